"""Knowledge inferred from the code under check: what the project's own functions and macros
compute, in the canonical vocabulary of linter/knowledge (issue 14, item 2).

`static inline float my_sin(float x) { return sinf(x); }` is sin; `float safe_acos(float x)
{ return std::acos(std::clamp(x, -1.0f, 1.0f)); }` is acos(clamp($0, -1, 1));
`#define DEG2RAD(x) ((x) * M_PI / 180.0)` is $0 * pi / 180; `#define COS cosf` is cos. Each
summary is a knowledge-table entry (`knowledge.Function`) whose `family` is "" and whose
spelling is the wrapped call's (a fix in code that calls `my_sin(my_acos(c))` writes `sqrtf`),
so the engine reads calls of the project's wrappers exactly as it reads a library's.

A function is summarized when it is a pure expression of its parameters: parameters passed by
value (or const reference), a body of local declarations and one `return`, calls only of
functions the table (or an earlier summary) knows. The project can name its own functions in
the configuration too (`[tool.notrig] functions = {"my_sin" = "sin($0)"}`), checked like every
key. Summaries of the files of a run are gathered by the runner and given to every file that
calls them (linter/runner.py), and they are part of the cache key of those files.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING, Iterable, Mapping

from tree_sitter import Node

from .knowledge import VOCABULARY, Function
from .languages import Spelling
from .syntax import binary_operator, iter_descendants, nodes_of_types, number_value, strip_parens, template_parameters, text

if TYPE_CHECKING:
    from .rule import FileContext

_MAX_DEPTH = 30
_MAX_STATEMENTS = 6
_ALL_LANGUAGES = frozenset({"c", "cpp", "cuda", "metal", "glsl", "hlsl"})
_BY_VALUE_QUALIFIERS = frozenset({"const", "constexpr", "in", "inline", "static", "__device__", "__host__",
                                  "__forceinline__"})


@dataclass(frozen=True)
class Summary:
    """What one project function or macro computes."""

    name: str
    expands: str  # canonical, over $0, $1, …
    arity: int
    spelling: Spelling  # how the call it wraps is spelled (its precision, library)
    origin: str  # where it is defined: "path:line"
    exact: bool = True  # False: a guard the meaning leaves out (a fix through it is unsafe)

    def entry(self, languages: frozenset[str] = _ALL_LANGUAGES) -> Function:
        means = _rename_of(self.expands, self.arity)
        head = means
        if head is None:
            m = re.match(r"^([A-Za-z_]\w*)\((.*)\)$", self.expands)
            head = m.group(1) if m is not None and _balanced(m.group(2)) else None
        return Function(self.spelling.family, self.name, ("",), self.expands, means, head, "", (), languages,
                        f"inferred from {self.origin}", exact=self.exact)

    def as_record(self) -> tuple[str, str, int, str, str, str, str]:
        s = self.spelling
        origin = self.origin if self.exact else "~" + self.origin  # "~": approximate
        return (self.name, self.expands, self.arity, s.prefix, s.suffix, s.family, origin)

    @classmethod
    def from_record(cls, record: tuple[str, str, int, str, str, str, str]) -> Summary:
        name, expands, arity, prefix, suffix, family, origin = record
        exact = not origin.startswith("~")
        return cls(name, expands, int(arity), Spelling(prefix=prefix, suffix=suffix, family=family),
                   origin.removeprefix("~"), exact)


def _rename_of(expands: str, arity: int) -> str | None:
    """`sin($0)` -> "sin": the summary is a plain rename of a canonical function."""
    m = re.match(r"^([A-Za-z_]\w*)\((.*)\)$", expands)
    if m is None or m.group(1) not in VOCABULARY:
        return None
    args = [a.strip() for a in m.group(2).split(",")] if m.group(2).strip() else []
    return m.group(1) if args == [f"${i}" for i in range(arity)] else None


def _balanced(inner: str) -> bool:
    depth = 0
    for ch in inner:
        depth += ch == "("
        depth -= ch == ")"
        if depth < 0:
            return False
    return depth == 0


# A definition that may be a wrapper: a `return` or a macro body that calls something trig-like
# (sin, Cos, ACOS, sqrt, …) or names π or a unit conversion. Files without one are not parsed for
# summaries (most files of a tree are never parsed at all, linter/prefilter.py).
# A `return` or `#define` line with a trig name (ending a word, so `btAcos`, `FMath::Sin` and
# `ImCos` but not `cost` or `distance`), a unit conversion or pi: the files worth parsing for
# summaries when no rule needs them (every other file costs a byte scan only). `\s` is any blank
# but a newline: a match stays on its line. The line must also hold one of `_LINE_HINT`'s stems
# (`M_PI_2` alone is not enough: `pi` must end a word there).
_LINE_HINT = re.compile(rb"(?i:sin|cos|tan|rad|deg|pi\b|3\.14159)")
_HINT_TAIL = (rb"[^;\n]*?(?:(?i:(?:a|arc)?(?:sin|cos|tan)(?:h|2|f|l|d|pi)?)\b|(?i:rad|deg)\w*[^\S\n]*\(|\bM_PI|"
              rb"(?i:\bpi\b)|3\.14159)")
_RETURN_HINT = re.compile(rb"return\b" + _HINT_TAIL)
_DEFINE_HINT = re.compile(rb"#[ \t]*define[ \t]+\w" + _HINT_TAIL)
_WORD_BYTES = frozenset(b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_")


def might_define(src: bytes) -> bool:
    """Whether the file may define a function or macro worth summarizing (cheap, on bytes): a
    `return` or `#define` line with a trig-like stem on it (`_LINE_HINT`), followed on the same
    statement by a trig name, a conversion or pi.

    Each scan is led by a literal (`return`, `#`): a scan led by the stems, case-insensitive,
    stopped at every `using`, `distance` and `gradient` of a file, and cost as much as parsing the
    files it let through. The name of a macro is matched
    by one word character, the rest of it by the line's scan: the same lines pass, without the
    backtracking of `\\w+` into a lazy scan."""
    for pattern, bounded in ((_RETURN_HINT, True), (_DEFINE_HINT, False)):
        pos = 0
        while True:
            hit = pattern.search(src, pos)
            if hit is None:
                break
            begin = hit.start()
            pos = begin + 1
            if bounded and begin > 0 and src[begin - 1] in _WORD_BYTES:
                continue
            start = src.rfind(b"\n", 0, begin) + 1
            end = src.find(b"\n", begin)
            if _LINE_HINT.search(src, start, end if end >= 0 else len(src)) is not None:
                return True
    return False


def summary_aliases(summaries: Iterable[Summary]) -> dict[bytes, frozenset[bytes]]:
    """Identifier -> the canonical names its meaning calls: for the prefilter, so that a file
    that only calls `my_acos` is parsed once the run knows what `my_acos` is."""
    out: dict[bytes, set[bytes]] = {}
    for s in summaries:
        names = {n.encode() for n in re.findall(r"([A-Za-z_]\w*)\s*\(", s.expands)}
        out.setdefault(s.name.split("::")[-1].encode(), set()).update(names)
    return {k: frozenset(v) for k, v in out.items()}


def summarize(ctx: "FileContext", path: str = "") -> list[Summary]:
    """The summaries of the functions and macros `ctx`'s file defines."""
    found: list[Summary] = []
    for node in nodes_of_types(ctx.tree.language, ctx.root,
                               frozenset({"function_definition", "preproc_function_def", "preproc_def"})):
        try:
            summary = _function(ctx, node, path) if node.type == "function_definition" else _macro(ctx, node, path)
        except RecursionError:  # nested too deeply to read: no summary, the rules still run
            summary = None
        if summary is None:
            continue
        found.append(summary)
        space = _namespaces(node) if node.type == "function_definition" and "::" not in summary.name else ""
        if space:
            # Callers outside the namespace qualify the name; callers inside it need not.
            found.append(Summary(space + summary.name, summary.expands, summary.arity, summary.spelling,
                                 summary.origin, summary.exact))
    return found


