"""The small pattern language rules are written in.

A pattern is a source expression with metavariables, `cos(acos($x))`; a template is one too,
`sqrt((1 - $x) * (1 + $x))`. Both are parsed by the same tree-sitter machinery as the code
(C's grammar: every supported language shares its expression syntax) and compared on the
language-neutral view, so one pattern serves every dialect:

- a call matches by canonical name (`acosf`, `std::acos`, GLSL `acos` all match `acos`);
- `$T(...)` in callee position binds the callee (a constructor such as `vec2`);
- a number matches by value (`2` matches `2.0f`);
- `*` and `+` match in either operand order;
- parentheses in the code are transparent;
- an identifier in the code is looked through to its initializer when the dataflow says it is
  a stable local, and the match remembers each variable it went through.

Templates render with the fewest parentheses that keep precedence, function names spelled in
the dialect of the code they replace (`sqrtf`, `std::sqrt`, `inversesqrt`, `rsqrt`), and integer
constants spelled as the language needs (`1.0` in GLSL, `1` elsewhere).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Callable

from tree_sitter import Node

from .dataflow import FileFacts, SeenThrough
from .languages import LANGUAGES, Dialect, Spelling
from .syntax import (
    BINARY_PRECEDENCE, PREC_ASSIGN, PREC_COMMA, PREC_POSTFIX, PREC_PRIMARY, PREC_UNARY, Callee, binary_operator,
    call_arguments, callee, canonical_name, number_value, precedence, required_precedence, spell, strip_parens,
    template_parameters, text,
)

_MV = "__mv_"
_MV_PATTERN = re.compile(r"\$(\w+)")  # `$x`, and `$0` in knowledge expansions
_COMMUTATIVE = frozenset({"min", "max"})
_MAX_SEE_THROUGH = 8  # chains of locals (a = b; b = acos(c)) longer than this are not followed


class PatternError(ValueError):
    """A pattern or template that does not parse as one expression."""


@dataclass(frozen=True)
class P:
    """A pattern node: 'mv', 'call', 'num', 'bin', 'unary' or 'id'."""

    kind: str
    value: object = None
    children: tuple["P", ...] = ()
    callee_mv: str | None = None  # `$T(...)`: the metavariable bound to the callee


@lru_cache(maxsize=None)
def compile_expression(source: str) -> P:
    # Parenthesized: `$0 * $0;` alone would parse as the declaration of a pointer.
    code = "void __pattern(void) { (" + _MV_PATTERN.sub(_MV + r"\1", source) + "); }"
    tree = LANGUAGES["c"].parser().parse(code.encode())
    if tree.root_node.has_error:
        raise PatternError(f"pattern does not parse: {source!r}")
    body = tree.root_node.named_children[0].child_by_field_name("body")
    statement = body.named_children[0] if body is not None and body.named_children else None
    if statement is None or statement.type != "expression_statement" or not statement.named_children:
        raise PatternError(f"pattern is not an expression: {source!r}")
    return _convert(statement.named_children[0])


def _convert(node: Node) -> P:
    node = strip_parens(node)
    kind = node.type
    if kind == "identifier":
        name = text(node)
        return P("mv", name[len(_MV):]) if name.startswith(_MV) else P("id", name)
    if kind == "number_literal":
        return P("num", number_value(node))
    if kind == "call_expression":
        fn = node.child_by_field_name("function")
        args_node = node.child_by_field_name("arguments")
        raw = text(fn) if fn is not None else ""
        named = [a for a in (args_node.named_children if args_node else ()) if a.type != "comment"]
        if raw == "__code" and named and named[0].type == "string_literal":
            # An opaque fragment of a project function's meaning (linter/summaries.py): its code
            # over @0, @1, …, which stand for the arguments after it.
            import json

            template = json.loads(text(named[0]))
            return P("code", template, tuple(_convert(a) for a in named[1:]))
        args = tuple(_convert(a) for a in named)
        if raw.startswith(_MV):
            return P("call", None, args, callee_mv=raw[len(_MV):])
        return P("call", raw, args)
    if kind == "binary_expression":
        left, right = node.child_by_field_name("left"), node.child_by_field_name("right")
        assert left is not None and right is not None  # a binary_expression always has both (the grammar requires them)
        return P("bin", binary_operator(node), (_convert(left), _convert(right)))
    if kind == "unary_expression":
        argument = node.child_by_field_name("argument")
        assert argument is not None  # a unary_expression always has its argument (the grammar requires it)
        return P("unary", binary_operator(node), (_convert(argument),))
    raise PatternError(f"unsupported pattern syntax: {kind} in {text(node)!r}")


@dataclass(frozen=True)
class Synthetic:
    """Part of a library function's meaning that a metavariable bound: `dot($0, $1)` inside
    `glm::angle(a, b)` = acos(clamp(dot(a, b), -1, 1)). It has no bytes of its own in the file;
    a template renders it in the spelling of the code (`env` holds the call's arguments)."""

    tree: "P"
    env: tuple[Node, ...]


@dataclass
class Match:
    """A pattern matched at `node`: what each metavariable bound, and what it went through."""

    node: Node
    bindings: dict[str, Node]
    through: list[SeenThrough] = field(default_factory=list)
    calls: list[tuple[Node, Callee]] = field(default_factory=list)
    # Metavariables bound to parts of a library function's meaning (see Synthetic).
    synthetic: dict[str, Synthetic] = field(default_factory=dict)
    # Library functions whose clamp of their argument to [-1, 1] the match looked past
    # (`btAcos(x)` is acos(clamp(x, -1, 1))): a rewrite that drops it differs for |x| > 1.
    unclamped: list[str] = field(default_factory=list)
    # Metavariables a fix renders as another text: a fresh local an impure part was moved to.
    renamed: dict[str, str] = field(default_factory=dict)
    # Project functions the match read through whose meaning leaves a special case out (a guard
    # returning -1 for a zero vector): a fix through them is unsafe.
    approximate: list[str] = field(default_factory=list)

    @property
    def spelling(self) -> Spelling:
        """The spelling of the outermost matched function call (not a constructor): the one
        whose result type the code uses."""
        for _, info in self.calls:
            if info.name is not None:
                return info.spelling
        return Spelling()


def same_expression(a: Node, b: Node) -> bool:
    """Token-for-token equality, ignoring whitespace, comments and redundant outer parentheses."""
    a, b = strip_parens(a), strip_parens(b)
    return _tokens(a) == _tokens(b)


def _tokens(node: Node) -> list[bytes]:
    out: list[bytes] = []
    stack = [node]
    while stack:
        n = stack.pop()
        if n.type == "comment":
            continue
        if n.child_count == 0:
            out.append(n.text or b"")
        else:
            stack.extend(reversed(n.children))
    return out


class Matcher:
    """Matches compiled patterns against the code of one file."""

    def __init__(self, dialect: Dialect, facts: FileFacts, callees: dict[int, Callee] | None = None,
                 resolve: "Callable[[Node], Callee] | None" = None) -> None:
        self.dialect = dialect
        self.facts = facts
        # Every pattern asks again about the same calls (the file's context shares its memo).
        self._callees: dict[int, Callee] = {} if callees is None else callees
        self._seen: dict[int, SeenThrough | None] = {}
        self._impure = False
        self._resolve = resolve

    def callee(self, node: Node) -> Callee:
        info = self._callees.get(node.id)
        if info is None:
            info = self._resolve(node) if self._resolve is not None else callee(node, self.dialect)
            self._callees[node.id] = info
        return info

    def resolved(self, node: Node, impure: bool = False) -> Node:
        """`node` without parentheses, looked through stable locals to what they hold (`impure`:
        also locals whose value calls something impure)."""
        node = strip_parens(node)
        for _ in range(_MAX_SEE_THROUGH):
            if node.type != "identifier":
                break
            if node.id not in self._seen:
                self._seen[node.id] = self.facts.see_through(node)
            seen = self._seen[node.id]
            if seen is None and impure:
                seen = self.facts.see_through(node, impure=True)
            if seen is None:
                break
            node = strip_parens(seen.value)
        return node

    def head(self, node: Node, impure: bool = False) -> tuple[str, str | None]:
        """A cheap shape of an expression, compared with `pattern_head` before matching."""
        node = self.resolved(node, impure)
        if node.type == "call_expression":
            info = self.callee(node)
            if info.expanded and info.name is None:
                return ("expanded", None)  # an expression's meaning: any pattern may match it
            return ("call", info.name)
        if node.type in ("binary_expression", "unary_expression"):
            return (node.type, binary_operator(node))
        return (node.type, None)

    def match(self, pattern: P | str, node: Node, impure: bool = False) -> Match | None:
        """`pattern` matched at `node`; `impure`: also through a local whose value calls something
        impure (the rule must then move that part into a local of its own, FileContext.hoist)."""
        if isinstance(pattern, str):
            pattern = compile_expression(pattern)
        m = Match(node, {})
        self._impure = impure
        try:
            return m if self._match(pattern, node, m) else None
        finally:
            self._impure = False

    def _match(self, p: P, node: Node, m: Match) -> bool:
        node = strip_parens(node)
        if p.kind == "mv":
            bound = m.bindings.get(p.value)  # type: ignore[call-overload]  # an "mv" pattern's value is its name, a str
            if bound is not None:
                return same_expression(bound, node)
            m.bindings[p.value] = node  # type: ignore[index]
            return True
        hops = 0
        while node.type == "identifier" and p.kind != "id" and hops < _MAX_SEE_THROUGH:
            if node.id in self._seen:
                seen = self._seen[node.id]
            else:
                seen = self._seen[node.id] = self.facts.see_through(node)
            if seen is None and self._impure:
                seen = self.facts.see_through(node, impure=True)
            if seen is None and p.kind == "call":
                clamped = self.facts.clamped_through(node)
                if clamped is not None and clamped.clamp is not None:
                    # `if (d > 1) d = 1; … acos(d)`: the local read as clamp(value, lo, hi).
                    m.through.append(clamped)
                    return self._match_meaning(p, _clamp_form(*clamped.clamp), (clamped.value,), m, "")
            if seen is None:
                break
            m.through.append(seen)
            node = strip_parens(seen.value)
            hops += 1
        if node.type == "call_expression" and p.callee_mv is None:
            info = self.callee(node)
            if info.expanded and info.entry is not None:
                arity = info.entry.arity
                if arity is not None and arity != len(info.args):
                    return False
                m.calls.append((node, info))
                if not info.entry.exact:
                    m.approximate.append(info.entry.name)
                return self._match_meaning(p, expansion_of(info.entry.expands), info.args, m, info.entry.name)
        if p.kind == "num":
            return number_value(node) == p.value or self._cast_number(node) == p.value
        if p.kind == "id":
            return node.type == "identifier" and text(node) == p.value
        if p.kind == "call":
            if node.type != "call_expression":
                return False
            info = self.callee(node)
            if len(info.args) != len(p.children):
                return False
            if p.callee_mv is not None:
                fn = node.child_by_field_name("function")
                if fn is None or p.callee_mv in m.bindings:
                    return False
                m.bindings[p.callee_mv] = fn
            elif info.name != p.value and not (info.name is None and info.raw == p.value):
                return False
            m.calls.append((node, info))
            saved_call = (dict(m.bindings), len(m.through), len(m.calls))
            if all(self._match(cp, arg, m) for cp, arg in zip(p.children, info.args, strict=True)):
                return True
            if info.name not in _COMMUTATIVE or len(info.args) != 2:
                return False
            # `max(-1, min(1, d))` is `max(min(d, 1), -1)`: the two operands of min and max commute.
            m.bindings = saved_call[0]
            del m.through[saved_call[1]:]
            del m.calls[saved_call[2]:]
            return self._match(p.children[0], info.args[1], m) and self._match(p.children[1], info.args[0], m)
        if p.kind == "bin":
            if node.type != "binary_expression" or binary_operator(node) != p.value:
                return False
            left, right = node.child_by_field_name("left"), node.child_by_field_name("right")
            if left is None or right is None:
                return False
            saved = (dict(m.bindings), len(m.through), len(m.calls))
            if self._match(p.children[0], left, m) and self._match(p.children[1], right, m):
                return True
            if p.value in ("*", "+"):
                m.bindings = saved[0]
                del m.through[saved[1]:]
                del m.calls[saved[2]:]
                return self._match(p.children[0], right, m) and self._match(p.children[1], left, m)
            return False
        if p.kind == "unary":
            if node.type != "unary_expression" or binary_operator(node) != p.value:
                return False
            arg = node.child_by_field_name("argument")
            return arg is not None and self._match(p.children[0], arg, m)
        return False


    def _cast_number(self, node: Node) -> float | None:
        """The value of a literal converted to an arithmetic type, when the conversion cannot
        change it: `T(-1)` (a template's type parameter), `float(1)`, `static_cast<Scalar>(0)`,
        a typedef's or a library scalar's `Real(1)`. Only small integers, which every
        arithmetic type holds exactly."""
        if node.type == "cast_expression":  # `(float)1`: C's cast
            inner = node.child_by_field_name("value")
            value = number_value(inner) if inner is not None else None
            return value if value is not None and value.is_integer() and abs(value) <= 1 << 24 else None
        if node.type != "call_expression":
            return None
        fn = node.child_by_field_name("function")
        args = call_arguments(node)
        if fn is None or len(args) != 1:
            return None
        value = number_value(args[0])
        if value is None or not value.is_integer() or abs(value) > 1 << 24:
            return None
        raw = "".join(text(fn).split())
        if raw.startswith("static_cast<") or fn.type in ("primitive_type", "sized_type_specifier"):
            return value
        if fn.type not in ("identifier", "type_identifier", "qualified_identifier"):
            return None
        if raw in template_parameters(node) or self.facts.typedef(raw) is not None:
            return value
        from .knowledge import for_language

        known = for_language(self.dialect.name).types.get(raw)
        return value if known is not None and known.kind == "scalar" else None

    def match_form(self, pattern: P | str, form: P, env: tuple[Node, ...], node: Node) -> Match | None:
        """`pattern` matched against `form`, an expression over `$0`, `$1`, … standing for the
        nodes `env` (linter/algebra's normal form of the call `node`)."""
        if isinstance(pattern, str):
            pattern = compile_expression(pattern)
        m = Match(node, {})
        self._impure = True
        try:
            return m if self._match_meaning(pattern, form, env, m, "") else None
        finally:
            self._impure = False

    def _match_meaning(self, p: P, e: P, env: tuple[Node, ...], m: Match, function: str) -> bool:
        """Match pattern `p` against `e`, part of what a library function computes (its
        `expands`), whose metavariables `$0`, `$1`, … stand for the call's arguments `env`."""
        if e.kind == "mv":
            index = int(str(e.value))
            return index < len(env) and self._match(p, env[index], m)
        if p.kind == "mv":
            if _is_range_clamp(e) and function:
                m.unclamped.append(function)
                return self._match_meaning(p, e.children[0], env, m, function)
            name = str(p.value)
            if name in m.bindings or name in m.synthetic:
                return False  # a second occurrence: comparing a meaning with code is not attempted
            m.synthetic[name] = Synthetic(e, env)
            return True
        if p.kind != e.kind or len(p.children) != len(e.children):
            return False
        if p.kind == "num":
            return p.value == e.value
        if p.kind == "id":
            return p.value == e.value
        if p.kind == "call":
            if p.callee_mv is not None or p.value != e.value:
                return False
            return all(self._match_meaning(pc, ec, env, m, function) for pc, ec in zip(p.children, e.children, strict=True))
        if p.kind in ("bin", "unary"):
            if p.value != e.value:
                return False
            saved = (dict(m.bindings), dict(m.synthetic), len(m.through), len(m.calls), len(m.unclamped))
            if all(self._match_meaning(pc, ec, env, m, function) for pc, ec in zip(p.children, e.children, strict=True)):
                return True
            if p.kind == "bin" and p.value in ("*", "+"):
                m.bindings, m.synthetic = saved[0], saved[1]
                del m.through[saved[2]:]
                del m.calls[saved[3]:]
                del m.unclamped[saved[4]:]
                return self._match_meaning(p.children[0], e.children[1], env, m, function) and \
                    self._match_meaning(p.children[1], e.children[0], env, m, function)
            return False
        return False


@lru_cache(maxsize=None)
def expansion_of(expands: str) -> P:
    """A knowledge entry's `expands`, compiled like a pattern."""
    return compile_expression(expands)


def _clamp_form(lower: float | None, upper: float | None) -> P:
    """clamp($0, lower, upper), or the one-sided min/max, as a meaning over the clamped value."""
    def bound(v: float) -> str:
        return str(int(v)) if v.is_integer() else repr(v)
    if lower is not None and upper is not None:
        return expansion_of(f"clamp($0, {bound(lower)}, {bound(upper)})")
    if upper is not None:
        return expansion_of(f"min($0, {bound(upper)})")
    assert lower is not None  # clamped_through gives at least one bound
    return expansion_of(f"max($0, {bound(lower)})")


def _is_range_clamp(e: P) -> bool:
    """`clamp(X, -1, 1)` or `saturate(X)`: what inverse-trig wrappers do to their argument."""
    if e.kind != "call":
        return False
    if e.value == "saturate" and len(e.children) == 1:
        return True
    return e.value == "clamp" and len(e.children) == 3 and e.children[1].kind == "num" and \
        e.children[1].value == -1 and e.children[2].kind == "num" and e.children[2].value == 1


def pattern_head(p: P) -> tuple[str, str | None] | None:
    """The shape `Matcher.head` must report for code `p` can match; None: anything."""
    if p.kind == "mv":
        return None
    if p.kind == "call":
        return None if p.callee_mv else ("call", str(p.value))
    if p.kind == "bin":
        return ("binary_expression", str(p.value))
    if p.kind == "unary":
        return ("unary_expression", str(p.value))
    if p.kind == "num":
        return None  # `2` also matches `-2`'s unary form and suffixed literals
    return None


class Unavailable(Exception):
    """A template names a function the language does not have (inversesqrt in C)."""


@dataclass(frozen=True)
class Template:
    """A rewrite, written as source with the metavariables of the pattern it replaces."""

    source: str

    @property
    def tree(self) -> P:
        return compile_expression(self.source)

    def render(self, m: Match, dialect: Dialect, spelling: Spelling | None = None, *, bare: bool = False,
               constants: str = "") -> str:
        """The replacement text for `m.node`, parenthesized for where it stands (unless `bare`).

        `constants` is how integer constants are written: "int" (`1`), "float" (`1.0f`) or
        "double" (`1.0`); by default the dialect's choice. Raises Unavailable when the dialect
        lacks a function the template needs."""
        style = constants or ("double" if dialect.float_constants else "int")
        out, prec = _render(self.tree, m, dialect, spelling or m.spelling, style)
        if not bare and prec < required_precedence(m.node):
            out = f"({out})"
        return out


def render_first(templates: tuple[Template, ...], m: Match, dialect: Dialect,
                 constants: str = "") -> tuple[Template, str]:
    """The first template the dialect can write."""
    for template in templates:
        try:
            return template, template.render(m, dialect, constants=constants)
        except Unavailable:
            continue
    raise Unavailable(", ".join(t.source for t in templates))


def _wrap(rendered: tuple[str, int], need: int) -> str:
    out, prec = rendered
    return f"({out})" if prec < need else out


_CONSTANT_SUFFIX = {"int": "", "float": ".0f", "double": ".0"}


def _render(p: P, m: Match, dialect: Dialect, spelling: Spelling, constants: str) -> tuple[str, int]:
    if p.kind == "mv":
        if str(p.value) in m.renamed:
            return m.renamed[str(p.value)], PREC_PRIMARY
        node = m.bindings.get(str(p.value))
        if node is None:
            synthetic = m.synthetic[str(p.value)]
            _check_writable(synthetic.tree, dialect, spelling)
            inner = Match(m.node, {str(i): arg for i, arg in enumerate(synthetic.env)})
            return _render(synthetic.tree, inner, dialect, spelling, constants)
        return text(node), precedence(node)
    if p.kind == "id":
        if p.value == "pi":
            raise Unavailable("pi")  # a library meaning's π: no spelling of it is known here
        return str(p.value), PREC_PRIMARY
    if p.kind == "num":
        value = float(p.value)  # type: ignore[arg-type]
        if value.is_integer():
            lit = f"{int(value)}{_CONSTANT_SUFFIX[constants]}"
        else:
            lit = repr(value)
        return lit, PREC_PRIMARY
    if p.kind == "code":
        template = str(p.value)
        for i in reversed(range(len(p.children))):
            rendered = _wrap(_render(p.children[i], m, dialect, spelling, constants), PREC_POSTFIX)
            template = template.replace(f"@{i}", rendered)
        return template, _fragment_precedence(template)
    if p.kind == "call":
        if p.callee_mv is not None:
            name = text(m.bindings[p.callee_mv])
        else:
            name = _spell_template_name(str(p.value), spelling, dialect)
        args = ", ".join(_wrap(_render(c, m, dialect, spelling, constants), PREC_ASSIGN) for c in p.children)
        return f"{name}({args})", PREC_POSTFIX
    if p.kind == "bin":
        op = str(p.value)
        prec = BINARY_PRECEDENCE[op]
        left = _wrap(_render(p.children[0], m, dialect, spelling, constants), prec)
        right = _wrap(_render(p.children[1], m, dialect, spelling, constants), prec + 1)
        return f"{left} {op} {right}", prec
    if p.kind == "unary":
        op = str(p.value)
        arg = _wrap(_render(p.children[0], m, dialect, spelling, constants), PREC_UNARY)
        if arg[:1] in ("-", "+") and op in ("-", "+"):
            arg = f"({arg})"
        return f"{op}{arg}", PREC_UNARY
    raise PatternError(f"cannot render {p.kind}")


# Canonical functions a C-family language has under their own names; the vector ones (dot,
# normalize, clamp, …) exist only in the shading languages and in libraries.
_SHADER_BUILTINS = frozenset({"abs", "min", "max", "clamp", "saturate", "dot", "cross", "normalize", "length",
                              "distance", "degrees", "radians", "mix", "sign", "step", "smoothstep", "fract",
                              "inversesqrt", "reflect", "refract", "faceforward"})


def _check_writable(tree: P, dialect: Dialect, spelling: Spelling) -> None:
    """Raise Unavailable when part of a library function's meaning names a function the code's
    language (or its library) cannot write: `min` in C, `dot` in C++ without a library."""
    from .syntax import C_MATH

    stack = [tree]
    while stack:
        node = stack.pop()
        stack.extend(node.children)
        if node.kind != "call":
            continue
        name = str(node.value)
        if spelling.family or name in C_MATH or (not dialect.c_suffixes and name in _SHADER_BUILTINS):
            continue
        raise Unavailable(name)


def code_precedence(code: str) -> int:
    """How tightly `code` (an expression's text) binds, on C's scale."""
    return _fragment_precedence(code)


@lru_cache(maxsize=1024)
def _fragment_precedence(code: str) -> int:
    """How tightly a piece of code copied from a project function binds (parsed as C)."""
    tree = LANGUAGES["c"].parser().parse(f"void __f(void) {{ ({code}); }}".encode("utf-8", "surrogateescape"))
    if tree.root_node.has_error:
        return PREC_COMMA
    body = tree.root_node.named_children[0].child_by_field_name("body")
    statement = body.named_children[0] if body is not None and body.named_children else None
    if statement is None or not statement.named_children:
        return PREC_COMMA
    return precedence(strip_parens(statement.named_children[0])) if \
        strip_parens(statement.named_children[0]).type != "parenthesized_expression" else PREC_PRIMARY


def _spell_template_name(name: str, spelling: Spelling, dialect: Dialect) -> str:
    if name == "vec2":
        if not dialect.vec2:
            raise Unavailable(name)
        return dialect.vec2
    canonical, _, _ = canonical_name(name, 1, dialect)
    if canonical is None:
        return name
    spelled = spell(canonical, spelling, dialect)
    if spelled is None:
        raise Unavailable(name)
    return spelled
