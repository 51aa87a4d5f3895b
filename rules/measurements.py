"""The measured figures of each rule's rewrites, as scripts/verify recorded them.

rules/measured.json ships with the package; `notrig rule CODE` prints a rule's part of it and
scripts/gen-docs tabulates it. Nothing here measures: see verify/ in the repository.
"""

from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources


@lru_cache(maxsize=1)
def load() -> dict:
    try:
        text = resources.files("notrig.rules").joinpath("measured.json").read_text(encoding="utf-8")
    except FileNotFoundError:
        return {}
    return json.loads(text)


@lru_cache(maxsize=1)
def studies() -> list[dict]:
    """The figures of rules that are not a list of expression rewrites (rotations, loops,
    thresholds): one JSON file per study script under rules/studies/, each a list of

        {"rule": "NT201", "title": "...", "command": "bench/rotations.py --json ...",
         "lines": ["one figure per line, as a reader reads it", ...], "data": {...}}

    written by the script named in "command" (never by hand)."""
    found: list[dict] = []
    folder = resources.files("notrig.rules").joinpath("studies")
    if not folder.is_dir():
        return found
    for entry in sorted(folder.iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".json"):
            found.extend(json.loads(entry.read_text(encoding="utf-8")))
    return found


def studies_of(code: str) -> list[dict]:
    return [s for s in studies() if s["rule"] == code]


def rewrites_of(code: str) -> list[dict]:
    return [r for r in load().get("rewrites", []) if r["rule"] == code]


def speed_of(code: str, pattern: str) -> list[dict]:
    return [s for s in load().get("speed", []) if s["rule"] == code and s["pattern"] == pattern]


def runs_of(code: str) -> list[dict]:
    return [r for r in load().get("runs", []) if r["rule"] == code]


def plain(source: str) -> str:
    """`sqrt((1 - $x) * (1 + $x))` as a reader writes it."""
    return source.replace("$T", "vec2").replace("$", "")


def number(value: float | str) -> str:
    if value == "inf" or value == 0:
        return str(value)
    value = float(value)
    if value >= 1000:
        return f"{value:.2g}".replace("e+0", "e").replace("e+", "e")
    return f"{value:.3g}"


def speed_text(entries: list[dict]) -> str:
    by_config: dict[str, list[str]] = {}
    for s in entries:
        by_config.setdefault(s["config"], []).append(f"{s['ratio']:.2g}× ({s['precision']})")
    return "; ".join(f"{config}: {', '.join(values)}" for config, values in by_config.items())


def explain(code: str) -> str:
    """The `## Measured` section of `notrig rule CODE`, or "" when nothing is recorded."""
    found = rewrites_of(code)
    if not found:
        return _explain_studies(code, ["## Measured"]) if studies_of(code) else ""
    generated = load().get("generated", {})
    lines = [
        "## Measured",
        f"Error in ulps of the true value (60-digit mpmath) over {generated.get('samples', '?')} inputs per",
        "precision, uniform plus clusters at the edges of the domain; vectors: absolute error / eps.",
        "Speed: naive time / rewrite time, interleaved runs in one process. Regenerate: scripts/verify.",
        "",
    ]
    seen_speed: set[str] = set()
    for r in found:
        lines.append(f"{plain(r['pattern'])} → {plain(r['template'])}  [{r['applicability']}; identity: {r['identity']}]")
        for precision, a in r["accuracy"].items():
            unit = a["unit"]
            lines.append(f"    {precision}: naive max {number(a['naive']['max'])} {unit}, mean {number(a['naive']['mean'])}"
                         f"  |  rewrite max {number(a['rewrite']['max'])} {unit}, mean {number(a['rewrite']['mean'])}")
        if r["pattern"] not in seen_speed:
            seen_speed.add(r["pattern"])
            speed = speed_of(code, r["pattern"])
            if speed:
                lines.append(f"    speed, as written in each language: {speed_text(speed)}")
    runs = runs_of(code)
    if runs:
        lines += ["", "Fixtures compiled and run before and after `notrig check --fix --unsafe-fixes`",
                  "(native: against the original widened to long double; llvmpipe: its own trig's error):"]
        for run in runs:
            lines.append(f"    {run['language']}: {run['functions']} functions, {run['points']} inputs, "
                         f"agree within {number(run['max_error_eps'])} eps")
    return "\n".join(lines)


def _explain_studies(code: str, lines: list[str]) -> str:
    """The studies of a rule (rules/studies/*.json) as `notrig rule CODE` prints them."""
    for study in studies_of(code):
        if lines[-1]:
            lines.append("")
        lines += [f"{study['title']} (regenerate: {study['command']}):"]
        lines += [f"    {line}" for line in study["lines"]]
    runs = runs_of(code)
    if runs and not rewrites_of(code):  # a rule with rewrites printed its runs already
        lines += ["", "Fixtures compiled and run before and after `notrig check --fix --unsafe-fixes`",
                  "(native: against the original widened to long double; llvmpipe: its own trig's error):"]
        for run in runs:
            lines.append(f"    {run['language']}: {run['functions']} functions, {run['points']} inputs, "
                         f"agree within {number(run['max_error_eps'])} eps")
    return "\n".join(lines)
