"""What a rule is, what it sees of a file, and what it reports.

A rule is a class in rules/ with a code, a name, a docstring in ruff's sections, the bytes a
file must contain for the rule to have anything to say (the prefilter), and `check()`, which
reads a `FileContext` and yields `Finding`s. The context hands out the language-neutral view:
calls indexed by canonical name, the pattern matcher, the dataflow, and the fix builder.
"""

from __future__ import annotations

import inspect
import re
from bisect import bisect_right
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from typing import Callable, ClassVar, Iterable, Iterator, TypeVar, cast

from tree_sitter import Node, Query, QueryCursor, Tree

from . import edits
from .dataflow import FileFacts, SeenThrough
from .fixes import Applicability, DeadDeclaration, Edit, Fix, dead_definitions, declaration_removal, whole_lines
from .knowledge import for_language
from .languages import Dialect, Language, Spelling
from .patterns import Match, Matcher, Template, Unavailable, compile_expression, pattern_head, render_first
from .syntax import (
    ALIASES, METHODS, PREC_UNARY, Callee, callee, canonical_name, is_pure, iter_descendants, required_precedence,
    strip_parens, text,
)
from .algebra import NormalForm, normal_form
from .knowledge import Function
from .summaries import Summary, configured, merge, summarize

BOM = b"\xef\xbb\xbf"
T = TypeVar("T")
_INTEGER_TYPE = re.compile(r"\b(?:int|unsigned|signed|long|short|char|bool|uint|u?int\d+_t|size_t|ptrdiff_t|[iu]vec\d)\b")


_WRAPPER_HINT = re.compile(rb"\breturn\b|#\s*define\s+\w+")


def _may_define_wrappers(src: bytes) -> bool:
    """Whether the file may define a function whose body starts with `return`, or a macro."""
    return _WRAPPER_HINT.search(src) is not None


def _configured(options: dict[str, object]) -> list[Summary]:
    functions = options.get("functions")
    return configured(functions) if isinstance(functions, (dict, tuple)) else []


@dataclass(frozen=True)
class Location:
    row: int  # 1-based
    column: int  # 1-based, in characters


@dataclass(frozen=True)
class Finding:
    code: str
    name: str
    message: str
    start: int  # byte offsets of the reported expression
    end: int
    location: Location
    end_location: Location
    fix: Fix | None = None
    # Spans of the code this finding reports as one smell besides its own (NT201's rotation and
    # the initializer of the local holding its angle): a finding of a rule it supersedes that lies
    # inside one is the same smell, reported once (`arbitrate`). Not cached: arbitration is done.
    claims: tuple[tuple[int, int], ...] = field(default=(), compare=False)


def arbitrate(findings: list[Finding], rules: Iterable["Rule"]) -> list[Finding]:
    """Drop each finding that a finding of a rule superseding its code covers (its span, or one
    of its claims): NT104 inside an NT202 quaternion, NT403 on the cos/sin of NT402's snap.
    Only findings reported count, so disabling a rule never silences another."""
    superseding = {rule.code: rule.supersedes for rule in rules if rule.supersedes}
    if not superseding:
        return findings
    covers: list[tuple[tuple[str, ...], int, int]] = []
    for f in findings:
        codes = superseding.get(f.code)
        if codes:
            covers += [(codes, a, b) for a, b in ((f.start, f.end), *f.claims)]
    if not covers:
        return findings
    return [f for f in findings
            if not any(f.code.startswith(codes) and a <= f.start and f.end <= b for codes, a, b in covers)]


