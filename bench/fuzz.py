"""Coverage-guided fuzzing of `check` and `--fix` on arbitrary bytes, every language (atheris).

The first byte of an input picks the language (c, cpp, cuda, glsl, hlsl, metal), the rest is the
file. Each input goes through the real `check_file` on a file in a scratch folder, with fixes on
(unsafe ones too) and written back; then, as properties, the fixed file must have no more parse
errors than the input, a second fix must change nothing, and a plain check must raise nothing.
A crash is any exception, an "internal error" the runner reported, or a property broken.

Seeds are every file under fixtures/. The fuzzer runs in child processes (libFuzzer stops at the
first crash; the parent saves the input under tests/fuzz_corpus/crashes/ and starts a new child
until the time is spent), then prints the time fuzzed, the executions and the crashes.
Not part of CI's default run: minutes, not seconds.

    .venv/bin/pip install -e '.[fuzz]'
    nice -n 19 .venv/bin/python bench/fuzz.py --seconds 300
"""

from __future__ import annotations

import argparse
import hashlib
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
FIXTURES = REPO / "fixtures"
CRASHES = REPO / "tests" / "fuzz_corpus" / "crashes"
LANGUAGES = ("c", "cpp", "cuda", "glsl", "hlsl", "metal")
EXTENSIONS = {"c": ".c", "cpp": ".cpp", "cuda": ".cu", "glsl": ".comp", "hlsl": ".hlsl", "metal": ".metal"}


# --------------------------------------------------------------------------- the target (child)


class PropertyBroken(AssertionError):
    pass


def make_target(scratch: Path):  # type: ignore[no-untyped-def]
    import atheris

    with atheris.instrument_imports(include=["notrig"]):
        from notrig.linter import runner
        from notrig.linter.languages import LANGUAGES as BY_NAME
        from notrig.linter.syntax import error_count
        from notrig.rules import RULES

    enabled = frozenset(r.code for r in RULES)
    fixing = runner.CheckOptions(enabled, fix=True, unsafe_fixes=True)
    checking = runner.CheckOptions(enabled)

    def crashed(result: runner.FileResult) -> str | None:
        message = result.error or ""
        return message if "internal error" in message else None

    def test_one_input(data: bytes) -> None:
        if not data:
            return
        language = LANGUAGES[data[0] % len(LANGUAGES)]
        src = data[1:]
        path = scratch / f"input{EXTENSIONS[language]}"
        path.write_bytes(src)
        result = runner.check_file(str(path), language, fixing)
        if (message := crashed(result)) is not None:
            # Again without the runner's net, for the traceback.
            runner.fix_source(src, BY_NAME[language], fixing, str(path), runner.FileResult(str(path)))
            raise PropertyBroken(message)
        if result.error:
            raise PropertyBroken(f"unexpected error: {result.error}")
        for warning in result.warnings:
            if "internal error" in warning or "skipped:" in warning and "nested" in warning:
                raise PropertyBroken(warning)
        fixed = path.read_bytes()
        if fixed != src:
            parser = BY_NAME[language].parser()
            # Measured on the text the parser sees (UTF-16 files are parsed as UTF-8).
            encoding = runner.detect_encoding(src)
            before = error_count(parser.parse(encoding.decode(src)).root_node)
            after = error_count(parser.parse(encoding.decode(fixed)).root_node)
            if after > before:
                raise PropertyBroken(f"the fix added parse errors: {before} -> {after}")
            again = runner.check_file(str(path), language, fixing)
            capped = any("passes" in w for w in result.warnings)
            if path.read_bytes() != fixed and not capped:
                raise PropertyBroken("a second --fix changed the file again")
            if crashed(again):
                raise PropertyBroken(str(again.error))
        plain = runner.check_file(str(path), language, checking)
        if crashed(plain):
            raise PropertyBroken(str(plain.error))

    return test_one_input


def child(args: argparse.Namespace, libfuzzer_args: list[str]) -> None:
    import atheris

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 10_000))
    with tempfile.TemporaryDirectory(prefix="notrig-fuzz-", dir="/dev/shm" if os.path.isdir("/dev/shm") else None) as tmp:
        target = make_target(Path(tmp))
        atheris.Setup([sys.argv[0], *libfuzzer_args], target)
        atheris.Fuzz()


