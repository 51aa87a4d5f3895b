"""The verification harness: every rewrite notrig ships is proven here before it ships.

Not part of the wheel (it needs numpy, sympy, mpmath, compilers and Mesa): it runs from the
repository, through the tests (tests/test_verify_*.py, tests/test_run_fixtures.py) and through
`scripts/verify`, which regenerates the measured figures in rules/measured.json that
`notrig rule CODE` prints and the docs tabulate.

    expressions.py  a rewrite's pattern and template as one small expression language,
                    evaluated by sympy (identity), mpmath (ground truth) and numpy (float32 and
                    float64, each operation rounded in that precision)
    sampling.py     inputs per domain: uniform plus clusters at the edges
    accuracy.py     max and mean error in ulps, naive vs rewrite
    identity.py     the symbolic check, with an exact rational fallback
    plan.py         what is verified: every (pattern, form) of every rule, and the catalog's
                    figures for the forms notrig avoids
    record.py       all figures into rules/measured.json (scripts/verify)
    execute.py      the fixtures compiled and run before and after `notrig --fix --unsafe-fixes`
    functions.py    the fixture functions a run can call (tree-sitter)
    native.py       C, C++ and CUDA drivers, built with gcc/g++ and run
    widen.py        the original rebuilt with float and double widened to long double
    gpu.py          GLSL and HLSL (through SPIR-V and spirv-cross) on Mesa's llvmpipe
    values.py       when two results agree
"""
