"""The machine-readable output formats, each checked the way its consumer reads it.

- sarif: validated against the SARIF 2.1.0 JSON schema (tests/schemas/, OASIS's file); its
  fixes, applied as a SARIF viewer applies them, give what `--fix` writes;
- github: parsed back with the runner's rules for workflow commands (unescaping included);
- gitlab: validated against the Code Quality shape GitLab documents;
- junit: read by junitparser, a real JUnit XML consumer;
- json-lines: the `json` format's objects, one per line;
- rdjson: validated against reviewdog's format (schema written from its proto definition), and
  its suggestions, applied with byte columns, give what `--fix` writes.

The sources cover what breaks formats: a finding spanning lines, a character before the finding
that is more than one byte, a CRLF file, a fix of two edits (the rewrite and a dead
declaration), an unsafe fix, `<` and `&` in a message, and a path with a space, a comma and a colon.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path
from typing import Iterator

import jsonschema
import pytest
from junitparser import Failure, JUnitXml

from notrig.linter.report.json import rule_url
from notrig.rules import RULES
from tools import REPO, notrig_command

SCHEMAS = REPO / "tests" / "schemas"

SOURCES = {
    # NT101 whose fix also removes the declaration it leaves dead: two edits.
    "src/dead.c": "#include <math.h>\nfloat f(float c)\n{\n    float a = acosf(c);\n    return cosf(a);\n}\n",
    # A finding after a two-byte character: character and byte columns differ.
    "src/wide.c": "#include <math.h>\n/* é */ float g(float x){ return sinf(acosf(x)); }\n",
    # A finding over two lines.
    "src/multi.c": "#include <math.h>\nfloat h(float x){ return cosf(\n    acosf(x)); }\n",
    # CRLF line endings, and a two-edit fix whose removal ends a line.
    "src/crlf.c": "#include <math.h>\r\nfloat f(float c)\r\n{\r\n    float a = acosf(c);\r\n    return cosf(a);\r\n}\r\n",
    # An unsafe fix only.
    "src/unsafe.c": "#include <math.h>\ndouble k(double y, double x){ return sin(atan2(y, x)); }\n",
    # Markup characters in the message, and a path that needs escaping everywhere.
    "src/we, ird:name.c": "#include <math.h>\nint m(float a, float b){ return cosf(acosf(a < b && b ? a : b)) > 0; }\n",
    "src/clean.c": "#include <math.h>\nfloat ok(float x){ return cosf(x); }\n",
}
SINGLE_FIX = ("src/dead.c", "src/wide.c", "src/multi.c", "src/crlf.c", "src/we, ird:name.c")


def notrig(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    proc = subprocess.run([*notrig_command(), "check", "--no-cache", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=120)
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc


@pytest.fixture(scope="module")
def tree(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("formats")
    for name, text in SOURCES.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(text.encode("utf-8"))
    return root


@pytest.fixture(scope="module")
def outputs(tree: Path) -> dict[str, str]:
    """Every format's output for the same run (each run must exit 1: findings remain)."""
    result = {}
    for fmt in ("json", "sarif", "github", "gitlab", "junit", "json-lines", "rdjson"):
        proc = notrig("--output-format", fmt, "src", cwd=tree)
        assert proc.returncode == 1, f"{fmt}: exit {proc.returncode}\n{proc.stderr}"
        assert proc.stderr == "", proc.stderr
        result[fmt] = proc.stdout
    return result


@pytest.fixture(scope="module")
def findings(outputs: dict[str, str], tree: Path) -> list[dict]:
    """The json format's findings: the reference the other formats are compared with."""
    items = json.loads(outputs["json"])
    for item in items:
        item["path"] = Path(item["filename"]).relative_to(tree).as_posix()
    assert {i["path"] for i in items} == set(SOURCES) - {"src/clean.c"}
    return items


def fixed_alone(tree: Path, name: str, tmp_path: Path) -> bytes:
    """What `notrig check --fix` writes for one file, on a copy."""
    copy = tmp_path / "copy" / Path(name).name
    copy.parent.mkdir(exist_ok=True)
    shutil.copyfile(tree / name, copy)
    notrig("--fix", "--unsafe-fixes", str(copy), cwd=tmp_path)
    return copy.read_bytes()