def merge(summaries: Iterable[Summary], known: Mapping[str, object] | None = None) -> dict[str, Summary]:
    """One summary per name; a name two files define differently is trusted for neither."""
    out: dict[str, Summary] = {}
    dropped: set[str] = set()
    for s in summaries:
        if s.name in dropped or (known is not None and s.name in known):
            continue
        other = out.get(s.name)
        if other is not None and (other.expands, other.arity) != (s.expands, s.arity):
            dropped.add(s.name)
            del out[s.name]
            continue
        out.setdefault(s.name, s)
    return out


# --- functions ------------------------------------------------------------------------------


def _function(ctx: "FileContext", node: Node, path: str) -> Summary | None:
    declarator = node.child_by_field_name("declarator")
    while declarator is not None and declarator.type != "function_declarator":
        declarator = declarator.child_by_field_name("declarator")
    if declarator is None:
        return None
    name_node = declarator.child_by_field_name("declarator")
    params_node = declarator.child_by_field_name("parameters")
    body = node.child_by_field_name("body")
    if name_node is None or params_node is None or body is None:
        return None
    name = _qualified_name(node, name_node)
    if name is None:
        return None  # a method that reads its object, an operator, a destructor: not summarized
    statements = [c for c in body.named_children if c.type != "comment"]
    if not statements or len(statements) > _MAX_STATEMENTS or statements[-1].type != "return_statement":
        return None
    params: list[str] = []
    types: dict[str, str] = {}
    for p in params_node.named_children:
        if p.type == "comment":
            continue
        if p.type != "parameter_declaration" or not _by_value(p):
            return None
        ident = p.child_by_field_name("declarator")
        while ident is not None and ident.type not in ("identifier",):
            ident = ident.child_by_field_name("declarator") or next(
                (c for c in ident.named_children if c.type == "identifier"), None)
        if ident is None:
            return None
        params.append(text(ident))
        type_node = p.child_by_field_name("type")
        types[text(ident)] = " ".join(text(p).split()[:-1]) if type_node is None else text(p)[: ident.start_byte - p.start_byte]
    reader = _Reader(ctx, params, types, template_parameters(node))
    expands = reader.body(statements)
    if expands is None or "$" not in expands or not (reader.spellings or re.search(r"\bpi\b", expands)):
        return None  # plain arithmetic says nothing about trigonometry
    return Summary(name, expands, len(params), reader.spellings[0] if reader.spellings else Spelling(),
                   f"{path}:{node.start_point[0] + 1}", exact=not reader.approximate)


