# ast-grep project for bench/corpus.py: the NT1 round trips (NT101-NT104) written the fast way,
# the callee's name constrained first. Ours, written for this benchmark.
ruleDirs:
  - rules
# Map every extension notrig reads as C++ to C++ here too (ast-grep reads `.h` as C by default,
# and knows nothing of `.inl` / `.ipp`), so both tools see the same files with the same grammar.
languageGlobs:
  cpp: ["*.h", "*.hh", "*.hpp", "*.hxx", "*.inl", "*.ipp", "*.cc", "*.cpp", "*.cxx"]
