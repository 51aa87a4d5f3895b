"""Properties of the fix engine on generated sources (hypothesis).

A generated file is a header, then units: functions whose bodies mix the NT1 smells
(`cos(acos(x))`, `sin(acos(x))`, `sin(atan2(y, x))`, nested, adjacent, through locals) with legit
trigonometry, comments, strings and suppressions; and global comments (with smell text, tabs and
bytes that are not UTF-8) and macros. The line ending (LF or CRLF), a UTF-8 BOM and the language
vary too. Through the real `check_file` (read, fix passes, atomic write) it must hold that:

- every byte outside the applied edits survives, in order, and the protected units (comments,
  macros, the header, the BOM) survive whole: the edits of every pass are recorded by wrapping
  the runner's `apply_edits` (the real one still does the work) and mapped back onto the original;
- generated text uses the file's line ending;
- fixing the file equals fixing each unit alone (nothing garbles where fixes meet or nest);
- a second `--fix` changes nothing, and the fixed file has no more tree-sitter errors.

Set NOTRIG_LONG=1 for a long run (many more examples).
"""

from __future__ import annotations

import os
import re
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Iterator, Sequence

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from notrig.linter import runner
from notrig.linter.fixes import Applicability, Edit, Fix, apply_edits, choose, newline_of, write_atomically
from notrig.linter.languages import LANGUAGES
from notrig.linter.runner import CheckOptions, FileResult, check_file, fix_source
from notrig.linter.syntax import error_count