class Rule:
    """Base of every rule. Subclasses set the class attributes and implement `check`."""

    code: ClassVar[str]
    name: ClassVar[str]
    summary: ClassVar[str]  # one line for tables
    default_enabled: ClassVar[bool] = True
    # The rule can only fire in a file that calls one of these functions (canonical C names:
    # `sin` stands for sinf, std::sin and __sinf too); empty: in any file. linter/prefilter.py
    # checks this on the bytes, so that a file no enabled rule can fire in is never parsed.
    needs: ClassVar[tuple[bytes, ...]] = ()
    # ...and only where one of these words comes before such a call (NT401: a loop keyword).
    needs_before: ClassVar[tuple[bytes, ...]] = ()
    # Codes (or prefixes) of the rules whose findings inside this rule's are the same smell,
    # reported once by this rule (`arbitrate`): NT202 supersedes the NT104 inside its quaternion.
    supersedes: ClassVar[tuple[str, ...]] = ()
    # Configuration keys the rule reads (`[tool.notrig]`, kebab-case) -> (type, default).
    # The context hands them out as `ctx.option(name)`.
    options: ClassVar[dict[str, tuple[type, object]]] = {}

    def check(self, ctx: "FileContext") -> Iterable[Finding]:
        raise NotImplementedError

    @classmethod
    def doc(cls) -> str:
        return inspect.cleandoc(cls.__doc__ or "")


class LineIndex:
    """Byte offsets to 1-based rows and character columns."""

    def __init__(self, src: bytes) -> None:
        self.src = src
        self.starts = [0] + [m.end() for m in re.finditer(b"\n", src)]

    def location(self, offset: int) -> Location:
        row = bisect_right(self.starts, offset) - 1
        start = self.starts[row]
        if row == 0 and self.src.startswith(BOM):
            start = min(len(BOM), offset)
        column = len(self.src[start:offset].decode("utf-8", "surrogateescape")) + 1
        return Location(row + 1, column)

    def line(self, row: int) -> bytes:
        start = self.starts[row - 1]
        end = self.starts[row] if row < len(self.starts) else len(self.src)
        return self.src[start:end].rstrip(b"\r\n")


_TAIL = re.compile(rb"[A-Za-z_]\w*(?=\s*(?:<[^()]*>)?\s*$)")


@lru_cache(maxsize=4096)
def _tail_canonical(tail: str, dialect: Dialect) -> frozenset[str | None]:
    """The canonical names a call whose callee ends in `tail` can have (method forms too)."""
    names: set[str | None] = {canonical_name(tail, 1, dialect)[0], canonical_name(tail, 2, dialect)[0]}
    names.add(METHODS.get(tail))
    if "::" not in tail:
        for ns in dialect.namespaces:
            names.add(canonical_name(ns + tail, 1, dialect)[0])
    for raw, name in ALIASES.items():  # `FVector::DotProduct` ends in `DotProduct`
        if raw.endswith("::" + tail):
            names.add(name)
    names |= for_language(dialect.name).heads(tail)  # a library's (`ACos` of `Math::ACos`)
    return frozenset(names)


def _tail_may_be(tail: str, dialect: Dialect, wanted: frozenset[str | None]) -> bool:
    return bool(_tail_canonical(tail, dialect) & wanted)


@lru_cache(maxsize=None)
def _call_query(language: Language) -> Query:
    return Query(language.ts_language(), "(call_expression) @call")