def row_col_keys(items: list[dict]) -> list[tuple[str, int, int, int, int, str]]:
    return sorted((i["path"], i["location"]["row"], i["location"]["column"], i["end_location"]["row"],
                   i["end_location"]["column"], i["code"]) for i in items)


def command_rows(output: str) -> list[str]:
    return [line for line in output.splitlines() if line]


# --- SARIF ------------------------------------------------------------------------------------


def sarif_validator() -> jsonschema.Draft4Validator:
    schema = json.loads((SCHEMAS / "sarif-schema-2.1.0.json").read_text(encoding="utf-8"))
    return jsonschema.Draft4Validator(schema, format_checker=jsonschema.FormatChecker())


def test_sarif_is_valid_against_the_2_1_0_schema(outputs: dict[str, str]) -> None:
    errors = [f"{list(e.absolute_path)}: {e.message}" for e in sarif_validator().iter_errors(json.loads(outputs["sarif"]))]
    assert not errors, "\n".join(errors[:10])


def test_sarif_validator_rejects_a_broken_document(outputs: dict[str, str]) -> None:
    doc = json.loads(outputs["sarif"])
    doc["runs"][0]["results"][0]["locations"][0]["physicalLocation"]["region"]["startLine"] = 0
    assert not sarif_validator().is_valid(doc)  # the schema check has teeth: lines are 1-based


def test_sarif_has_a_rule_entry_per_code(outputs: dict[str, str]) -> None:
    run = json.loads(outputs["sarif"])["runs"][0]
    rules = run["tool"]["driver"]["rules"]
    assert [r["id"] for r in rules] == [r.code for r in RULES]
    for entry, rule in zip(rules, RULES):
        assert entry["shortDescription"]["text"] == rule.summary
        assert entry["fullDescription"]["text"] and "##" not in entry["fullDescription"]["text"]
        assert entry["helpUri"] == rule_url(rule.code, rule.name)
    for result in run["results"]:
        assert rules[result["ruleIndex"]]["id"] == result["ruleId"]


def test_sarif_regions_are_the_findings_locations(outputs: dict[str, str], findings: list[dict]) -> None:
    run = json.loads(outputs["sarif"])["runs"][0]
    assert run["columnKind"] == "unicodeCodePoints"  # notrig's columns count characters
    assert run["originalUriBaseIds"]["%SRCROOT%"]["uri"].startswith("file:///")
    got = []
    for r in run["results"]:
        loc = r["locations"][0]["physicalLocation"]
        region = loc["region"]
        assert loc["artifactLocation"]["uriBaseId"] == "%SRCROOT%"
        path = loc["artifactLocation"]["uri"].replace("%20", " ").replace("%2C", ",").replace("%3A", ":")
        got.append((path, region["startLine"], region["startColumn"], region["endLine"], region["endColumn"],
                    r["ruleId"]))
    assert sorted(got) == row_col_keys(findings)
    uris = {r["locations"][0]["physicalLocation"]["artifactLocation"]["uri"] for r in run["results"]}
    assert "src/we,%20ird%3Aname.c" in uris or "src/we%2C%20ird%3Aname.c" in uris  # a URI, percent-encoded


def apply_sarif_replacements(text: str, replacements: list[dict]) -> str:
    """Apply a SARIF fix as a viewer does: regions in lines and code-point columns of `text`."""
    starts = [0] + [m.end() for m in re.finditer("\n", text)]

    def offset(line: int, column: int) -> int:
        return starts[line - 1] + column - 1

    spans = []
    for rep in replacements:
        reg = rep["deletedRegion"]
        spans.append((offset(reg["startLine"], reg["startColumn"]), offset(reg["endLine"], reg["endColumn"]),
                      rep["insertedContent"]["text"]))
    for start, end, new in sorted(spans, reverse=True):
        text = text[:start] + new + text[end:]
    return text


