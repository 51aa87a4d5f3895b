"""Every fixture, and every expected fix output beside it, compiles with the real compiler.

A fixture lives under fixtures/<language>/ (subfolders allowed); its expected output after
fixes is the same name plus `.fixed` (`foo.c` -> `foo.c.fixed`). A rewrite that reads right but
does not compile is worse than the smell it replaced, so both files go through the language's
compiler:

    c      gcc -std=c11 -Wall -fsyntax-only -x c
    cpp    g++ -std=c++17 -Wall -fsyntax-only -x c++
    cuda   g++ as C++17, with __global__/__device__/__host__ defined away (no nvcc here)
    glsl   glslangValidator -S <stage>, the stage from the extension (.glsl: comp)
    hlsl   glslangValidator -D -V -S comp -e main (a compute shader with entry point `main`)
    metal  no compiler exists here: the .fixed file must parse (tree-sitter, C++ grammar) with
           no more ERROR/MISSING nodes than its source

The folder names the language (a `.h` under fixtures/c/ is compiled as C); the extension only
picks the GLSL stage. A file is a fixture source when notrig knows its extension; anything else
(notes, expected JSON) is left alone.

Opting out: a fixture that cannot compile on purpose (a fragment, a deliberate error) contains
the line comment `// notrig-test: no-compile`; its compile test, and that of its .fixed file,
is then reported as skipped with that reason. The Metal parse check still applies.

rules/reference/ is on the include path, so a fix that adds `#include "trigfree.h"` compiles;
so is Eigen's /usr/include/eigen3 for C++ and CUDA (the rotation fixtures use Eigen types).
"""

from __future__ import annotations

import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import pytest
import tree_sitter

from notrig.linter.languages import LANGUAGES, language_for_path
from tools import FIXTURES, REPO, require_tool

LANGUAGE_DIRS = ("c", "cpp", "cuda", "metal", "glsl", "hlsl")
FIXED_SUFFIX = ".fixed"
REFERENCE = REPO / "rules" / "reference"
EIGEN = "-I/usr/include/eigen3"  # Debian's libeigen3-dev (scripts/install-deps)
NO_COMPILE = re.compile(r"//\s*notrig-test:\s*no-compile\b")
COMPILE_TIMEOUT_S = 120

# glslang names its stages after the extensions it knows; the other GLSL extensions notrig
# accepts are mapped onto them, and a bare .glsl is taken as a compute shader.
GLSL_STAGES = {
    ".comp": "comp", ".vert": "vert", ".frag": "frag", ".geom": "geom", ".tesc": "tesc",
    ".tese": "tese", ".glsl": "comp", ".vs": "vert", ".fs": "frag", ".gs": "geom",
    ".rgen": "rgen", ".rchit": "rchit", ".rmiss": "rmiss", ".rahit": "rahit", ".rint": "rint",
    ".rcall": "rcall", ".mesh": "mesh", ".task": "task",
}  # fmt: skip


@dataclass(frozen=True)
class FixtureFile:
    path: Path
    language: str  # the fixtures/<language>/ folder it lives in

    @property
    def source_name(self) -> str:
        """The name the file has as a fixture source: `foo.c` for both foo.c and foo.c.fixed."""
        name = self.path.name
        return name[: -len(FIXED_SUFFIX)] if self.is_fixed else name

    @property
    def is_fixed(self) -> bool:
        return self.path.name.endswith(FIXED_SUFFIX)

    @property
    def source(self) -> Path:
        return self.path.with_name(self.source_name)

    @property
    def extension(self) -> str:
        return Path(self.source_name).suffix.lower()

    @property
    def test_id(self) -> str:
        return self.path.relative_to(FIXTURES).as_posix()


def fixture_files() -> list[FixtureFile]:
    """Fixture sources and .fixed outputs present now (collection time), in a stable order."""
    found = []
    for language in LANGUAGE_DIRS:
        folder = FIXTURES / language
        if not folder.is_dir():
            continue
        for path in sorted(folder.rglob("*")):
            if not path.is_file():
                continue
            candidate = FixtureFile(path, language)
            if language_for_path(candidate.source_name) is not None:
                found.append(candidate)
    return found


def opts_out(fixture: FixtureFile) -> bool:
    """A file opts out when it, or (for a .fixed file) its source, has the no-compile comment."""
    texts = [fixture.path]
    if fixture.is_fixed and fixture.source.is_file():
        texts.append(fixture.source)
    return any(NO_COMPILE.search(p.read_text(encoding="utf-8", errors="replace")) for p in texts)