def _namespaces(definition: Node) -> str:
    """`vcg::` for a definition inside `namespace vcg { … }` (nested ones joined)."""
    names: list[str] = []
    parent = definition.parent
    while parent is not None:
        if parent.type == "namespace_definition":
            name = parent.child_by_field_name("name")
            if name is not None:
                names.append("".join(text(name).split()))
        parent = parent.parent
    return "".join(f"{n}::" for n in reversed(names))


def _qualified_name(definition: Node, name_node: Node) -> str | None:
    """The name callers use: `my_acos`, `idMath::ACos` (defined out of its class, or a static
    member defined in it), `vcg::Angle` (in a namespace; callers may also leave it out)."""
    if name_node.type == "qualified_identifier":
        return "".join(text(name_node).split())
    if name_node.type != "identifier":
        return None
    parent = definition.parent
    while parent is not None and parent.type == "template_declaration":
        parent = parent.parent
    if parent is not None and parent.type == "field_declaration_list":
        if not any(c.type == "storage_class_specifier" and text(c) == "static" for c in definition.children):
            return None  # a member function that reads its object
        owner = parent.parent
        owner_name = owner.child_by_field_name("name") if owner is not None else None
        return f"{text(owner_name)}::{text(name_node)}" if owner_name is not None else None
    return text(name_node)