@pytest.mark.parametrize("name", SINGLE_FIX)
def test_sarif_fix_applied_gives_what_fix_writes(name: str, outputs: dict[str, str], tree: Path,
                                                 tmp_path: Path) -> None:
    run = json.loads(outputs["sarif"])["runs"][0]
    uri = name.replace(" ", "%20").replace(":", "%3A")
    (result,) = [r for r in run["results"]
                 if r["locations"][0]["physicalLocation"]["artifactLocation"]["uri"].replace("%2C", ",") == uri]
    (fix,) = result["fixes"]
    (change,) = fix["artifactChanges"]
    original = (tree / name).read_bytes().decode("utf-8")
    applied = apply_sarif_replacements(original, change["replacements"])
    assert applied.encode("utf-8") == fixed_alone(tree, name, tmp_path)
    assert fix["properties"]["applicability"] == "safe"


def test_sarif_marks_an_unsafe_fix(outputs: dict[str, str]) -> None:
    run = json.loads(outputs["sarif"])["runs"][0]
    (result,) = [r for r in run["results"]
                 if r["locations"][0]["physicalLocation"]["artifactLocation"]["uri"] == "src/unsafe.c"]
    assert result["fixes"][0]["properties"]["applicability"] == "unsafe"


def sarif_fingerprints(cwd: Path, path: str) -> list[str]:
    run = json.loads(notrig("--output-format", "sarif", path, cwd=cwd).stdout)["runs"][0]
    return [r["partialFingerprints"]["notrig/v1"] for r in run["results"]]


def test_sarif_fingerprints_survive_edits_above_and_change_with_the_finding(tmp_path: Path) -> None:
    body = "float f(float x)\n{\n    return cosf(acosf(x));\n}\n"
    src = tmp_path / "a.c"
    src.write_text("#include <math.h>\n" + body)
    before = sarif_fingerprints(tmp_path, "a.c")
    src.write_text("#include <math.h>\n/* a comment */\nstatic int unrelated = 1;\n\n" + body)
    assert sarif_fingerprints(tmp_path, "a.c") == before
    src.write_text("#include <math.h>\n" + body.replace("    return", "  return"))
    assert sarif_fingerprints(tmp_path, "a.c") == before  # whitespace is not a change
    src.write_text("#include <math.h>\n" + body.replace("acosf(x)", "acosf(x * 2)"))
    assert sarif_fingerprints(tmp_path, "a.c") != before
    src.write_text("#include <math.h>\n" + body + body.replace("float f(", "float g("))
    twice = sarif_fingerprints(tmp_path, "a.c")
    # Same line, same neighbours ("{" and "}"): the occurrence index tells them apart.
    assert len(set(twice)) == 2 and twice[0] == before[0]


# --- GitHub workflow commands ---------------------------------------------------------------


def unescape(value: str) -> str:
    # The runner's order (toolkit's command.ts escapes % first, so it unescapes it last).
    for code, char in (("%0D", "\r"), ("%0A", "\n"), ("%3A", ":"), ("%2C", ","), ("%25", "%")):
        value = value.replace(code, char)
    return value


def parse_command(line: str) -> tuple[str, dict[str, str], str]:
    """A workflow command read as the runner reads it: `::name k=v,k=v::message`."""
    match = re.fullmatch(r"::(\w+)(?: ([^:]*))?::(.*)", line)
    assert match, f"not a workflow command: {line!r}"
    props = {}
    for pair in (match.group(2) or "").split(","):
        key, sep, value = pair.partition("=")
        assert sep, f"property without '=' in {line!r}"
        props[key] = unescape(value)
    return match.group(1), props, unescape(match.group(3))


def test_github_commands_parse_back_to_the_findings(outputs: dict[str, str], findings: list[dict]) -> None:
    got = []
    messages = {}
    for line in command_rows(outputs["github"]):
        name, props, message = parse_command(line)
        assert name == "warning"
        assert set(props) <= {"file", "line", "col", "endLine", "endColumn", "title"}
        single = props["line"] == props["endLine"]
        assert ("col" in props) == single and ("endColumn" in props) == single
        got.append((props["file"], int(props["line"]), int(props.get("col", 0)), int(props["endLine"]),
                    int(props.get("endColumn", 0)), props["title"]))
        messages[(props["file"], int(props["line"]), props["title"])] = message
    expected = [(p, r, c if r == er else 0, er, ec if r == er else 0, code)
                for p, r, c, er, ec, code in row_col_keys(findings)]
    assert sorted(got) == expected
    for f in findings:
        assert messages[(f["path"], f["location"]["row"], f["code"])] == f["message"]
    assert any("," in p and ":" in p for p, *_ in got)


