"""The user documentation tells the truth about the code.

- docs/rules.md and the generated parts of README.md are what scripts/gen-docs makes now;
- every rule's docstring has ruff's five sections, and its Fix safety names its fix levels;
- the README starts with the two commands (install and run on the examples; the whole suite),
  documents every `check` option and configuration key, and its TOML and suppression examples
  work as shown;
- every bundled example has a finding, except `examples/legitimate.*`, which have none.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import json
import re
import subprocess
import sys
from collections import Counter
from pathlib import Path
from types import ModuleType

import pytest

from notrig.linter import config
from notrig.linter.cli import build_parser
from notrig.linter.languages import EXTENSIONS, language_for_path
from notrig.linter.report.json import rule_url
from notrig.rules import RULES
from tools import REPO, notrig_command

README = REPO / "README.md"
RULES_MD = REPO / "docs" / "rules.md"
GEN_DOCS = REPO / "scripts" / "gen-docs"
EXAMPLES = REPO / "examples"
SECTIONS = ("What it does", "Why is this bad?", "Example", "Use instead", "Fix safety")
INSTALL_AND_RUN = "python3 -m venv .venv && .venv/bin/pip install . && .venv/bin/notrig check examples/"
RUN_TESTS = "bash .ci/run"


def load_gen_docs() -> ModuleType:
    """scripts/gen-docs as a module (it has no .py suffix, so it needs an explicit loader)."""
    loader = importlib.machinery.SourceFileLoader("gen_docs", str(GEN_DOCS))
    spec = importlib.util.spec_from_loader("gen_docs", loader)
    assert spec is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["gen_docs"] = module  # dataclasses look their module up while the file runs
    loader.exec_module(module)
    return module


gen_docs = load_gen_docs()


def readme() -> str:
    return README.read_text(encoding="utf-8")


def fenced_blocks(text: str, language: str) -> list[str]:
    return re.findall(rf"^```{re.escape(language)}\n(.*?)^```$", text, flags=re.M | re.S)


def section(text: str, heading: str) -> str:
    """The body of a `## heading` section of a Markdown text."""
    match = re.search(rf"^## {re.escape(heading)}\n(.*?)(?=^## |\Z)", text, flags=re.M | re.S)
    assert match, f"no '## {heading}' section"
    return match.group(1)


# --- generated files ----------------------------------------------------------------------------


def test_generated_docs_are_up_to_date() -> None:
    result = subprocess.run([sys.executable, str(GEN_DOCS), "--check"], capture_output=True, text=True,
                            cwd=REPO, timeout=120)
    assert result.returncode == 0, (
        "docs/rules.md or README.md is stale: run `.venv/bin/python scripts/gen-docs` and commit the result\n"
        f"{result.stdout}{result.stderr}"
    )


def test_gen_docs_check_fails_on_a_stale_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    stale = tmp_path / "rules.md"
    stale.write_text("# Rules\n\nhand-edited\n", encoding="utf-8")
    monkeypatch.setattr(gen_docs, "RULES_MD", stale)
    assert gen_docs.main(["--check"]) == 1
    assert stale.read_text(encoding="utf-8") == "# Rules\n\nhand-edited\n"  # --check writes nothing


def test_rules_md_has_one_section_per_rule_at_the_json_url_anchor() -> None:
    text = RULES_MD.read_text(encoding="utf-8")
    headings = re.findall(r"^## (.+)$", text, flags=re.M)
    assert headings == [f"{rule.code} {rule.name}" for rule in RULES]
    for rule in RULES:
        # GitHub's anchor for "## NT101 trig-inverse-identity", as the JSON report links it.
        anchor = gen_docs.anchor(rule)
        assert anchor == re.sub(r"[^\w\- ]", "", f"{rule.code} {rule.name}".lower()).replace(" ", "-")
        assert rule_url(rule.code, rule.name).endswith(f"docs/rules.md#{anchor}")
        assert f"(docs/rules.md#{anchor})" in readme(), f"README rules table lacks {rule.code}"


# --- rule docstrings ----------------------------------------------------------------------------


@pytest.mark.parametrize("rule", RULES, ids=[r.code for r in RULES])
def test_rule_docstring_has_the_five_sections(rule) -> None:
    sections = gen_docs.split_sections(rule.doc())
    assert tuple(sections) == SECTIONS, f"{rule.code}: sections {list(sections)}, expected {list(SECTIONS)}"
    for title, body in sections.items():
        assert body.strip(), f"{rule.code}: '## {title}' is empty"
    for title in ("Example", "Use instead"):
        assert "```" in sections[title], f"{rule.code}: '## {title}' has no code block"


@pytest.mark.parametrize("rule", RULES, ids=[r.code for r in RULES])
def test_fix_safety_names_every_fix_level(rule) -> None:
    levels = gen_docs.fix_levels(rule)
    assert levels, f"{rule.code}: no fix level found in its rewrites or its Fix safety section"
    text = gen_docs.split_sections(rule.doc())["Fix safety"]
    for level in levels:
        assert re.search(rf"(?<![\w-]){level.value}(?![\w-])", text, re.I), (
            f"{rule.code}: its fixes can be {level.value}, but its Fix safety section never says so"
        )


@pytest.mark.parametrize("rule", RULES, ids=[r.code for r in RULES])
def test_rule_summary_is_one_line(rule) -> None:
    assert rule.summary.strip() and "\n" not in rule.summary


# --- README -------------------------------------------------------------------------------------


def test_readme_starts_with_the_two_commands() -> None:
    lines = [line for line in readme().splitlines() if line.strip()]
    assert lines[0] == "# notrig"
    assert lines[1].startswith("```")
    assert lines[2] == INSTALL_AND_RUN
    assert lines[3] == RUN_TESTS
    assert lines[4] == "```"


def test_readme_documents_every_check_option() -> None:
    parser = build_parser()
    subparsers = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    check = subparsers.choices["check"]
    text = readme()
    options = [s for action in check._actions for s in action.option_strings if s.startswith("--")]
    missing = [o for o in options if o != "--help" and f"`{o}" not in text]
    assert not missing, f"README does not mention: {', '.join(missing)}"
    formats = next(a for a in check._actions if "--output-format" in a.option_strings).choices
    assert all(f"`{f}`" in text for f in formats)


def test_readme_documents_every_configuration_key() -> None:
    text = section(readme(), "Configuration")
    from notrig.linter.runner import known_rule_options

    missing = [key for key in (*config._KEYS, *known_rule_options()) if f"`{key}`" not in text]
    assert not missing, f"README's Configuration lacks: {', '.join(missing)}"
    missing = [name for name in config.DEFAULT_EXCLUDE if f"`{name}`" not in text]
    assert not missing, f"README's default excludes lack: {', '.join(missing)}"


def test_readme_toml_examples_load(tmp_path: Path) -> None:
    from notrig.linter.runner import known_rule_options

    blocks = fenced_blocks(section(readme(), "Configuration"), "toml")
    assert blocks, "README's Configuration has no TOML example"
    codes = [rule.code for rule in RULES]
    for i, block in enumerate(blocks):
        folder = tmp_path / str(i)
        folder.mkdir()
        name = "pyproject.toml" if "[tool.notrig" in block else "notrig.toml"
        path = folder / name
        path.write_text(block, encoding="utf-8")
        settings = config.load_settings(path, codes, known_rule_options())
        assert settings != config.Settings(root=folder, source=path), f"example {i + 1} sets nothing"


def test_readme_suppression_example_silences_what_it_says(tmp_path: Path) -> None:
    (block,) = fenced_blocks(section(readme(), "Suppressions"), "c")
    body = "\n".join("    " + line if line else "" for line in block.splitlines())
    program = f"#include <math.h>\nvoid f(float c, float x, float y)\n{{\n{body}\n}}\n"
    suppressed = tmp_path / "suppressed.c"
    suppressed.write_text(program, encoding="utf-8")
    bare = tmp_path / "bare.c"
    bare.write_text(re.sub(r"\s*(//|/\*) notrig:.*", "", program), encoding="utf-8")
    quiet = subprocess.run([*notrig_command(), "check", "--no-cache", "--output-format", "json", str(suppressed)],
                           capture_output=True, text=True, timeout=120)
    assert quiet.returncode == 0 and json.loads(quiet.stdout) == [], quiet.stdout + quiet.stderr
    loud = subprocess.run([*notrig_command(), "check", "--no-cache", "--output-format", "json", str(bare)],
                          capture_output=True, text=True, timeout=120)
    found = Counter(f["code"] for f in json.loads(loud.stdout))
    assert found == Counter({"NT102": 2, "NT104": 1, "NT103": 1, "NT101": 1}), loud.stdout + loud.stderr


def test_pre_commit_files_regex_covers_every_extension() -> None:
    match = re.search(r"^\s*files: '(.+)'$", section(readme(), "pre-commit"), flags=re.M)
    assert match, "README's pre-commit hook has no files: regex"
    files = re.compile(match.group(1))
    missing = [ext for ext in EXTENSIONS if not files.search(f"src/name{ext}")]
    assert not missing, f"the pre-commit regex misses {missing}"
    for other in ("setup.py", "notes.md", "Program.cs", "main.c.orig", "shader.hlsl.bak"):
        assert not files.search(other), other


# --- examples -----------------------------------------------------------------------------------


def example_sources() -> list[Path]:
    return sorted(p for p in EXAMPLES.iterdir() if p.is_file() and language_for_path(p) is not None)


def is_legitimate(path: Path) -> bool:
    return path.name.split(".", 1)[0] == "legitimate"


def test_examples_cover_the_main_languages() -> None:
    sources = example_sources()
    languages = {language_for_path(p).name for p in sources}  # type: ignore[union-attr]
    assert {"c", "cpp", "glsl", "hlsl"} <= languages, languages
    assert any(is_legitimate(p) for p in sources), "no examples/legitimate.* file"
    assert any(not is_legitimate(p) for p in sources)


def test_examples_have_findings_except_the_legitimate_ones() -> None:
    result = subprocess.run([*notrig_command(), "check", "--no-cache", "--output-format", "json", "examples/"],
                            capture_output=True, text=True, cwd=REPO, timeout=120)
    assert result.returncode == 1, f"expected exit 1 (findings), got {result.returncode}\n{result.stderr}"
    counts = Counter(Path(f["filename"]).resolve() for f in json.loads(result.stdout))
    for path in example_sources():
        n = counts[path.resolve()]
        if is_legitimate(path):
            assert n == 0, f"{path.name} must stay quiet, has {n} finding(s)"
        else:
            assert n >= 1, f"{path.name} has no finding"