def compile_params() -> list[object]:
    params = []
    for fixture in fixture_files():
        if fixture.language == "metal":
            continue
        marks = [pytest.mark.skip(reason="opted out: // notrig-test: no-compile")] if opts_out(fixture) else []
        params.append(pytest.param(fixture, id=fixture.test_id, marks=marks))
    return params


def metal_fixed_params() -> list[object]:
    return [
        pytest.param(f, id=f.test_id) for f in fixture_files() if f.language == "metal" and f.is_fixed
    ]


def copy_with_extension(fixture: FixtureFile, extension: str, tmp_path: Path) -> Path:
    """glslang reads the stage and the input language from the extension, which a .fixed
    file hides; compile a copy that has the extension it needs."""
    copy = tmp_path / (Path(fixture.source_name).stem + extension)
    shutil.copyfile(fixture.path, copy)
    return copy


def compiler_command(fixture: FixtureFile, tmp_path: Path) -> list[str]:
    path = str(fixture.path)
    include = f"-I{REFERENCE}"
    if fixture.language == "c":
        return [require_tool("gcc"), "-std=c11", "-Wall", "-fsyntax-only", include, "-x", "c", path]
    if fixture.language == "cpp":
        return [require_tool("g++"), "-std=c++17", "-Wall", "-fsyntax-only", include, EIGEN, "-x", "c++", path]
    if fixture.language == "cuda":
        qualifiers = ["-D__global__=", "-D__device__=", "-D__host__=", "-D__forceinline__=inline"]
        return [require_tool("g++"), "-std=c++17", "-fsyntax-only", include, EIGEN, "-x", "c++", *qualifiers, path]
    # glslang compiles a copy in tmp_path, so the fixture's own folder goes on the include path.
    includes = [include, f"-I{fixture.path.parent}"]
    if fixture.language == "glsl":
        stage = GLSL_STAGES.get(fixture.extension, "comp")
        copy = copy_with_extension(fixture, "." + stage, tmp_path)
        return [require_tool("glslangValidator"), *includes, "-S", stage, str(copy)]
    if fixture.language == "hlsl":
        copy = copy_with_extension(fixture, ".hlsl", tmp_path)
        return [require_tool("glslangValidator"), "-D", "-V", *includes, "-S", "comp", "-e", "main", str(copy), "-o", "/dev/null"]  # fmt: skip
    raise AssertionError(f"no compiler for language {fixture.language!r}")


@pytest.mark.parametrize("fixture", compile_params())
def test_fixture_compiles(fixture: FixtureFile, tmp_path: Path) -> None:
    command = compiler_command(fixture, tmp_path)
    result = subprocess.run(
        command, capture_output=True, text=True, timeout=COMPILE_TIMEOUT_S, cwd=fixture.path.parent
    )
    assert result.returncode == 0, (
        f"{fixture.test_id} does not compile (add `// notrig-test: no-compile` if intended)\n"
        f"$ {' '.join(command)}\n{result.stdout}{result.stderr}"
    )


def syntax_problems(tree: tree_sitter.Tree) -> int:
    """How many ERROR and MISSING nodes the tree has."""
    count = 0
    cursor = tree.walk()
    while True:
        node = cursor.node
        if node is not None and (node.is_error or node.is_missing):
            count += 1
        if cursor.goto_first_child() or cursor.goto_next_sibling():
            continue
        while cursor.goto_parent():
            if cursor.goto_next_sibling():
                break
        else:
            return count


@pytest.mark.parametrize("fixture", metal_fixed_params())
def test_metal_fixed_parses_no_worse_than_source_no_compiler(fixture: FixtureFile) -> None:
    assert fixture.source.is_file(), f"{fixture.test_id} has no source {fixture.source_name} beside it"
    parser = LANGUAGES["metal"].parser()
    before = syntax_problems(parser.parse(fixture.source.read_bytes()))
    after = syntax_problems(parser.parse(fixture.path.read_bytes()))
    assert after <= before, (
        f"{fixture.test_id}: {after} ERROR/MISSING nodes after the fix, {before} in the source"
    )


def test_fixture_dirs_exist() -> None:
    """Every language has fixtures: an empty folder would make its compile tests vanish."""
    sources: dict[str, int] = {language: 0 for language in LANGUAGE_DIRS}
    for fixture in fixture_files():
        if not fixture.is_fixed:
            sources[fixture.language] += 1
    empty = [language for language, count in sources.items() if count == 0]
    assert not empty, f"no fixture sources under {FIXTURES}/ for: {', '.join(empty)}"