def test_github_escapes_percent_and_line_breaks() -> None:
    from notrig.linter.report.github import escape_data, escape_property

    message = "50% of\r\nx"
    assert parse_command(f"::warning file={escape_property('a,b:c%d.c')}::{escape_data(message)}") == (
        "warning", {"file": "a,b:c%d.c"}, "50% of\r\nx")
    assert escape_property("a,b:c%\n") == "a%2Cb%3Ac%25%0A"


# --- GitLab Code Quality --------------------------------------------------------------------


def test_gitlab_report_has_the_required_fields(outputs: dict[str, str], findings: list[dict]) -> None:
    report = json.loads(outputs["gitlab"])
    schema = json.loads((SCHEMAS / "gitlab-code-quality.schema.json").read_text(encoding="utf-8"))
    jsonschema.Draft7Validator(schema).validate(report)
    assert sorted((i["location"]["path"], i["location"]["lines"]["begin"], i["check_name"]) for i in report) == \
        sorted((f["path"], f["location"]["row"], f["code"]) for f in findings)
    assert len({i["fingerprint"] for i in report}) == len(report)  # GitLab drops duplicates


def test_gitlab_fingerprints_are_the_sarif_ones(outputs: dict[str, str]) -> None:
    sarif = sorted(r["partialFingerprints"]["notrig/v1"] for r in json.loads(outputs["sarif"])["runs"][0]["results"])
    assert sorted(i["fingerprint"] for i in json.loads(outputs["gitlab"])) == sarif


# --- JUnit ----------------------------------------------------------------------------------


def test_junit_is_read_by_junitparser(outputs: dict[str, str], findings: list[dict], tmp_path: Path) -> None:
    report = tmp_path / "junit.xml"
    report.write_text(outputs["junit"], encoding="utf-8")
    xml = JUnitXml.fromfile(str(report))
    cases = [(suite.name, case) for suite in xml for case in suite]
    assert len(cases) == len(findings) == xml.tests == xml.failures
    got = []
    for suite_name, case in cases:
        (failure,) = case.result
        assert isinstance(failure, Failure)
        assert case.classname == suite_name
        got.append((suite_name, failure.type, failure.message))
    assert sorted(got) == sorted((f["path"], f["code"], f["message"]) for f in findings)
    assert any("<" in message and "&" in message for *_, message in got)


def test_junit_clean_run_is_one_passing_case(tree: Path, tmp_path: Path) -> None:
    proc = notrig("--output-format", "junit", "src/clean.c", cwd=tree)
    assert proc.returncode == 0, proc.stderr
    report = tmp_path / "clean.xml"
    report.write_text(proc.stdout, encoding="utf-8")
    xml = JUnitXml.fromfile(str(report))
    cases = [case for suite in xml for case in suite]
    assert len(cases) == 1 and cases[0].is_passed and xml.failures == 0


# --- JSON lines -----------------------------------------------------------------------------


def test_json_lines_are_the_json_objects(outputs: dict[str, str]) -> None:
    # ruff's json-lines, like its json, names files by absolute path; it stays the same shape.
    lines = outputs["json-lines"].splitlines()
    assert [json.loads(line) for line in lines] == json.loads(outputs["json"])


# --- rdjson ---------------------------------------------------------------------------------


def rdjson_validator() -> jsonschema.Draft7Validator:
    schema = json.loads((SCHEMAS / "rdjson.schema.json").read_text(encoding="utf-8"))
    return jsonschema.Draft7Validator(schema)


def test_rdjson_is_valid(outputs: dict[str, str], findings: list[dict]) -> None:
    doc = json.loads(outputs["rdjson"])
    rdjson_validator().validate(doc)
    assert doc["source"]["name"] == "notrig"
    diags = doc["diagnostics"]
    assert sorted((d["location"]["path"], d["location"]["range"]["start"]["line"], d["code"]["value"])
                  for d in diags) == sorted((f["path"], f["location"]["row"], f["code"]) for f in findings)
    for d in diags:
        assert d["code"]["url"].startswith("https://") and d["code"]["value"] in d["code"]["url"].upper()


def iter_ranges(doc: dict) -> Iterator[tuple[str, dict]]:
    for d in doc["diagnostics"]:
        yield d["location"]["path"], d["location"]["range"]


