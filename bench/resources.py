"""Resource bounds of `notrig check` (and `--fix`) on inputs built to be extreme.

Each case runs the installed console script as a child process and prints its wall time, its
peak resident memory (ru_maxrss of that child, from wait4), its exit code and what it said:

    big file       a 50 MB C file, at the default --max-file-size (skipped, with a message)
                   and with the limit raised (checked, then fixed)
    many files     100 000 small files in one tree, 1 in 100 with a smell
    deep nesting   10 000-deep `((((x))))`, `-(-(-(x)))`, `a+(a+(a+x))`, each around a smell;
                   and smells nested in smells (`cos(acos(cos(acos(...))))`, 1 000 deep)
    long line      a 1 MB line holding ~29 000 smells (full text output: its size is printed)

A RecursionError or a traceback is a failure, as is a case that prints no finding where it must.
Exits 1 when any case failed. Minutes on a small machine; not part of the test suite (tests/
test_resources.py holds the cheap checks CI runs).

    .venv/bin/python bench/resources.py [--only NAME] [--scale 0.1] [--jobs N]
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from notrig.linter.config import DEFAULT_MAX_FILE_SIZE

HEADER = "#include <math.h>\n"
SMELLY = "float f{i}(float x) {{ return cosf(acosf(x)) * 2.0f; }}\n"
PLAIN = "float g{i}(float x, float y) {{ float r = x * y + 1.0f; return r > 0.0f ? r : -r; }}\n"


def notrig() -> str:
    beside = Path(sys.executable).parent / "notrig"
    return str(beside) if beside.exists() else shutil.which("notrig") or sys.exit("notrig is not installed")


@dataclass
class Outcome:
    seconds: float
    peak_mib: float
    code: int
    stdout_bytes: int
    stdout_ends: str  # the first and the last 4 KiB
    stderr: str


def run(args: list[str], cwd: Path) -> Outcome:
    """Run notrig as a child. The peak RSS is wait4's ru_maxrss: on Linux the largest of that
    process and the workers it reaped, each on its own (not their sum)."""
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        started = time.monotonic()
        proc = subprocess.Popen([notrig(), *args], cwd=cwd, stdout=out, stderr=err)
        _, status, usage = os.wait4(proc.pid, 0)
        seconds = time.monotonic() - started
        proc.returncode = os.waitstatus_to_exitcode(status)
        size = out.tell()
        out.seek(0)
        ends = out.read(4096)
        out.seek(max(0, size - 4096))
        ends += out.read()
        err.seek(0)
        return Outcome(seconds, usage.ru_maxrss / 1024, proc.returncode, size, ends.decode(errors="replace"),
                       err.read().decode(errors="replace"))


@dataclass
class Case:
    name: str
    args: list[str]
    build: Callable[[Path], Path]  # writes the input under the folder, returns the path to check
    expect_code: tuple[int, ...]
    expect_stderr: str = ""  # a phrase stderr must hold ("" for none)
    note: str = ""


def big_file(size: int) -> Callable[[Path], Path]:
    def build(folder: Path) -> Path:
        path = folder / "big.c"
        with open(path, "w") as fh:
            fh.write(HEADER)
            i, written = 0, 0
            while written < size:
                chunk = "".join(PLAIN.format(i=i * 10 + k) for k in range(9)) + SMELLY.format(i=i)
                fh.write(chunk)
                written += len(chunk)
                i += 1
        return path
    return build


def many_files(count: int) -> Callable[[Path], Path]:
    def build(folder: Path) -> Path:
        root = folder / "tree"
        for i in range(count):
            sub = root / f"d{i // 1000:03d}"
            if i % 1000 == 0:
                sub.mkdir(parents=True)
            body = SMELLY.format(i=i) if i % 100 == 0 else PLAIN.format(i=i)
            (sub / f"f{i}.c").write_text(HEADER + body)
        return root
    return build


def nested(opening: str, closing: str, depth: int, params: str = "float x") -> Callable[[Path], Path]:
    def build(folder: Path) -> Path:
        path = folder / "deep.c"
        path.write_text(f"{HEADER}float f({params}) {{ return {opening * depth}cosf(acosf(x)){closing * depth}; }}\n")
        return path
    return build


def long_line(size: int) -> Callable[[Path], Path]:
    def build(folder: Path) -> Path:
        path = folder / "line.c"
        statement = "v += cosf(acosf(x)) + 1.0f; "
        path.write_text(f"{HEADER}float f(float x) {{ float v = 0.0f; {statement * (size // len(statement))}return v; }}\n")
        return path
    return build


def cases(scale: float, jobs: int) -> list[Case]:
    mb50 = int(50_000_000 * scale)
    files = max(100, int(100_000 * scale))
    deep = max(100, int(10_000 * scale))
    common = ["--no-cache", "--exit-zero", "--output-format", "concise", "--jobs", str(jobs)]
    raised = ["--max-file-size", str(mb50 + 10**6)]
    return [
        Case("big file, default limit", ["check", *common], big_file(mb50), (0,),
             "--max-file-size" if mb50 > DEFAULT_MAX_FILE_SIZE else "",
             "skipped with a message" if mb50 > DEFAULT_MAX_FILE_SIZE else "under the limit at this scale"),
        Case("big file, checked", ["check", *common, *raised], big_file(mb50), (0,)),
        Case("big file, fixed", ["check", "--fix", *common, *raised], big_file(mb50), (0,)),
        Case(f"{files} files, checked", ["check", *common], many_files(files), (0,)),
        Case(f"{files} files, fixed", ["check", "--fix", *common], many_files(files), (0,)),
        Case(f"parentheses {deep} deep, fixed", ["check", "--fix", *common], nested("(", ")", deep), (0,)),
        Case(f"unary minus {deep} deep, fixed", ["check", "--fix", *common], nested("-(", ")", deep), (0,)),
        Case(f"a+(a+(... {deep} deep, fixed", ["check", "--fix", *common],
             nested("a+(", ")", deep, "float a, float x"), (0,)),
        Case(f"smells nested {deep // 10} deep, fixed", ["check", "--fix", *common],
             nested("cosf(acosf(", "))", deep // 10), (0,), "passes",
             "MAX_PASSES fixes 10 levels per run; the rest stays, with a warning"),
        Case("1 MB line, checked (full text output)", ["check", "--no-cache", "--exit-zero", "--jobs", str(jobs)],
             long_line(int(1_000_000 * scale)), (0,)),
        Case("1 MB line, fixed", ["check", "--fix", *common], long_line(int(1_000_000 * scale)), (0,)),
    ]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", help="run the cases whose name holds this")
    parser.add_argument("--scale", type=float, default=1.0, help="shrink every input (0.1: a tenth)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    failures = 0
    print(f"{'case':44} {'input':>10} {'seconds':>8} {'peak MiB':>9} {'exit':>4} {'stdout':>10}  note")
    for case in cases(args.scale, args.jobs):
        if args.only and args.only not in case.name:
            continue
        with tempfile.TemporaryDirectory(prefix="notrig-resources-") as tmp:
            folder = Path(tmp)
            target = case.build(folder)
            size = sum(p.stat().st_size for p in target.rglob("*") if p.is_file()) if target.is_dir() \
                else target.stat().st_size
            outcome = run([*case.args, str(target)], folder)
        problems = []
        if outcome.code not in case.expect_code:
            problems.append(f"exit {outcome.code}")
        if "Traceback" in outcome.stderr or "RecursionError" in outcome.stderr:
            problems.append("traceback")
        if case.expect_stderr and case.expect_stderr not in outcome.stderr:
            problems.append(f"no {case.expect_stderr!r} message")
        if not case.expect_stderr and "error" in outcome.stderr:
            problems.append("an error reported")
        wanted = "" if case.expect_stderr == "--max-file-size" else " fixed" if "--fix" in case.args else "NT101"
        if wanted not in outcome.stdout_ends:
            problems.append(f"no {wanted.strip()!r} in the output")
        failures += bool(problems)
        note = "; ".join(problems) if problems else case.note
        print(f"{case.name:44} {size / 2**20:>8.1f}MB {outcome.seconds:>8.1f} {outcome.peak_mib:>9.0f} "
              f"{outcome.code:>4} {outcome.stdout_bytes / 2**20:>8.2f}MB  {'FAIL: ' if problems else ''}{note}",
              flush=True)
        if problems:
            print("    stderr: " + outcome.stderr[-1000:].replace("\n", "\n    "), file=sys.stderr)
    print(f"failures: {failures}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
