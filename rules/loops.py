"""NT401: sin/cos of a phase that advances by a fixed step each time round a loop.

The loop analysis: a phase is affine in an induction variable of the loop (the `for`
counter, or a variable the body advances once per iteration by a loop-invariant step), seen
through locals assigned once per iteration; everything else it reads is loop-invariant. Then
(sin, cos) of the next iteration is (sin, cos) of this one rotated by the fixed step, which
costs four multiplications instead of two transcendental calls.

The drift figures in the messages come from rules/studies/loops.json (bench/loops.py, which
measures the fix as notrig writes it): nothing here is a hand-copied number.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import ClassVar, cast

from notrig.linter.dataflow import FunctionFacts, Loop, SeenThrough, Variable, lvalue_base
from notrig.linter.fixes import (
    Applicability,
    DeadDeclaration,
    Edit,
    dead_definitions,
    Fix,
    whole_lines,
    declaration_removal,
)
from notrig.linter.edits import append_to_block, fresh_names, indent_at
from notrig.linter.knowledge import Function
from notrig.linter.rule import FileContext, Finding, Rule
from notrig.linter.syntax import (
    PURE,
    VALUE_TYPE,
    nodes_of_types,
    binary_operator,
    callee,
    is_pure,
    iter_descendants,
    number_value,
    precedence,
    spell,
    strip_parens,
    template_parameters,
    text,
)
from tree_sitter import Node

from .measurements import studies_of

CODE = "NT401"
_REASON = ("an accumulated error in a loop: the rotated (sin, cos) drifts from the exact values "
           "with every step; re-seeding from sin/cos every K iterations bounds the drift")
_INT_TYPE = re.compile(r"\b(?:int|unsigned|signed|long|short|char|uint|u?int\d+_t|size_t|ptrdiff_t)\b")
_FLOAT_CAST = re.compile(r"^(?:float|double|long double|half)$")
_DOUBLE_NAMES = re.compile(r"^M_\w+$")  # <math.h>'s constants are double
# Integer types narrow enough for a loop counter to wrap around: their ranges ("char" may be
# either signed or not: what both share).
_NARROW: dict[str, tuple[int, int]] = {
    "char": (0, 127), "signed char": (-128, 127), "unsigned char": (0, 255), "int8_t": (-128, 127), "uint8_t": (0, 255),
    "std::int8_t": (-128, 127), "std::uint8_t": (0, 255), "short": (-32768, 32767), "short int": (-32768, 32767),
    "signed short": (-32768, 32767), "unsigned short": (0, 65535), "unsigned short int": (0, 65535),
    "int16_t": (-32768, 32767), "uint16_t": (0, 65535), "std::int16_t": (-32768, 32767), "std::uint16_t": (0, 65535),
    "int_least8_t": (-128, 127), "uint_least8_t": (0, 255), "int_least16_t": (-32768, 32767),
    "uint_least16_t": (0, 65535), "min16int": (-32768, 32767), "min16uint": (0, 65535),
}
# Swizzles of several components (a vector-valued phase).
_SWIZZLE = re.compile(r"^(?:[xyzw]{2,4}|[rgba]{2,4}|[stpq]{2,4})$")


# --- the measured drift (rules/studies/loops.json) --------------------------------------


def drift_study() -> dict:
    """The `data` of the drift study: {"drift": {"float": {"64": eps, ...}, "double": ...},
    "reseed": {"float": {"16": {"64": eps, ...}, ...}, ...}}; {} when not measured yet."""
    for study in studies_of(CODE):
        if "drift" in study.get("data", {}):
            return study["data"]
    return {}


def drift_for(iterations: int, precision: str) -> tuple[int, float] | None:
    """(N, eps): the measured worst drift without re-seeding for the smallest measured loop
    length N >= `iterations` (drift grows with the length, so that bounds it); None when
    the loop is longer than anything measured."""
    table = drift_study().get("drift", {}).get(precision, {})
    worst = 0.0
    for n in sorted(int(n) for n in table):
        worst = max(worst, float(table[str(n)]))  # not quite monotonic: keep the worst so far
        if n >= iterations:
            return n, worst
    return None


def reseeded_drift(every: int, precision: str) -> tuple[int, float] | None:
    """(K', eps): the worst drift over every measured length when re-seeding every K' >= K
    iterations (the smallest measured one), None when no such K' was measured."""
    table = drift_study().get("reseed", {}).get(precision, {})
    for k in sorted(int(k) for k in table):
        if k >= every:
            return k, max(float(v) for v in table[str(k)].values())
    return None


def _eps(value: float) -> str:
    return f"{value:.2g}" if value < 10 else f"{value:.0f}"


# --- affine phases ------------------------------------------------------------------------


@dataclass(frozen=True)
class Induction:
    """A variable that advances by a loop-invariant `delta` once per iteration."""

    variable: Variable
    delta: str  # the advance per iteration, as code: "1", "-1", "dt", "-(dt)"
    in_update: bool  # the `for` counter (advanced after the body) or a body statement
    position: int  # byte offset of the advancing statement in the body (in_update: end of body)
    start: Node | None = None  # the `for` counter's initial value
    delta_value: float | None = None
    # Calls that receive it without a signature in view, taken to leave it unchanged.
    assumed: tuple[tuple[Node, Variable], ...] = ()


@dataclass(frozen=True)
class Affine:
    """coef * var + offset; var None means loop-invariant (coef is then None). Texts are code,
    None meaning zero."""

    var: Variable | None
    coef: str | None
    offset: str | None
    # The literal 1 of the floating type the coefficient computes in, when its text may be an
    # integer expression (`1` for `(float)i`, `n` for `(float)i * n`): a division of it by an
    # integer must not become an integer division (`(1 / n) * 2 * pi`). None: the text is fine.
    one: str | None = None


_ATOM = re.compile(r"^(?:-?[\d.]+[fFlL]?|[\w.:]+|[\w:]+\([^()]*\)|\([^()]*\))$")


_NUMBER_MACRO = re.compile(rb"^[ \t]*#[ \t]*define[ \t]+([A-Za-z_]\w*)[ \t]+\(?[ \t]*([-+]?(?:0[xX][0-9a-fA-F]+|[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)[uUlLfF]*)[ \t]*\)?[ \t]*(?://[^\n]*|/\*.*?\*/)?[ \t]*$",
                           re.MULTILINE)


def macro_number(ctx: FileContext, name: str) -> float | None:
    """The value of an object-like macro of the file that is one number (`#define N 4`,
    `#define STEPS (16u)`); None for any other macro, or one defined twice (an #if/#else)."""

    def scan() -> dict[str, float | None]:
        found: dict[str, float | None] = {}
        for m in _NUMBER_MACRO.finditer(ctx.src):
            key = m.group(1).decode()
            raw = m.group(2).decode().rstrip("uUlLfF")
            try:
                value = float(int(raw, 16)) if raw.lower().lstrip("+-").startswith("0x") else float(raw)
            except ValueError:
                value = None
            found[key] = value if key not in found else None
        for m in re.finditer(rb"^[ \t]*#[ \t]*(?:define|undef)[ \t]+([A-Za-z_]\w*)", ctx.src, re.MULTILINE):
            key = m.group(1).decode()
            if key in found and ctx.src.count(m.group(0)) > 1:
                found[key] = None
        return found

    return ctx.shared("loops.macro_numbers", scan).get(name)


def float_typedefs(ctx: FileContext) -> dict[str, str]:
    """The file's typedefs and aliases of floating types (`typedef float Float;`,
    `using real = double;`, chains of them), name -> the floating type."""

    def scan() -> dict[str, str]:
        pairs: list[tuple[str, str]] = []
        for node in nodes_of_types(ctx.tree.language, ctx.root, frozenset({"type_definition", "alias_declaration"})):
            if node.type == "type_definition":
                base = node.child_by_field_name("type")
                for declarator in node.children_by_field_name("declarator"):
                    if base is not None and declarator.type in ("type_identifier", "identifier"):
                        pairs.append((text(declarator), " ".join(text(base).split())))
            else:
                name, base = node.child_by_field_name("name"), node.child_by_field_name("type")
                if name is not None and base is not None:
                    pairs.append((text(name), " ".join(text(base).split())))
        found: dict[str, str] = {}
        for _ in range(4):  # `typedef float real; typedef real Float;`
            for alias, aliased in pairs:
                target = aliased if _FLOAT_CAST.match(aliased) else found.get(aliased)
                if target is not None:
                    found.setdefault(alias, target)
        return found

    return ctx.shared("loops.float_typedefs", scan)


def dependent_typedefs(ctx: FileContext) -> frozenset[str]:
    """The file's typedefs and aliases of a dependent type (`typedef typename Derived::Scalar
    Scalar;`, `using Real = typename T::value_type;`): generic code's name for its scalar."""

    def scan() -> frozenset[str]:
        found: set[str] = set()
        for node in nodes_of_types(ctx.tree.language, ctx.root, frozenset({"type_definition", "alias_declaration"})):
            base = node.child_by_field_name("type")
            if base is None or base.type != "dependent_type" and not (base.type == "type_descriptor" and base.named_children
                                                                     and base.named_children[0].type == "dependent_type"):
                continue
            names = node.children_by_field_name("declarator") if node.type == "type_definition" else \
                [n for n in (node.child_by_field_name("name"),) if n is not None]
            found.update(text(n) for n in names if n.type in ("type_identifier", "identifier"))
        return frozenset(found)

    return ctx.shared("loops.dependent_typedefs", scan)


_SCALE_TEXT = re.compile(r"(?:\d+\.?\d*(?:[eE][-+]?\d+)?|\.\d+|pi|[*/()])*")


def linear_meaning(expands: str) -> bool:
    """Whether a meaning over one argument is that argument scaled by a constant: `$0`,
    `$0 * pi / 180`, `radians($0)` (a unit conversion, an angle type's constructor). Applied
    to the parts of an affine phase, it keeps the phase affine: f(a*i + b) = f(a)*i + f(b)."""
    e = expands.replace(" ", "")
    e = re.sub(r"\bradians\(", "(pi/180)*(", e)
    e = re.sub(r"\bdegrees\(", "(180/pi)*(", e)
    if e.count("$0") != 1 or _SCALE_TEXT.fullmatch(e.replace("$0", "")) is None:
        return False
    try:  # only digits, pi and * / ( ) are left: evaluate it at a few points
        values = [eval(e.replace("$0", f"({x})").replace("pi", repr(math.pi)), {"__builtins__": {}}) for x in (1.0, 2.0, -3.0)]
    except (SyntaxError, ZeroDivisionError, TypeError):
        return False
    return values[0] != 0 and all(math.isclose(v, x * values[0]) for v, x in zip(values, (1.0, 2.0, -3.0)))


def _led_meaning(expands: str) -> str | None:
    """`sin` or `cos` when a meaning is sin/cos of its argument scaled by a constant
    (`cos($0 * pi / 180)`: a wrapper taking degrees), else None."""
    m = re.fullmatch(r"\s*(sin|cos)\s*\((.*)\)\s*", expands)
    return m.group(1) if m is not None and linear_meaning(m.group(2)) else None


def _paren(code: str) -> str:
    return code if _ATOM.match(code) else f"({code})"


def _mul(a: str | None, b: str) -> str | None:
    if a is None:
        return None
    return b if a == "1" else f"{_paren(a)} * {_paren(b)}"


def _premul(factor: str, a: str | None) -> str | None:
    if a is None:
        return None
    return factor if a == "1" else f"{factor} * {_paren(a)}"


def _floating(code: str, one: str) -> str:
    """`code` (an integer expression) computed in the floating type whose 1 is `one`: `2` with
    `1.0f` is `2.0f`, anything else `1.0f * (code)`."""
    if re.fullmatch(r"\d+", code):
        return code + one[1:]
    return one if code == "1" else f"{one} * {_paren(code)}"


def _cast(affine: Affine | None, convert, one: str | None) -> Affine | None:
    """`affine` under a conversion to floating point: the parts are converted (integer parts
    still compute in floating point); a coefficient of 1 stays `1`, remembering `one`."""
    if affine is None or affine.var is None:
        return affine
    coef = affine.coef if affine.coef in (None, "1") else convert(affine.coef)
    offset = None if affine.offset is None else convert(affine.offset)
    return Affine(affine.var, coef, offset, one if coef == "1" else None)


def _div(a: str | None, b: str, one: str | None = None) -> str | None:
    """a / b; with `one`, a's text may be an integer expression that must divide in floating point."""
    if a is None:
        return None
    if one is not None:
        a = _floating(a, one)
    return f"{_paren(a)} / {_paren(b)}"


def _add(a: str | None, b: str | None, op: str) -> str | None:
    if b is None:
        return a
    if a is None:
        return b if op == "+" else f"-{_paren(b)}"
    return f"{a} {op} {_paren(b) if op == '-' else b}"


def _neg(a: str | None) -> str | None:
    return None if a is None else f"-{_paren(a)}"


class _Analysis:
    """One loop of one function: its induction variables and the phases affine in them."""

    def __init__(self, ctx: FileContext, facts: FunctionFacts, loop: Loop) -> None:
        self.ctx = ctx
        self.facts = facts
        self.loop = loop
        self.inductions: dict[int, Induction] = {}  # keyed by id(Variable)
        self._find_inductions()

    # -- induction variables -------------------------------------------------------------

    def _writes_in(self, var: Variable, region: Node, skip: tuple[Node | None, ...] = (),
                   assumed: list[tuple[Node, Variable]] | None = None) -> int:
        """How many times `var` is written in `region` outside `skip`; with `assumed`, a call
        that receives it without a signature in view (`obj.set(j, v)`) is taken to leave it
        unchanged, and noted there."""
        count = 0
        for node, v in self.facts.write_sites:
            if v is not var or not (region.start_byte <= node.start_byte < region.end_byte):
                continue
            if any(s is not None and s.start_byte <= node.start_byte < s.end_byte for s in skip):
                continue
            if assumed is not None:
                call = self.facts.unseen_writer(node)
                if call is not None:
                    assumed.append((call, var))
                    continue
            count += 1
        return count

    def _advance(self, expr: Node) -> tuple[Node, str, float | None] | None:
        """`v++`, `--v`, `v += s`, `v -= s`, `v = v + s`: (the identifier, delta, its value)."""
        expr = strip_parens(expr)
        if expr.type == "update_expression":
            arg = expr.child_by_field_name("argument")
            operator = expr.child_by_field_name("operator")
            op = text(operator) if operator is not None else ""
            if arg is None or arg.type != "identifier" or op not in ("++", "--"):
                return None
            return (arg, "1", 1.0) if "++" in op else (arg, "-1", -1.0)
        if expr.type != "assignment_expression":
            return None
        left, right = expr.child_by_field_name("left"), expr.child_by_field_name("right")
        operator = expr.child_by_field_name("operator")
        assert operator is not None  # an assignment_expression always has its operator (the grammar requires it)
        op = text(operator)
        if left is None or right is None or left.type != "identifier":
            return None
        if op in ("+=", "-="):
            step: Node | None = right
        elif op == "=":
            right = strip_parens(right)
            if right.type != "binary_expression" or binary_operator(right) not in ("+", "-"):
                return None
            first = right.child_by_field_name("left")
            if first is None or strip_parens(first).type != "identifier" or text(strip_parens(first)) != text(left):
                return None
            op = binary_operator(right) + "="
            step = right.child_by_field_name("right")
        else:
            return None
        if step is None or not self.facts.invariant_in(step, self.loop.node):
            return None
        value = number_value(step)
        if op == "-=":
            return left, f"-{_paren(text(step))}", -value if value is not None else None
        return left, text(step), value

    def _find_inductions(self) -> None:
        loop, body = self.loop, self.loop.body
        if body is None:
            return
        if loop.node.type == "for_statement":
            update = loop.node.child_by_field_name("update")
            init = loop.node.child_by_field_name("initializer")
            # `++i, a += da`: each part of a comma expression advances its own variable.
            for part in _comma_parts(update) if update is not None else []:
                found = self._advance(part)
                if found is None:
                    continue
                ident, delta, value = found
                var = self.facts.resolve(ident)
                if var is None or id(var) in self.inductions or self._writes_in(var, cast(Node, update)) != 1:
                    continue
                assumed: list[tuple[Node, Variable]] = []
                if self._writes_in(var, loop.node, (init, update), assumed) == 0:
                    start = loop.start if loop.counter == var.name else None
                    if start is None and init is not None and init.start_byte <= var.node.start_byte < init.end_byte:
                        start = var.value  # `for (int i = 0, a = 0; ...; ++i, a += da)`
                        if start is None:
                            continue
                    self.inductions[id(var)] = Induction(var, delta, True, body.end_byte, start, value, tuple(assumed))
        if body.type != "compound_statement":
            return
        for stmt in body.named_children:
            if stmt.type != "expression_statement" or not stmt.named_children:
                continue
            found = self._advance(stmt.named_children[0])
            if found is None:
                continue
            ident, delta, value = found
            var = self.facts.resolve(ident) or self.facts.file.globals.get(text(ident))
            if var is None or id(var) in self.inductions:
                continue
            init = loop.node.child_by_field_name("initializer") if loop.node.type == "for_statement" else None
            start = None
            if init is not None and init.start_byte <= var.node.start_byte < init.end_byte:
                # `for (float a = 0; a < end;) { a += da; ... }`: declared by the loop, advanced
                # by the body; its start is the initializer's value.
                start = var.value
                if start is None:
                    continue
            elif loop.node.start_byte <= var.node.start_byte < loop.node.end_byte:
                continue
            noted: list[tuple[Node, Variable]] = []
            if self._writes_in(var, loop.node, (init,) if start is not None else (), noted) == 1:
                self.inductions[id(var)] = Induction(var, delta, False, stmt.start_byte, start, value, tuple(noted))

    # -- affine expressions --------------------------------------------------------------

    def _inside(self, var: Variable) -> bool:
        return self.loop.node.start_byte <= var.node.start_byte < self.loop.node.end_byte

    def affine(self, node: Node) -> Affine | None:
        node = strip_parens(node)
        kind = node.type
        if kind == "identifier":
            var = self.facts.resolve(node) or self.facts.file.globals.get(text(node))
            if var is None:
                return Affine(None, None, text(node))
            if id(var) in self.inductions:
                return Affine(var, "1", None, self.one_of(var.type_text))
            if self._inside(var) or self.facts.written_within(var, self.loop.node):
                value = self.see_local(node)
                return self.affine(value) if value is not None else None
            return Affine(None, None, text(node))
        if kind == "number_literal":
            return Affine(None, None, text(node))
        if kind == "unary_expression" and binary_operator(node) in ("-", "+"):
            argument = node.child_by_field_name("argument")
            assert argument is not None  # a unary_expression always has its argument (the grammar requires it)
            inner = self.affine(argument)
            if inner is None or binary_operator(node) == "+":
                return inner
            return Affine(inner.var, _neg(inner.coef), _neg(inner.offset))
        if kind == "cast_expression":
            type_node = node.child_by_field_name("type")
            kind_text = " ".join(text(type_node).split()) if type_node else ""
            floating = self.floating_type(kind_text)
            if floating is None:
                return self._invariant(node)
            value = node.child_by_field_name("value")
            assert value is not None  # a cast_expression always has its value (the grammar requires it)
            inner = self.affine(value)
            if inner is not None and inner.var is None:
                return Affine(None, None, self.render(node))
            return _cast(inner, lambda c: f"({kind_text}){_paren(c)}", self.one_of(floating))
        if kind == "call_expression":
            info = callee(node, self.ctx.dialect)
            function_node = node.child_by_field_name("function")
            assert function_node is not None  # a call_expression always has its function (the grammar requires it)
            function = " ".join(text(function_node).split())
            static = re.match(r"^static_cast\s*<\s*(.+?)\s*>$", function)
            target = static.group(1) if static else info.raw
            floating = self.floating_type(target)
            one = self.one_of(floating) if floating is not None else None
            if floating is None and len(info.args) == 1 and self.generic_scalar(target, node):
                floating, one = target, f"{target}(1)"  # `T(j)`: generic code's scalar type
            if len(info.args) == 1 and floating is not None:
                # The conversion stays on the parts, so integer parts still compute in floating point.
                inner = self.affine(info.args[0])
                if inner is not None and inner.var is None:
                    return Affine(None, None, self.render(node))
                return _cast(inner, lambda c: f"{function}({c})", one)
            if self._linear_call(node):
                # `DEG2RAD(i * 20)`, `Radian(i * step)`: a constant scale, kept on the parts.
                known = self.ctx.callee(node)
                inner = self.affine(known.args[0])
                if inner is None or inner.var is None:
                    return inner if inner is None else Affine(None, None, self.render(node))
                return Affine(inner.var, None if inner.coef is None else f"{function}({inner.coef})",
                              None if inner.offset is None else f"{function}({inner.offset})")
            return self._invariant(node)
        if kind == "binary_expression":
            return self._binary(node)
        return self._invariant(node)

    def see_local(self, ident: Node) -> Node | None:
        """The initializer of a local declared inside the loop (so assigned once per
        iteration), when it still holds at `ident`: never written, pure, and nothing it reads
        is written between the declaration and the use (an induction variable advanced by
        the `for` update is not)."""
        var = self.facts.resolve(ident)
        if var is not None and not self._inside(var) and id(var) not in self.inductions:
            return self._see_assigned(ident, var)
        if var is None or not self._inside(var) or var.kind != "local" or var.value is None:
            return None
        if var.written or var.is_static or not self.is_pure(var.value):
            return None
        if var.value.start_byte <= ident.start_byte < var.value.end_byte:
            return None
        for sub in iter_descendants(var.value):
            if sub.type != "identifier":
                continue
            read = self.facts.resolve(sub)
            if read is None:
                continue
            if self.facts._resolve_at(text(sub), ident.start_byte) is not read:
                return None  # shadowed at the use
            for node, v in self.facts.write_sites:
                if v is read and var.node.start_byte <= node.start_byte < ident.start_byte:
                    return None
        return var.value

    def _see_assigned(self, ident: Node, var: Variable) -> Node | None:
        """For a variable declared before the loop: the value of `v = value;`, a statement of the
        loop's body ahead of `ident` (so it runs every iteration before the read), when it is
        the one definition reaching `ident` and what it reads still holds there."""
        body = self.loop.body
        if body is None or not self.facts.written_within(var, self.loop.node):
            return None
        seen = self.facts.see_through(ident)
        if seen is None or seen.unstable or len(seen.definitions) != 1:
            return None
        statement = seen.assignment
        if statement is None or statement.parent is None or statement.parent.id != body.id or \
                statement.end_byte > ident.start_byte or not self.is_pure(seen.value):
            return None
        return seen.value

    def assigned(self, ident: Node) -> SeenThrough | None:
        """What `_see_assigned` looked through, for the fix to remove the assignment it frees."""
        var = self.facts.resolve(ident)
        if var is None or self._inside(var) or id(var) in self.inductions or self._see_assigned(ident, var) is None:
            return None
        return self.facts.see_through(ident)

    def _invariant(self, node: Node) -> Affine | None:
        if self.facts.invariant_in(node, self.loop.node):
            return Affine(None, None, self.render(node))
        return None

    def _binary(self, node: Node) -> Affine | None:
        op = binary_operator(node)
        left_node, right_node = node.child_by_field_name("left"), node.child_by_field_name("right")
        if left_node is None or right_node is None:
            return None
        if op not in ("+", "-", "*", "/"):
            return self._invariant(node)
        left, right = self.affine(left_node), self.affine(right_node)
        if left is None or right is None:
            return None
        if left.var is None and right.var is None:
            return Affine(None, None, self.render(node))
        if op in ("+", "-"):
            if left.var is not None and right.var is not None and left.var is not right.var:
                return None
            var = left.var or right.var
            coef = _add(left.coef, right.coef, op)
            return Affine(var, coef, _add(left.offset, right.offset, op), left.one or right.one)
        if op == "*":
            if left.var is not None and right.var is not None:
                return None
            if left.var is not None:
                factor = self.render(right_node)
                one = left.one if self.is_integer(right_node) else None
                return Affine(left.var, _mul(left.coef, factor), _mul(left.offset, factor), one)
            # `2.0 * PI * i`: keep the factor in front, as the code wrote it.
            factor = self.render(left_node)
            if precedence(strip_parens(left_node)) < precedence(node):
                factor = f"({factor})"
            one = right.one if self.is_integer(left_node) else None
            return Affine(right.var, _premul(factor, right.coef), _premul(factor, right.offset), one)
        # Division: by an invariant only, and never an integer division of the counter.
        if right.var is not None or (self.is_integer(left_node) and self.is_integer(right_node)):
            return None
        divisor = self.render(right_node)
        one = left.one if self.is_integer(right_node) else None
        return Affine(left.var, _div(left.coef, divisor, one), _div(left.offset, divisor), None)

    def is_pure(self, node: Node) -> bool:
        """`syntax.is_pure`, with conversions to the file's floating typedefs (`Float(i)`) and to
        generic code's scalar type (`T(i)`) pure too."""
        if is_pure(node, self.ctx.dialect):
            return True
        for sub in iter_descendants(node):
            if sub.type in ("assignment_expression", "update_expression", "comma_expression", "ERROR") or sub.is_missing:
                return False
            if sub.type != "call_expression":
                continue
            info = callee(sub, self.ctx.dialect)
            if len(info.args) == 1 and (self.floating_type(info.raw) is not None or self.generic_scalar(info.raw, sub)
                                        or self._linear_call(sub)):
                continue
            if info.name is None or info.name not in PURE:
                if not (info.constructor or VALUE_TYPE.match(info.raw) or info.raw == "static_cast"):
                    return False
        return True

    def floating_type(self, name: str) -> str | None:
        """The floating type a cast to `name` converts to (`float`, `double`, `long double`,
        `half`, or through a typedef or alias of the file, `Float`), else None."""
        name = " ".join(name.split())
        if _FLOAT_CAST.match(name):
            return name
        return float_typedefs(self.ctx).get(name)

    def _linear_call(self, call: Node) -> bool:
        """Whether a call of one argument computes it scaled by a constant (the knowledge table's
        or the project's: a unit conversion, an angle type's constructor). With an integer
        argument, a macro's division could be an integer one: only a meaning that first
        multiplies it by pi or a fraction (`$0 * pi / 180`) computes in floating point."""
        known = self.ctx.callee(call)
        if len(known.args) != 1 or known.entry is None or not linear_meaning(known.entry.expands):
            return False
        e = known.entry.expands.replace(" ", "")
        return "/" not in e or not self.is_integer(known.args[0]) or \
            re.match(r"^\(*\$0\)*\*\(*(?:pi|\d*\.\d*(?:[eE][-+]?\d+)?)\b", e) is not None

    def generic_scalar(self, name: str, at: Node) -> bool:
        """Whether `name` is the scalar type of generic code: a type parameter of a template
        around `at`, or a typedef of a dependent type (`typedef typename D::Scalar Scalar;`).
        A conversion of the counter to it (`T(j)`) is taken as the conversion to the type the
        phase computes in, as a cast to `float` is."""
        name = " ".join(name.split())
        return name in template_parameters(at) or name in dependent_typedefs(self.ctx)

    def one_of(self, type_text: str) -> str | None:
        """The literal 1 of a floating type as this language writes it; None for other types."""
        words = re.sub(r"\b(?:const|constexpr|static|volatile|register|highp|mediump|lowp)\b", "", type_text).split()
        name = " ".join(words)
        floating = self.floating_type(name)
        if floating is None:
            return None
        if floating == "long double":
            return "1.0L"
        if floating == "float" and self.ctx.dialect.c_suffixes:
            return "1.0f"
        if floating in ("float", "double"):
            return "1.0"
        return f"{name}(1)"

    def is_integer(self, node: Node) -> bool:
        """Whether an expression computes in integers (literals, integer variables, their
        arithmetic), seen through the locals the phase goes through."""
        node = strip_parens(node)
        if node.type == "identifier":
            var = self.facts.resolve(node) or self.facts.file.globals.get(text(node))
            if var is not None and id(var) not in self.inductions:
                value = self.see_local(node)
                if value is not None:
                    return self.is_integer(value)
            return self.ctx.is_integer(node)
        if node.type == "number_literal":
            return self.ctx.is_integer(node)
        if node.type == "binary_expression":
            parts = [node.child_by_field_name("left"), node.child_by_field_name("right")]
            return all(p is not None and self.is_integer(p) for p in parts)
        if node.type == "unary_expression":
            arg = node.child_by_field_name("argument")
            return arg is not None and self.is_integer(arg)
        return False

    def render_phase(self, node: Node, substitute: dict[int, str] | None = None) -> str:
        """`render` of a sin/cos argument: a bare local is written as its value, unparenthesized."""
        bare = strip_parens(node)
        if bare.type == "identifier":
            value = self.see_local(bare)
            if value is not None:
                return self.render_phase(value, substitute)
        return self.render(node, substitute)

    def render(self, node: Node, substitute: dict[int, str] | None = None) -> str:
        """The code of `node` with the locals it sees through inlined (parenthesized) and the
        induction variables in `substitute` (keyed by id(Variable)) replaced."""
        substitute = substitute or {}
        out: list[str] = []
        pos = node.start_byte
        src = self.ctx.src
        for sub in iter_descendants(node):
            if sub.type != "identifier" or sub.start_byte < pos:
                continue
            var = self.facts.resolve(sub)
            replacement = None
            if var is not None and id(var) in substitute:
                replacement = substitute[id(var)]
            elif var is not None and id(var) not in self.inductions:
                value = self.see_local(sub)
                if value is not None:
                    replacement = _paren(self.render(value, substitute))
            if replacement is None:
                continue
            if sub.parent is not None and sub.parent.type == "argument_list" and sub.parent.named_child_count == 1:
                replacement = _bare(replacement)  # `Float(i + 1)`, not `Float((i + 1))`
            out.append(src[pos:sub.start_byte].decode("utf-8", "surrogateescape"))
            out.append(replacement)
            pos = sub.end_byte
        out.append(src[pos:node.end_byte].decode("utf-8", "surrogateescape"))
        return " ".join("".join(out).split())

    # -- the loop as a whole ----------------------------------------------------------------

    def loop_iterations(self) -> int | None:
        """How many times the body runs, from whichever counter makes it a compile-time constant."""
        for induction in self.inductions.values():
            count = self.iterations(induction)
            if count is not None:
                return count
        return None

    def iterations(self, induction: Induction) -> int | None:
        """How many times the body runs, when the loop's bounds are constants: the counter
        starts from a constant (the `for` initializer, or the declaration of a local nothing
        else writes before the loop) and the condition compares it with one."""
        if induction.delta_value in (None, 0.0):
            return None
        start = self._start_value(induction)
        cond = _condition(self.loop)
        if start is None or cond is None or cond.type != "binary_expression":
            return None
        left, right, op = cond.child_by_field_name("left"), cond.child_by_field_name("right"), binary_operator(cond)
        if left is None or right is None:
            return None
        if strip_parens(right).type == "identifier" and text(strip_parens(right)) == induction.variable.name:
            left, right = right, left
            op = {"<": ">", ">": "<", "<=": ">=", ">=": "<="}.get(op, op)
        if strip_parens(left).type != "identifier" or text(strip_parens(left)) != induction.variable.name:
            return None
        bound = self._constant(right)
        delta = induction.delta_value
        if bound is None or delta is None:
            return None
        span = {"<": bound - start, "<=": bound - start, "!=": bound - start, ">": start - bound, ">=": start - bound}.get(op)
        if span is None:
            return None
        step = abs(delta)
        if (op in ("<", "<=") and delta < 0) or (op in (">", ">=") and delta > 0):
            return None
        count = math.ceil(span / step - 1e-9) if op in ("<", ">", "!=") else math.floor(span / step + 1e-9) + 1
        if self.loop.node.type == "do_statement":
            return max(count, 1)  # the body runs before the first test
        return max(count, 0)

    def _start_value(self, induction: Induction) -> float | None:
        if induction.start is not None:
            return self._constant(induction.start)
        var = induction.variable
        if var.kind != "local" or var.value is None or self.loop.node.type == "for_statement" and \
                self.loop.node.child_by_field_name("initializer") is not None:
            return None
        loop = self.loop.node
        if any(v is var and not (loop.start_byte <= n.start_byte < loop.end_byte) for n, v in self.facts.write_sites):
            return None  # written outside the loop too: its value at the loop is not the initializer
        return number_value(var.value)

    def _constant(self, node: Node) -> float | None:
        value = number_value(node)
        if value is not None:
            return value
        node = strip_parens(node)
        if node.type == "identifier":
            seen = self.facts.file.see_through(node)
            if seen is not None and (seen.variable.is_const or not seen.variable.written):
                return number_value(seen.value)
            if seen is None and self.facts.resolve(node) is None:
                return macro_number(self.ctx, text(node))  # `#define N 4`
        return None

    def skips_the_end(self) -> bool:
        """Whether a `continue` of this loop, or a `goto`, could skip the end of the body."""
        body = self.loop.body
        if body is None:
            return True
        for sub in iter_descendants(self.facts.function):
            if sub.type == "goto_statement":
                return True
            if sub.type == "continue_statement" and body.start_byte <= sub.start_byte < body.end_byte:
                owner = sub.parent
                while owner is not None and owner.type not in ("for_statement", "while_statement", "do_statement", "for_range_loop"):
                    owner = owner.parent
                if owner is not None and owner.id == self.loop.node.id:
                    return True
        return False


# --- one finding per sin/cos, one fix per (loop, phase) ---------------------------------


@dataclass
class _Group:
    analysis: _Analysis
    affine: Affine
    induction: Induction
    phase: Node  # the argument of the first call
    calls: list[Node] = field(default_factory=list)


class LoopPhaseTrig(Rule):
    """## What it does
    Finds `sin`/`cos` of a phase that advances by the same step each time round a loop: a
    phase affine in the loop counter (`2*PI*i/n`, `k*i + c`, `time + i*dt`, also through
    locals assigned once per iteration, and in the inner loop of a DFT, where `k*n*2π/N`
    moves by `k*2π/N` per `n`) or an accumulator advanced once per iteration (`t += dt`).

    ## Why is this bad?
    Two transcendental calls per iteration compute what one rotation gives: with
    a = cos(step), b = sin(step), the next (sin, cos) is (b·c + a·s, a·c − b·s), four
    multiplications. The recurrence drifts, though: its error grows with the loop length
    (the figures below, measured as notrig writes the fix), and in float32 cos(step) rounds
    to exactly 1 for steps below 2.4e-4 (2π/N for N above about 2.6e4), so only re-seeding
    keeps it close.

    ## Example
    ```c
    for (int i = 0; i < n; i++) {
        float t = 2.0f * PI * i / n;
        x[i] = r * cosf(t);
        y[i] = r * sinf(t);
    }
    ```

    ## Use instead
    ```c
    float t_step_cos = cosf(2.0f * PI / n), t_step_sin = sinf(2.0f * PI / n);
    float t_sin = 0.0f, t_cos = 1.0f;
    int t_count = 0;
    for (int i = 0; i < n; i++) {
        x[i] = r * t_cos;
        y[i] = r * t_sin;
        if (++t_count == 64) {
            t_count = 0;
            t_sin = sinf(2.0f * PI * (i + 1) / n);
            t_cos = cosf(2.0f * PI * (i + 1) / n);
        } else {
            float t_next = t_step_sin * t_cos + t_step_cos * t_sin;
            t_cos = t_step_cos * t_cos - t_step_sin * t_sin;
            t_sin = t_next;
        }
    }
    ```

    The counter may be a `for` variable the body advances (`for (float a = 0; a < end;)
    { a += da; ... }`), the phase may go through casts to the file's floating typedefs
    (`Float(i)`), and a loop bound may be a `#define` of a number.

    Quiet on loops known to run fewer than `loop-min-iterations` times (default 8), on
    phases that do not move with the loop (`sin(time)`) or move with data (`sin(data[i])`),
    on steps that vary, on a counter the body also writes, on an advance under a condition,
    on loops a `continue` or `goto` could leave before the rotation at the end of the body,
    and on a sin/cos whose value steers a recurrence of a nested loop (its state, or its step,
    `x = c * x - s * y`, as in notrig's own fix of a DFT's inner loop): its cost is already
    spread over the inner loop. A value a nested loop merely reads, sums or stores (the radius
    of a sphere's ring, for each point of the ring) is reported.

    The recurrence pays off with a single sin or cos per iteration too, and from a handful of
    iterations on (both measured, below): `loop-min-iterations` is there for the short fixed
    loops (the corners of a quad, a triangle's vertices) that read better as they are.

    ## Fix safety
    Unsafe: an accumulated error in a loop. The rotated values drift from the exact ones by
    the figures below; the fix re-seeds from sin/cos every `loop-reseed-every` iterations
    (default 64, where float32 and float64 stay within a few times the naive error at a few
    percent of the speed; 0 re-seeds never), which bounds the drift by the figure for that K.
    A loop known to end before the first re-seed gets none. In shaders, whose invocations run
    in lock-step, the re-seeding `if` made the loop slower than the original on llvmpipe
    (measured): there a `for (T i = S; i < B; i++)` loop without `break` becomes an outer loop
    over blocks of K iterations, each seeded from sin/cos, around the original loop limited to
    its block (`i < B && i < i_block + K`), with no branch per step; other loops keep the `if`.

    The figures hold for an exact phase. A phase the loop sums in floating point (`t += 0.01f`)
    rounds at every step in the original, by half an ulp of `t`, and not in the rotation: the
    message says so and quotes how far the two measured apart for such a loop (growing with
    |t|). A suggestion only where the recurrence is not what the code computes: the phase read
    both before and after its advance in one iteration (two phases a step apart), and a counter
    of a narrow integer type (`uint8_t`, `short`) that may wrap around, since the phase wraps
    with it (one known to stay in its range is fixed). The step keeps a floating division where
    the code divided a floating value by an integer (`float(v) / n`), and a `long double` phase
    keeps `long double` state.
    """

    code = CODE
    name = "loop-phase-trig"
    supersedes = ("NT403",)  # the sin/cos of the phase are replaced by the recurrence
    summary = "sin/cos of a phase advancing by a fixed step in a loop → one rotation per step"
    needs = (b"sin", b"cos")
    needs_before = (b"for", b"while", b"do")  # the call is in a loop's body
    options: ClassVar[dict[str, tuple[type, object]]] = {"loop-min-iterations": (int, 8), "loop-reseed-every": (int, 64)}

    def check(self, ctx: FileContext) -> Iterator[Finding]:
        # Computed once per file: NT403 asks too (which calls are a loop's phase), and the
        # fixes' fresh names must be reserved once.
        return iter(ctx.shared("loops.findings", lambda: list(self._check(ctx))))

    def _check(self, ctx: FileContext) -> Iterator[Finding]:
        groups: dict[tuple[int, int, str], _Group] = {}
        analyses: dict[int, _Analysis] = {}
        # sin/cos, and wrappers computing sin/cos of their argument scaled by a constant (a
        # degree-taking `Cos`): the argument is then affine in the counter as well.
        led = [c for c in ctx.calls_led_by("sin", "cos") if _led_meaning(cast(Function, ctx.callee(c).entry).expands)]
        for call in sorted([*ctx.calls("sin", "cos"), *led], key=lambda n: n.start_byte):
            found = self._candidate(ctx, call, analyses)
            if found is None:
                continue
            analysis, affine, induction = found
            phase = callee(call, ctx.dialect).args[0]
            entry = ctx.callee(call).entry
            unit = re.sub(r"^\s*(?:sin|cos)\s*", "", entry.expands) if entry is not None and entry.means is None else ""
            key = (analysis.loop.node.id, id(induction.variable), analysis.render(phase).replace(" ", "") + unit)
            group = groups.setdefault(key, _Group(analysis, affine, induction, phase))
            group.calls.append(call)
        for group in groups.values():
            fix = self._fix(ctx, group)
            # What the fix rewrites is this smell's: a sin/cos pair there (NT403) goes with it.
            claims = [(e.start, e.end) for e in fix.edits if e.end > e.start] if fix is not None else []
            for call in group.calls:
                yield ctx.finding(self, call, self._message(ctx, group, call), fix, claims)

    # -- finding -----------------------------------------------------------------------------

    def _candidate(self, ctx: FileContext, call: Node,
                   analyses: dict[int, _Analysis]) -> tuple[_Analysis, Affine, Induction] | None:
        info = callee(call, ctx.dialect)
        if len(info.args) != 1:
            return None
        facts = ctx.facts.facts_for(call)
        if facts is None:
            return None
        loops = [loop for loop in facts.enclosing_loops(call)
                 if loop.body is not None and loop.body.start_byte <= call.start_byte < loop.body.end_byte]
        loops.sort(key=lambda loop: loop.node.start_byte, reverse=True)  # innermost first
        for loop in loops:
            analysis = analyses.get(loop.node.id)
            if analysis is None:
                analysis = analyses[loop.node.id] = _Analysis(ctx, facts, loop)
            affine = analysis.affine(info.args[0])
            if affine is None:
                return None  # moves with data, or with a step that varies
            if affine.var is None:
                continue  # does not move in this loop: maybe in an outer one
            if affine.coef is None or number_value_text(affine.coef) == 0:
                return None
            induction = analysis.inductions[id(affine.var)]
            if analysis.skips_the_end() or self._amortized(ctx, facts, call, loop) or self._reseeds(facts, call, loop):
                return None
            count = analysis.loop_iterations()
            if count is not None and count < int(cast(int, ctx.option(self, "loop-min-iterations"))):
                return None
            return analysis, affine, induction
        return None

    @staticmethod
    def _target(call: Node) -> Node | None:
        """The variable identifier a call's value is stored into (`float a = 2*cos(t)`,
        `a = cos(t)`), through arithmetic around it."""
        node = call
        while node.parent is not None and node.parent.type in ("binary_expression", "parenthesized_expression",
                                                               "unary_expression", "cast_expression"):
            node = node.parent
        parent = node.parent
        if parent is None:
            return None
        if parent.type == "init_declarator":
            return parent.child_by_field_name("declarator")
        operator = parent.child_by_field_name("operator") if parent.type == "assignment_expression" else None
        if operator is not None and text(operator) == "=":  # an assignment_expression always has its operator
            left = parent.child_by_field_name("left")
            return left if left is not None and left.type == "identifier" else None
        return None

    def _amortized(self, ctx: FileContext, facts: FunctionFacts, call: Node, loop: Loop) -> bool:
        """Whether the value steers a recurrence of a loop nested in `loop`: it is that loop's
        state (written there too: the seed of a rotation) or goes into the update of a variable
        the nested loop carries (`x = c * x - s * y`: the step of a rotation). One call per run
        of that loop is then what its recurrence costs (what notrig's own fix of a DFT's inner
        loop leaves). A value the nested loop merely reads, sums or stores (a ring's radius for
        each of its points) does not count."""
        target = self._target(call)
        var = _variable_at(facts, target)
        if var is None:
            return False
        for inner in facts.loops:
            if inner.node.id == loop.node.id or not (loop.node.start_byte < inner.node.start_byte < loop.node.end_byte):
                continue
            if inner.node.start_byte <= call.start_byte < inner.node.end_byte:
                continue
            if facts.written_within(var, inner.node):
                return True
            if any(inner.node.start_byte <= r.start_byte < inner.node.end_byte and _feeds_carried(facts, r, inner.node)
                   for r in var.reads):
                return True
        return False

    def _reseeds(self, facts: FunctionFacts, call: Node, loop: Loop) -> bool:
        """Whether the call re-seeds a recurrence: it is assigned to a variable that the loop
        also writes elsewhere (the rotation notrig wrote, or one written by hand)."""
        target = self._target(call)
        if target is None or target.parent is None or target.parent.type != "assignment_expression":
            return False
        var = _variable_at(facts, target)
        if var is None:
            return False
        sites = [n for n, v in facts.write_sites if v is var and loop.node.start_byte <= n.start_byte < loop.node.end_byte]
        return len(sites) >= 2

    # -- message -----------------------------------------------------------------------------

    def _vector_valued(self, group: _Group, node: Node, depth: int = 0) -> bool:
        """Whether the phase may be a vector (or any value type of several components, syntax's
        VALUE_TYPE): it builds one (`vec3(...)`, `float2(...)`), takes a
        swizzle of two or more components, or reads a variable of a vector type, directly or
        through the loop's locals."""
        for sub in iter_descendants(node):
            if sub.type == "call_expression" and VALUE_TYPE.match(text(sub.child_by_field_name("function") or sub)):
                return True
            if sub.type == "field_expression" and _SWIZZLE.match(text(sub.child_by_field_name("field") or sub)):
                return True
            if sub.type != "identifier":
                continue
            var = group.analysis.facts.resolve(sub) or group.analysis.facts.file.globals.get(text(sub))
            if var is None:
                continue
            if VALUE_TYPE.match(re.sub(r"\b(?:const|constexpr|static|uniform|in|highp|mediump|lowp)\b", "",
                                         var.type_text).strip()):
                return True
            value = group.analysis.see_local(sub)
            if value is not None and depth < 8 and self._vector_valued(group, value, depth + 1):
                return True
        return False

    def _precision(self, ctx: FileContext, group: _Group) -> str:
        """"float" or "double": the type sin/cos compute in at the call."""
        info = callee(group.calls[0], ctx.dialect)
        if not ctx.dialect.c_suffixes:
            return "float"  # GLSL and HLSL: float built-ins
        if info.spelling.suffix == "f":
            return "float"
        if info.spelling.suffix == "l":
            return "long double"
        if not ctx.dialect.references:
            return "double"  # C's sin takes a double
        if self._reads_long_double(group.analysis, group.phase):
            return "long double"  # std::sin's long double overload: the state must keep its precision
        return "double" if self._computes_in_double(ctx, group.analysis, group.phase) else "float"

    def _reads_long_double(self, analysis: _Analysis, node: Node, depth: int = 0) -> bool:
        """Whether the phase reads a `long double` (a variable, an `L` literal, a cast), also
        through the loop's locals."""
        for sub in iter_descendants(node):
            if sub.type == "number_literal":
                raw = text(sub).lower()
                if raw.endswith("l") and not raw.startswith("0x") and any(c in raw for c in ".e"):
                    return True
            elif sub.type in ("type_descriptor", "sized_type_specifier") and "long double" in " ".join(text(sub).split()):
                return True
            elif sub.type == "identifier":
                var = analysis.facts.resolve(sub) or analysis.facts.file.globals.get(text(sub))
                if var is None:
                    continue
                declared = " ".join(var.type_text.split())
                if "long double" in declared or float_typedefs(analysis.ctx).get(declared) == "long double":
                    return True
                value = analysis.see_local(sub) if id(var) not in analysis.inductions else None
                if value is not None and depth < 8 and self._reads_long_double(analysis, value, depth + 1):
                    return True
        return False

    def _declared_type(self, ctx: FileContext, group: _Group) -> str | None:
        """In C++, the type of a floating variable the phase reads when it is not a built-in
        one (`Scalar`, `T`, `real_t`): the state then has the precision the code chose."""
        if not ctx.dialect.references or not ctx.dialect.c_suffixes or callee(group.calls[0], ctx.dialect).spelling.suffix:
            return None
        for sub in iter_descendants(group.phase):
            if sub.type != "identifier":
                continue
            var = group.analysis.facts.resolve(sub) or group.analysis.facts.file.globals.get(text(sub))
            if var is None or id(var) in group.analysis.inductions:
                continue
            declared = re.sub(r"\b(?:const|constexpr|static|volatile)\b", "", var.type_text).strip()
            if re.fullmatch(r"[A-Za-z_][\w:]*", declared) and not _INT_TYPE.search(declared) and \
                    declared not in ("float", "double", "auto", "bool", "half"):
                return declared
        return None

    def _computes_in_double(self, ctx: FileContext, analysis: _Analysis, node: Node) -> bool:
        floating = False
        for sub in iter_descendants(node):
            if sub.type == "number_literal":
                raw = text(sub).lower()
                if any(c in raw for c in ".e") and not raw.startswith("0x"):
                    if not raw.endswith("f"):
                        return True
                    floating = True
            elif sub.type == "identifier":
                if _DOUBLE_NAMES.match(text(sub)):
                    return True
                var = analysis.facts.resolve(sub) or analysis.facts.file.globals.get(text(sub))
                if var is None:
                    continue
                if id(var) not in analysis.inductions:
                    value = analysis.see_local(sub)
                    if value is not None and self._computes_in_double(ctx, analysis, value):
                        return True
                if "double" in var.type_text:
                    return True
                if re.search(r"float|half", var.type_text):
                    floating = True
        return not floating  # integers alone: the double overload

    def _message(self, ctx: FileContext, group: _Group, call_node: Node) -> str:
        measured = "float" if self._precision(ctx, group) == "float" else "double"
        call = " ".join(text(call_node).split())
        wrapped = ctx.callee(call_node)
        unit = f" (in the unit `{wrapped.raw}` takes)" if wrapped.name is None else ""
        head = (f"`{call}` in a loop: the phase advances by `{self._step(group)}`{unit} each iteration; "
                f"rotate (sin, cos) by that step instead of calling sin/cos")
        every = int(cast(int, ctx.option(self, "loop-reseed-every")))
        if every > 0:
            bound = reseeded_drift(every, measured)
            reseed = f"; the fix re-seeds from sin/cos every {every} iterations"
            if bound is not None:
                reseed += f" (within {_eps(bound[1])} eps, measured)"
        else:
            reseed = "; re-seeding is off (loop-reseed-every = 0)"
        summed = self._summed_text(group, measured, every)
        return f"{head} ({self._drift_text(group.analysis.loop_iterations(), measured)}{reseed}{summed})"

    @staticmethod
    def _summed_text(group: _Group, measured: str, every: int) -> str:
        """What the figures leave out when the phase is a floating variable the loop sums
        (`t += 0.01f`): they hold for an exact phase, while the original rounds its sum at each
        step and the rotation turns by the rounded step exactly (bench/loops.py measured the
        two apart: rules/studies/loops.json's `accumulator`)."""
        var = group.induction.variable
        declared = " ".join(re.sub(r"\b(?:const|volatile|register|static)\b", "", var.type_text).split())
        if group.analysis.floating_type(declared) is None:
            return ""
        label = "float32" if measured == "float" else "float64"
        text_ = (f"; those figures assume an exact phase: `{var.name}` is summed in {label} here, a rounding per step "
                 f"(half an ulp of `{var.name}`) that the original has and the rotation has not")
        table = drift_study().get("accumulator", {}).get(measured, {})
        if not table or every <= 0:
            return text_
        longest = max((n for row in table.values() for n in row), key=int)
        worst = max(table.values(), key=lambda row: row.get(longest, 0.0))
        dt = next(k for k, row in table.items() if row is worst)
        return (text_ + f", which grows with |{var.name}|: measured for `t += {dt}` from t0 < 2π, re-seeding every 64, "
                f"{_eps(worst.get('1000', 0.0))} eps apart after 1000 steps, {_eps(worst[longest])} after {longest}")

    @staticmethod
    def _drift_text(count: int | None, measured: str) -> str:
        """What the study says about a loop of `count` iterations (None: not known)."""
        label = "float32" if measured == "float" else "float64"
        table = drift_study().get("drift", {}).get(measured, {})
        if count is None:
            if not table:
                return "the recurrence drifts with the loop length"
            figures = ", ".join(f"{_eps(float(table[n]))} at {n}" for n in sorted(table, key=int))
            return f"the recurrence drifts with the loop length ({label}, eps: {figures}, measured)"
        drift = drift_for(count, measured)
        if drift is not None:
            n, eps = drift
            return f"over {count} iterations the recurrence drifts up to {_eps(eps)} eps ({label}, measured at N = {n})"
        if not table:
            return f"over {count} iterations the recurrence drifts (not measured here)"
        longest = max(table, key=int)
        return (f"over {count} iterations the recurrence drifts more than the {_eps(float(table[longest]))} eps "
                f"measured at N = {longest} ({label})")

    # -- fix ---------------------------------------------------------------------------------

    @staticmethod
    def _step(group: _Group) -> str:
        coef, delta = group.affine.coef or "0", group.induction.delta
        if coef == "1":
            return delta
        if delta == "1":
            return coef
        if delta == "-1":
            return f"-{_paren(coef)}"
        return f"{_paren(coef)} * {_paren(delta)}"

    @staticmethod
    def _names(ctx: FileContext, group: _Group) -> dict[str, str]:
        """`t_sin`, `t_cos`, ... (`t2_sin`, ... when one of them is taken): linter/edits.py."""
        phase = strip_parens(group.phase)
        base = text(phase) if phase.type == "identifier" else "phase"
        roles = ("sin", "cos", "step_sin", "step_cos", "next", "count", "block")
        names = fresh_names(ctx, group.phase, lambda k: [f"{base if k == 1 else f'{base}{k}'}_{role}" for role in roles])
        return dict(zip(roles, names))

    def _fix(self, ctx: FileContext, group: _Group) -> Fix | None:
        loop = group.analysis.loop
        body = loop.body
        wrapped = next((ctx.callee(c) for c in group.calls if ctx.callee(c).name is None), None)
        if wrapped is not None and wrapped.entry is not None:
            return ctx.display_only("Rotate (sin, cos) once per iteration",
                                    f"`{wrapped.raw}` computes {wrapped.entry.expands}: the rotation would be written in "
                                    "its unit, with the wrapper of the other function")
        if body is None or body.type != "compound_statement" or ctx.statement_of(loop.node).id != loop.node.id:
            return ctx.display_only("Rotate (sin, cos) once per iteration", "the loop's body is not a block directly inside a block")
        induction = group.induction
        if not induction.in_update and any(c.start_byte < induction.position for c in group.calls) and \
                any(c.start_byte > induction.position for c in group.calls):
            # `s += sinf(t); t += 0.1f; s += cosf(t);`: two phases a step apart, not one state.
            return ctx.display_only("Rotate (sin, cos) once per iteration",
                                    f"the phase is read both before and after `{induction.variable.name}` advances in "
                                    "one iteration: two recurrences a step apart, not one as written")
        wraps = self._wraps(group)
        if wraps:
            return ctx.display_only("Rotate (sin, cos) once per iteration", wraps)
        seeds = self._seeds(group)
        if isinstance(seeds, str):
            return ctx.display_only("Rotate (sin, cos) once per iteration", seeds)
        if self._vector_valued(group, group.phase):
            # The rotation holds component by component, but the state would need the phase's
            # vector type, which notrig does not infer (found in a real shader: `sin(k*h + vec3(...))`).
            return ctx.display_only("Rotate (sin, cos) once per iteration",
                                    "the phase is a vector: the rotated state needs its type")
        first, nxt = seeds
        precision = self._precision(ctx, group)
        ftype = self._declared_type(ctx, group) or precision
        like = callee(group.calls[0], ctx.dialect).spelling
        sin_, cos_ = spell("sin", like, ctx.dialect) or "sin", spell("cos", like, ctx.dialect) or "cos"
        names = self._names(ctx, group)
        every = int(cast(int, ctx.option(self, "loop-reseed-every")))
        count = group.analysis.loop_iterations()
        if count is not None and count <= every:
            every = 0  # the loop ends before the first re-seed
        step = _bare(self._step(group))
        if every > 0 and ctx.dialect.simd:
            blocks = self._blocks(ctx, group, names, ftype, every, sin_, cos_)
            if blocks is not None:
                hoist = f"{ftype} {names['step_cos']} = {cos_}({step}), {names['step_sin']} = {sin_}({step});"
                return Fix(Applicability.UNSAFE, "Rotate (sin, cos) by the fixed step once per iteration, re-seeding "
                           f"every {every} in an outer loop", (ctx.insert_before_statement(loop.node, hoist), blocks),
                           (), self._reason(group))
        if first is None:
            lit = self._literal(ctx, precision)
            seed = f"{ftype} {names['sin']} = {lit('0')}, {names['cos']} = {lit('1')};"
        else:
            seed = f"{ftype} {names['sin']} = {sin_}({_bare(first)}), {names['cos']} = {cos_}({_bare(first)});"
        hoisted = [f"{ftype} {names['step_cos']} = {cos_}({step}), {names['step_sin']} = {sin_}({step});", seed]
        if every > 0:
            hoisted.append(f"int {names['count']} = 0;")
        edits = [ctx.insert_before_statement(loop.node, "\n".join(hoisted))]
        for call in group.calls:
            edits.append(Edit(call.start_byte, call.end_byte, names[callee(call, ctx.dialect).name or "cos"]))
        block = self._update(names, ftype, every, f"{sin_}({_bare(nxt)})", f"{cos_}({_bare(nxt)})")
        edits.append(append_to_block(ctx.src, body, block))
        dead = self._dead_locals(ctx, group)
        return Fix(Applicability.UNSAFE, "Rotate (sin, cos) by the fixed step once per iteration", tuple(edits), tuple(dead),
                   self._reason(group))

    def _blocks(self, ctx: FileContext, group: _Group, names: dict[str, str], ftype: str, every: int,
                sin_: str, cos_: str) -> Edit | None:
        """For shaders: the loop as an outer loop over blocks of `every` iterations, each
        re-seeded, around the original loop limited to its block, which rotates — no branch
        per iteration (on llvmpipe the re-seeding `if` made the loop slower than the original).
        One edit replacing the whole loop; None where the loop does not have the shape
        (`for (T i = S; i < B; i++) {` … `}` on lines of their own, no `break`)."""
        analysis, loop, induction = group.analysis, group.analysis.loop, group.induction
        node, body = loop.node, loop.body
        assert body is not None  # check() analyses only the loops that have a body
        init, update = node.child_by_field_name("initializer"), node.child_by_field_name("update")
        cond = _condition(loop)
        if not induction.in_update or induction.delta_value != 1.0 or induction.start is None or init is None \
                or init.type != "declaration" or update is None or cond is None or cond.type != "binary_expression":
            return None
        left, bound, op = cond.child_by_field_name("left"), cond.child_by_field_name("right"), binary_operator(cond)
        if op not in ("<", "<=") or left is None or bound is None or text(strip_parens(left)) != induction.variable.name:
            return None
        if not is_pure(bound, ctx.dialect) or not analysis.facts.invariant_in(bound, node) or self._breaks(body, node):
            return None
        src = ctx.src
        open_end = src.find(b"\n", body.start_byte) + 1
        close_line = src.rfind(b"\n", 0, body.end_byte - 1) + 1
        if src[body.start_byte + 1:open_end].strip() or src[close_line:body.end_byte - 1].strip() or open_end > close_line:
            return None
        ind0 = indent_at(src, src.rfind(b"\n", 0, node.start_byte) + 1)
        inner = self._body_lines(ctx, group, names, open_end, close_line)
        if inner is None:
            return None
        first_line = next((line for line in inner if line.strip()), "")
        unit = first_line[: len(first_line) - len(first_line.lstrip())][len(ind0):] or "    "
        ind1, ind2 = ind0 + unit, ind0 + unit + unit
        counter, kind = induction.variable.name, re.sub(r"\b(?:const|highp|mediump|lowp)\b", "", induction.variable.type_text).strip()
        block, start, limit = names["block"], text(induction.start), text(bound)
        seed = analysis.render_phase(group.phase, {id(induction.variable): block})
        update_text = text(update)
        rotate = self._update(names, ftype, 0, "", "")[1:-1]
        lines = [f"for ({kind} {block} = {start}; {block} {op} {limit}; {block} += {every}) {{",
                 f"{ind1}{ftype} {names['sin']} = {sin_}({_bare(seed)}), {names['cos']} = {cos_}({_bare(seed)});",
                 (f"{ind1}for ({kind} {counter} = {block}; {counter} {op} {limit} && {counter} < {block} + {every}; "
                  f"{update_text}) {{"),
                 *[(unit + line if line.strip() else line) for line in inner],
                 *[ind2 + line.replace("\t", "") for line in rotate],
                 f"{ind1}}}",
                 f"{ind0}}}"]
        return Edit(node.start_byte, node.end_byte, "\n".join(lines))

    @staticmethod
    def _reason(group: _Group) -> str:
        """Why the fix is unsafe: the drift, and what it takes on trust (a call that receives the
        counter without a signature in view is taken to leave it unchanged)."""
        assumed = group.induction.assumed
        if not assumed:
            return _REASON
        calls = sorted({" ".join(text(call.child_by_field_name("function") or call).split()) for call, _ in assumed})
        name = group.induction.variable.name
        return (_REASON + f"; it also takes {', '.join(f'`{c}`' for c in calls)}, whose signature is not in view, "
                f"not to write `{name}` through a reference")

    @staticmethod
    def _breaks(body: Node, loop: Node) -> bool:
        """Whether a `break` in `body` leaves `loop` (not an inner loop or a switch)."""
        for sub in iter_descendants(body):
            if sub.type != "break_statement":
                continue
            owner = sub.parent
            while owner is not None and owner.type not in ("for_statement", "while_statement", "do_statement",
                                                            "for_range_loop", "switch_statement"):
                owner = owner.parent
            if owner is not None and owner.id == loop.id:
                return True
        return False

    def _body_lines(self, ctx: FileContext, group: _Group, names: dict[str, str], start: int, end: int) -> list[str] | None:
        """The body's lines [start, end) with the calls replaced and the phase's dead locals
        removed (those whose every read is a replaced call)."""
        edits = [Edit(c.start_byte, c.end_byte, names[callee(c, ctx.dialect).name or "cos"]) for c in group.calls]
        covered = [(e.start, e.end) for e in edits]
        for dead in self._dead_locals(ctx, group):
            if all(any(a <= r0 and r1 <= b for a, b in covered) for r0, r1 in dead.reads):
                edits.append(dead.removal)
                covered.append((dead.removal.start, dead.removal.end))
        edits.sort(key=lambda e: e.start)
        out, pos = [], start
        for edit in edits:
            if edit.start < pos or edit.end > end:
                return None
            out.append(ctx.src[pos:edit.start].decode("utf-8", "surrogateescape"))
            out.append(edit.content)
            pos = edit.end
        out.append(ctx.src[pos:end].decode("utf-8", "surrogateescape"))
        return "".join(out).replace("\r\n", "\n").rstrip("\n").split("\n")

    @staticmethod
    def _update(names: dict[str, str], ftype: str, every: int, sin_next: str, cos_next: str) -> list[str]:
        """The statements ending the body (a tab is one indent level): rotate by the step, or
        every `every` iterations re-seed from sin/cos of the next phase instead."""
        s, c, a, b = names["sin"], names["cos"], names["step_cos"], names["step_sin"]
        rotate = [f"{ftype} {names['next']} = {b} * {c} + {a} * {s};", f"{c} = {a} * {c} - {b} * {s};", f"{s} = {names['next']};"]
        if every <= 0:
            return ["{", *("\t" + line for line in rotate), "}"]
        count = names["count"]
        return [f"if (++{count} == {every}) {{", f"\t{count} = 0;", f"\t{s} = {sin_next};", f"\t{c} = {cos_next};",
                "} else {", *("\t" + line for line in rotate), "}"]

    @staticmethod
    def _wraps(group: _Group) -> str:
        """Why the counter may wrap around (a narrow integer: the phase wraps with it, the
        rotation does not), or "" when it cannot within the loop."""
        induction = group.induction
        declared = " ".join(re.sub(r"\b(?:const|volatile|register|static)\b", "", induction.variable.type_text).split())
        bounds = _NARROW.get(declared)
        if bounds is None:
            return ""
        low, high = bounds
        analysis = group.analysis
        count, start = analysis.iterations(induction), analysis._start_value(induction)
        if count is not None and start is not None and induction.delta_value is not None:
            last = start + count * induction.delta_value  # the value after the last advance too
            if low <= min(start, last) and max(start, last) <= high:
                return ""
        return (f"the counter `{induction.variable.name}` is a `{declared}`, which wraps around at {high + 1 if low == 0 else high}: "
                "the phase wraps with it, the rotation goes on turning")

    @staticmethod
    def _seeds(group: _Group) -> tuple[str | None, str] | str:
        """The phase where the loop first evaluates it (code valid before the loop; None for a
        phase of 0) and where the next iteration evaluates it (code valid at the end of the
        body), or why they cannot be written."""
        analysis, induction = group.analysis, group.induction
        name, delta = induction.variable.name, induction.delta
        advanced = f"({name} - {delta[1:]})" if delta.startswith("-") else f"({name} + {delta})"
        key = id(induction.variable)
        if not induction.in_update:
            # Advanced by a statement of the body: before the use, the use sees it one step on.
            before_use = induction.position < group.calls[0].start_byte
            phase = analysis.render_phase(group.phase, {key: advanced} if before_use else {})
            if induction.start is None:
                return phase, phase
            # Declared by the `for`: before the loop it does not exist yet, but its start does.
            if not analysis.facts.invariant_in(induction.start, analysis.loop.node) and number_value(induction.start) is None:
                return "the counter's start is not known before the loop"
            begin = _paren(text(induction.start))
            if before_use and number_value(induction.start) == 0:
                begin = _paren(delta)
            elif before_use:
                begin = f"({begin} - {delta[1:]})" if delta.startswith("-") else f"({begin} + {delta})"
            return analysis.render_phase(group.phase, {key: begin}), phase
        nxt = analysis.render_phase(group.phase, {key: advanced})  # the `for` update runs after the body
        start, loop = induction.start, analysis.loop.node
        init = loop.child_by_field_name("initializer")
        if start is None and (init is None or analysis._writes_in(induction.variable, init) == 0):
            # `for (; i < n; ++i)`, `for (i = 0; ...; ++i, a += da)`: the variable holds its start.
            return analysis.render_phase(group.phase), nxt
        if start is None or not analysis.facts.invariant_in(start, loop) and number_value(start) is None:
            return "the counter's start is not known before the loop"
        if number_value(start) == 0:
            return group.affine.offset, nxt
        return analysis.render_phase(group.phase, {key: _paren(text(start))}), nxt

    @staticmethod
    def _literal(ctx: FileContext, precision: str):
        suffix = "f" if precision == "float" and ctx.dialect.c_suffixes else "L" if precision == "long double" else ""
        return lambda digit: f"{digit}.0{suffix}"

    def _dead_locals(self, ctx: FileContext, group: _Group) -> list[DeadDeclaration]:
        """Locals declared in the body that only fed the phase: they may go once every read
        of them is rewritten (a read elsewhere keeps them)."""
        analysis = group.analysis
        dead: list[DeadDeclaration] = []
        for call in group.calls:
            for sub in iter_descendants(call):
                if sub.type != "identifier":
                    continue
                var = analysis.facts.resolve(sub)
                if var is None or id(var) in analysis.inductions:
                    continue
                seen = analysis.assigned(sub) if not analysis._inside(var) else None
                if seen is not None:
                    # `angle = 2 * pi * i / n;` in the body of a variable declared before the loop:
                    # the assignment, and the declaration once nothing else reads or assigns it.
                    dead.extend(d for d in dead_definitions(seen, ctx.src, ctx.dialect) if d not in dead)
                    continue
                if not analysis._inside(var) or analysis.see_local(sub) is None:
                    continue
                removal = _removal(analysis, var)
                if removal is not None and removal not in dead:
                    dead.append(removal)
                    dead.extend(self._chain(ctx, analysis, var.value))
        return dead

    def _chain(self, ctx: FileContext, analysis: _Analysis, value: Node | None) -> list[DeadDeclaration]:
        found: list[DeadDeclaration] = []
        if value is None:
            return found
        for sub in iter_descendants(value):
            if sub.type != "identifier":
                continue
            var = analysis.facts.resolve(sub)
            if var is None or not analysis._inside(var) or id(var) in analysis.inductions:
                continue
            removal = _removal(analysis, var)
            if removal is not None:
                found.append(removal)
                found.extend(self._chain(ctx, analysis, var.value))
        return found


def _removal(analysis: _Analysis, var: Variable) -> DeadDeclaration | None:
    """`fixes.declaration_removal`, also for an initializer that is pure only through the
    file's floating typedefs (`float a = Float(i) / n;`), which syntax.is_pure cannot know."""
    ctx = analysis.ctx
    found = declaration_removal(var, ctx.src, ctx.dialect)
    if found is not None or var.value is None or is_pure(var.value, ctx.dialect) or not analysis.is_pure(var.value):
        return found
    decl = var.declaration
    if var.kind != "local" or decl.type != "declaration" or decl.parent is None or decl.parent.type != "compound_statement" \
            or len(decl.children_by_field_name("declarator")) != 1 \
            or any(sub.type == "comment" for sub in iter_descendants(decl)):
        return None
    reads = tuple((r.start_byte, r.end_byte) for r in var.reads)
    return DeadDeclaration(whole_lines(decl.start_byte, decl.end_byte, ctx.src), reads)


def _bare(code: str) -> str:
    """`(t + dt)` as a call's only argument needs no parentheses of its own."""
    if not (code.startswith("(") and code.endswith(")")):
        return code
    depth = 0
    for i, ch in enumerate(code):
        depth += ch == "("
        depth -= ch == ")"
        if depth == 0 and i < len(code) - 1:
            return code
    return code[1:-1]


def _comma_parts(node: Node) -> list[Node]:
    """The expressions of a comma expression, in order (the expression itself otherwise)."""
    node = strip_parens(node)
    if node.type != "comma_expression":
        return [node]
    left, right = node.child_by_field_name("left"), node.child_by_field_name("right")
    return (_comma_parts(left) if left is not None else []) + (_comma_parts(right) if right is not None else [])


def _condition(loop: Loop) -> Node | None:
    """A loop's condition as an expression: C++ grammars wrap a while's in a condition_clause."""
    cond = loop.condition
    if cond is not None and cond.type == "condition_clause":
        cond = cond.child_by_field_name("value") or (cond.named_children[0] if cond.named_children else None)
    return strip_parens(cond) if cond is not None else None


def _feeds_carried(facts: FunctionFacts, read: Node, loop: Node) -> bool:
    """Whether `read` is part of a recurrence `loop` carries: the value stored into a variable
    declared outside it that also reads that variable (`x = c * x - s * y`), or scales it
    (`x *= c`). Summing (`re += c * v[n]`) or filling (`v[i] = r * c`) is not one."""
    node = read
    while node.parent is not None and node.parent.type not in ("assignment_expression", "init_declarator") \
            and not node.parent.type.endswith("statement"):
        node = node.parent
    parent = node.parent
    if parent is None or parent.type != "assignment_expression":
        return False  # a declaration inside the loop starts afresh each iteration
    left, operator = parent.child_by_field_name("left"), parent.child_by_field_name("operator")
    if left is None or operator is None or left.id == node.id:
        return False
    base = lvalue_base(left)
    var = facts.resolve(base) if base is not None else None
    if base is None or var is None or loop.start_byte <= var.node.start_byte < loop.end_byte:
        return False
    if text(operator) != "=":
        return text(operator) in ("*=", "/=")
    return any(sub.type == "identifier" and facts.resolve(sub) is var for sub in iter_descendants(node))


def _variable_at(facts: FunctionFacts, ident: Node | None) -> Variable | None:
    """The variable an identifier names, its own declarator included."""
    if ident is None or ident.type != "identifier":
        return None
    own = next((v for v in facts.variables if v.node.id == ident.id), None)
    return own or facts.resolve(ident)


def number_value_text(code: str) -> float | None:
    try:
        return float(code.rstrip("fFlL"))
    except ValueError:
        return None
