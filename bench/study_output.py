"""How a study script hands over its figures: printed for the reader, and with `--json PATH`
written where rules/measurements.py reads them (rules/studies/<name>.json)."""

from __future__ import annotations

import json
from pathlib import Path


def emit(found: list[dict], json_path: Path | None) -> None:
    for study in found:
        print(f"{study['rule']}: {study['title']}")
        for line in study["lines"]:
            print(f"    {line}")
    if json_path:
        json_path.parent.mkdir(parents=True, exist_ok=True)
        json_path.write_text(json.dumps(found, indent=2) + "\n", encoding="utf-8")