class FileContext:
    """One parsed file as rules see it."""

    def __init__(self, language: Language, src: bytes, tree: Tree,
                 options: tuple[tuple[str, object], ...] | dict[str, object] | None = None,
                 path: str = "", summaries: "Iterable[Summary]" = (), local: bool = True) -> None:
        self.language = language
        self.path = path  # as given on the command line; "" when not from a file
        self.dialect: Dialect = language.dialect
        self.src = src
        self.tree = tree
        self.root: Node = tree.root_node
        self.options: dict[str, object] = dict(options or {})
        self._shared: dict[str, object] = {}
        # Rules ask about the same calls again and again: each call's callee is worked out once.
        self._callees: dict[int, Callee] = {}
        self._calls: dict[frozenset[str | None], list[Node]] = {}
        self._led: dict[frozenset[str], list[Node]] = {}  # calls_led_by
        # The project's functions: those of the run and the configuration (`summaries`), then
        # those this file defines (`local`: summarized on first use).
        given = list(summaries)
        self._given = given if any(s.origin == "configuration" for s in given) else [*given, *_configured(self.options)]
        self._local = local
        # What the project's functions could change here (linter/runner.py's second round): the
        # callees looked up (as syntax.callee looks a name up in the project) by this context and
        # by the rounds of its summaries, and the sets of names `calls` was asked for.
        self.asked: set[str] = set()
        self.wanted: set[frozenset[str | None]] = set()

    def shared(self, key: str, compute: "Callable[[], T]") -> "T":
        """A value computed once per file and shared by the rules that ask for it under the same
        key (an analysis two rules both need): it lives and dies with the context, so no
        module keeps state between files."""
        if key not in self._shared:
            self._shared[key] = compute()
        return cast("T", self._shared[key])  # what `compute` returned for this key

    def option(self, rule: "Rule | type[Rule]", name: str) -> object:
        """A rule option from the configuration, else the rule's default."""
        return self.options.get(name, rule.options[name][1])

    @cached_property
    def lines(self) -> LineIndex:
        return LineIndex(self.src)

    @cached_property
    def facts(self) -> FileFacts:
        return FileFacts(self.root, self.dialect, self.tree.language, self._callees, self._resolve)

    @cached_property
    def matcher(self) -> Matcher:
        return Matcher(self.dialect, self.facts, self._callees, self._resolve)

    @cached_property
    def summaries(self) -> dict[str, Summary]:
        """The project's functions this file may call: the run's and the configuration's, and
        those it defines itself (a wrapper of a wrapper is summarized in a second round)."""
        given = merge(self._given)
        if not self._local or not _may_define_wrappers(self.src):
            return given
        table = dict(given)
        for _ in range(3):
            probe = FileContext(self.language, self.src, self.tree, self.options, self.path, table.values(), local=False)
            probe.asked = self.asked
            found = merge([*given.values(), *summarize(probe, self.path)])
            if found.keys() == table.keys():
                if found == table:
                    self._adopt(probe)
                return found
            table = found
        return table

    def _adopt(self, probe: "FileContext") -> None:
        """Take over what the last round of `summaries` worked out, when its probe knew exactly
        the summaries this context ends with: its callees, dataflow and matcher are what this
        context would compute again (reaching definitions of every function a summary read)."""
        if self._callees or "facts" in self.__dict__ or "matcher" in self.__dict__:
            return  # this context has started its own: keep them apart
        self._callees = probe._callees
        for name in ("facts", "matcher"):
            if name in probe.__dict__:
                self.__dict__[name] = probe.__dict__[name]

    @cached_property
    def project(self) -> dict[str, tuple[Function, Spelling]]:
        return {name: (s.entry(), s.spelling) for name, s in self.summaries.items()}

    def _resolve(self, node: Node) -> Callee:
        info = callee(node, self.dialect, self.project)
        self.asked.add(info.raw)
        return info

    def callee(self, node: Node) -> Callee:
        """`syntax.callee(node)`, worked out once per call of this file."""
        info = self._callees.get(node.id)
        if info is None:
            info = self._callees[node.id] = self._resolve(node)
        return info

    @cached_property
    def _calls_by_tail(self) -> dict[bytes, list[Node]]:
        """Every call, keyed by the last word of its callee (`acosf`, `acos` of `std::acos`,
        `dot` of `a.dot`): cheap to build; canonical names are worked out only on demand."""
        index: dict[bytes, list[Node]] = {}
        captures = QueryCursor(_call_query(self.language)).captures(self.root)
        for node in captures.get("call", ()):
            fn = node.child_by_field_name("function")
            raw = fn.text if fn is not None and fn.text is not None else b""
            tail = _TAIL.search(raw)
            index.setdefault(tail.group(0) if tail else raw, []).append(node)
        return index

    def calls(self, *names: str | None) -> Iterator[Node]:
        """Calls of the canonical functions `names` (None: calls of unknown functions and
        constructors), in source order."""
        wanted = frozenset(names)
        self.wanted.add(wanted)
        nodes = self._calls.get(wanted)
        if nodes is None:
            nodes = []
            project = {name.split("::")[-1] for name, (entry, _) in self.project.items() if entry.head in wanted or
                       entry.means in wanted or (None in wanted and entry.head is None)}
            for tail, group in self._calls_by_tail.items():
                word = tail.decode("utf-8", "surrogateescape")
                if word in project or _tail_may_be(word, self.dialect, wanted):
                    nodes.extend(n for n in group if self.callee(n).name in wanted)
            nodes.sort(key=lambda n: n.start_byte)
            self._calls[wanted] = nodes
        return iter(nodes)

    def calls_led_by(self, *heads: str) -> Iterator[Node]:
        """Calls whose meaning is an expression led by one of the canonical functions `heads`
        without being a plain call of it (a project's `Cos(x)` computing cos(x * pi / 180)):
        `calls` leaves them out, their canonical name being None. In source order."""
        wanted = frozenset(heads)
        nodes = self._led.get(wanted)
        if nodes is None:
            nodes = []
            project = {name.split("::")[-1] for name, (entry, _) in self.project.items() if entry.head in wanted}
            for tail, group in self._calls_by_tail.items():
                word = tail.decode("utf-8", "surrogateescape")
                if word in project or _tail_may_be(word, self.dialect, wanted):
                    for n in group:
                        info = self.callee(n)
                        if info.name is None and info.entry is not None and info.entry.head in wanted:
                            nodes.append(n)
            nodes.sort(key=lambda n: n.start_byte)
            self._led[wanted] = nodes
        return iter(nodes)

    def match(self, pattern: str, node: Node, impure: bool = False) -> Match | None:
        return self.matcher.match(pattern, node, impure)

    def finding(self, rule: Rule | type[Rule], node: Node, message: str, fix: Fix | None = None,
                claims: Iterable[tuple[int, int]] = ()) -> Finding:
        return Finding(
            rule.code, rule.name, message, node.start_byte, node.end_byte,
            self.lines.location(node.start_byte), self.lines.location(node.end_byte), fix, tuple(claims),
        )

    def replacement(self, match: Match, content: str, applicability: Applicability,
                    message: str, reason: str = "", hoisted: tuple[Edit, ...] = ()) -> Fix:
        """A fix replacing the matched expression; declarations it leaves dead go with it.
        `hoisted`: the edits that moved impure parts into locals of their own (`hoist`)."""
        dead: list[DeadDeclaration] = []
        edits = [Edit(match.node.start_byte, match.node.end_byte, content), *hoisted]
        for seen in match.through:
            if seen.impure:
                removal = declaration_removal(seen.variable, self.src, self.dialect, hoisted=True)
                if removal is not None and seen.definitions and seen.definitions[0].kind == "init":
                    dead.append(removal)
                continue
            dead.extend(dead_definitions(seen, self.src, self.dialect))
            if seen.unstable:
                undo = self._undo_reassignment(match, seen)
                if undo is None:
                    return self.display_only(message, "the value was computed from a variable that is assigned "
                                                      "again before this use; rewrite it by hand")
                edits.append(undo)
        if applicability is Applicability.SAFE and self._drops_comment(match):
            applicability, reason = Applicability.UNSAFE, "the fix would delete a comment inside the expression"
        return Fix(applicability, message, tuple(edits), tuple(dead), reason)

    def hoist(self, m: Match) -> tuple[tuple[Edit, ...], str]:
        """Move the impure part of a local's value into a local of its own, so that a fix can
        use it twice without calling it twice: `float phi = acos(1 - 2*rand01());` gets
        `const double cos_phi = 1 - 2*rand01();` before it and `acos(cos_phi)` (which goes away
        once every read of phi is rewritten). Sets `m.renamed`; returns the edits, or "" and
        why it cannot."""
        edits: list[Edit] = []
        for seen in m.through:
            if not seen.impure:
                continue
            value = seen.value
            inside = [(name, node) for name, node in m.bindings.items()
                      if value.start_byte <= node.start_byte and node.end_byte <= value.end_byte
                      and not is_pure(node, self.dialect)]
            if len(inside) != 1:
                return (), "the local's value calls something impure in more than one place"
            name, node = inside[0]
            if seen.unstable and any(
                    other is not node and value.start_byte <= other.start_byte and other.end_byte <= value.end_byte
                    and any(sub.type == "identifier" for sub in iter_descendants(other))
                    for other in m.bindings.values()):
                return (), "what the local's value read changes before this use"
            facts = self.facts.facts_for(value)
            outside = [c for c in iter_descendants(value) if c.type == "call_expression" and
                       not (node.start_byte <= c.start_byte and c.end_byte <= node.end_byte) and
                       (facts is None or not facts.call_is_pure(c))]
            if outside:
                return (), "the local's value calls something impure besides the part the rewrite needs"
            definition = seen.definitions[0] if seen.definitions else None
            statement = seen.variable.declaration if definition is None or definition.kind == "init" \
                else definition.statement
            if statement is None or statement.parent is None or statement.parent.type != "compound_statement":
                return (), "the local is not declared in a block of its own"
            type_name = self._hoisted_type(m, node, seen)
            if type_name is None:
                return (), "the type of the impure part is not known here"
            fresh = self._hoist_name(m, node, seen)
            edits.append(self.insert_before_statement(statement, f"{type_name} {fresh} = {text(node)};"))
            edits.append(Edit(node.start_byte, node.end_byte, fresh))
            m.renamed[name] = fresh
        return tuple(edits), ""

    def _hoisted_type(self, m: Match, node: Node, seen: SeenThrough) -> str | None:
        if self.dialect.references:
            return "const auto"
        call = node.parent.parent if node.parent is not None and node.parent.type == "argument_list" else None
        info = self.callee(call) if call is not None and call.type == "call_expression" else None
        if info is None or info.name not in ("acos", "asin", "atan", "atan2"):
            return None
        if self.dialect.c_suffixes:
            return "const " + {"f": "float", "l": "long double"}.get(info.spelling.suffix, "double")
        declared = " ".join(seen.variable.type_text.split()).removeprefix("const ")
        return f"const {declared}" if declared else None

    def _hoist_name(self, m: Match, node: Node, seen: SeenThrough) -> str:
        call = node.parent.parent if node.parent is not None and node.parent.type == "argument_list" else None
        info = self.callee(call) if call is not None and call.type == "call_expression" else None
        stem = {"acos": "cos_", "asin": "sin_", "atan": "tan_"}.get((info.name or "") if info else "", "")
        base = f"{stem}{seen.variable.name}" if stem else f"{seen.variable.name}_arg"
        function = self.facts.function_of(node)
        scope = (function.text if function is not None else self.src) or b""
        fresh, n = base, 1
        while re.search(rb"\b" + re.escape(fresh.encode()) + rb"\b", scope):
            n += 1
            fresh = f"{base}{n}"
        return fresh

    def _undo_reassignment(self, match: Match, seen: SeenThrough) -> Edit | None:
        """`t = asin(t); … cos(t)` → the rewrite of `cos(t)` reads the earlier `t`, so the
        reassignment must go with it: possible when it is a statement of its own, pure, and every
        read it reaches is inside the rewritten expression."""
        statement = seen.assignment
        if statement is None or seen.unstable != {seen.variable} or statement.parent is None or \
                statement.parent.type != "compound_statement":
            return None
        definition = seen.definitions[0]
        if definition.value is None or not is_pure(definition.value, self.dialect):
            return None
        if not all(match.node.start_byte <= r.start_byte and r.end_byte <= match.node.end_byte
                   for r in definition.reads):
            return None
        removal = whole_lines(statement.start_byte, statement.end_byte, self.src)
        return removal

    def _drops_comment(self, match: Match) -> bool:
        """Whether the replaced expression holds a comment that no bound part carries over."""
        if self.src.find(b"/", match.node.start_byte, match.node.end_byte) < 0:
            return False  # no comment can start here; walking the subtree of nested smells is n²
        kept = [(n.start_byte, n.end_byte) for n in match.bindings.values()]
        for sub in iter_descendants(match.node):
            if sub.type == "comment" and not any(a <= sub.start_byte and sub.end_byte <= b for a, b in kept):
                return True
        return False

    def constant_style(self, m: Match) -> str:
        """How integer constants must be written next to the matched operands.

        GLSL wants `1.0`. glm's operators are templates that deduce the scalar type, so
        `1 - v` does not compile for a glm::vec3: write `1.0f`, or `1.0` for double operands."""
        if self.dialect.float_constants:
            return "double"
        if m.spelling.prefix != "glm::":
            return "int"
        return "double" if any(self.is_double(n) for n in m.bindings.values()) else "float"

    def is_double(self, node: Node) -> bool:
        """Whether the declared type of a variable the expression reads is double precision."""
        for sub in iter_descendants(node):
            if sub.type != "identifier":
                continue
            var = self.facts.variable_of(sub)
            if var is not None and re.search(r"double|\bdvec|\bdmat|\bdquat|\w+d\b", var.type_text):
                return True
        return False

    def is_integer(self, node: Node) -> bool:
        """Whether an operand is an integer literal or a variable declared with an integer type."""
        node = strip_parens(node)
        if node.type == "number_literal":
            raw = text(node).lower()
            return not raw.startswith("0x") and not any(c in raw for c in ".ef") or \
                (raw.startswith("0x") and "p" not in raw)
        if node.type != "identifier":
            return False
        var = self.facts.variable_of(node)
        return var is not None and bool(_INTEGER_TYPE.search(var.type_text)) and \
            not re.search(r"float|double|half|vec|mat", var.type_text)

    # -- fixes that insert code (linter/edits.py does the work) ----------------------------

    def statement_of(self, node: Node) -> Node:
        """The statement (or declaration) directly inside a block that contains `node`."""
        return edits.statement_of(node)

    def insert_before_statement(self, node: Node, code: str) -> Edit:
        """An edit adding `code` (one or more lines) before the statement holding `node`,
        indented like it."""
        return edits.insert_before_statement(self.src, node, code)

    def helper(self, name: str, definition: str, header: str, near: Node | None = None) -> Edit | None:
        """The edit that makes helper `name` available at `near`, or None when the file
        already has it (edits.helper: an include, or `definition` pasted before the use)."""
        return edits.helper(self, name, definition, header, near)

    def display_only(self, message: str, reason: str = "") -> Fix:
        return Fix(Applicability.DISPLAY_ONLY, message, (), (), reason)


