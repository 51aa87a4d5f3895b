"""Input notrig cannot (fully) read: a one-line message naming the file, the run goes on, and
exit 2 at the end when a file could not be read. Never a traceback.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

from notrig.linter.runner import CheckOptions, check_file
from tools import notrig_command

ONE_SAFE = "#include <math.h>\nfloat f(float x){ return cosf(acosf(x)); }\n"


def notrig(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    proc = subprocess.run([*notrig_command(), *args], capture_output=True, text=True, cwd=cwd,
                          timeout=120, errors="replace")
    assert "Traceback" not in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stdout, proc.stdout
    return proc


def concise(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return notrig("check", "--output-format", "concise", "-q", *args, cwd=cwd)


def messages(proc: subprocess.CompletedProcess[str], name: str) -> list[str]:
    return [line for line in proc.stderr.splitlines() if name in line]


@pytest.fixture
def good(tmp_path: Path) -> Path:
    """A file with one finding, beside the bad one: it must still be checked."""
    path = tmp_path / "good.c"
    path.write_text(ONE_SAFE)
    return path


def assert_good_checked(proc: subprocess.CompletedProcess[str]) -> None:
    assert "good.c:2:26: NT101" in proc.stdout


# --- files that are read, but not as source ------------------------------------------------------


def test_binary_file_is_skipped_with_a_message(tmp_path: Path, good: Path) -> None:
    (tmp_path / "blob.c").write_bytes(b"\x7fELF\x00\x00\x01" + b"cosf(acosf(x))" + bytes(range(256)))
    proc = concise(".", cwd=tmp_path)
    assert proc.returncode == 1  # skipping a binary file is no read error
    assert_good_checked(proc)
    assert "blob.c" not in proc.stdout
    [line] = messages(proc, "blob.c")
    assert "binary" in line


def test_invalid_utf8_is_checked_as_bytes(tmp_path: Path) -> None:
    (tmp_path / "bad.c").write_bytes(b"#include <math.h>\n/* \xff\xfe\xc3( */\nfloat f(float x){ return cosf(acosf(x)); }\n")
    proc = concise("bad.c", cwd=tmp_path)
    assert proc.returncode == 1
    assert "bad.c:3:26: NT101" in proc.stdout
    assert len(messages(proc, "bad.c")) <= 1


def test_invalid_utf16_is_skipped(tmp_path: Path, good: Path) -> None:
    (tmp_path / "odd.c").write_bytes(b"\xff\xfe" + "float x;".encode("utf-16-le") + b"\x00\xd8")  # lone surrogate
    proc = concise(".", cwd=tmp_path)
    assert_good_checked(proc)
    [line] = messages(proc, "odd.c")
    assert "utf-16" in line


def test_utf16_with_bom_is_checked(tmp_path: Path) -> None:
    (tmp_path / "w.c").write_bytes(b"\xfe\xff" + ONE_SAFE.encode("utf-16-be"))
    proc = concise("w.c", cwd=tmp_path)
    assert proc.stdout.startswith("w.c:2:26: NT101")


def test_syntax_errors_do_not_hide_findings_in_what_parses(tmp_path: Path) -> None:
    (tmp_path / "broken.c").write_text(
        "#include <math.h>\n"
        "float f(float x){ return cosf(acosf(x)); }\n"
        "int g( { ;;; }}} )) int\n"
        "float h(float x){ return sinf(acosf(x)); }\n"
        "struct {\n")
    proc = concise("broken.c", cwd=tmp_path)
    assert proc.returncode == 1
    assert "broken.c:2:26: NT101" in proc.stdout
    assert "broken.c:4:26: NT102" in proc.stdout


def test_fix_in_a_file_with_syntax_errors(tmp_path: Path) -> None:
    path = tmp_path / "broken.c"
    path.write_text("#include <math.h>\nfloat f(float x){ return cosf(acosf(x)); }\nint g( {\n")
    proc = notrig("check", "--fix", "broken.c", cwd=tmp_path)
    assert proc.returncode == 0
    assert path.read_text() == "#include <math.h>\nfloat f(float x){ return x; }\nint g( {\n"


def test_empty_file(tmp_path: Path) -> None:
    (tmp_path / "empty.c").write_bytes(b"")
    proc = notrig("check", "empty.c", cwd=tmp_path)
    assert proc.returncode == 0
    assert proc.stderr == ""


# --- size and depth ------------------------------------------------------------------------------


def test_file_over_max_file_size_is_skipped_with_a_message(tmp_path: Path, good: Path) -> None:
    line = b"float f(float x){ return cosf(acosf(x)); }\n"
    with open(tmp_path / "huge.c", "wb") as out:
        out.write(line * (24 * 2**20 // len(line)))  # 24 MiB, over the 10 MiB default
    proc = concise(".", cwd=tmp_path)
    assert proc.returncode == 1
    assert_good_checked(proc)
    assert "huge.c" not in proc.stdout
    [message] = messages(proc, "huge.c")
    assert "skipped" in message and "--max-file-size" in message


def test_max_file_size_option(tmp_path: Path, good: Path) -> None:
    proc = concise("--max-file-size", "10", "good.c", cwd=tmp_path)
    assert proc.returncode == 0
    assert "skipped" in proc.stderr
    proc = concise("--max-file-size", str(10**6), "good.c", cwd=tmp_path)
    assert_good_checked(proc)


def test_expression_nested_10000_deep(tmp_path: Path, good: Path) -> None:
    depth = 10_000
    (tmp_path / "deep.c").write_text(
        "#include <math.h>\nfloat f(float x){ return " + "(" * depth + "cosf(acosf(x))" + ")" * depth + "; }\n")
    proc = concise(".", cwd=tmp_path)
    assert proc.returncode == 1, proc.stderr
    assert_good_checked(proc)
    assert f"deep.c:2:{26 + depth}: NT101" in proc.stdout


def test_fix_in_an_expression_nested_10000_deep(tmp_path: Path) -> None:
    depth = 10_000
    path = tmp_path / "deep.c"
    path.write_text("float f(float x){ return " + "(" * depth + "cosf(acosf(x))" + ")" * depth + "; }\n")
    proc = notrig("check", "--fix", "deep.c", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert path.read_text() == "float f(float x){ return " + "(" * depth + "x" + ")" * depth + "; }\n"


def test_blocks_and_unary_operators_nested_deep(tmp_path: Path) -> None:
    (tmp_path / "blocks.c").write_text("void f(void)" + "{" * 5000 + "}" * 5000 + "\nfloat g(float x){ return cosf(acosf(x)); }\n")
    (tmp_path / "unary.c").write_text("float f(float x){ return " + "-" * 10_000 + "cosf(acosf(x)); }\n")
    proc = concise(".", cwd=tmp_path)
    assert proc.returncode == 1, proc.stderr
    assert "blocks.c:2:26: NT101" in proc.stdout
    assert "unary.c:1:10026: NT101" in proc.stdout


# --- files that cannot be read -------------------------------------------------------------------


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads a chmod 000 file anyway")
def test_unreadable_file(tmp_path: Path, good: Path) -> None:
    path = tmp_path / "secret.c"
    path.write_text(ONE_SAFE)
    path.chmod(0)
    try:
        proc = concise(".", cwd=tmp_path)
    finally:
        path.chmod(0o644)
    assert proc.returncode == 2
    assert_good_checked(proc)
    [line] = messages(proc, "secret.c")
    assert line.startswith("notrig: error: ")


def test_dangling_symlink_named_on_the_command_line(tmp_path: Path, good: Path) -> None:
    (tmp_path / "dangling.c").symlink_to(tmp_path / "nowhere.c")
    proc = concise("dangling.c", "good.c", cwd=tmp_path)
    assert proc.returncode == 2
    assert_good_checked(proc)
    [line] = messages(proc, "dangling.c")
    assert line.startswith("notrig: error: dangling.c: ")


def test_symlink_loop_named_on_the_command_line(tmp_path: Path, good: Path) -> None:
    (tmp_path / "loop1.c").symlink_to(tmp_path / "loop2.c")
    (tmp_path / "loop2.c").symlink_to(tmp_path / "loop1.c")
    proc = concise("loop1.c", "good.c", cwd=tmp_path)
    assert proc.returncode == 2
    assert_good_checked(proc)
    [line] = messages(proc, "loop1.c")
    assert line.startswith("notrig: error: loop1.c: ")


def test_symlink_loop_and_dangling_link_inside_a_walk(tmp_path: Path, good: Path) -> None:
    (tmp_path / "loop1.c").symlink_to(tmp_path / "loop2.c")
    (tmp_path / "loop2.c").symlink_to(tmp_path / "loop1.c")
    (tmp_path / "dangling.c").symlink_to(tmp_path / "nowhere.c")
    proc = concise(".", cwd=tmp_path)
    assert_good_checked(proc)
    assert messages(proc, "loop1.c") and messages(proc, "dangling.c")
    assert proc.returncode == 2


def test_symlinked_directory_loop_does_not_trap_the_walk(tmp_path: Path, good: Path) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "up").symlink_to(tmp_path, target_is_directory=True)
    proc = concise(".", cwd=tmp_path)
    assert proc.returncode == 1
    assert proc.stdout.count("good.c:2:26: NT101") == 1


def test_directory_named_like_a_source_file_is_walked_not_read(tmp_path: Path, good: Path) -> None:
    (tmp_path / "foo.c").mkdir()
    (tmp_path / "foo.c" / "inner.c").write_text(ONE_SAFE)
    proc = concise(".", cwd=tmp_path)
    assert proc.returncode == 1, proc.stderr
    assert_good_checked(proc)
    assert "foo.c/inner.c:2:26: NT101" in proc.stdout
    assert proc.stderr == ""


def test_fifo_named_like_a_source_file(tmp_path: Path, good: Path) -> None:
    os.mkfifo(tmp_path / "pipe.c")
    walked = concise(".", cwd=tmp_path)  # must not block reading the pipe
    assert_good_checked(walked)
    named = concise("pipe.c", "good.c", cwd=tmp_path)
    assert named.returncode == 2
    assert_good_checked(named)
    [line] = messages(named, "pipe.c")
    assert line.startswith("notrig: error: pipe.c: ")


def test_check_file_reports_a_read_error_instead_of_raising(tmp_path: Path) -> None:
    options = CheckOptions(frozenset({"NT101"}))
    (tmp_path / "dir.c").mkdir()
    for path in (tmp_path / "dir.c", tmp_path / "gone.c"):
        result = check_file(str(path), "c", options)
        assert result.error is not None and str(path) in result.error
        assert "\n" not in result.error
        assert result.findings == []


def test_unwritable_fix_target_is_an_error_and_the_file_is_kept(tmp_path: Path) -> None:
    if os.geteuid() == 0:
        pytest.skip("root writes into a read-only directory anyway")
    folder = tmp_path / "ro"
    folder.mkdir()
    path = folder / "a.c"
    path.write_text(ONE_SAFE)
    folder.chmod(0o555)
    try:
        proc = notrig("check", "--fix", str(path))
    finally:
        folder.chmod(0o755)
    assert proc.returncode == 2
    assert path.read_text() == ONE_SAFE
