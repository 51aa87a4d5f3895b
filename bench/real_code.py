"""`notrig check --fix --unsafe-fixes` over a copy of large real trees, then proof it did no harm.

The corpus is the headers of Debian's packages: Eigen, GLM and Boost (what bench/throughput.py
uses), plus OGRE, Bullet, Irrlicht and OpenSceneGraph where they are installed (`dpkg -l`).
They are copied to a scratch folder and fixed there; then:

    parse-checked    every changed file re-parsed: no more tree-sitter errors than before
    compile-sampled  a sample of the changed C/C++ files, each as `#include <it>` in a
                     translation unit, and each package's umbrella header, with
                     `g++ -std=c++17 -fsyntax-only`, first against the original tree, then
                     against the fixed copy: what compiled before must compile after

Prints files, findings, files changed, parse-checked, compile-sampled (and how many of the
sample did not compile even before), failures; exits 1 on any failure.

    .venv/bin/python bench/real_code.py [--sample 40] [--jobs 2] [--keep DIR]
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from notrig.linter.languages import language_for_path
from notrig.linter.syntax import error_count

INCLUDE = Path("/usr/include")


@dataclass(frozen=True)
class Package:
    name: str
    dpkg: tuple[str, ...]  # any one of these installed
    roots: tuple[str, ...]  # folders under /usr/include it owns
    include_dirs: tuple[str, ...]  # -I folders under /usr/include its headers expect
    umbrellas: tuple[str, ...]  # headers that pull in most of it


PACKAGES = (
    Package("eigen", ("libeigen3-dev",), ("eigen3",), ("eigen3",), ("Eigen/Dense", "Eigen/Geometry")),
    Package("glm", ("libglm-dev",), ("glm",), ("",), ("glm/glm.hpp", "glm/ext.hpp")),
    Package("boost", ("libboost1.74-dev", "libboost-dev"), ("boost",), ("",),
            ("boost/math/quaternion.hpp", "boost/qvm.hpp", "boost/geometry.hpp")),
    Package("ogre", ("libogre-1.12-dev",), ("OGRE",), ("OGRE",), ("Ogre.h",)),
    Package("bullet", ("libbullet-dev",), ("bullet",), ("bullet",), ("btBulletDynamicsCommon.h",)),
    Package("irrlicht", ("libirrlicht-dev",), ("irrlicht",), ("irrlicht",), ("irrlicht.h",)),
    Package("openscenegraph", ("libopenscenegraph-dev",),
            ("osg", "osgAnimation", "osgUtil", "osgViewer", "osgGA", "osgSim", "osgParticle"), ("",),
            ("osg/Quat", "osg/Matrixd")),
)
CXX_LANGUAGES = {"c", "cpp", "cuda"}
SUMMARY = re.compile(r"Found (\d+) errors? \((\d+) fixed, (\d+) remaining\)")


def installed(package: Package) -> bool:
    for name in package.dpkg:
        proc = subprocess.run(["dpkg-query", "-W", "-f=${Status}", name], capture_output=True, text=True)
        if proc.returncode == 0 and "install ok installed" in proc.stdout:
            return all((INCLUDE / root).is_dir() for root in package.roots)
    return False


def notrig() -> str:
    beside = Path(sys.executable).parent / "notrig"
    return str(beside) if beside.exists() else shutil.which("notrig") or sys.exit("notrig is not installed")


def known_files(root: Path) -> list[Path]:
    return sorted(p for p in root.rglob("*") if p.is_file() and not p.is_symlink() and language_for_path(p))


@dataclass
class Report:
    files: int = 0
    findings: int = 0
    fixed: int = 0
    changed: int = 0
    parse_checked: int = 0
    compile_sampled: int = 0
    compile_not_before: int = 0
    failures: list[str] = field(default_factory=list)


def errors_of(data: bytes, path: Path) -> int:
    language = language_for_path(path)
    assert language is not None
    return error_count(language.parser().parse(data).root_node)


def compiles(header: str, include_root: Path, packages: list[Package]) -> tuple[bool, str]:
    flags = [f"-I{include_root / d}" if d else f"-I{include_root}" for p in packages for d in p.include_dirs]
    source = f"#include <{header}>\nint main() {{ return 0; }}\n"
    proc = subprocess.run(["g++", "-std=c++17", "-fsyntax-only", "-w", "-DGLM_ENABLE_EXPERIMENTAL",
                           *dict.fromkeys(flags), "-x", "c++", "-"], input=source, capture_output=True, text=True,
                          timeout=600)
    return proc.returncode == 0, proc.stderr


def header_name(path: Path, root: Path, package: Package) -> str:
    """How a translation unit includes the file, relative to its package's include folder."""
    rel = path.relative_to(root)
    for d in sorted(package.include_dirs, key=len, reverse=True):
        if not d:
            return str(rel)
        if rel.parts[0] == d:
            return str(Path(*rel.parts[1:]))
    return str(rel)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", type=int, default=40, help="changed files to compile (0: none)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--keep", type=Path, help="fix the copy in this folder and keep it")
    args = parser.parse_args()
    if shutil.which("g++") is None:
        sys.exit("g++ is needed (scripts/install-deps)")
    packages = [p for p in PACKAGES if installed(p)]
    print("packages: " + ", ".join(p.name for p in packages))
    missing = [p.name for p in PACKAGES if p not in packages]
    if missing:
        print("not installed (skipped): " + ", ".join(missing))

    scratch = args.keep or Path(tempfile.mkdtemp(prefix="notrig-real-"))
    copy = scratch / "include"
    report = Report()
    try:
        started = time.monotonic()
        for package in packages:
            for root in package.roots:
                shutil.copytree(INCLUDE / root, copy / root, symlinks=True, dirs_exist_ok=True)
        originals = {p: INCLUDE / p.relative_to(copy) for p in known_files(copy)}
        report.files = len(originals)
        print(f"copied to {copy} in {time.monotonic() - started:.0f} s")

        started = time.monotonic()
        proc = subprocess.run([notrig(), "check", "--fix", "--unsafe-fixes", "--no-cache", "--exit-zero",
                               "--output-format", "concise", "--jobs", str(args.jobs), str(copy)],
                              capture_output=True, text=True, errors="replace")
        print(f"notrig --fix --unsafe-fixes: {time.monotonic() - started:.0f} s, exit {proc.returncode}")
        if proc.returncode != 0 or "Traceback" in proc.stderr:
            report.failures.append(f"notrig exited {proc.returncode}: {proc.stderr[-2000:]}")
        if m := SUMMARY.search(proc.stdout):
            report.findings, report.fixed = int(m[1]), int(m[2])
        elif "All checks passed" not in proc.stdout:
            report.failures.append("no summary line in notrig's output")
        for line in proc.stderr.splitlines():
            if "internal error" in line or "dropped" in line:
                report.failures.append(line)

        changed = [p for p, orig in originals.items() if p.read_bytes() != orig.read_bytes()]
        report.changed = len(changed)
        for path in changed[:20]:
            print(f"  changed: {path.relative_to(copy)}")
        for path in changed:
            before, after = errors_of(originals[path].read_bytes(), path), errors_of(path.read_bytes(), path)
            report.parse_checked += 1
            if after > before:
                report.failures.append(f"{path}: {before} -> {after} parse errors")

        package_of = {p: next(k for k in packages if any(p.relative_to(copy).parts[0] == r for r in k.roots))
                      for p in changed}
        cxx = [p for p in changed if language_for_path(p).name in CXX_LANGUAGES]  # type: ignore[union-attr]
        step = max(1, len(cxx) // args.sample) if args.sample else 0
        sample = cxx[::step][:args.sample] if step else []
        units = [(header_name(p, copy, package_of[p]), package_of[p]) for p in sample]
        touched = {package_of[p].name for p in changed}
        units += [(u, k) for k in packages if k.name in touched for u in k.umbrellas]

        def verify(unit: tuple[str, Package]) -> tuple[str, bool, bool, str]:
            header, package = unit
            ok_before, _ = compiles(header, INCLUDE, packages)
            if not ok_before:
                return header, False, False, ""
            ok_after, err = compiles(header, copy, packages)
            return header, True, ok_after, err

        started = time.monotonic()
        with ThreadPoolExecutor(max_workers=args.jobs) as pool:
            for header, before, after, err in pool.map(verify, units):
                report.compile_sampled += 1
                if not before:
                    report.compile_not_before += 1
                elif not after:
                    first = next((ln for ln in err.splitlines() if "error" in ln), err[:300])
                    report.failures.append(f"compiled before, not after: {header}: {first}")
        print(f"compiling: {time.monotonic() - started:.0f} s")
    finally:
        if args.keep is None:
            shutil.rmtree(scratch, ignore_errors=True)

    print(f"files: {report.files}")
    print(f"findings: {report.findings} ({report.fixed} fixed)")
    print(f"files changed: {report.changed}")
    print(f"parse-checked: {report.parse_checked}")
    print(f"compile-sampled: {report.compile_sampled} "
          f"({report.compile_not_before} did not compile before either, so prove nothing)")
    print(f"failures: {len(report.failures)}")
    for failure in report.failures:
        print(f"  {failure}")
    return 1 if report.failures else 0


if __name__ == "__main__":
    sys.exit(main())