@dataclass(frozen=True)
class Form:
    """A template with a fix level of its own: a form only some dialects can write may be safer
    (`fma(2*x, x, -1)` rounds once) than the fallback the others get."""

    source: str
    applicability: Applicability
    reason: str  # why the level, one sentence


@dataclass(frozen=True)
class Rewrite:
    """One naive form and what replaces it.

    `templates` are tried in order; the first one the dialect can write is used (GLSL gets
    `inversesqrt`, C falls back to `1 / sqrt`). A plain string takes the rewrite's level and
    reason; a `Form` brings its own. `less_accurate`, when set, says why the verification
    measured the rewrite less accurate than the naive form somewhere, and by how much: only an
    unsafe rewrite may be (tests/test_verify_accuracy.py)."""

    pattern: str
    templates: tuple[str | Form, ...]
    applicability: Applicability
    reason: str  # why the level, one sentence
    less_accurate: str = ""

    def forms(self) -> tuple[Form, ...]:
        return tuple(t if isinstance(t, Form) else Form(t, self.applicability, self.reason) for t in self.templates)

    def levels(self) -> frozenset[Applicability]:
        return frozenset(f.applicability for f in self.forms())


class PatternRule(Rule):
    """A rule that is a list of expression rewrites: match, render, report."""

    rewrites: ClassVar[tuple[Rewrite, ...]]

    def message(self, code: str, replacement: str) -> str:
        raise NotImplementedError

    def accepts(self, ctx: FileContext, m: Match) -> bool:
        """A last say on a match before it is reported (a rule may find it legitimate)."""
        return True

    @classmethod
    def outer_names(cls) -> tuple[str, ...]:
        names = {str(compile_expression(r.pattern).value) for r in cls.rewrites}
        return tuple(sorted(names))

    @classmethod
    def _first_argument_heads(cls) -> list[tuple[str, str | None] | None]:
        heads = []
        for r in cls.rewrites:
            p = compile_expression(r.pattern)
            heads.append(pattern_head(p.children[0]) if p.children else None)
        return heads

    def check(self, ctx: FileContext) -> Iterator[Finding]:
        heads = self._first_argument_heads()
        for node in ctx.calls(*self.outer_names()):
            args = ctx.matcher.callee(node).args
            head = ctx.matcher.head(args[0], impure=True) if args else None
            if head is not None and head[0] == "expanded":
                head = None
            matched = False
            for rewrite, want in zip(self.rewrites, heads, strict=True):
                if want is not None and head is not None and want != head:
                    continue  # cannot match: skip building a Match
                m = ctx.match(rewrite.pattern, node, impure=True)
                if m is None:
                    continue
                matched = True
                if not self.accepts(ctx, m):
                    break
                finding = rewrite_finding(self, ctx, m, rewrite)
                if finding is not None:
                    yield finding
                break
            if not matched:
                yield from self._normal_form_findings(ctx, node)

    def _normal_form_findings(self, ctx: FileContext, node: Node) -> Iterator[Finding]:
        """The call in linter/algebra's normal form (`sin(π/2 - acos(c))` is `cos(acos(c))`),
        matched against the same rewrites."""
        form = ctx.shared(f"algebra.{node.id}", lambda: normal_form(ctx, node))
        if form is None or form.trivial:
            return
        tree = form.tree()
        for rewrite in self.rewrites:
            m = ctx.matcher.match_form(rewrite.pattern, tree, form.calls, node)
            if m is None:
                continue
            m.through[:0] = list(form.through)
            if not self.accepts(ctx, m):
                return
            finding = rewrite_finding(self, ctx, m, rewrite, form)
            if finding is not None:
                yield finding
            return


