"""Measure every rewrite and write the figures to rules/measured.json.

`scripts/verify` is the one command that regenerates them (then the docs, through
scripts/gen-docs). The file is data the package ships: `notrig rule CODE` prints it, and
tests/test_verify_coverage.py checks it covers every rewrite of every rule.
"""

from __future__ import annotations

import json
import platform
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Iterable

import mpmath
import numpy as np
import sympy

from .accuracy import DIGITS, PRECISIONS, measure
from .expressions import Expression
from .identity import prove
from .plan import REJECTED, items
from .sampling import describe, domain_of

REPO = Path(__file__).resolve().parent.parent
MEASURED = REPO / "rules" / "measured.json"
FULL_SAMPLES = 100_000
CI_SAMPLES = 10_000


def _measure_pattern(job: tuple[str, tuple[str, ...], int]) -> dict[str, dict]:
    pattern, templates, n = job
    naive = Expression.parse(pattern)
    domain = domain_of(naive)
    rewrites = [Expression.parse(t) for t in templates]
    out: dict[str, dict] = {t: {} for t in templates}
    for precision in PRECISIONS:
        accuracy = measure(naive, rewrites, domain, precision, n)
        for index, template in enumerate(templates):
            out[template][precision] = accuracy.as_json(index)
    return out


def accuracy_of(pairs: Iterable[tuple[str, str]], n: int, jobs: int = 2) -> dict[tuple[str, str], dict]:
    """{(pattern, template): {precision: figures}} with the truth shared by a pattern's templates."""
    by_pattern: dict[str, list[str]] = defaultdict(list)
    for pattern, template in pairs:
        if template not in by_pattern[pattern]:
            by_pattern[pattern].append(template)
    work = [(p, tuple(ts), n) for p, ts in by_pattern.items()]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        results = list(pool.map(_measure_pattern, work))
    return {(p, t): figures for (p, ts, _), result in zip(work, results) for t, figures in result.items()}


def record(n: int = FULL_SAMPLES, speed: list[dict] | None = None, runs: list[dict] | None = None,
           jobs: int = 2, previous: dict | None = None) -> dict:
    """All figures; with `previous`, accuracy already recorded at n inputs is kept, not re-measured."""
    plan = list(items())
    pairs = [(i.pattern, i.template) for i in plan] + [(c.pattern, c.template) for c in REJECTED]
    accuracy: dict[tuple[str, str], dict] = {}
    if previous and previous.get("generated", {}).get("samples") == n:
        for entry in previous.get("rewrites", []) + previous.get("rejected", []):
            accuracy[(entry["pattern"], entry["template"])] = entry["accuracy"]
    todo = [p for p in pairs if p not in accuracy]
    if todo:
        accuracy.update(accuracy_of(todo, n, jobs))
    rewrites = []
    for item in plan:
        proof = prove(Expression.parse(item.pattern), Expression.parse(item.template), item.domain)
        rewrites.append({
            "rule": item.rule, "pattern": item.pattern, "template": item.template,
            "applicability": item.applicability, "domain": item.domain,
            "identity": proof.method if proof.holds else f"FAILS: {proof.detail}",
            "accuracy": accuracy[(item.pattern, item.template)],
        })
    rejected = [{"pattern": c.pattern, "template": c.template, "catalog": c.says,
                 "accuracy": accuracy[(c.pattern, c.template)]} for c in REJECTED]
    domains = sorted({i.domain for i in plan})
    return {
        "generated": {
            "command": "scripts/verify", "samples": n, "mpmath_digits": DIGITS,
            "sampling": {d: describe(d) for d in domains},
            "numpy": np.__version__, "sympy": sympy.__version__, "mpmath": mpmath.__version__,
            "machine": platform.machine(), "python": platform.python_version(),
        },
        "rewrites": rewrites,
        "rejected": rejected,
        "speed": speed or [],
        "runs": runs or [],
    }


def load(path: Path = MEASURED) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


def write(data: dict, path: Path = MEASURED) -> None:
    path.write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
