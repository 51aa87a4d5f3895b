"""Inputs the fuzzer (bench/fuzz.py) found, replayed through the properties it checks.

tests/fuzz_corpus/crashes/ holds every input that once crashed notrig or broke a property;
tests/fuzz_corpus/seeds/ holds a few small inputs of the fuzzer's corpus that reached new code.
An input's first byte picks the language (as in the fuzzer), the rest is the file. Each must be
checked and fixed without an internal error, the fix must add no parse error, a second fix must
change nothing, and a plain check afterwards must be clean of errors too.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from notrig.linter.languages import LANGUAGES
from notrig.linter.runner import CheckOptions, FileResult, check_file, detect_encoding
from notrig.linter.syntax import error_count
from notrig.rules import RULES

CORPUS = Path(__file__).resolve().parent / "fuzz_corpus"
# The fuzzer's own table of what the first input byte means: a replay must read an input as the
# fuzzer did (bench/fuzz.py imports atheris only when it fuzzes, so importing it here is cheap).
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
from fuzz import EXTENSIONS, LANGUAGES as ORDER  # noqa: E402

ENABLED = frozenset(r.code for r in RULES)
INPUTS = sorted(CORPUS.glob("*/*.bin"))


def parse_errors(data: bytes, language: str) -> int:
    return error_count(LANGUAGES[language].parser().parse(detect_encoding(data).decode(data)).root_node)


def no_internal_error(result: FileResult) -> None:
    assert result.error is None or "internal error" not in result.error, result.error
    assert not any("internal error" in w or "nested too deeply" in w for w in result.warnings), result.warnings


def test_the_corpus_is_there() -> None:
    assert (CORPUS / "seeds").is_dir() and any((CORPUS / "seeds").iterdir())


@pytest.mark.parametrize("input_path", INPUTS, ids=[f"{p.parent.name}/{p.stem}" for p in INPUTS])
def test_replayed_input_holds_the_properties(input_path: Path, tmp_path: Path) -> None:
    data = input_path.read_bytes()
    if not data:
        return
    language = ORDER[data[0] % len(ORDER)]
    src = data[1:]
    path = tmp_path / f"input{EXTENSIONS[language]}"
    path.write_bytes(src)
    fixing = CheckOptions(ENABLED, fix=True, unsafe_fixes=True)

    first = check_file(str(path), language, fixing)
    no_internal_error(first)
    fixed = path.read_bytes()
    if fixed != src:
        assert parse_errors(fixed, language) <= parse_errors(src, language)
    second = check_file(str(path), language, fixing)
    no_internal_error(second)
    if not any("passes" in w for w in first.warnings):
        assert path.read_bytes() == fixed, "a second --fix changed the file again"
    no_internal_error(check_file(str(path), language, CheckOptions(ENABLED)))