_SNIPPET = 80


def _negated(template: Template, m: Match, ctx: FileContext, spelling: Spelling, constants: str,
             bare: bool = False) -> str:
    """`-(rewrite)`, parenthesized for where the call stands."""
    inner = template.render(m, ctx.dialect, spelling, bare=True, constants=constants)
    tree = template.tree
    simple = tree.kind in ("mv", "call", "id", "num") and not inner.startswith("-")
    out = f"-{inner}" if simple else f"-({inner})"
    if not bare and PREC_UNARY < required_precedence(m.node):
        out = f"({out})"
    return out


def _computes_in_double(ctx: FileContext, m: Match) -> bool:
    from .constants import precision_of

    outer = ctx.callee(m.node)
    operand = outer.args[0] if outer.args else m.node
    return precision_of(ctx, outer.spelling, operand) != "float"


def unclamped_reason(m: Match) -> str:
    names = ", ".join(f"`{n}`" for n in dict.fromkeys(m.unclamped))
    return f"{names} clamps its argument to [-1, 1] and the rewrite does not: they differ for |x| > 1"


def _binding_pure(m: Match, name: str, dialect: Dialect) -> bool:
    node = m.bindings.get(name)
    if node is not None:
        return is_pure(node, dialect)
    return all(is_pure(arg, dialect) for arg in m.synthetic[name].env)