class _Reader:
    """Reads a function body into a canonical expression of its parameters: locals are
    followed by value as written, in order (no reaching definitions needed in a body this
    small), with two idioms of real wrappers: a clamp of a local by `if`s (`if (t > 1) t = 1;
    else if (t < -1) t = -1;`) and guard returns (`if (a <= -1) return PI;`), which are the clamp
    of an inverse trig when they return its values at ±1, and otherwise make the summary
    approximate (a fix through it is unsafe). What the vocabulary cannot say of the parameters
    (`p1 * p2` of a class with its own operator, `p.Norm()`) stays as the code's own text, an
    opaque fragment a fix may copy to the call site."""

    def __init__(self, ctx: "FileContext", params: list[str], types: dict[str, str] | None = None,
                 template_parameters: frozenset[str] = frozenset()) -> None:
        self.ctx = ctx
        self.params = params
        self.types = types or {}  # parameter -> its declared type
        self.template_parameters = template_parameters
        self.env: dict[str, str] = {}  # local -> canonical meaning
        self.source: dict[str, str] = {}  # local -> its value as code over @0, @1, …
        self.spellings: list[Spelling] = []
        self.approximate = False
        self.guards: list[tuple[str, str, float]] = []  # (operand meaning, operator, returned value)

    def body(self, statements: list[Node]) -> str | None:
        for statement in statements[:-1]:
            if statement.type == "declaration":
                if not self._declaration(statement):
                    return None
            elif statement.type == "expression_statement":
                if not self._assignment(statement):
                    return None
            elif statement.type == "if_statement":
                if not self._if(statement):
                    return None
            else:
                return None
        returned = next((c for c in statements[-1].named_children if c.type != "comment"), None)
        if returned is None:
            return None
        expands = self.canonical(returned, 0)
        if expands is None:
            return None
        return self._apply_guards(expands)

    # -- statements --------------------------------------------------------------------------

    def _declaration(self, statement: Node) -> bool:
        for declarator in statement.children_by_field_name("declarator"):
            if declarator.type != "init_declarator":
                return False
            name = declarator.child_by_field_name("declarator")
            value = declarator.child_by_field_name("value")
            if name is None or name.type != "identifier" or value is None:
                return False
            if value.type in ("argument_list", "initializer_list"):
                inner = [c for c in value.named_children if c.type != "comment"]
                if len(inner) != 1:
                    return False
                value = inner[0]
            if not self._bind(text(name), value):
                return False
        return True

    def _bind(self, name: str, value: Node) -> bool:
        meaning = self.canonical(value, 0)
        code = self.code(value)
        if meaning is None and code is None:
            return False
        self.env[name] = meaning if meaning is not None else _opaque(code, len(self.params))  # type: ignore[arg-type]
        if code is not None:
            self.source[name] = code
        else:
            self.source.pop(name, None)
        return True

    def _assignment(self, statement: Node) -> bool:
        expr = next((c for c in statement.named_children if c.type != "comment"), None)
        if expr is None or expr.type != "assignment_expression":
            return False
        left, right = expr.child_by_field_name("left"), expr.child_by_field_name("right")
        op = expr.child_by_field_name("operator")
        if left is None or right is None or op is None or op.type != "=" or left.type != "identifier" or \
                text(left) not in self.env:
            return False
        return self._bind(text(left), right)

    def _if(self, statement: Node) -> bool:
        """A clamp of a local by ifs, or a guard that returns a constant."""
        condition = statement.child_by_field_name("condition")
        then = statement.child_by_field_name("consequence")
        other = statement.child_by_field_name("alternative")
        test = _comparison(condition)
        if test is None or then is None:
            return False
        operand, op, bound = test
        body = _only_statement(then)
        if body is not None and body.type == "return_statement":
            value = next((c for c in body.named_children if c.type != "comment"), None)
            meaning = self.canonical(operand, 0)
            returned = self._constant(value) if value is not None else None
            if meaning is None or returned is None:
                return False
            self.guards.append((meaning, op, bound, returned))  # type: ignore[arg-type]
            return other is None or self._if_else(other)
        # `if (t > 1) t = 1;` / `if (t < -1) t = -1;`: one side of a range clamp of a local.
        if body is None or body.type != "expression_statement" or operand.type != "identifier" or \
                text(operand) not in self.env:
            return False
        assign = next((c for c in body.named_children if c.type != "comment"), None)
        if assign is None or assign.type != "assignment_expression":
            return False
        target, value = assign.child_by_field_name("left"), assign.child_by_field_name("right")
        if target is None or value is None or text(target) != text(operand) or self._constant(value) != bound:
            return False
        name = text(operand)
        side = self._clamp_sides.setdefault(name, set())
        if op in (">", ">=") and bound == 1.0:
            side.add("hi")
        elif op in ("<", "<=") and bound == -1.0:
            side.add("lo")
        else:
            return False
        if side == {"hi", "lo"}:
            self.env[name] = f"clamp({self.env[name]}, -1, 1)"
            self.source.pop(name, None)
        return other is None or self._if_else(other)

    @property
    def _clamp_sides(self) -> dict[str, set[str]]:
        if not hasattr(self, "_sides"):
            self._sides: dict[str, set[str]] = {}
        return self._sides

    def _if_else(self, other: Node) -> bool:
        body = other.named_children[-1] if other.type == "else_clause" and other.named_children else other
        return body.type == "if_statement" and self._if(body)

    def _constant(self, node: Node) -> float | None:
        value = number_value(node)
        if value is not None:
            return value
        from .constants import constant_of

        c = constant_of(self.ctx, node)
        return c.value if c is not None else None

    def _apply_guards(self, expands: str) -> str:
        """Guards that return acos's (asin's) own values at ±1 make the clamp; others are
        dropped, and the summary is approximate."""
        if not self.guards:
            return expands
        m = re.match(r"^(acos|asin)\((.*)\)$", expands)
        inner = m.group(2) if m is not None and _balanced(m.group(2)) else None
        ends = {"acos": {"lo": math.pi, "hi": 0.0}, "asin": {"lo": -math.pi / 2, "hi": math.pi / 2}}
        covered: set[str] = set()
        for operand, op, bound, returned in self.guards:  # type: ignore[misc]
            if inner is not None and _same_meaning(operand, inner):
                expected = ends[m.group(1)]  # type: ignore[union-attr]
                if op in ("<", "<=") and bound == -1.0 and math.isclose(returned, expected["lo"], rel_tol=1e-6):
                    covered.add("lo")
                    continue
                if op in (">", ">=") and bound == 1.0 and math.isclose(returned, expected["hi"], rel_tol=1e-6, abs_tol=1e-12):
                    covered.add("hi")
                    continue
            self.approximate = True
        if covered == {"lo", "hi"} and inner is not None and m is not None:
            return f"{m.group(1)}(clamp({inner}, -1, 1))"
        if covered:
            self.approximate = True
        return expands

    # -- expressions -------------------------------------------------------------------------

    def canonical(self, node: Node, depth: int) -> str | None:
        """`node` as a canonical expression over `$i` (the parameters), or None."""
        if depth > _MAX_DEPTH:
            return None
        node = strip_parens(node)
        kind = node.type
        value = number_value(node)
        if value is not None:
            return _number(value)
        if kind == "identifier":
            name = text(node)
            if name in self.params:
                return f"${self.params.index(name)}"
            if name in self.env:
                return self.env[name]
            return _pi_constant(self.ctx, node)
        if kind == "qualified_identifier":
            return _pi_constant(self.ctx, node)
        if kind == "binary_expression" and binary_operator(node) in ("+", "-", "*", "/"):
            dot = self._component_dot(node, depth)
            if dot is not None:
                return dot
            if any(self._object(operand) for operand in (node.child_by_field_name("left"),
                                                         node.child_by_field_name("right"))):
                return self._opaque_of(node)  # `p1 * p2` of a class: its own operator (a dot, maybe)
            a = self.canonical(node.child_by_field_name("left"), depth + 1)  # type: ignore[arg-type]
            b = self.canonical(node.child_by_field_name("right"), depth + 1)  # type: ignore[arg-type]
            if a is None or b is None:
                return self._opaque_of(node)
            return f"({a}) {binary_operator(node)} ({b})"
        if kind == "unary_expression" and binary_operator(node) in ("-", "+"):
            a = self.canonical(node.child_by_field_name("argument"), depth + 1)  # type: ignore[arg-type]
            if a is None:
                return self._opaque_of(node)
            return f"-({a})" if binary_operator(node) == "-" else a
        if kind == "cast_expression":
            return self.canonical(node.child_by_field_name("value"), depth + 1)  # type: ignore[arg-type]
        if kind == "call_expression":
            found = self._call(node, depth)
            return found if found is not None else self._opaque_of(node)
        if kind in ("field_expression", "subscript_expression"):
            return self._opaque_of(node)
        return None

    def _object(self, node: Node | None) -> bool:
        """Whether `node` is a parameter of a class type the engine cannot read arithmetic of
        (`Point3<T> const&`: its `*` is the class's own operator)."""
        node = strip_parens(node) if node is not None else None
        if node is None or node.type != "identifier" or text(node) not in self.params:
            return False
        type_text = self.types.get(text(node), "")
        plain = re.sub(r"\b(?:const|volatile|struct|class|typename)\b|[&*]", "", type_text).strip()
        if re.match(r"^(?:float|double|long double|half|int|unsigned|unsigned int|long|short|char|bool|"
                    r"[bdiu]?vec\d|[bdiu]?mat\d(?:x\d)?|(?:float|double|half|int|uint)\d(?:x\d)?|"
                    r"glm::[bdiu]?vec\d|glm::[di]?mat\d(?:x\d)?)$", plain):
            return False
        if plain in self.template_parameters or self.ctx.facts.typedef(plain) in ("float", "double"):
            return False
        from .knowledge import for_language

        known = for_language(self.ctx.dialect.name).types.get(plain)
        return not (known is not None and known.kind == "scalar")

    def _call(self, node: Node, depth: int) -> str | None:
        info = self.ctx.callee(node)
        fn = node.child_by_field_name("function")
        raw = text(fn).replace(" ", "") if fn is not None else ""
        if info.constructor and raw in ("float", "double", "half") and len(info.args) == 1 or \
                re.match(r"^static_cast<(?:float|double|longdouble)>$", raw.replace(" ", "")):
            return self.canonical(info.args[0], depth + 1) if info.args else None
        args = [self.canonical(a, depth + 1) for a in info.args]
        if any(a is None for a in args):
            return None
        if info.entry is not None:
            expands = info.entry.expands
            if info.entry.arity is not None and info.entry.arity > len(args):
                return None
            self.spellings.append(info.spelling)
            return re.sub(r"\$(\d+)", lambda m: f"({args[int(m.group(1))]})", expands)
        name = _VOCABULARY_ALIASES.get(info.name or "", info.name)
        if name is not None and name in VOCABULARY:
            self.spellings.append(info.spelling)
            out = _clamp_form(f"{name}({', '.join(a for a in args if a is not None)})")
            if name == "sqrt":
                m = re.match(r"^sqrt\(dot\((\$\d+), \1\)\)$", out)
                if m is not None:
                    return f"length({m.group(1)})"
            return out
        return None

    def _component_dot(self, node: Node, depth: int) -> str | None:
        """`a.x*b.x + a.y*b.y + a.z*b.z` (or `a[0]*b[0] + …`) of two parameters: dot(a, b)."""
        terms = _sum_terms(node)
        if len(terms) not in (2, 3, 4):
            return None
        bases: set[tuple[str, str]] = set()
        components: list[str] = []
        for term in terms:
            if term.type != "binary_expression" or binary_operator(term) != "*":
                return None
            left, right = term.child_by_field_name("left"), term.child_by_field_name("right")
            a, b = _component(left), _component(right)
            if a is None or b is None or a[1] != b[1]:
                return None
            bases.add((a[0], b[0]))
            components.append(a[1])
        if len(bases) != 1 or sorted(components) not in (["x", "y"], ["x", "y", "z"], ["w", "x", "y", "z"],
                                                          ["0", "1"], ["0", "1", "2"], ["0", "1", "2", "3"]):
            return None
        (left_base, right_base), = bases
        if left_base not in self.params or right_base not in self.params:
            return None
        self.spellings.append(Spelling())  # a dot product is worth knowing about
        return f"dot(${self.params.index(left_base)}, ${self.params.index(right_base)})"

    # -- opaque fragments --------------------------------------------------------------------

    def code(self, node: Node) -> str | None:
        """`node` as code over @0, @1, … (the parameters), locals replaced by their values:
        what a fix may write at a call site. None when it reads anything else but constants."""
        node = strip_parens(node)
        if node.type == "identifier":
            name = text(node)
            if name in self.params:
                return f"@{self.params.index(name)}"
            if name in self.source:
                value = self.source[name]
                simple = re.match(r"^[@\w.:\[\]]+(?:\([^()]*\))?$", value) is not None
                return value if simple else f"({value})"
            if re.match(r"^[A-Z][A-Z0-9_]*$", name) or _pi_constant(self.ctx, node) is not None:
                return name
            return None
        out: list[str] = []
        pos = node.start_byte
        stack: list[Node] = [node]
        identifiers = []
        while stack:
            n = stack.pop()
            if n.type == "identifier":
                parent = n.parent
                if parent is not None and parent.type == "call_expression" and \
                        (function := parent.child_by_field_name("function")) is not None and \
                        function.id == n.id:
                    return None  # a call of a function the caller may not see, or impure
                identifiers.append(n)
            elif n.type in ("assignment_expression", "update_expression", "lambda_expression", "comma_expression"):
                return None
            else:
                stack.extend(n.named_children)
        identifiers.sort(key=lambda n: n.start_byte)
        src = node.text or b""
        base = node.start_byte
        for ident in identifiers:
            piece = self.code(ident)
            if piece is None:
                return None
            out.append(src[pos - base:ident.start_byte - base].decode("utf-8", "surrogateescape"))
            out.append(piece)
            pos = ident.end_byte
        out.append(src[pos - base:].decode("utf-8", "surrogateescape"))
        code = " ".join("".join(out).split())
        if "@" not in code:
            return None
        return code

    def _opaque_of(self, node: Node) -> str | None:
        code = self.code(node)
        return _opaque(code, len(self.params)) if code is not None else None


