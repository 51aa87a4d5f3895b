"""The fix engine: edits never overlap, passes repeat until nothing changes (with a cap), a fix
that adds a syntax error is dropped and reported, and the write is atomic and keeps every byte
outside the edits (line endings, BOM, encoding, invalid UTF-8), the file's mode and symlinks.

Byte-level and file-system behaviour is tested through the installed `notrig`; the pass loop is
driven directly with small stand-in rules, since no real rule makes a bad fix on purpose.
"""

from __future__ import annotations

import os
import stat
import subprocess
from pathlib import Path
from typing import Callable, Iterator

import pytest

from notrig.linter import runner
from notrig.linter.fixes import Applicability, Edit, Fix, WriteError, apply_edits, choose, write_atomically
from notrig.linter.languages import LANGUAGES
from notrig.linter.rule import FileContext, Finding, Rule
from notrig.linter.runner import CheckOptions, FileResult, fix_source
from tools import notrig_command

ONE_SAFE = "#include <math.h>\nfloat f(float x){ return cosf(acosf(x)); }\n"


def notrig(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    proc = subprocess.run([*notrig_command(), *args], capture_output=True, text=True, cwd=cwd,
                          timeout=120, errors="replace")
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc


def fix(path: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    return notrig("check", "--fix", "--exit-zero", "-q", *extra, str(path))


def changed_ranges(before: bytes, after: bytes) -> tuple[bytes, bytes, bytes]:
    """The common prefix, and what differs in `before` and in `after` after it (common suffix cut)."""
    start = 0
    while start < min(len(before), len(after)) and before[start] == after[start]:
        start += 1
    end = 0
    while end < min(len(before), len(after)) - start and before[-1 - end] == after[-1 - end]:
        end += 1
    return before[:start], before[start:len(before) - end], after[start:len(after) - end]


# --- bytes outside the edits survive --------------------------------------------------------------


def test_crlf_is_kept_everywhere_and_only_the_edit_differs(tmp_path: Path) -> None:
    before = (b"#include <math.h>\r\n"
              b"float f(float x)\r\n{\r\n\treturn cosf(acosf(x));   \r\n}\r\n"
              b"float g(float x){ return sinf(acosf(x)); }\r\n")
    path = tmp_path / "crlf.c"
    path.write_bytes(before)
    fix(path)
    after = path.read_bytes()
    assert after == before.replace(b"cosf(acosf(x))", b"x").replace(b"sinf(acosf(x))", b"sqrtf((1 - x) * (1 + x))")
    assert after.count(b"\r\n") == before.count(b"\r\n") and after.count(b"\n") == before.count(b"\n")


def test_crlf_kept_when_a_fix_removes_a_declaration(tmp_path: Path) -> None:
    before = b"#include <math.h>\r\nfloat f(float x)\r\n{\r\n    float a = acosf(x);\r\n    return cosf(a);\r\n}\r\n"
    path = tmp_path / "dead.c"
    path.write_bytes(before)
    fix(path)
    assert path.read_bytes() == b"#include <math.h>\r\nfloat f(float x)\r\n{\r\n    return x;\r\n}\r\n"


def test_utf8_bom_is_kept(tmp_path: Path) -> None:
    path = tmp_path / "bom.c"
    path.write_bytes(b"\xef\xbb\xbf" + ONE_SAFE.encode())
    proc = notrig("check", "--output-format", "concise", "-q", str(path))
    assert ":2:26: NT101" in proc.stdout  # the BOM takes no column
    fix(path)
    assert path.read_bytes() == b"\xef\xbb\xbf#include <math.h>\nfloat f(float x){ return x; }\n"


def test_bom_on_the_line_of_the_finding_takes_no_column(tmp_path: Path) -> None:
    path = tmp_path / "bom1.c"
    path.write_bytes(b"\xef\xbb\xbffloat f(float x){ return cosf(acosf(x)); }\n")
    proc = notrig("check", "--output-format", "concise", "-q", str(path))
    assert ":1:26: NT101" in proc.stdout


def test_latin1_bytes_in_a_comment_are_kept(tmp_path: Path) -> None:
    before = b"#include <math.h>\n/* Fran\xe7ois, \xa9 1999 */\nfloat f(float x){ return cosf(acosf(x)); } // d\xe9j\xe0\n"
    path = tmp_path / "latin1.c"
    path.write_bytes(before)
    fix(path)
    after = path.read_bytes()
    assert after == before.replace(b"cosf(acosf(x))", b"x")
    _, old, new = changed_ranges(before, after)
    assert (old, new) == (b"cosf(acosf(x))", b"x")


def test_utf16_file_is_written_back_as_utf16(tmp_path: Path) -> None:
    text = "#include <math.h>\r\n// größe\r\nfloat f(float x){ return cosf(acosf(x)); }\r\n"
    for bom, codec in ((b"\xff\xfe", "utf-16-le"), (b"\xfe\xff", "utf-16-be")):
        path = tmp_path / f"{codec}.c"
        path.write_bytes(bom + text.encode(codec))
        fix(path)
        assert path.read_bytes() == bom + text.replace("cosf(acosf(x))", "x").encode(codec)


def test_tabs_and_trailing_text_are_kept(tmp_path: Path) -> None:
    before = b"#include <math.h>\nfloat f(float x)\t{\treturn\tcosf( acosf( x ) )\t;\t}\t\n"
    path = tmp_path / "tabs.c"
    path.write_bytes(before)
    fix(path)
    assert path.read_bytes() == b"#include <math.h>\nfloat f(float x)\t{\treturn\tx\t;\t}\t\n"


def test_no_final_newline_stays_so(tmp_path: Path) -> None:
    path = tmp_path / "nonl.c"
    path.write_bytes(ONE_SAFE.rstrip("\n").encode())
    fix(path)
    assert path.read_bytes() == b"#include <math.h>\nfloat f(float x){ return x; }"


def test_second_fix_changes_nothing(tmp_path: Path) -> None:
    path = tmp_path / "again.c"
    path.write_text(ONE_SAFE + "float g(float x){ return sinf(acosf(x)); }\n"
                    "double k(double y, double x){ return sin(atan2(y, x)); }\n")
    fix(path, "--unsafe-fixes")
    once = path.read_bytes()
    mtime = path.stat().st_mtime_ns
    proc = fix(path, "--unsafe-fixes")
    assert path.read_bytes() == once
    assert path.stat().st_mtime_ns == mtime  # not even rewritten
    assert proc.stdout == ""


# --- the write ------------------------------------------------------------------------------------


def test_file_mode_is_kept(tmp_path: Path) -> None:
    path = tmp_path / "mode.c"
    path.write_text(ONE_SAFE)
    path.chmod(0o640)
    fix(path)
    assert "return x;" in path.read_text()
    assert stat.S_IMODE(path.stat().st_mode) == 0o640


def test_executable_bit_is_kept(tmp_path: Path) -> None:
    path = tmp_path / "mode.c"
    path.write_text(ONE_SAFE)
    path.chmod(0o751)
    fix(path)
    assert stat.S_IMODE(path.stat().st_mode) == 0o751


def test_symlink_stays_a_symlink_and_its_target_is_fixed(tmp_path: Path) -> None:
    (tmp_path / "real").mkdir()
    target = tmp_path / "real" / "target.c"
    target.write_text(ONE_SAFE)
    link = tmp_path / "link.c"
    link.symlink_to(Path("real") / "target.c")
    fix(link)
    assert link.is_symlink()
    assert os.readlink(link) == os.path.join("real", "target.c")
    assert target.read_text() == "#include <math.h>\nfloat f(float x){ return x; }\n"


def test_no_temporary_file_is_left_behind(tmp_path: Path) -> None:
    path = tmp_path / "a.c"
    path.write_text(ONE_SAFE)
    fix(path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.c"]


def test_write_atomically_replaces_the_file(tmp_path: Path) -> None:
    path = tmp_path / "w.c"
    path.write_bytes(b"old\r\n")
    path.chmod(0o600)
    write_atomically(path, b"old\r\n", b"new\r\n")
    assert path.read_bytes() == b"new\r\n"
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert [p.name for p in tmp_path.iterdir()] == ["w.c"]


def test_write_atomically_refuses_a_file_changed_meanwhile(tmp_path: Path) -> None:
    path = tmp_path / "w.c"
    path.write_bytes(b"edited by someone else\n")
    with pytest.raises(WriteError, match="changed on disk"):
        write_atomically(path, b"what notrig read\n", b"what notrig would write\n")
    assert path.read_bytes() == b"edited by someone else\n"
    assert [p.name for p in tmp_path.iterdir()] == ["w.c"]


def test_write_atomically_through_a_symlink(tmp_path: Path) -> None:
    target = tmp_path / "t.c"
    target.write_bytes(b"a")
    link = tmp_path / "l.c"
    link.symlink_to(target)
    write_atomically(link, b"a", b"b")
    assert link.is_symlink() and target.read_bytes() == b"b"


def test_write_atomically_on_a_vanished_file(tmp_path: Path) -> None:
    with pytest.raises(WriteError):
        write_atomically(tmp_path / "gone.c", b"a", b"b")


def test_a_file_changed_before_the_write_is_reported_not_overwritten(tmp_path: Path,
                                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "race.c"
    path.write_text(ONE_SAFE)
    real_fix_source = runner.fix_source

    def edit_meanwhile(*args: object, **kwargs: object) -> object:
        out = real_fix_source(*args, **kwargs)  # type: ignore[arg-type]
        path.write_text(ONE_SAFE + "// typed in an editor meanwhile\n")
        return out

    monkeypatch.setattr(runner, "fix_source", edit_meanwhile)
    result = runner.check_file(str(path), "c", CheckOptions(frozenset({"NT101"}), fix=True))
    assert result.error is not None and "changed on disk" in result.error
    assert result.fixed == {}
    assert path.read_text() == ONE_SAFE + "// typed in an editor meanwhile\n"


# --- choosing and applying edits ------------------------------------------------------------------


def _fix(*edits: Edit, level: Applicability = Applicability.SAFE) -> Fix:
    return Fix(level, "test", edits)


def test_choose_skips_a_fix_that_overlaps_one_taken() -> None:
    outer, inner, apart = _fix(Edit(0, 10, "a")), _fix(Edit(2, 5, "b")), _fix(Edit(10, 12, "c"))
    taken, edits = choose([outer, inner, apart], unsafe_fixes=False)
    assert taken == [outer, apart]
    assert edits == [Edit(0, 10, "a"), Edit(10, 12, "c")]


def test_choose_two_insertions_at_one_point_conflict() -> None:
    first, second = _fix(Edit(3, 3, "x")), _fix(Edit(3, 3, "y"))
    assert choose([first, second], unsafe_fixes=False)[0] == [first]


def test_choose_respects_applicability() -> None:
    safe = _fix(Edit(0, 1, "a"))
    unsafe = _fix(Edit(2, 3, "b"), level=Applicability.UNSAFE)
    display = Fix(Applicability.DISPLAY_ONLY, "look", ())
    assert choose([safe, unsafe, display], unsafe_fixes=False)[0] == [safe]
    assert choose([safe, unsafe, display], unsafe_fixes=True)[0] == [safe, unsafe]


def test_apply_edits_keeps_bytes_outside_and_writes_crlf_in_a_crlf_file() -> None:
    src = b"a\r\nbcd\xff\r\ne"
    assert apply_edits(src, [Edit(3, 4, "X\nY"), Edit(7, 7, "!")]) == b"a\r\nX\r\nYcd\xff!\r\ne"
    assert apply_edits(b"a\nb", [Edit(1, 1, "\n")]) == b"a\n\nb"


def test_nested_smells_take_two_passes(tmp_path: Path) -> None:
    path = tmp_path / "nested.c"
    path.write_text("#include <math.h>\nfloat h(float x){ return cosf(acosf(cosf(acosf(x)))); }\n")
    proc = notrig("check", "--fix", "--show-fixes", "-q", str(path))
    assert proc.returncode == 0
    assert path.read_text() == "#include <math.h>\nfloat h(float x){ return x; }\n"
    assert "2 × NT101" in proc.stdout


def test_shared_dead_declaration_goes_once_every_read_is_rewritten(tmp_path: Path) -> None:
    path = tmp_path / "shared.c"
    path.write_text("#include <math.h>\nfloat g(float x)\n{\n    float a = acosf(x);\n    return cosf(a) + sinf(a);\n}\n")
    fix(path)
    assert path.read_text() == "#include <math.h>\nfloat g(float x)\n{\n    return x + sqrtf((1 - x) * (1 + x));\n}\n"


def test_declaration_stays_while_a_read_is_left(tmp_path: Path) -> None:
    path = tmp_path / "kept.c"
    path.write_text("#include <math.h>\nfloat g(float x)\n{\n    float a = acosf(x);\n    return cosf(a) * tanf(a);\n}\n")
    fix(path, "--select", "NT101")  # tanf(a) is left, and reads `a`
    assert path.read_text() == "#include <math.h>\nfloat g(float x)\n{\n    float a = acosf(x);\n    return x * tanf(a);\n}\n"


# --- the pass loop, with stand-in rules -----------------------------------------------------------

Offer = Callable[[FileContext], Iterator[tuple[int, int, str]]]


def stand_in(code: str, offer: Offer) -> Rule:
    """A rule that offers a safe fix for each (start, end, content) `offer` yields."""

    class StandIn(Rule):
        """A rule made up for the test."""

        name = "stand-in"
        summary = "a rule made up for the test"

        def check(self, ctx: FileContext) -> Iterator[Finding]:
            for start, end, content in offer(ctx):
                yield Finding(self.code, self.name, f"replace with {content!r}", start, end,
                              ctx.lines.location(start), ctx.lines.location(end),
                              Fix(Applicability.SAFE, "Replace", (Edit(start, end, content),)))

    StandIn.code = code
    return StandIn()


def run_fixes(monkeypatch: pytest.MonkeyPatch, src: bytes, *rules: Rule) -> tuple[bytes, FileResult]:
    monkeypatch.setattr(runner, "_rules", lambda: rules)
    result = FileResult("t.c")
    options = CheckOptions(frozenset(r.code for r in rules), fix=True)
    new, _ = fix_source(src, LANGUAGES["c"], options, "t.c", result)
    return new, result


def occurrences(needle: bytes, content: str) -> Offer:
    def offer(ctx: FileContext) -> Iterator[tuple[int, int, str]]:
        start = ctx.src.find(needle)
        while start >= 0:
            yield start, start + len(needle), content
            start = ctx.src.find(needle, start + 1)
    return offer


def test_a_fix_that_adds_a_syntax_error_is_dropped_and_reported(monkeypatch: pytest.MonkeyPatch) -> None:
    src = b"int f(int x) { return BAD + GOOD; }\n"
    breaking = stand_in("NT991", occurrences(b"BAD", "(x"))
    fine = stand_in("NT992", occurrences(b"GOOD", "x"))
    new, result = run_fixes(monkeypatch, src, breaking, fine)
    assert new == b"int f(int x) { return BAD + x; }\n"
    assert result.fixed == {"NT992": 1}
    [warning] = result.warnings
    assert warning == "t.c:1:23: fix for NT991 dropped: it would add a syntax error"


def test_a_fix_in_a_file_already_broken_is_judged_by_the_errors_it_adds(monkeypatch: pytest.MonkeyPatch) -> None:
    src = b"int f(int x) { return GOOD; }\nint g( {\n"
    new, result = run_fixes(monkeypatch, src, stand_in("NT992", occurrences(b"GOOD", "x")))
    assert new == b"int f(int x) { return x; }\nint g( {\n"
    assert result.warnings == []


def test_passes_stop_at_the_cap_with_a_message(monkeypatch: pytest.MonkeyPatch) -> None:
    def forever(ctx: FileContext) -> Iterator[tuple[int, int, str]]:
        yield 0, 0, "/**/"

    new, result = run_fixes(monkeypatch, b"int x;\n", stand_in("NT991", forever))
    assert new == b"/**/" * runner.MAX_PASSES + b"int x;\n"
    assert result.fixed == {"NT991": runner.MAX_PASSES}
    [warning] = result.warnings
    assert f"after {runner.MAX_PASSES} passes" in warning and warning.startswith("t.c: ")


def test_converging_on_the_last_pass_is_no_failure(monkeypatch: pytest.MonkeyPatch) -> None:
    def until_cap(ctx: FileContext) -> Iterator[tuple[int, int, str]]:
        if ctx.src.count(b"/**/") < runner.MAX_PASSES:
            yield 0, 0, "/**/"

    new, result = run_fixes(monkeypatch, b"int x;\n", stand_in("NT991", until_cap))
    assert new.count(b"/**/") == runner.MAX_PASSES
    assert result.warnings == []


def test_conflicting_fixes_wait_for_the_next_pass(monkeypatch: pytest.MonkeyPatch) -> None:
    # Two rules want overlapping ranges; the second applies after the first has.
    wide = stand_in("NT991", occurrences(b"AB", "C"))
    narrow = stand_in("NT992", occurrences(b"B", "D"))
    new, result = run_fixes(monkeypatch, b"int AB;\nint B;\n", wide, narrow)
    assert new == b"int C;\nint D;\n"
    assert result.fixed == {"NT991": 1, "NT992": 1}
    assert result.warnings == []
