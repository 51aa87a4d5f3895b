"""Throughput of `notrig check` on a large real C/C++ corpus, against the floors under it.

Prints files/s and MB/s side by side, from one run, for:

    read        read every file's bytes (the floor no linter beats)
    parse x1    read + tree-sitter parse of every file, one process
    parse xN    the same on N processes (what notrig's runner could reach if it did no more)
    notrig      `notrig check --exit-zero --output-format concise --jobs N --no-cache CORPUS`,
                the installed console script as a subprocess (startup included, stdout dropped)

The modes are interleaved round by round (read, parse, notrig, read, ...), so a machine that
slows down part-way through slows every mode alike, and each figure is the median of the rounds.
Quote the ratios (notrig / parse, notrig / read), not the absolute times: those depend on the
machine; the ratios say how much work notrig does beyond parsing. See bench/README.md.

The default corpus is the headers of Eigen, GLM and Boost from Debian's packages, installed with
apt-get when missing and used where they lie: notrig only reads them.

    .venv/bin/python bench/throughput.py [--corpus DIR ...] [--jobs N] [--rounds 3]
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import re
import shutil
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import tree_sitter

from notrig.linter.languages import Language, language_for_path

DEFAULT_ROOTS = (Path("/usr/include/eigen3"), Path("/usr/include/glm"), Path("/usr/include/boost"))
# Debian names the Boost headers package after its version; the unversioned name is the fallback.
BOOST_PACKAGES = ("libboost1.74-dev", "libboost-dev")
OTHER_PACKAGES = {Path("/usr/include/eigen3"): "libeigen3-dev", Path("/usr/include/glm"): "libglm-dev"}
# The NT1 rules' byte prefilter: a file that names no inverse trig function is never parsed.
INVERSE_TRIG = re.compile(rb"\ba(?:cos|sin|tan)")
MB = 1_000_000


# ---------------------------------------------------------------------------------- corpus


@dataclass(frozen=True)
class Corpus:
    roots: tuple[Path, ...]
    files: tuple[str, ...]  # only files whose extension notrig knows
    total_bytes: int
    inverse_trig_files: int


def apt_candidate(package: str) -> bool:
    """Whether apt knows a version of `package` it could install (needs fresh package lists)."""
    result = subprocess.run(["apt-cache", "policy", package], capture_output=True, text=True)
    return any(
        line.strip().startswith("Candidate:") and "(none)" not in line for line in result.stdout.splitlines()
    )


def as_root(command: list[str]) -> list[str]:
    if os.geteuid() == 0:
        return command
    if shutil.which("sudo") is None:
        sys.exit(f"not root and no sudo to run {' '.join(command)}; pass --corpus DIR instead")
    return ["sudo", *command]


def ensure_default_roots() -> tuple[Path, ...]:
    """The default corpus roots, installing their Debian packages only when a root is absent."""
    missing = [root for root in DEFAULT_ROOTS if not root.is_dir()]
    if not missing:
        return DEFAULT_ROOTS
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    # Before an update apt-cache may know no package at all (a fresh machine has no lists).
    subprocess.run(as_root(["apt-get", "update"]), check=True, env=env, stdout=subprocess.DEVNULL)
    packages = [OTHER_PACKAGES[root] for root in missing if root in OTHER_PACKAGES]
    if Path("/usr/include/boost") in missing:
        boost = next((name for name in BOOST_PACKAGES if apt_candidate(name)), None)
        if boost is None:
            sys.exit(f"apt knows none of {', '.join(BOOST_PACKAGES)}; pass --corpus DIR")
        packages.append(boost)
    print(f"installing {' '.join(packages)} (apt-get)", file=sys.stderr)
    command = ["apt-get", "install", "-y", "--no-install-recommends", *packages]
    subprocess.run(as_root(command), check=True, env=env, stdout=subprocess.DEVNULL)
    return DEFAULT_ROOTS


def source_files(roots: tuple[Path, ...]) -> list[str]:
    files = []
    for root in roots:
        for folder, _, names in os.walk(root):
            for name in sorted(names):
                path = os.path.join(folder, name)
                if language_for_path(path) is not None and os.path.isfile(path):
                    files.append(path)
    return files


def build_corpus(roots: tuple[Path, ...]) -> Corpus:
    """Lists the corpus and reads it once, untimed: the counts, and the OS page cache warmed
    so that the first timed round of any mode does not pay for the disk."""
    files = source_files(roots)
    total = 0
    inverse_trig = 0
    for path in files:
        data = Path(path).read_bytes()
        total += len(data)
        inverse_trig += INVERSE_TRIG.search(data) is not None
    return Corpus(roots, tuple(files), total, inverse_trig)


# ---------------------------------------------------------------------------------- modes


def read_all(files: tuple[str, ...]) -> int:
    total = 0
    for path in files:
        with open(path, "rb") as handle:
            total += len(handle.read())
    return total


_parsers: dict[str, tree_sitter.Parser] = {}  # per process; a worker builds each language's parser once


def parse_files(files: list[str] | tuple[str, ...]) -> int:
    total = 0
    for path in files:
        language: Language | None = language_for_path(path)
        assert language is not None  # source_files kept only known extensions
        parser = _parsers.get(language.name)
        if parser is None:
            parser = _parsers[language.name] = language.parser()
        with open(path, "rb") as handle:
            data = handle.read()
        parser.parse(data)
        total += len(data)
    return total


def prefilter_parse(files: tuple[str, ...]) -> int:
    """Read every file, parse only those notrig's byte prefilter lets through (its default
    rules): the floor under `notrig check` in one process."""
    from notrig.linter.runner import prefilter
    from notrig.rules import RULES

    selection = prefilter(frozenset(r.code for r in RULES if r.default_enabled))
    parsed = 0
    for path in files:
        with open(path, "rb") as handle:
            data = handle.read()
        if selection.wanted(data):
            parse_files([path])
            parsed += 1
    return parsed


def chunks(files: tuple[str, ...], count: int) -> list[list[str]]:
    # Many more chunks than workers, so one chunk of huge headers does not leave the rest idle.
    size = max(1, len(files) // (count * 16))
    return [list(files[i : i + size]) for i in range(0, len(files), size)]


def parse_parallel(files: tuple[str, ...], jobs: int) -> int:
    """Pool start-up is inside the timing, as notrig's own start-up is inside its figure."""
    with multiprocessing.get_context("spawn" if sys.platform != "linux" else "fork").Pool(jobs) as pool:
        return sum(pool.imap_unordered(parse_files, chunks(files, jobs)))