# C's fmin/fmax keep their own canonical names in the engine; in a meaning they are min/max.
_VOCABULARY_ALIASES = {"fmin": "min", "fmax": "max"}
_MIN_MAX = re.compile(r"^min\(\(?max\((.*), \(?-1\)?\)\)?, \(?1\)?\)$|^max\(\(?min\((.*), \(?1\)?\)\)?, \(?-1\)?\)$")


def _clamp_form(expands: str) -> str:
    """`min(max(X, -1), 1)` and `max(min(X, 1), -1)` are clamp(X, -1, 1): one spelling of the
    range clamp, which the matcher knows (patterns._is_range_clamp)."""
    m = _MIN_MAX.match(expands.replace("(-(1))", "-1").replace("((1))", "1").replace("(1)", "1").replace("(-1)", "-1"))
    if m is not None:
        inner = m.group(1) or m.group(2)
        return f"clamp({inner}, -1, 1)"
    return expands


def _by_value(param: Node) -> bool:
    """A parameter the function cannot write through: by value, or a const reference."""
    raw = text(param)
    for child in param.children:
        if child.type in ("out", "inout") or (child.type == "type_qualifier" and text(child) in ("out", "inout")):
            return False
    declarator = param.child_by_field_name("declarator")
    if declarator is not None and declarator.type in ("pointer_declarator", "array_declarator"):
        return False
    if declarator is not None and declarator.type == "reference_declarator":
        return bool(re.search(r"\bconst\b", raw))
    return True