LONG = os.environ.get("NOTRIG_LONG") == "1"
# Tuned so that this file stays within a few seconds in CI's default run.
EXAMPLES = 2000 if LONG else 60
ENGINE_EXAMPLES = 5000 if LONG else 300
PROFILE = settings(max_examples=EXAMPLES, deadline=None,
                   suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
ENABLED = frozenset({"NT101", "NT102", "NT103", "NT104", "NT900"})
BOM = b"\xef\xbb\xbf"


# --- how each language spells the generated code --------------------------------------------------


@dataclass(frozen=True)
class Spelling:
    language: str
    extension: str
    header: bytes
    prefix: str = ""  # std::
    suffix: str = ""  # the C float suffix
    atan2: str = "atan2"
    strings: bool = True  # whether the language has string literals

    def call(self, name: str, *args: str) -> str:
        if name == "atan2":
            return f"{self.prefix}{self.atan2}{self.suffix}({', '.join(args)})"
        return f"{self.prefix}{name}{self.suffix}({', '.join(args)})"


SPELLINGS = {
    "c": Spelling("c", ".c", b"#include <math.h>\n", suffix="f"),
    "cpp": Spelling("cpp", ".cpp", b"#include <cmath>\n", prefix="std::"),
    "cuda": Spelling("cuda", ".cu", b"#include <math.h>\n", suffix="f"),
    "glsl": Spelling("glsl", ".comp", b"#version 450\n", atan2="atan", strings=False),
    "hlsl": Spelling("hlsl", ".hlsl", b"", strings=False),
    "metal": Spelling("metal", ".metal", b"#include <metal_stdlib>\nusing namespace metal;\n", strings=False),
}


# --- generated sources ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Unit:
    text: bytes  # LF line endings; converted with the whole file
    protected: bool  # must come out byte for byte (comments, macros)


def _space() -> st.SearchStrategy[str]:
    return st.sampled_from(["", "", " ", "\t", "  "])


@st.composite
def expressions(draw: st.DrawFn, sp: Spelling, locals_: tuple[str, ...], depth: int = 0) -> str:
    """An expression of x and y mixing smells, legit trig and the locals' uses."""
    leaf = st.sampled_from(["x", "y", "(x * 0.5)", "-x"])
    choices = ["plain", "legit", "round_trip", "cofunction", "atan2"]
    if locals_:
        choices.append("local")
    if depth < 2:
        choices += ["nested", "binary", "binary"]
    kind = draw(st.sampled_from(choices))
    s = draw(_space())
    if kind == "plain":
        return draw(leaf)
    if kind == "legit":
        return sp.call(draw(st.sampled_from(["cos", "sin", "acos"])), draw(leaf))
    if kind == "round_trip":
        outer, inner = draw(st.sampled_from([("cos", "acos"), ("sin", "asin"), ("tan", "atan")]))
        return sp.call(outer, s + sp.call(inner, draw(leaf)) + s)
    if kind == "cofunction":
        outer, inner = draw(st.sampled_from([("sin", "acos"), ("cos", "asin")]))
        return sp.call(outer, sp.call(inner, draw(leaf)))
    if kind == "atan2":
        return sp.call(draw(st.sampled_from(["sin", "cos"])), sp.call("atan2", "y", s + "x"))
    if kind == "local":
        name = draw(st.sampled_from(locals_))
        return draw(st.sampled_from([sp.call("cos", name), sp.call("sin", name), name]))
    if kind == "nested":
        outer, inner = draw(st.sampled_from([("cos", "acos"), ("sin", "acos")]))
        return sp.call(outer, sp.call(inner, draw(expressions(sp, locals_, depth + 1))))
    op = draw(st.sampled_from(["+", "*", "-"]))
    left, right = draw(expressions(sp, locals_, depth + 1)), draw(expressions(sp, locals_, depth + 1))
    return f"{left}{s}{op}{s}{right}"


@st.composite
def functions(draw: st.DrawFn, sp: Spelling, index: int) -> Unit:
    indent = draw(st.sampled_from(["\t", "    ", "  "]))
    locals_: list[str] = []
    lines = [f"float f{index}(float x, float y)" + draw(st.sampled_from([" {", "\n{"]))]
    if draw(st.booleans()):
        lines.append(f"{indent}float a = {sp.call('acos', 'x')};")
        locals_.append("a")
    if draw(st.booleans()):
        lines.append(f"{indent}float t = {sp.call('atan2', 'y', 'x')};")
        locals_.append("t")
    for _ in range(draw(st.integers(0, 2))):
        extra = draw(st.sampled_from(["comment", "string", "suppressed", "statement"]))
        if extra == "comment":
            lines.append(f"{indent}/* {sp.call('cos', sp.call('acos', 'x'))}\t*/")
        elif extra == "string" and sp.strings:
            lines.append(f'{indent}const char *s = "{sp.call("sin", sp.call("acos", "x"))}";')
        elif extra == "suppressed":
            lines.append(f"{indent}y = {sp.call('cos', sp.call('acos', 'y'))}; // notrig: ignore[NT101]")
        else:
            lines.append(f"{indent}y = y * 2.0;")
    lines.append(f"{indent}float r = {draw(expressions(sp, tuple(locals_)))};")
    lines.append(f"{indent}return r + {draw(expressions(sp, tuple(locals_)))};")
    lines.append("}")
    return Unit(("\n".join(lines) + "\n").encode(), protected=False)


_NOT_UTF8 = st.binary(min_size=1, max_size=4).map(lambda b: bytes(0x80 | c for c in b))


@st.composite
def global_comments(draw: st.DrawFn, sp: Spelling) -> Unit:
    words = draw(st.lists(st.sampled_from([
        sp.call("cos", sp.call("acos", "x")).encode(), b"\t", b"angle", b"caf\xc3\xa9", b"*", b"/",
    ]) | _NOT_UTF8, max_size=6))
    body = b" ".join(words).replace(b"*/", b"* /")
    if draw(st.booleans()):
        return Unit(b"// " + body.replace(b"\n", b" ") + b"\n", protected=True)
    return Unit(b"/* " + body + b" */\n", protected=True)


def macros(sp: Spelling, index: int) -> st.SearchStrategy[Unit]:
    return st.just(Unit(f"#define M{index}(v) {sp.call('cos', sp.call('acos', 'v'))}\n".encode(), protected=True))


@dataclass(frozen=True)
class Source:
    spelling: Spelling
    units: tuple[Unit, ...]
    newline: bytes
    bom: bool

    def encode(self, units: Sequence[bytes] | None = None) -> bytes:
        body = self.spelling.header + b"".join(units if units is not None else [u.text for u in self.units])
        body = body.replace(b"\n", self.newline)
        return (BOM if self.bom else b"") + body

    def protected_spans(self) -> list[tuple[int, int]]:
        """Byte ranges of the encoded file that no fix may touch."""
        spans = []
        pos = len(BOM) if self.bom else 0
        header = len(self.spelling.header.replace(b"\n", self.newline))
        spans.append((0, pos + header))
        pos += header
        for unit in self.units:
            size = len(unit.text.replace(b"\n", self.newline))
            if unit.protected:
                spans.append((pos, pos + size))
            pos += size
        return spans


@st.composite
def sources(draw: st.DrawFn) -> Source:
    sp = SPELLINGS[draw(st.sampled_from(sorted(SPELLINGS)))]
    units = []
    for i in range(draw(st.integers(1, 5))):
        kind = draw(st.sampled_from(["function", "function", "comment", "macro"]))
        if kind == "function":
            units.append(draw(functions(sp, i)))
        elif kind == "comment":
            units.append(draw(global_comments(sp)))
        else:
            units.append(draw(macros(sp, i)))
    return Source(sp, tuple(units), draw(st.sampled_from([b"\n", b"\r\n"])), draw(st.booleans()))


# --- the real code path, with the edits of every pass recorded ------------------------------------


@dataclass(frozen=True)
class Pass:
    src: bytes
    edits: tuple[Edit, ...]
    out: bytes


@contextmanager
def recorded_passes() -> Iterator[list[Pass]]:
    """Wrap the runner's apply_edits so that each call's input, edits and output are kept."""
    real = runner.apply_edits
    calls: list[Pass] = []

    def spy(src: bytes, edits: Sequence[Edit]) -> bytes:
        out = real(src, edits)
        calls.append(Pass(src, tuple(edits), out))
        return out

    runner.apply_edits = spy  # type: ignore[assignment]
    try:
        yield calls
    finally:
        runner.apply_edits = real  # type: ignore[assignment]


def applied_chain(calls: list[Pass], original: bytes, final: bytes) -> list[Pass]:
    """The passes that led from `original` to `final` (trial applications left out)."""
    by_out: dict[bytes, Pass] = {}
    for call in calls:
        by_out.setdefault(call.out, call)
    chain: list[Pass] = []
    current = final
    while current != original:
        assert current in by_out, "the written file is no output of apply_edits"
        step = by_out[current]
        chain.append(step)
        current = step.src
        assert len(chain) <= runner.MAX_PASSES
    return chain[::-1]


def inserted_bytes(content: str, newline: str) -> bytes:
    """What the engine promises to write for an edit's content: the file's line ending."""
    if newline == "\r\n":
        content = content.replace("\r\n", "\n").replace("\n", "\r\n")
    return content.encode("utf-8", "surrogateescape")


def provenance(chain: list[Pass], original: bytes, rule_output: bool = True) -> list[int]:
    """For each byte of the final text, its offset in the original, or -1 if a fix wrote it.

    Built from the edit lists alone, so it checks apply_edits too: the result must equal the
    text this model predicts. With `rule_output` the written text must also use the file's
    line ending (rules write LF and the engine converts; arbitrary edits may hold a CR)."""
    prov = list(range(len(original)))
    text = original
    for step in chain:
        assert step.src == text
        newline = newline_of(step.src)
        new_prov: list[int] = []
        predicted = bytearray()
        pos = 0
        for edit in sorted(step.edits):
            assert pos <= edit.start <= edit.end <= len(text), "edits overlap or leave the text"
            new_prov += prov[pos:edit.start]
            predicted += text[pos:edit.start]
            added = inserted_bytes(edit.content, newline)
            if not rule_output:
                pass
            elif newline == "\r\n":
                assert b"\n" not in added.replace(b"\r\n", b""), "a lone LF written into a CRLF file"
            else:
                assert b"\r" not in added, "a CR written into an LF file"
            new_prov += [-1] * len(added)
            predicted += added
            pos = edit.end
        new_prov += prov[pos:]
        predicted += text[pos:]
        assert bytes(predicted) == step.out, "apply_edits wrote something else than its edits say"
        prov, text = new_prov, step.out
    return prov


_DECLARATION_LINE = re.compile(rb"[ \t]*float [at] = [^;\n]*;[ \t]*\r?\n")


def assert_edits_stay_on_matches(chain: list[Pass], language: str) -> None:
    """Each edit replaces bytes inside a finding's span, or removes a whole line holding one
    of the generated declarations (left dead by the fix): no byte around them goes too."""
    for step in chain:
        findings = runner.analyze(step.src, LANGUAGES[language], ENABLED).findings
        for edit in step.edits:
            if any(f.start <= edit.start and edit.end <= f.end for f in findings):
                continue
            removed = step.src[edit.start:edit.end]
            assert edit.content == "" and _DECLARATION_LINE.fullmatch(removed), \
                f"edit {edit} is outside every finding: {removed!r}"
            assert edit.start == 0 or step.src[edit.start - 1:edit.start] == b"\n"


def fix_file(path: Path, language: str) -> FileResult:
    return check_file(str(path), language, CheckOptions(ENABLED, fix=True, unsafe_fixes=True))


@lru_cache(maxsize=4096)
def fixed_alone(language: str, header: bytes, unit: bytes, newline: bytes) -> bytes:
    """A unit fixed on its own (after the header): what it must become inside any file."""
    src = (header + unit).replace(b"\n", newline)
    result = FileResult("alone")
    new, _ = fix_source(src, LANGUAGES[language], CheckOptions(ENABLED, fix=True, unsafe_fixes=True), "alone", result)
    head = header.replace(b"\n", newline)
    assert new.startswith(head)
    return new[len(head):]


def errors_in(src: bytes, language: str) -> int:
    return error_count(LANGUAGES[language].parser().parse(src).root_node)


# --- the properties -------------------------------------------------------------------------------


@PROFILE
@given(sources())
def test_fixing_keeps_every_byte_outside_the_edits(source: Source) -> None:
    original = source.encode()
    language = source.spelling.language
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"gen{source.spelling.extension}"
        path.write_bytes(original)
        with recorded_passes() as calls:
            result = fix_file(path, language)
        assert result.error is None, result.error
        final = path.read_bytes()
        assert [p.name for p in Path(tmp).iterdir()] == [path.name], "a temporary file was left"

        # Alignment: the final text minus what fixes wrote equals the original minus what they
        # replaced, byte for byte and in order.
        chain = applied_chain(calls, original, final)
        assert_edits_stay_on_matches(chain, language)
        prov = provenance(chain, original)
        kept = [p for p in prov if p >= 0]
        assert kept == sorted(set(kept)), "original bytes reordered or duplicated"
        assert bytes(final[i] for i, p in enumerate(prov) if p >= 0) == bytes(original[p] for p in kept)
        where = {p: i for i, p in enumerate(prov) if p >= 0}
        for start, end in source.protected_spans():
            assert all(p in where for p in range(start, end)), f"protected bytes {start}:{end} were edited"
            if end > start:  # and nothing was written into them
                assert where[end - 1] - where[start] == end - 1 - start, f"text inserted into {start}:{end}"

        # Composition: the file fixed equals each unit fixed alone.
        expected = source.encode([
            u.text if u.protected else
            fixed_alone(language, source.spelling.header, u.text, source.newline).replace(source.newline, b"\n")
            for u in source.units])
        assert final == expected

        assert errors_in(final, language) <= errors_in(original, language)

        # Idempotence: a second run finds nothing left to fix and writes nothing.
        again = fix_file(path, language)
        assert again.original is None and again.fixed == {}
        assert path.read_bytes() == final


def _valid_utf8(source: Source) -> bool:
    try:
        source.encode().decode("utf-8")
    except UnicodeDecodeError:
        return False
    return not source.bom


@settings(max_examples=EXAMPLES // 2, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much])
@given(sources().filter(_valid_utf8), st.sampled_from(["utf-16-le", "utf-16-be"]))
def test_a_utf16_file_is_fixed_as_its_utf8_twin_and_stays_utf16(source: Source, codec: str) -> None:
    utf8 = source.encode()
    bom = b"\xff\xfe" if codec == "utf-16-le" else b"\xfe\xff"
    language = source.spelling.language
    with tempfile.TemporaryDirectory() as tmp:
        twin, wide = Path(tmp) / f"a{source.spelling.extension}", Path(tmp) / f"b{source.spelling.extension}"
        twin.write_bytes(utf8)
        wide.write_bytes(bom + utf8.decode("utf-8").encode(codec))
        assert fix_file(twin, language).error is None
        assert fix_file(wide, language).error is None
        assert wide.read_bytes() == bom + twin.read_bytes().decode("utf-8").encode(codec)


# --- the engine's pieces on arbitrary bytes and edits -----------------------------------------------


@st.composite
def edit_lists(draw: st.DrawFn, size: int) -> list[Edit]:
    """Non-overlapping edits over [0, size): replacements, deletions, insertions, adjacent ones."""
    points = sorted(draw(st.lists(st.integers(0, size), max_size=12)))
    edits = []
    last_insert: int | None = None
    for a, b in zip(points[::2], points[1::2]):
        content = draw(st.text(alphabet=st.sampled_from("ab\n\t\r é"), max_size=6))
        if a == b and last_insert == a:
            continue  # two insertions at one point do conflict
        edits.append(Edit(a, b, content))
        last_insert = a if a == b else None
    return edits


@settings(max_examples=ENGINE_EXAMPLES, deadline=None)
@given(st.data())
def test_apply_edits_matches_the_model(data: st.DataObject) -> None:
    src = data.draw(st.binary(max_size=64) | st.sampled_from([b"a\r\nb\r\n", b"a\nb\n", BOM + b"x\r\ny"]))
    edits = data.draw(edit_lists(len(src)))
    out = apply_edits(src, edits)
    prov = provenance([Pass(src, tuple(edits), out)], src, rule_output=False)
    kept = [p for p in prov if p >= 0]
    replaced = {i for e in edits for i in range(e.start, e.end)}
    assert kept == [i for i in range(len(src)) if i not in replaced]
    assert apply_edits(src, list(reversed(edits))) == out  # order given does not matter


@st.composite
def fix_lists(draw: st.DrawFn) -> list[Fix]:
    fixes = []
    for _ in range(draw(st.integers(0, 8))):
        edits = []
        for _ in range(draw(st.integers(1, 3))):
            a = draw(st.integers(0, 40))
            edits.append(Edit(a, a + draw(st.integers(0, 6)), draw(st.sampled_from(["", "x", "yy"]))))
        level = draw(st.sampled_from(list(Applicability)))
        fixes.append(Fix(level, "generated", tuple(sorted(set(edits))) if level is not Applicability.DISPLAY_ONLY else ()))
    return fixes


@settings(max_examples=ENGINE_EXAMPLES, deadline=None)
@given(fix_lists(), st.booleans())
def test_choose_never_returns_overlapping_edits(fixes: list[Fix], unsafe: bool) -> None:
    taken, edits = choose(fixes, unsafe)
    for i, e in enumerate(edits):
        for o in edits[i + 1:]:
            assert not e.overlaps(o), (e, o)
    for fix in taken:
        assert fix.applicability.applies(unsafe)
        assert set(fix.edits) <= set(edits)  # a fix applies whole or not at all
    for fix in fixes:  # a fix left out conflicts with one taken or with itself, or may not apply
        if fix not in taken and fix.applicability.applies(unsafe) and fix.edits:
            own = any(e.overlaps(o) for i, e in enumerate(fix.edits) for o in fix.edits[i + 1:])
            assert own or any(e.overlaps(o) for e in fix.edits for o in edits if e != o)


def choose_by_pairs(fixes: list[Fix], unsafe: bool) -> list[Fix]:
    """choose() as the definition says it, comparing every pair of edits."""
    taken: list[Fix] = []
    edits: list[Edit] = []
    for fix in fixes:
        if not fix.applicability.applies(unsafe) or not fix.edits:
            continue
        if any(e.overlaps(o) for i, e in enumerate(fix.edits) for o in fix.edits[i + 1:]):
            continue
        if any(e.overlaps(o) for e in fix.edits for o in edits if e != o):
            continue
        taken.append(fix)
        edits.extend(fix.edits)
    return taken


@settings(max_examples=ENGINE_EXAMPLES, deadline=None)
@given(fix_lists(), st.booleans())
def test_choose_takes_what_comparing_every_pair_would(fixes: list[Fix], unsafe: bool) -> None:
    assert choose(fixes, unsafe)[0] == choose_by_pairs(fixes, unsafe)


@settings(max_examples=100 if not LONG else 1000, deadline=None)
@given(st.binary(max_size=256), st.binary(max_size=256), st.sampled_from([0o600, 0o644, 0o755]))
def test_write_atomically_writes_exactly_the_new_bytes(old: bytes, new: bytes, mode: int) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "f.c"
        path.write_bytes(old)
        path.chmod(mode)
        write_atomically(path, old, new)
        assert path.read_bytes() == new
        assert path.stat().st_mode & 0o777 == mode
        assert [p.name for p in Path(tmp).iterdir()] == ["f.c"]


def test_generator_makes_what_the_properties_need() -> None:
    """The strategy must reach the cases the properties are about, or they would pass vacuously."""
    seen: set[str] = set()

    @settings(max_examples=200, deadline=None, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(sources())
    def look(source: Source) -> None:
        data = source.encode()
        result = FileResult("g")
        new, _ = fix_source(data, LANGUAGES[source.spelling.language],
                            CheckOptions(ENABLED, fix=True, unsafe_fixes=True), "g", result)
        if new != data:
            seen.add("changed")
        if b"\r\n" in data and new != data:
            seen.add("crlf fixed")
        if source.bom and new != data:
            seen.add("bom fixed")
        if any(c >= 0x80 for c in data) and new != data:
            try:
                data.decode("utf-8")
            except UnicodeDecodeError:
                seen.add("invalid utf-8 fixed")
        if sum(result.fixed.values()) >= 3:
            seen.add("several fixes")
        if any(u.protected for u in source.units):
            seen.add("protected")

    look()
    assert seen >= {"changed", "crlf fixed", "bom fixed", "invalid utf-8 fixed", "several fixes", "protected"}