def _render_first_spelled(templates: tuple[Template, ...], m: Match, dialect: Dialect, spelling: Spelling,
                          constants: str) -> tuple[Template, str]:
    for template in templates:
        try:
            return template, template.render(m, dialect, spelling, constants=constants)
        except Unavailable:
            continue
    raise Unavailable(", ".join(t.source for t in templates))


def _snippet(code: str) -> str:
    """Code for a message: one line, and long expressions shortened (ruff does the same)."""
    code = " ".join(code.split())
    return code if len(code) <= _SNIPPET else code[: _SNIPPET - 1] + "…"


def rewrite_finding(rule: "PatternRule", ctx: FileContext, m: Match, rewrite: Rewrite,
                    form: "NormalForm | None" = None) -> Finding | None:
    """The finding for a matched rewrite, with its fix (or why it has none); `form`: the call
    was matched in linter/algebra's normal form (its sign and folded offset apply).

    None when the dialect cannot write the rewrite."""
    code = _snippet(text(m.node))
    constants = ctx.constant_style(m)
    # An impure part of a local's value (a random number) moves into a local of its own first.
    hoisted, hoist_problem = ctx.hoist(m) if any(s.impure for s in m.through) else ((), "")
    forms = rewrite.forms()
    templates = tuple(Template(f.source) for f in forms)
    spelling = m.spelling
    library_gap = ""
    try:
        template, content = render_first(templates, m, ctx.dialect, constants)
    except Unavailable:
        if not spelling.family:
            return None
        # The library spells none of the forms (it has no sqrt, say): show the form in the
        # language's own spelling, as a suggestion.
        spelling = Spelling(prefix="", method=False)
        try:
            template, content = _render_first_spelled(templates, m, ctx.dialect, spelling, constants)
        except Unavailable:
            return None
        library_gap = f"the library ({m.spelling.family}) has no function for this form"
    chosen = next(f for f in forms if f.source == template.source)
    if form is not None and form.sign < 0:
        content = _negated(template, m, ctx, spelling, constants)
    bare = _snippet(template.render(m, ctx.dialect, spelling, bare=True, constants=constants))
    if form is not None and form.sign < 0:
        bare = _snippet(_negated(template, m, ctx, spelling, constants, bare=True))
    message = rule.message(code, bare)
    repeated = {name for name in (*m.bindings, *m.synthetic) if template.source.count("$" + name) > 1}
    impure = [name for name in repeated if name not in m.renamed and not _binding_pure(m, name, ctx.dialect)]
    if hoist_problem:
        fix = ctx.display_only(f"Replace with `{content}`", hoist_problem)
    elif library_gap:
        fix = ctx.display_only(f"Replace with `{content}`", library_gap)
    elif impure:
        fix = ctx.display_only(
            f"Replace with `{content}`",
            "the argument has side effects or calls an unknown function and would be evaluated twice; bind it to a local first",
        )
    else:
        level, reason = chosen.applicability, chosen.reason
        if form is not None and form.offset_rounding == "approximate" and level is Applicability.SAFE:
            level, reason = Applicability.UNSAFE, ("the offset is a multiple of π/2 written to a few digits only: "
                                                   "the rewrite uses it exactly, so the result moves by that error")
        elif form is not None and form.offset_rounding == "float" and _computes_in_double(ctx, m) and \
                level is Applicability.SAFE:
            level, reason = Applicability.UNSAFE, ("the offset is π/2 rounded to float in code that computes in "
                                                   "double: the rewrite uses π/2 exactly, 4.4e-8 away")
        whole = template.source[1:] if template.source.startswith("$") and template.source[1:].isidentifier() else ""
        if whole and whole in m.bindings and ctx.is_integer(m.bindings[whole]):
            # `cos(acos(n)) / 2` is a floating-point division; `n / 2` would not be.
            level, reason = Applicability.UNSAFE, "the operand is an integer: the original computed in floating point"
        if m.unclamped and level is Applicability.SAFE:
            level, reason = Applicability.UNSAFE, unclamped_reason(m)
        if m.approximate and level is Applicability.SAFE:
            names = ", ".join(f"`{n}`" for n in dict.fromkeys(m.approximate))
            level, reason = Applicability.UNSAFE, (f"{names} returns something else for some inputs (a guard the "
                                                   "rewrite does not keep)")
        fix = ctx.replacement(m, content, level, f"Replace with `{content}`", reason, hoisted)
    return ctx.finding(rule, m.node, message, fix)