def _comparison(condition: Node | None) -> tuple[Node, str, float] | None:
    """`(t > 1)` -> (t, ">", 1.0); the constant on either side (the operator mirrored)."""
    if condition is None:
        return None
    node = strip_parens(condition.named_children[0] if condition.type == "condition_clause" and
                        condition.named_children else condition)
    if node.type != "binary_expression" or binary_operator(node) not in ("<", "<=", ">", ">=", "==", "!="):
        return None
    left, right = node.child_by_field_name("left"), node.child_by_field_name("right")
    if left is None or right is None:
        return None
    mirror = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "==", "!=": "!="}
    value = number_value(right)
    if value is not None:
        return left, binary_operator(node), value
    value = number_value(left)
    if value is not None:
        return right, mirror[binary_operator(node)], value
    return None


def _only_statement(node: Node) -> Node | None:
    """The one statement of a block (or the statement itself)."""
    if node.type == "compound_statement":
        inner = [c for c in node.named_children if c.type != "comment"]
        return inner[0] if len(inner) == 1 else None
    return node


def _opaque(code: str, arity: int) -> str:
    """An opaque fragment in a meaning: `__code("<code over @i>", $0, $1, …)`."""
    return f"__code({json.dumps(code)}{''.join(f', ${i}' for i in range(arity))})"


def _same_meaning(a: str, b: str) -> bool:
    return re.sub(r"[\s()]", "", a) == re.sub(r"[\s()]", "", b)


def _sum_terms(node: Node) -> list[Node]:
    """The terms of a sum, left to right, without recursion (a file may nest ten thousand)."""
    terms: list[Node] = []
    pending = [node]
    while pending:
        node = strip_parens(pending.pop())
        if node.type == "binary_expression" and binary_operator(node) == "+":
            left, right = node.child_by_field_name("left"), node.child_by_field_name("right")
            if left is not None and right is not None:
                pending += [right, left]
                continue
        terms.append(node)
    return terms