# --------------------------------------------------------------------------- the driver (parent)


def seed_corpus(folder: Path) -> int:
    """Every fixture, prefixed with its language's byte."""
    count = 0
    for path in sorted(FIXTURES.rglob("*")):
        if not path.is_file():
            continue
        language = path.relative_to(FIXTURES).parts[0]
        if language not in LANGUAGES:
            continue
        data = bytes([LANGUAGES.index(language)]) + path.read_bytes()
        (folder / hashlib.sha1(data).hexdigest()).write_bytes(data)
        count += 1
    return count


@dataclass
class Totals:
    seconds: float = 0.0
    executions: int = 0
    crashes: int = 0
    children: int = 0


_EXECS = re.compile(r"stat::number_of_executed_units:\s*(\d+)")
_PROGRESS = re.compile(r"^#(\d+)\s", re.M)


def executions_of(log: str) -> int:
    found = _EXECS.findall(log)
    if found:
        return int(found[-1])
    progress = _PROGRESS.findall(log)
    return int(progress[-1]) if progress else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=int, default=120, help="total time to fuzz")
    parser.add_argument("--max-len", type=int, default=4096, help="longest input, in bytes")
    parser.add_argument("--corpus", type=Path, help="keep the working corpus here (default: a temporary folder)")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args, rest = parser.parse_known_args()
    if args.child:
        child(args, rest)
        return 0
    try:
        import atheris  # noqa: F401
    except ImportError:
        sys.exit("atheris is not installed: .venv/bin/pip install -e '.[fuzz]'")

    with tempfile.TemporaryDirectory(prefix="notrig-fuzz-corpus-") as tmp:
        corpus = args.corpus or Path(tmp) / "corpus"
        corpus.mkdir(parents=True, exist_ok=True)
        seeds = seed_corpus(corpus)
        artifacts = Path(tmp) / "artifacts"
        artifacts.mkdir()
        totals = Totals()
        deadline = time.monotonic() + args.seconds
        while (left := int(deadline - time.monotonic())) > 0:
            command = [sys.executable, __file__, "--child", f"-max_total_time={left}", f"-max_len={args.max_len}",
                       "-timeout=20", "-rss_limit_mb=3072", "-print_final_stats=1",
                       f"-artifact_prefix={artifacts}/", str(corpus)]
            started = time.monotonic()
            proc = subprocess.run(command, capture_output=True, text=True, errors="replace")
            totals.seconds += time.monotonic() - started
            totals.children += 1
            totals.executions += executions_of(proc.stderr)
            found = sorted(artifacts.iterdir())
            for artifact in found:
                CRASHES.mkdir(parents=True, exist_ok=True)
                kind = artifact.name.split("-")[0]  # crash, timeout, oom, slow-unit
                dest = CRASHES / f"{kind}-{hashlib.sha1(artifact.read_bytes()).hexdigest()[:16]}.bin"
                shutil.move(artifact, dest)
                totals.crashes += 1
                trace = [line for line in proc.stderr.splitlines() if "Error" in line or "Exception" in line]
                print(f"crash saved: {dest.relative_to(REPO)}: {trace[-1] if trace else kind}", file=sys.stderr)
            if not found and proc.returncode != 0:
                print(proc.stderr[-3000:], file=sys.stderr)
                print(f"fuzzer child exited {proc.returncode} without an artifact; stopping", file=sys.stderr)
                break
            if not found:
                break  # the child used up its time
        corpus_size = sum(1 for _ in corpus.iterdir())
    print(f"fuzzed for {totals.seconds:.0f} s ({totals.children} fuzzer process{'es' if totals.children != 1 else ''})")
    print(f"executions: {totals.executions} ({totals.executions / max(totals.seconds, 1e-9):.0f}/s)")
    print(f"seeds: {seeds}, corpus at the end: {corpus_size}")
    print(f"crashes: {totals.crashes}" + (f" (saved under {CRASHES.relative_to(REPO)})" if totals.crashes else ""))
    return 1 if totals.crashes else 0


if __name__ == "__main__":
    sys.exit(main())
