"""The command line end to end: the installed `notrig` run in a subprocess on files in tmp_path.

Every run is checked for a traceback; exit codes are 0 (nothing left to report), 1 (findings
remain) and 2 (usage, configuration or read errors). Output formats follow ruff's.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

from tools import notrig_command

# Line 2: NT101 (safe fix), 3: NT102 (safe), 4: NT102 (unsafe), 5: NT103 (unsafe).
SMELLS = (
    "#include <math.h>\n"
    "float f(float x){ return cosf(acosf(x)); }\n"
    "float g(float x){ return sinf(acosf(x)); }\n"
    "double h(double x){ return sin(atan(x)); }\n"
    "double k(double y, double x){ return sin(atan2(y, x)); }\n"
)
SAFE_FIXED = (
    "#include <math.h>\n"
    "float f(float x){ return x; }\n"
    "float g(float x){ return sqrtf((1 - x) * (1 + x)); }\n"
    "double h(double x){ return sin(atan(x)); }\n"
    "double k(double y, double x){ return sin(atan2(y, x)); }\n"
)
CLEAN = "#include <math.h>\nfloat f(float x){ return cosf(x); }\n"
ONE_SAFE = "#include <math.h>\nfloat f(float x){ return cosf(acosf(x)); }\n"


def notrig(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    proc = subprocess.run([*notrig_command(), *args], capture_output=True, text=True, cwd=cwd, timeout=120)
    assert "Traceback" not in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stdout, proc.stdout
    return proc


def codes_by_row(proc: subprocess.CompletedProcess[str]) -> list[tuple[str, int, str]]:
    """(file name, row, code) of every finding in a JSON run."""
    return sorted((Path(d["filename"]).name, d["location"]["row"], d["code"]) for d in json.loads(proc.stdout))


@pytest.fixture
def smelly(tmp_path: Path) -> Path:
    path = tmp_path / "smelly.c"
    path.write_text(SMELLS)
    return path


# --- paths ----------------------------------------------------------------------------------------


def test_default_path_is_the_working_directory(tmp_path: Path) -> None:
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "a.c").write_text(ONE_SAFE)
    (tmp_path / "b.frag").write_text("float f(float x){ return cos(acos(x)); }\n")
    proc = notrig("check", "--output-format", "concise", cwd=tmp_path)
    assert proc.returncode == 1
    lines = proc.stdout.splitlines()
    assert "b.frag:1:26: NT101 [*] Inverse-trig round trip: `cos(acos(x))` is just `x`" in lines
    assert any(line.startswith("src/a.c:2:26: NT101 [*] ") for line in lines)


def test_files_as_pre_commit_passes_them(tmp_path: Path) -> None:
    (tmp_path / "a.c").write_text(ONE_SAFE)
    (tmp_path / "b.c").write_text(CLEAN)
    (tmp_path / "README.md").write_text("cos(acos(x))\n")  # not a language we read: no error
    proc = notrig("check", "--output-format", "json", "a.c", "b.c", "README.md", cwd=tmp_path)
    assert proc.returncode == 1, proc.stderr
    assert codes_by_row(proc) == [("a.c", 2, "NT101")]
    assert proc.stderr == ""


def test_listfile_reads_one_path_per_line_and_skips_blank_lines(tmp_path: Path) -> None:
    (tmp_path / "listed.c").write_text(ONE_SAFE)
    (tmp_path / "not_listed.c").write_text(ONE_SAFE)
    (tmp_path / "files.txt").write_text("listed.c\n\n")
    proc = notrig("check", "--output-format", "json", "@files.txt", cwd=tmp_path)
    assert proc.returncode == 1, proc.stderr
    # A blank line is no path: it must not turn into "" and check the whole directory.
    assert codes_by_row(proc) == [("listed.c", 2, "NT101")]


def test_missing_listfile_is_a_usage_error(tmp_path: Path) -> None:
    proc = notrig("check", "@nope.txt", cwd=tmp_path)
    assert proc.returncode == 2
    assert "nope.txt" in proc.stderr


def test_missing_path_is_an_error_but_the_others_are_checked(tmp_path: Path) -> None:
    (tmp_path / "a.c").write_text(ONE_SAFE)
    proc = notrig("check", "--output-format", "concise", "gone.c", "a.c", cwd=tmp_path)
    assert proc.returncode == 2
    assert "gone.c" in proc.stderr and "No such file" in proc.stderr
    assert "a.c:2:26: NT101" in proc.stdout


def test_glsl_and_hlsl_extensions(tmp_path: Path) -> None:
    (tmp_path / "s.comp").write_text("#version 450\nfloat f(float x){ return cos(acos(x)); }\nvoid main(){}\n")
    (tmp_path / "s.frag").write_text("float f(float x){ return sin(acos(x)); }\n")
    (tmp_path / "s.hlsl").write_text("float f(float y, float x){ return sin(atan2(y, x)); }\n")
    proc = notrig("check", "--output-format", "json", ".", cwd=tmp_path)
    assert codes_by_row(proc) == [("s.comp", 2, "NT101"), ("s.frag", 1, "NT102"), ("s.hlsl", 1, "NT103")]


# --- exit codes -----------------------------------------------------------------------------------


def test_clean_file_exits_0_with_all_checks_passed(tmp_path: Path) -> None:
    (tmp_path / "ok.c").write_text(CLEAN)
    proc = notrig("check", "ok.c", cwd=tmp_path)
    assert proc.returncode == 0
    assert proc.stdout == "All checks passed!\n"


def test_findings_exit_1_and_exit_zero_exits_0(smelly: Path) -> None:
    assert notrig("check", str(smelly)).returncode == 1
    proc = notrig("check", "--exit-zero", str(smelly))
    assert proc.returncode == 0
    assert "Found 4 errors." in proc.stdout


def test_exit_zero_does_not_hide_errors(tmp_path: Path) -> None:
    proc = notrig("check", "--exit-zero", "missing.c", cwd=tmp_path)
    assert proc.returncode == 2


@pytest.mark.parametrize("args", [
    ["check", "--output-format", "xml"],
    ["check", "--jobs", "many"],
    ["check", "--no-such-flag"],
    ["frobnicate"],
    [],
])
def test_usage_errors_exit_2(tmp_path: Path, args: list[str]) -> None:
    proc = notrig(*args, cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr


def test_version() -> None:
    proc = notrig("--version")
    assert proc.returncode == 0
    assert proc.stdout.startswith("notrig ")
    assert proc.stdout.split()[1][0].isdigit()


def test_no_cache_is_accepted(smelly: Path) -> None:
    proc = notrig("check", "--no-cache", "--output-format", "json", str(smelly))
    assert proc.returncode == 1
    assert len(json.loads(proc.stdout)) == 4


# --- rule selection -------------------------------------------------------------------------------


@pytest.mark.parametrize("select, expected", [
    ("NT", {"NT101", "NT102", "NT103"}),
    ("NT1", {"NT101", "NT102", "NT103"}),
    ("NT10", {"NT101", "NT102", "NT103"}),
    ("NT101", {"NT101"}),
    ("nt102", {"NT102"}),
    ("NT101,NT103", {"NT101", "NT103"}),
])
def test_select_takes_codes_and_prefixes(smelly: Path, select: str, expected: set[str]) -> None:
    proc = notrig("check", "--select", select, "--output-format", "json", str(smelly))
    assert {d["code"] for d in json.loads(proc.stdout)} == expected


@pytest.mark.parametrize("ignore, expected", [
    ("NT10", set()),
    ("NT102", {"NT101", "NT103"}),
    ("NT101,NT103", {"NT102"}),
])
def test_ignore_takes_codes_and_prefixes(smelly: Path, ignore: str, expected: set[str]) -> None:
    proc = notrig("check", "--ignore", ignore, "--output-format", "json", str(smelly))
    assert {d["code"] for d in json.loads(proc.stdout)} == expected
    assert proc.returncode == (1 if expected else 0)


def test_select_then_ignore_and_extend_select(smelly: Path) -> None:
    proc = notrig("check", "--select", "NT1", "--ignore", "NT102", "--output-format", "json", str(smelly))
    assert {d["code"] for d in json.loads(proc.stdout)} == {"NT101", "NT103"}
    proc = notrig("check", "--select", "NT101", "--extend-select", "NT103", "--output-format", "json", str(smelly))
    assert {d["code"] for d in json.loads(proc.stdout)} == {"NT101", "NT103"}


@pytest.mark.parametrize("flag", ["--select", "--ignore", "--extend-select"])
def test_unknown_code_is_an_error_even_without_files(tmp_path: Path, flag: str) -> None:
    proc = notrig("check", flag, "NT777", str(tmp_path))
    assert proc.returncode == 2
    assert "NT777" in proc.stderr
    assert proc.stdout == ""


# --- output formats -------------------------------------------------------------------------------


def test_full_text_output_like_ruff(smelly: Path) -> None:
    proc = notrig("check", "smelly.c", cwd=smelly.parent)
    assert proc.returncode == 1
    expected_first = (
        "smelly.c:2:26: NT101 [*] Inverse-trig round trip: `cosf(acosf(x))` is just `x`\n"
        "  |\n"
        "2 | float f(float x){ return cosf(acosf(x)); }\n"
        "  |                          ^^^^^^^^^^^^^^ NT101\n"
        "  |\n"
        "  = help: Replace with `x` (safe fix)\n"
        "\n"
    )
    assert proc.stdout.startswith(expected_first)
    # An unsafe fix is shown, without the [*] marker, with its level and reason.
    assert "smelly.c:4:28: NT102 Trig of an inverse trig" in proc.stdout
    assert "= help: Replace with `x / sqrt(1 + x * x)` (unsafe fix: " in proc.stdout
    assert proc.stdout.endswith(
        "Found 4 errors.\n"
        "[*] 2 fixable with the `--fix` option (2 hidden fixes can be enabled with the `--unsafe-fixes` option).\n"
    )


def test_full_is_an_alias_of_text(smelly: Path) -> None:
    text = notrig("check", "--output-format", "text", str(smelly)).stdout
    assert notrig("check", "--output-format", "full", str(smelly)).stdout == text


def test_unsafe_fixes_are_offered_with_the_flag(smelly: Path) -> None:
    proc = notrig("check", "--unsafe-fixes", "--output-format", "concise", "smelly.c", cwd=smelly.parent)
    assert proc.stdout.splitlines()[:4] == [
        "smelly.c:2:26: NT101 [*] Inverse-trig round trip: `cosf(acosf(x))` is just `x`",
        "smelly.c:3:26: NT102 [*] Trig of an inverse trig: `sinf(acosf(x))` is algebraic, use `sqrtf((1 - x) * (1 + x))`",
        "smelly.c:4:28: NT102 [*] Trig of an inverse trig: `sin(atan(x))` is algebraic, use `x / sqrt(1 + x * x)`",
        "smelly.c:5:38: NT103 [*] Trig of atan2: `sin(atan2(y, x))` only normalizes the vector, use `y / hypot(x, y)`",
    ]
    assert proc.stdout.endswith("Found 4 errors.\n[*] 4 fixable with the `--fix` option.\n")


def test_only_hidden_fixes_summary(smelly: Path) -> None:
    proc = notrig("check", "--select", "NT103", str(smelly))
    assert proc.stdout.endswith(
        "Found 1 error.\nNo fixes available (1 hidden fix can be enabled with the `--unsafe-fixes` option).\n")


def test_quiet_prints_findings_only(smelly: Path) -> None:
    proc = notrig("check", "-q", "--output-format", "concise", str(smelly))
    assert len(proc.stdout.splitlines()) == 4
    assert "Found" not in proc.stdout


def test_json_output_in_ruffs_shape(smelly: Path) -> None:
    proc = notrig("check", "--output-format", "json", str(smelly))
    assert proc.returncode == 1
    items = json.loads(proc.stdout)
    assert [(d["code"], d["location"]["row"]) for d in items] == [
        ("NT101", 2), ("NT102", 3), ("NT102", 4), ("NT103", 5)]
    first = items[0]
    assert first["filename"] == str(smelly.resolve())
    assert first["message"] == "Inverse-trig round trip: `cosf(acosf(x))` is just `x`"
    assert first["location"] == {"row": 2, "column": 26}
    assert first["end_location"] == {"row": 2, "column": 40}
    assert first["fix"] == {
        "applicability": "safe",
        "message": "Replace with `x`",
        "edits": [{"content": "x", "location": {"row": 2, "column": 26}, "end_location": {"row": 2, "column": 40}}],
    }
    assert first["url"].startswith("http") and "nt101" in first["url"]
    assert items[2]["fix"]["applicability"] == "unsafe"
    assert items[3]["fix"]["applicability"] == "unsafe"
    for item in items:
        assert {"code", "message", "filename", "location", "end_location", "fix", "url"} <= item.keys()


def test_json_output_when_clean_is_an_empty_list(tmp_path: Path) -> None:
    (tmp_path / "ok.c").write_text(CLEAN)
    proc = notrig("check", "--output-format", "json", "ok.c", cwd=tmp_path)
    assert proc.returncode == 0
    assert json.loads(proc.stdout) == []


def test_json_columns_count_characters_not_bytes(tmp_path: Path) -> None:
    (tmp_path / "u.c").write_text("#include <math.h>\nfloat é(float x){ return cosf(acosf(x)); }\n", encoding="utf-8")
    proc = notrig("check", "--output-format", "json", "u.c", cwd=tmp_path)
    item = json.loads(proc.stdout)[0]
    assert item["location"] == {"row": 2, "column": 26}


def test_statistics(smelly: Path) -> None:
    proc = notrig("check", "--statistics", str(smelly))
    assert proc.returncode == 1
    assert proc.stdout == (
        "2\tNT102\t[*] trig-inverse-cofunction\n"
        "1\tNT101\t[*] trig-inverse-identity\n"
        "1\tNT103\t[ ] trig-of-atan2\n"
        "Found 4 errors.\n"
        "[*] 2 fixable with the `--fix` option (2 hidden fixes can be enabled with the `--unsafe-fixes` option).\n"
    )


def test_statistics_without_fixable_findings_has_no_marker(smelly: Path) -> None:
    proc = notrig("check", "--statistics", "--select", "NT103", str(smelly))
    assert proc.stdout.splitlines()[0] == "1\tNT103\ttrig-of-atan2"


def test_statistics_on_clean_input_prints_nothing(tmp_path: Path) -> None:
    (tmp_path / "ok.c").write_text(CLEAN)
    proc = notrig("check", "--statistics", "ok.c", cwd=tmp_path)
    assert proc.returncode == 0
    assert proc.stdout == ""


# --- fixing ---------------------------------------------------------------------------------------


def test_fix_applies_safe_fixes_only(smelly: Path) -> None:
    proc = notrig("check", "--fix", str(smelly))
    assert proc.returncode == 1  # the unsafe ones remain
    assert smelly.read_text() == SAFE_FIXED
    assert "Found 4 errors (2 fixed, 2 remaining).\n" in proc.stdout
    assert proc.stdout.endswith(
        "No fixes available (2 hidden fixes can be enabled with the `--unsafe-fixes` option).\n")
    # A second --fix changes nothing and fixes nothing.
    again = notrig("check", "--fix", str(smelly))
    assert smelly.read_text() == SAFE_FIXED
    assert "Found 2 errors.\n" in again.stdout


def test_fix_with_unsafe_fixes_fixes_everything_and_exits_0(smelly: Path) -> None:
    proc = notrig("check", "--fix", "--unsafe-fixes", str(smelly))
    assert proc.returncode == 0, proc.stdout
    assert proc.stdout == "Found 4 errors (4 fixed, 0 remaining).\n"
    assert smelly.read_text() == (
        "#include <math.h>\n"
        "float f(float x){ return x; }\n"
        "float g(float x){ return sqrtf((1 - x) * (1 + x)); }\n"
        "double h(double x){ return x / sqrt(1 + x * x); }\n"
        "double k(double y, double x){ return y / hypot(x, y); }\n"
    )
    again = notrig("check", "--fix", "--unsafe-fixes", str(smelly))
    assert again.returncode == 0
    assert again.stdout == "All checks passed!\n"


def test_show_fixes_lists_what_was_fixed(smelly: Path) -> None:
    proc = notrig("check", "--fix", "--show-fixes", "-q", "smelly.c", cwd=smelly.parent)
    assert (
        "Fixed 2 errors:\n"
        "- smelly.c:\n"
        "    1 × NT101 (trig-inverse-identity)\n"
        "    1 × NT102 (trig-inverse-cofunction)\n"
    ) in proc.stdout


def test_show_fixes_without_fixing(smelly: Path) -> None:
    proc = notrig("check", "--show-fixes", "-q", str(smelly))
    assert "Fixed" not in proc.stdout
    assert smelly.read_text() == SMELLS


def test_diff_prints_a_unified_diff_and_writes_nothing(smelly: Path) -> None:
    proc = notrig("check", "--diff", "smelly.c", cwd=smelly.parent)
    assert proc.returncode == 1
    assert smelly.read_text() == SMELLS
    assert proc.stdout == (
        "--- a/smelly.c\n"
        "+++ b/smelly.c\n"
        "@@ -1,5 +1,5 @@\n"
        " #include <math.h>\n"
        "-float f(float x){ return cosf(acosf(x)); }\n"
        "-float g(float x){ return sinf(acosf(x)); }\n"
        "+float f(float x){ return x; }\n"
        "+float g(float x){ return sqrtf((1 - x) * (1 + x)); }\n"
        " double h(double x){ return sin(atan(x)); }\n"
        " double k(double y, double x){ return sin(atan2(y, x)); }\n"
    )
    assert "Would fix 2 errors." in proc.stderr


def test_diff_with_unsafe_fixes(smelly: Path) -> None:
    proc = notrig("check", "--diff", "--unsafe-fixes", str(smelly))
    assert proc.returncode == 1
    assert "+double k(double y, double x){ return y / hypot(x, y); }\n" in proc.stdout
    assert smelly.read_text() == SMELLS


def test_diff_without_changes_exits_0(tmp_path: Path) -> None:
    (tmp_path / "ok.c").write_text(CLEAN)
    (tmp_path / "unsafe.c").write_text("#include <math.h>\ndouble k(double y, double x){ return sin(atan2(y, x)); }\n")
    proc = notrig("check", "--diff", ".", cwd=tmp_path)
    assert proc.returncode == 0
    assert proc.stdout == ""


def test_diff_with_exit_zero_exits_0(smelly: Path) -> None:
    proc = notrig("check", "--diff", "--exit-zero", str(smelly))
    assert proc.returncode == 0
    assert proc.stdout.startswith("---")


def test_diff_of_a_file_without_final_newline(tmp_path: Path) -> None:
    (tmp_path / "n.c").write_text(ONE_SAFE.rstrip("\n"))
    proc = notrig("check", "--diff", "n.c", cwd=tmp_path)
    assert proc.stdout.endswith("+float f(float x){ return x; }\n\\ No newline at end of file\n")


def test_diff_of_a_utf16_file_is_readable(tmp_path: Path) -> None:
    path = tmp_path / "w.c"
    path.write_bytes(b"\xff\xfe" + ONE_SAFE.encode("utf-16-le"))
    proc = notrig("check", "--diff", "w.c", cwd=tmp_path)
    assert proc.returncode == 1
    assert "-float f(float x){ return cosf(acosf(x)); }\n+float f(float x){ return x; }\n" in proc.stdout
    assert path.read_bytes() == b"\xff\xfe" + ONE_SAFE.encode("utf-16-le")


# --- parallel runs --------------------------------------------------------------------------------


def test_jobs_1_and_jobs_2_give_identical_results(tmp_path: Path) -> None:
    variants = [ONE_SAFE, SMELLS, CLEAN, "float f(float x){ return cos(acos(x)); }\n"]
    for i in range(24):
        folder = tmp_path / f"d{i % 3}"
        folder.mkdir(exist_ok=True)
        ext = ".frag" if i % 4 == 3 else ".c"
        (folder / f"f{i:02d}{ext}").write_text(variants[i % 4])
    outputs = {}
    for fmt in ("json", "text"):
        one = notrig("check", "--jobs", "1", "--output-format", fmt, ".", cwd=tmp_path)
        two = notrig("check", "--jobs", "2", "--output-format", fmt, ".", cwd=tmp_path)
        assert one.returncode == two.returncode == 1
        assert one.stdout == two.stdout
        outputs[fmt] = one.stdout
    assert len(json.loads(outputs["json"])) == 6 * 1 + 6 * 4 + 6 * 1


def test_jobs_2_fixes_like_jobs_1(tmp_path: Path) -> None:
    for jobs in ("1", "2"):
        tree = tmp_path / f"j{jobs}"
        tree.mkdir()
        for i in range(20):
            (tree / f"f{i:02d}.c").write_text(SMELLS)
        proc = notrig("check", "--fix", "--jobs", jobs, ".", cwd=tree)
        assert "Found 80 errors (40 fixed, 40 remaining)." in proc.stdout
        assert all(p.read_text() == SAFE_FIXED for p in tree.glob("*.c"))  # .notrig_cache is there too


# --- notrig rule ----------------------------------------------------------------------------------

SECTIONS = ("## What it does", "## Why is this bad?", "## Example", "## Use instead", "## Fix safety")


def test_rule_prints_the_docstring() -> None:
    proc = notrig("rule", "NT101")
    assert proc.returncode == 0
    assert proc.stdout.startswith("# trig-inverse-identity (NT101)\n")
    positions = [proc.stdout.index(s) for s in SECTIONS]
    assert positions == sorted(positions)


def test_rule_code_is_case_insensitive() -> None:
    assert notrig("rule", "nt102").stdout == notrig("rule", "NT102").stdout


def test_rule_all_prints_every_rule_with_every_section() -> None:
    proc = notrig("rule", "--all")
    assert proc.returncode == 0
    chunks = proc.stdout.split("\n# ")
    assert len(chunks) >= 5
    for code in ("NT101", "NT102", "NT103", "NT104", "NT900"):
        assert f"({code})\n" in proc.stdout
    for chunk in chunks:
        for section in SECTIONS:
            assert section in chunk, (chunk.splitlines()[0], section)


def test_rule_json() -> None:
    items = json.loads(notrig("rule", "--all", "--output-format", "json").stdout)
    assert {"NT101", "NT900"} <= {i["code"] for i in items}
    assert all("## What it does" in i["explanation"] for i in items)


@pytest.mark.parametrize("args", [["rule", "NT999"], ["rule"]])
def test_rule_errors_exit_2(args: list[str]) -> None:
    proc = notrig(*args)
    assert proc.returncode == 2
    assert proc.stderr.startswith("notrig: error: ")


# --- configuration, end to end --------------------------------------------------------------------


def test_pyproject_select_and_ignore(tmp_path: Path) -> None:
    (tmp_path / "pyproject.toml").write_text('[tool.notrig]\nselect = ["NT1"]\nignore = ["NT103"]\n')
    (tmp_path / "a.c").write_text(SMELLS)
    proc = notrig("check", "--output-format", "json", cwd=tmp_path)
    assert codes_by_row(proc) == [("a.c", 2, "NT101"), ("a.c", 3, "NT102"), ("a.c", 4, "NT102")]


def test_pyproject_without_notrig_table_is_not_a_config(tmp_path: Path) -> None:
    (tmp_path / "pyproject.toml").write_text('[tool.notrig]\nselect = ["NT101"]\n')
    sub = tmp_path / "py"
    sub.mkdir()
    (sub / "pyproject.toml").write_text('[project]\nname = "x"\n')
    (sub / "a.c").write_text(SMELLS)
    proc = notrig("check", "--output-format", "json", cwd=tmp_path)
    assert codes_by_row(proc) == [("a.c", 2, "NT101")]


def test_closest_config_wins_and_command_line_overrides(tmp_path: Path) -> None:
    (tmp_path / "pyproject.toml").write_text('[tool.notrig]\nselect = ["NT101"]\n')
    (tmp_path / "top.c").write_text(SMELLS)
    sub = tmp_path / "sub"
    sub.mkdir()
    (sub / "notrig.toml").write_text('select = ["NT103"]\n')
    (sub / "low.c").write_text(SMELLS)
    proc = notrig("check", "--output-format", "json", cwd=tmp_path)
    assert codes_by_row(proc) == [("low.c", 5, "NT103"), ("top.c", 2, "NT101")]
    proc = notrig("check", "--select", "NT102", "--output-format", "json", cwd=tmp_path)
    assert codes_by_row(proc) == [("low.c", 3, "NT102"), ("low.c", 4, "NT102"),
                                  ("top.c", 3, "NT102"), ("top.c", 4, "NT102")]
    proc = notrig("check", "--extend-select", "NT102", "--output-format", "json", cwd=tmp_path)
    assert {c for _, _, c in codes_by_row(proc)} == {"NT101", "NT102", "NT103"}


def test_config_extend_select_and_per_file_ignores(tmp_path: Path) -> None:
    (tmp_path / "pyproject.toml").write_text(
        '[tool.notrig]\nselect = ["NT101"]\nextend-select = ["NT103"]\n'
        '[tool.notrig.per-file-ignores]\n"vendor/*" = ["NT1"]\n"legacy.c" = ["NT103"]\n')
    (tmp_path / "vendor").mkdir()
    (tmp_path / "vendor" / "v.c").write_text(SMELLS)
    (tmp_path / "legacy.c").write_text(SMELLS)
    (tmp_path / "main.c").write_text(SMELLS)
    proc = notrig("check", "--output-format", "json", cwd=tmp_path)
    assert codes_by_row(proc) == [("legacy.c", 2, "NT101"), ("main.c", 2, "NT101"), ("main.c", 5, "NT103")]


def test_config_exclude_extend_exclude_and_gitignore(tmp_path: Path) -> None:
    (tmp_path / "notrig.toml").write_text('extend-exclude = ["generated"]\n')
    (tmp_path / ".gitignore").write_text("build/\n*.gen.c\n")
    for name in ("generated/g.c", "build/b.c", "x.gen.c", "kept/k.c", "node_modules/n.c"):
        path = tmp_path / name
        path.parent.mkdir(exist_ok=True)
        path.write_text(ONE_SAFE)
    proc = notrig("check", "--output-format", "json", cwd=tmp_path)
    assert codes_by_row(proc) == [("k.c", 2, "NT101")]
    # `exclude` replaces the defaults: node_modules is checked again.
    (tmp_path / "notrig.toml").write_text('exclude = ["generated"]\n')
    proc = notrig("check", "--output-format", "json", cwd=tmp_path)
    assert codes_by_row(proc) == [("k.c", 2, "NT101"), ("n.c", 2, "NT101")]
    # A file named on the command line is checked whatever the excludes say.
    proc = notrig("check", "--output-format", "json", "generated/g.c", cwd=tmp_path)
    assert codes_by_row(proc) == [("g.c", 2, "NT101")]


def test_config_unsafe_fixes_and_command_line_override(tmp_path: Path) -> None:
    (tmp_path / "notrig.toml").write_text("unsafe-fixes = true\n")
    path = tmp_path / "a.c"
    path.write_text(SMELLS)
    proc = notrig("check", "--diff", "--no-unsafe-fixes", "a.c", cwd=tmp_path)
    assert "hypot" not in proc.stdout
    proc = notrig("check", "--fix", "a.c", cwd=tmp_path)
    assert proc.returncode == 0
    assert "hypot(x, y)" in path.read_text()


def test_config_extensions(tmp_path: Path) -> None:
    (tmp_path / "notrig.toml").write_text('[extensions]\nshader = "glsl"\n')
    (tmp_path / "a.shader").write_text("float f(float x){ return cos(acos(x)); }\n")
    proc = notrig("check", "--output-format", "json", cwd=tmp_path)
    assert codes_by_row(proc) == [("a.shader", 1, "NT101")]


@pytest.mark.parametrize("config, needle", [
    ('[tool.notrig]\nselct = ["NT1"]\n', "selct"),
    ('[tool.notrig]\nselect = ["NT7"]\n', "NT7"),
    ('[tool.notrig]\nignore = ["XX101"]\n', "XX101"),
    ('[tool.notrig.per-file-ignores]\n"*.c" = ["NT555"]\n', "NT555"),
    ('[tool.notrig]\nunsafe-fixes = "yes"\n', "unsafe-fixes"),
    ('[tool.notrig\n', "TOML"),
])
def test_bad_config_is_a_clear_error(tmp_path: Path, config: str, needle: str) -> None:
    (tmp_path / "pyproject.toml").write_text(config)
    (tmp_path / "a.c").write_text(ONE_SAFE)
    proc = notrig("check", cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.startswith("notrig: error: pyproject.toml: ")
    assert needle in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert proc.stdout == ""


def test_command_line_extension(tmp_path: Path) -> None:
    (tmp_path / "a.shader").write_text("float f(float x){ return cos(acos(x)); }\n")
    proc = notrig("check", "--extension", "shader:glsl", "--output-format", "json", ".", cwd=tmp_path)
    assert codes_by_row(proc) == [("a.shader", 1, "NT101")]
    assert notrig("check", "--extension", "shader", ".", cwd=tmp_path).returncode == 2
    bad = notrig("check", "--extension", "shader:cobol", ".", cwd=tmp_path)
    assert bad.returncode == 2 and "cobol" in bad.stderr


def test_config_option_forces_one_file(tmp_path: Path) -> None:
    (tmp_path / "conf").mkdir()
    (tmp_path / "conf" / "strict.toml").write_text('select = ["NT103"]\n')
    (tmp_path / "notrig.toml").write_text('select = ["NT101"]\n')
    (tmp_path / "a.c").write_text(SMELLS)
    proc = notrig("check", "--config", "conf/strict.toml", "--output-format", "json", cwd=tmp_path)
    assert codes_by_row(proc) == [("a.c", 5, "NT103")]
    missing = notrig("check", "--config", "conf/none.toml", cwd=tmp_path)
    assert missing.returncode == 2 and "conf/none.toml" in missing.stderr


def test_force_exclude_applies_excludes_to_named_files(tmp_path: Path) -> None:
    (tmp_path / "gen").mkdir()
    (tmp_path / "gen" / "g.c").write_text(ONE_SAFE)
    assert notrig("check", "--exclude", "gen", "gen/g.c", cwd=tmp_path).returncode == 1
    proc = notrig("check", "--exclude", "gen", "--force-exclude", "gen/g.c", cwd=tmp_path)
    assert proc.returncode == 0


def test_full_output_of_a_file_with_a_bom_and_tabs(tmp_path: Path) -> None:
    (tmp_path / "b.c").write_bytes(b"\xef\xbb\xbffloat f(float x){\treturn cosf(acosf(x)); }\n")
    proc = notrig("check", "b.c", cwd=tmp_path)
    assert proc.stdout.startswith(
        "b.c:1:26: NT101 [*] Inverse-trig round trip: `cosf(acosf(x))` is just `x`\n"
        "  |\n"
        "1 | float f(float x){   return cosf(acosf(x)); }\n"
        "  | " + " " * 27 + "^" * 14 + " NT101\n")