def notrig_command() -> list[str] | None:
    """The console script beside this interpreter (a venv's bin/), else the one on PATH."""
    beside = Path(sys.executable).parent / "notrig"
    if beside.is_file() and os.access(beside, os.X_OK):
        return [str(beside)]
    found = shutil.which("notrig")
    return [found] if found else None


class NotrigFailed(Exception):
    pass


def run_notrig(command: list[str], roots: tuple[Path, ...], jobs: int) -> None:
    """The whole command: start-up, discovery, prefilter, parse, every default rule, report."""
    args = [*command, "check", "--exit-zero", "--output-format", "concise", "--jobs", str(jobs), "--no-cache"]
    result = subprocess.run(
        [*args, *map(str, roots)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )
    if result.returncode != 0:
        last = (result.stderr.strip().splitlines() or ["(no message)"])[-1]
        raise NotrigFailed(f"exit {result.returncode}: {last[:80]}")


# ---------------------------------------------------------------------------------- timing


@dataclass
class Mode:
    name: str
    seconds: list[float] = field(default_factory=list)
    problem: str = ""  # why there is no figure: "not installed", an error

    def median(self) -> float | None:
        return statistics.median(self.seconds) if self.seconds and not self.problem else None


def timed(mode: Mode, action: Callable[[], object]) -> None:
    if mode.problem:
        return
    start = time.perf_counter()
    try:
        action()
    except NotrigFailed as failure:
        mode.problem = f"failed ({failure})"
        return
    mode.seconds.append(time.perf_counter() - start)


def measure(corpus: Corpus, jobs: int, rounds: int) -> list[Mode]:
    read, parse1, parsen = Mode("read"), Mode("parse x1"), Mode(f"parse x{jobs}")
    floor, notrig1, notrig = Mode("prefilter+parse x1"), Mode("notrig --jobs 1"), Mode(f"notrig --jobs {jobs}")
    command = notrig_command()
    if command is None:
        notrig.problem = notrig1.problem = "not installed"
    for number in range(1, rounds + 1):
        print(f"round {number}/{rounds}", file=sys.stderr)
        timed(read, lambda: read_all(corpus.files))
        timed(parse1, lambda: parse_files(corpus.files))
        timed(parsen, lambda: parse_parallel(corpus.files, jobs))
        timed(floor, lambda: prefilter_parse(corpus.files))
        timed(notrig1, lambda: run_notrig(command or [], corpus.roots, 1))
        timed(notrig, lambda: run_notrig(command or [], corpus.roots, jobs))
    return [read, parse1, parsen, floor, notrig1, notrig]


# ---------------------------------------------------------------------------------- report


def print_report(corpus: Corpus, modes: list[Mode], jobs: int, rounds: int) -> None:
    files, megabytes = len(corpus.files), corpus.total_bytes / MB
    print(f"corpus: {', '.join(map(str, corpus.roots))}")
    print(f"  {files} files with a known extension, {megabytes:.1f} MB")
    share = corpus.inverse_trig_files / files if files else 0.0
    print(f"  {corpus.inverse_trig_files} files naming an inverse trig function ({share:.1%}; the NT1 byte prefilter passes these)")
    print(f"  cpus: {os.cpu_count()}, jobs: {jobs}, rounds: {rounds} (median shown)")
    print()
    read_s = modes[0].median()
    print(f"{'mode':<18} {'median s':>9} {'files/s':>10} {'MB/s':>9} {'x read':>8}")
    for mode in modes:
        seconds = mode.median()
        if seconds is None:
            print(f"{mode.name:<18} notrig: {mode.problem}")
            continue
        slower = f"{seconds / read_s:.1f}" if read_s else "-"
        print(f"{mode.name:<18} {seconds:9.3f} {files / seconds:10.0f} {megabytes / seconds:9.1f} {slower:>8}")
    by_name = {mode.name: mode.median() for mode in modes}
    print()
    for top, base in ((f"notrig --jobs {jobs}", f"parse x{jobs}"), (f"notrig --jobs {jobs}", "read"),
                      ("notrig --jobs 1", "parse x1"), ("notrig --jobs 1", "prefilter+parse x1"),
                      (f"notrig --jobs {jobs}", "notrig --jobs 1")):
        a, b = by_name.get(top), by_name.get(base)
        if a and b:
            print(f"{top} / {base:<20} {a / b:6.2f}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--corpus", type=Path, action="append", metavar="DIR",
                        help="an existing folder to use (repeatable); default: Eigen, GLM, Boost headers")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="processes (default: cpu count)")
    parser.add_argument("--rounds", type=int, default=3, help="interleaved rounds; the median is shown")
    args = parser.parse_args(argv)
    if args.jobs < 1 or args.rounds < 1:
        parser.error("--jobs and --rounds must be at least 1")
    if args.corpus:
        for root in args.corpus:
            if not root.is_dir():
                parser.error(f"--corpus {root}: not a folder")
        roots = tuple(args.corpus)
    else:
        roots = ensure_default_roots()
    corpus = build_corpus(roots)
    if not corpus.files:
        parser.error("the corpus holds no file with an extension notrig knows")
    print_report(corpus, measure(corpus, args.jobs, args.rounds), args.jobs, args.rounds)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