def _component(node: Node | None) -> tuple[str, str] | None:
    """`a.x` -> ("a", "x"); `a[0]` -> ("a", "0"); `a.v[0]` -> ("a", "0")."""
    if node is None:
        return None
    node = strip_parens(node)
    if node.type == "field_expression":
        base, field = node.child_by_field_name("argument"), node.child_by_field_name("field")
        if base is not None and field is not None and strip_parens(base).type == "identifier" and \
                text(field) in ("x", "y", "z", "w"):
            return text(strip_parens(base)), text(field)
        return None
    if node.type == "subscript_expression":
        base = node.child_by_field_name("argument")
        index = node.child_by_field_name("indices") or node.child_by_field_name("index")
        raw = text(index).strip("[] \t") if index is not None else ""
        if base is None or not raw.isdigit():
            return None
        base = strip_parens(base)
        if base.type == "identifier":
            return text(base), raw
        if base.type == "field_expression":  # `p._v[0]`: the array member of the vector
            inner = base.child_by_field_name("argument")
            if inner is not None and strip_parens(inner).type == "identifier":
                return text(strip_parens(inner)), raw
    return None


def _pi_constant(ctx: "FileContext", node: Node) -> str | None:
    from .constants import constant_of

    c = constant_of(ctx, node)
    if c is None:
        return None
    if c.pi is not None:
        return _number_of_pi(c.pi)
    if c.rational is not None:
        return _number(float(c.rational))
    return None


def _number_of_pi(multiple: Fraction) -> str:
    if multiple == 1:
        return "pi"
    if multiple.denominator == 1:
        return f"{multiple.numerator} * pi"
    if multiple.numerator == 1:
        return f"pi / {multiple.denominator}"
    return f"{multiple.numerator} * pi / {multiple.denominator}"


def _number(value: float) -> str:
    if value.is_integer():
        return str(int(value))
    return repr(value)


# --- macros ---------------------------------------------------------------------------------


def _macro(ctx: "FileContext", node: Node, path: str) -> Summary | None:
    """`#define COS cosf` (an alias) and `#define DEG2RAD(x) ((x) * M_PI / 180.0)`."""
    name_node = node.child_by_field_name("name")
    value = node.child_by_field_name("value")
    if name_node is None or value is None:
        return None
    name = text(name_node)
    body = re.sub(r"//.*$|/\*.*?\*/", "", text(value), flags=re.S).strip()
    expands: str | None
    if node.type == "preproc_def":
        # An alias of a function: `#define COS cosf`, `#define ACOS std::acos`.
        if not re.match(r"^[A-Za-z_][\w:]*$", body):
            return _constant_macro(ctx, name, body, f"{path}:{node.start_point[0] + 1}")
        from .syntax import canonical_name

        canonical, _, spelling = canonical_name(body, 1, ctx.dialect)
        if canonical is None or canonical not in VOCABULARY:
            return _constant_macro(ctx, name, body, f"{path}:{node.start_point[0] + 1}")
        arity = 2 if canonical in ("atan2", "hypot", "pow", "min", "max", "dot", "cross", "fmod", "copysign") else 1
        if canonical == "clamp" or canonical == "fma":
            arity = 3
        expands = f"{canonical}({', '.join(f'${i}' for i in range(arity))})"
        return Summary(name, expands, arity, spelling, f"{path}:{node.start_point[0] + 1}")
    params_node = node.child_by_field_name("parameters")
    if params_node is None:
        return None
    params = [text(p) for p in params_node.named_children if p.type == "identifier"]
    if not params or len(params) != len([p for p in params_node.named_children if p.type != "comment"]):
        return None  # variadic or odd parameters
    expression = _parse_body(ctx, body)
    if expression is None:
        return None
    spellings: list[Spelling] = []
    expands = _canonical_foreign(ctx, expression, params, spellings, 0)
    if expands is None or "$" not in expands or not (spellings or re.search(r"\bpi\b", expands)):
        return None  # plain arithmetic (`SQR(x)`) says nothing about trigonometry
    return Summary(name, expands, len(params), spellings[0] if spellings else Spelling(),
                   f"{path}:{node.start_point[0] + 1}")


def _constant_macro(ctx: "FileContext", name: str, body: str, origin: str) -> Summary | None:
    """`#define M_HALFPI M_PI_2`, `#define TWO_PI (2 * M_PI)`: a name of a rational multiple of
    π, as a summary of arity 0 (`pi / 2`) that the constant evaluator reads in the run's other
    files (linter/constants.py). A plain number says nothing about π and is left out."""
    expression = _parse_body(ctx, body)
    if expression is None:
        return None
    expands = _canonical_foreign(ctx, expression, [], [], 0)
    if expands is None or "$" in expands or not re.search(r"\bpi\b", expands):
        return None
    from .knowledge import parse_pi_value

    try:
        pi, _ = parse_pi_value(expands)
    except ValueError:
        return None
    if pi is None or pi == 0:
        return None
    return Summary(name, _number_of_pi(pi), 0, Spelling(), origin)