def byte_offset(data: bytes, position: dict) -> int:
    starts = [0] + [m.end() for m in re.finditer(b"\n", data)]
    return starts[position["line"] - 1] + position["column"] - 1


def test_rdjson_columns_count_utf8_bytes(outputs: dict[str, str], tree: Path) -> None:
    for path, rng in iter_ranges(json.loads(outputs["rdjson"])):
        data = (tree / path).read_bytes()
        text = data[byte_offset(data, rng["start"]):byte_offset(data, rng["end"])]
        assert re.fullmatch(rb"(cosf?|sinf?)\((.|\s)*\)", text), (path, text)


@pytest.mark.parametrize("name", SINGLE_FIX)
def test_rdjson_suggestion_applied_gives_what_fix_writes(name: str, outputs: dict[str, str], tree: Path,
                                                        tmp_path: Path) -> None:
    (diag,) = [d for d in json.loads(outputs["rdjson"])["diagnostics"] if d["location"]["path"] == name]
    (suggestion,) = diag["suggestions"]
    data = (tree / name).read_bytes()
    start, end = byte_offset(data, suggestion["range"]["start"]), byte_offset(data, suggestion["range"]["end"])
    assert data[:start] + suggestion["text"].encode("utf-8") + data[end:] == fixed_alone(tree, name, tmp_path)


def test_rdjson_suggests_unsafe_fixes_only_when_enabled(tree: Path, outputs: dict[str, str]) -> None:
    (diag,) = [d for d in json.loads(outputs["rdjson"])["diagnostics"] if d["location"]["path"] == "src/unsafe.c"]
    assert "suggestions" not in diag
    doc = json.loads(notrig("--output-format", "rdjson", "--unsafe-fixes", "src/unsafe.c", cwd=tree).stdout)
    (diag,) = doc["diagnostics"]
    assert diag["suggestions"][0]["text"]


def test_rdjson_validator_rejects_a_misspelt_field() -> None:
    bad = {"diagnostics": [{"message": "m", "location": {"path": "a.c", "range": {"begin": {"line": 1}}}}]}
    assert not rdjson_validator().is_valid(bad)


# --- every format -------------------------------------------------------------------------


@pytest.mark.parametrize("fmt", ["sarif", "github", "gitlab", "junit", "rdjson"])
def test_machine_formats_print_no_summary_and_use_relative_paths(fmt: str, outputs: dict[str, str],
                                                                 tree: Path) -> None:
    out = outputs[fmt]
    assert "Found " not in out and "fixable with" not in out
    assert str(tree) not in out.replace(tree.as_uri(), "")  # only SARIF's %SRCROOT% names the folder


def test_files_not_checked_are_reported_not_passed(tree: Path, tmp_path: Path) -> None:
    """A path that does not exist (an error) and a binary file (skipped, a warning) show up in
    SARIF's notifications and as GitHub ::error, so a CI service does not take them for clean."""
    (tmp_path / "binary.c").write_bytes(b"\x00\x01cos(acos(x))")
    (tmp_path / "ok.c").write_text(SOURCES["src/clean.c"])
    sarif = notrig("--output-format", "sarif", "gone.c", "binary.c", "ok.c", cwd=tmp_path)
    assert sarif.returncode == 2
    doc = json.loads(sarif.stdout)
    assert sarif_validator().is_valid(doc)
    (invocation,) = doc["runs"][0]["invocations"]
    assert invocation["executionSuccessful"] is False
    notes = {(n["level"], n["locations"][0]["physicalLocation"]["artifactLocation"]["uri"])
             for n in invocation["toolExecutionNotifications"]}
    assert notes == {("error", "gone.c"), ("warning", "binary.c")}
    github = notrig("--output-format", "github", "gone.c", "ok.c", cwd=tmp_path)
    assert github.returncode == 2
    (line,) = command_rows(github.stdout)
    name, props, message = parse_command(line)
    assert name == "error" and props["file"] == "gone.c" and "gone.c" in message
    clean = json.loads(notrig("--output-format", "sarif", "ok.c", cwd=tmp_path).stdout)
    assert clean["runs"][0]["invocations"][0] == {"executionSuccessful": True, "toolExecutionNotifications": []}