def _parse_body(ctx: "FileContext", body: str) -> Node | None:
    from tree_sitter import Parser

    tree = Parser(ctx.tree.language).parse(f"void __notrig_macro(void) {{ ({body}); }}".encode("utf-8", "surrogateescape"))
    if tree.root_node.has_error:
        return None
    for node in iter_descendants(tree.root_node):
        if node.type == "expression_statement" and node.named_children:
            return strip_parens(node.named_children[0])
    return None


def _canonical_foreign(ctx: "FileContext", node: Node, params: list[str], spellings: list[Spelling],
                       depth: int) -> str | None:
    """`_canonical` for a macro body (nodes of another tree: names are not looked up in the file)."""
    from .syntax import callee as resolve

    if depth > _MAX_DEPTH:
        return None
    node = strip_parens(node)
    value = number_value(node)
    if value is not None:
        return _number(value)
    kind = node.type
    if kind == "identifier":
        name = text(node)
        if name in params:
            return f"${params.index(name)}"
        from .knowledge import for_language

        known = for_language(ctx.dialect.name).constants.get(name)
        if known is not None and known.pi is not None:
            return _number_of_pi(known.pi)
        macro = ctx.facts.macro(name)
        if macro is not None:
            return _canonical_foreign(ctx, macro, [], spellings, depth + 1)
        return None
    if kind == "binary_expression" and binary_operator(node) in ("+", "-", "*", "/"):
        a = _canonical_foreign(ctx, node.child_by_field_name("left"), params, spellings, depth + 1)  # type: ignore[arg-type]
        b = _canonical_foreign(ctx, node.child_by_field_name("right"), params, spellings, depth + 1)  # type: ignore[arg-type]
        return None if a is None or b is None else f"({a}) {binary_operator(node)} ({b})"
    if kind == "unary_expression" and binary_operator(node) == "-":
        a = _canonical_foreign(ctx, node.child_by_field_name("argument"), params, spellings, depth + 1)  # type: ignore[arg-type]
        return None if a is None else f"-({a})"
    if kind == "cast_expression":
        return _canonical_foreign(ctx, node.child_by_field_name("value"), params, spellings, depth + 1)  # type: ignore[arg-type]
    if kind == "call_expression":
        info = resolve(node, ctx.dialect)
        args = [_canonical_foreign(ctx, a, params, spellings, depth + 1) for a in info.args]
        if any(a is None for a in args):
            return None
        if info.entry is not None:
            spellings.append(info.spelling)
            return re.sub(r"\$(\d+)", lambda m: f"({args[int(m.group(1))]})", info.entry.expands)
        if info.name is not None and info.name in VOCABULARY:
            spellings.append(info.spelling)
            return f"{info.name}({', '.join(a for a in args if a is not None)})"
    return None


def from_configuration(value: object) -> dict[str, str]:
    """The `functions` option: {"name": "canonical expression over $0, $1, …"}, checked."""
    if not isinstance(value, dict):
        raise ValueError('must be a table of name = "canonical expression", e.g. {"my_sin" = "sin($0)"}')
    out: dict[str, str] = {}
    for name, expands in value.items():
        if not isinstance(name, str) or not re.match(r"^[A-Za-z_][\w:]*$", name):
            raise ValueError(f"{name!r} is not a function name")
        if not isinstance(expands, str):
            raise ValueError(f"{name}: the meaning must be a string such as \"sin($0)\"")
        problem = expansion_problem(expands)
        if problem:
            raise ValueError(f"{name}: {problem}")
        out[name] = expands
    return out


def expansion_problem(expands: str) -> str:
    from .patterns import PatternError, compile_expression

    for called in re.findall(r"([A-Za-z_]\w*)\s*\(", expands):
        if called not in VOCABULARY:
            return f"{called!r} is not a canonical function (sin, acos, sqrt, dot, … — see linter/knowledge/SCHEMA.md)"
    for word in re.findall(r"(?<![\w$])([A-Za-z_]\w*)\b(?!\s*\()", expands):
        if word != "pi":
            return f"{word!r}: only $0, $1, …, numbers and pi may appear"
    if "$" not in expands:
        return "the meaning reads none of the arguments ($0, $1, …)"
    try:
        compile_expression(expands)
    except PatternError:
        return f"{expands!r} does not parse"
    return ""


class FunctionsOption(tuple):
    """The `functions` key: the project's own functions named in the configuration,
    `functions = {"my_sin" = "sin($0)", "safe_acos" = "acos(clamp($0, -1, 1))"}` (hashable:
    sorted (name, meaning) pairs)."""

    @classmethod
    def from_config(cls, value: object) -> FunctionsOption:
        return cls(sorted(from_configuration(value).items()))


def configured(functions: Mapping[str, str] | Iterable[tuple[str, str]]) -> list[Summary]:
    pairs = functions.items() if isinstance(functions, Mapping) else functions
    out = []
    for name, expands in pairs:
        found = [int(n) for n in re.findall(r"\$(\d+)", expands)]
        out.append(Summary(name, expands, max(found) + 1 if found else 0, Spelling(), "configuration"))
    return out


__all__ = ["FunctionsOption", "Summary", "configured", "expansion_problem", "from_configuration", "merge", "summarize"]

