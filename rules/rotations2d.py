"""NT2 rules about directions turned into angles and back: NT203 rotation-from-atan2 and
NT204 euler-from-direction."""

from __future__ import annotations

import re
from collections.abc import Iterator
from decimal import Decimal, localcontext
from dataclasses import dataclass
from typing import ClassVar, cast

from notrig.linter.dataflow import SeenThrough
from notrig.linter.edits import fresh_name
from notrig.linter.fixes import Applicability, Edit, Fix
from notrig.linter.patterns import Match
from notrig.linter.rule import FileContext, Finding, Rule
from notrig.linter.syntax import (
    binary_operator,
    callee,
    iter_descendants,
    precedence,
    required_precedence,
    strip_parens,
    text,
)
from tree_sitter import Node

from notrig.linter.constants import PI, constant_of, cos_decimal, exact_cos, exact_sin, f32, literal, precision_of, rounded
from notrig.linter.syntax import spelled, wrap
from notrig.linter.uses import angle_needed_elsewhere

UNSAFE = Applicability.UNSAFE
_ORIGIN = "at d = 0 atan2 gives 0 and the original the identity rotation; normalize(0) is NaN"

# The rotation by a: columns (cos a, sin a) and (-sin a, cos a). GLSL and glm build mat2
# from columns, HLSL's float2x2 from rows: the same matrix is spelled transposed there.
_COLUMN_MATRICES = re.compile(r"^(?:glm::)?(?:mat2|dmat2|mat2x2|dmat2x2|fmat2)$")
_ROW_MATRICES = re.compile(r"^(?:float2x2|double2x2|half2x2|min16float2x2)$")
_MATRIX_FORMS = ("$M(cos($a), sin($a), -sin($a), cos($a))", "$M(cos($a), -sin($a), sin($a), cos($a))")
_OFFSETS = ("atan2($y, $x) + $k", "$k + atan2($y, $x)", "atan2($y, $x) - $k", "atan2($y, $x)")
# A hand-rolled rotation of (p, q): p cos a - q sin a, p sin a + q cos a, in any order.
_HAND_FORMS = ("$p * cos($a) - $q * sin($a)", "$p * sin($a) + $q * cos($a)", "$p * cos($a) + $q * sin($a)",
               "$q * cos($a) - $p * sin($a)")


@dataclass(frozen=True)
class Direction:
    """a = atan2(y, x) + k: the vector (x, y) and the constant offset."""

    x: Node
    y: Node
    offset: float  # radians; 0 when none
    offset_float32: bool
    offset_text: str = ""  # the offset as written (negated for `- k`), for long double code


def direction_of(ctx: FileContext, angle: Node, outer: Match | None = None) -> Direction | None:
    """The direction whose angle `angle` is; the locals it went through join `outer`."""
    for form in _OFFSETS:
        m = ctx.match(form, angle)
        if m is None:
            continue
        if outer is not None:
            outer.through.extend(m.through)
        if "k" not in m.bindings:
            return Direction(m.bindings["x"], m.bindings["y"], 0.0, False)
        k = constant_of(ctx, m.bindings["k"])
        if k is None:
            return None
        written = " ".join(text(m.bindings["k"]).split())
        negated = form.endswith("- $k")
        return Direction(m.bindings["x"], m.bindings["y"], -k.value if negated else k.value, k.float32,
                         f"-({written})" if negated else written)
    return None


def _whole_vector(x: Node, y: Node) -> str | None:
    """`v` when x and y are `v.x` and `v.y` of one simple expression."""
    if x.type != "field_expression" or y.type != "field_expression":
        return None
    bx, by = x.child_by_field_name("argument"), y.child_by_field_name("argument")
    fx, fy = x.child_by_field_name("field"), y.child_by_field_name("field")
    if bx is None or by is None or fx is None or fy is None or text(bx) != text(by):
        return None
    if (text(fx), text(fy)) != ("x", "y") or bx.type not in ("identifier", "field_expression"):
        return None
    return text(bx)


class RotationFromAtan2(Rule):
    """## What it does
    Finds a 2D rotation built from the angle of a direction: `mat2(cos(a), sin(a), -sin(a),
    cos(a))` (HLSL `float2x2(cos(a), -sin(a), sin(a), cos(a))`, glm::mat2), glm's
    `glm::rotate(v, a)` of a 2-vector (glm/gtx/rotate_vector.inl: `v.x*cos a - v.y*sin a`,
    `v.x*sin a + v.y*cos a`) or a hand-rolled `x*cos(a) - y*sin(a)`, with
    `a = atan2(d.y, d.x)`, optionally plus or minus a constant.

    ## Why is this bad?
    The cosine and sine of the angle of d are the components of normalize(d): the rotation's
    first column is the unit direction itself. atan2, cos and sin (three transcendental calls)
    become one square root. A constant offset k is a product with the constant unit complex
    number (cos k, sin k), folded at lint time.

    ## Example
    ```glsl
    float a = atan(d.y, d.x);
    mat2 r = mat2(cos(a), sin(a), -sin(a), cos(a));
    ```

    ## Use instead
    ```glsl
    vec2 dir = normalize(d);
    mat2 r = mat2(dir.x, dir.y, -dir.y, dir.x);
    ```
    With `a = atan(d.y, d.x) + k`: `dir = normalize(vec2(ck * d.x - sk * d.y, sk * d.x + ck * d.y))`
    with ck = cos k, sk = sin k written as constants. The hand-rolled form gets the two
    components in place: `x * (ck * d.x - sk * d.y) / hypot(d.x, d.y) - ...` in C.

    The matrix and glm::rotate get a local `dir` (a fresh name) declared before the statement;
    the reference library's `rotation_from_direction(d)` builds the same matrix, but inline code
    needs nothing the file does not have. Measured (bench/angles.py): 7.6× faster than
    atan2/cos/sin at g++ -O2 for the hand-rolled form (float32; 4.5× float64), and about as
    accurate (max absolute error in float32: 2.0e-7 vs 2.8e-7 for d uniform, 2.0e-7 vs 1.8e-7
    near ±π; float64 4.1e-16 vs 3.3e-16: hypot and the division add their roundings).

    ## Fix safety
    Unsafe: at d = 0, atan2(0, 0) = 0 makes the original the identity (or the constant
    rotation by k) where normalize(0) is NaN. A plain `cos(a)`/`sin(a)` of an atan2 without
    offset is NT103's; the matrix built from them is reported here, once, and NT103's per-entry
    findings on the same line give way to this fix (it starts first).
    """

    code = "NT203"
    name = "rotation-from-atan2"
    summary = "`mat2(cos a, sin a, -sin a, cos a)` with `a = atan2(d.y, d.x)` → columns from `normalize(d)`"
    needs = (b"atan", b"atan2")
    # The cos/sin of the angle inside the matrix, and in the locals it reads, become its columns.
    supersedes: ClassVar[tuple[str, ...]] = ("NT103",)

    def check(self, ctx: FileContext) -> Iterator[Finding]:
        covered: list[tuple[int, int]] = []
        for node in ctx.calls(None):
            info = ctx.matcher.callee(node)
            raw = "".join(info.raw.split())
            if len(info.args) != 4 or not (_COLUMN_MATRICES.match(raw) or _ROW_MATRICES.match(raw)):
                continue
            finding = self._matrix(ctx, node, bool(_ROW_MATRICES.match(raw)))
            if finding is not None:
                covered.append((finding.start, finding.end))
                yield finding
        for node in ctx.calls(None):
            finding = self._glm_rotate(ctx, node)
            if finding is not None:
                covered.append((finding.start, finding.end))
                yield finding
        for finding in self._hand_rolled(ctx):
            if not any(s <= finding.start and finding.end <= e for s, e in covered):
                yield finding

    # -- the matrix ------------------------------------------------------------------------

    def _matrix(self, ctx: FileContext, node: Node, rows: bool) -> Finding | None:
        for index, form in enumerate(_MATRIX_FORMS):
            m = ctx.match(form, node)
            if m is None:
                continue
            d = direction_of(ctx, m.bindings["a"], m)
            if d is None or angle_needed_elsewhere(ctx, m):
                return None
            # cos a becomes dir.x and sin a dir.y wherever they stand, so the matrix keeps its
            # meaning (by a or by -a, from rows or from columns).
            return self._matrix_finding(ctx, m, d, index == 1)
        return None

    def _matrix_finding(self, ctx: FileContext, m: Match, d: Direction, by_minus: bool) -> Finding:
        cos_call = next(n for n, info in m.calls if info.name == "cos")
        spelling = ctx.matcher.callee(cos_call).spelling
        precision = precision_of(ctx, spelling, d.x)
        vec2 = self._vec2_type(ctx, m, precision)
        normalize = spelled("normalize", spelling if spelling.prefix == "glm::" else m.spelling, ctx.dialect)
        if vec2.startswith("glm::") and not normalize.startswith("glm::"):
            normalize = "glm::normalize"
        direction = self._rotated(ctx, d, vec2, precision)
        name = fresh_name(ctx, m.node, "dir", first_number=1)
        declaration = f"{vec2} {name} = {normalize}({direction});"
        c, s = f"{name}.x", f"{name}.y"
        if by_minus:
            entries = (c, f"-{s}", s, c)
        else:
            entries = (c, s, f"-{s}", c)
        function = m.node.child_by_field_name("function")
        assert function is not None  # m matched a `$M(...)` form: a call_expression, which has its function
        ctor = text(function)
        content = f"{ctor}({', '.join(entries)})"
        base = ctx.replacement(m, content, UNSAFE, "", _ORIGIN)
        insert = ctx.insert_before_statement(m.node, declaration)
        edits = tuple(sorted((insert, *base.edits)))
        fix = Fix(UNSAFE, f"Declare `{declaration}` and replace with `{content}`", edits, base.dead, _ORIGIN)
        code = " ".join(text(m.node).split())
        message = (f"Rotation from atan2: `{code}` turns a direction into an angle and back; its columns are "
                   f"the normalized direction: `{content}`")
        # The locals the matrix alone reads (`float c = cos(a), s = sin(a);`) go with the fix.
        claims = [(s.value.start_byte, s.value.end_byte) for s in m.through
                  if all(m.node.start_byte <= r.start_byte < m.node.end_byte for r in s.reads)]
        return ctx.finding(self, m.node, message, fix, claims)

    def _glm_rotate(self, ctx: FileContext, node: Node) -> Finding | None:
        """`glm::rotate(v, a)` of a 2-vector (glm/gtx/rotate_vector.inl: v.x cos a - v.y sin a,
        v.x sin a + v.y cos a) with a = atan2(d.y, d.x) [+ k]: the complex product v * dir."""
        info = ctx.matcher.callee(node)
        if "".join(info.raw.split()) != "glm::rotate" or len(info.args) != 2:
            return None
        v, angle = info.args
        if not _is_glm_vec2(ctx, v):
            return None
        m = Match(node, {"v": v, "a": angle})
        d = direction_of(ctx, angle, m)
        if d is None or not _read_only_inside(m, node):
            return None
        precision = "double" if ctx.is_double(v) or ctx.is_double(d.x) else "float"
        vec2 = "glm::dvec2" if precision == "double" else "glm::vec2"
        name = fresh_name(ctx, node, "dir", first_number=1)
        declaration = f"{vec2} {name} = glm::normalize({self._rotated(ctx, d, vec2, precision)});"
        vc = wrap(text(v), precedence(v), 15)
        content = f"{vec2}({vc}.x * {name}.x - {vc}.y * {name}.y, {vc}.x * {name}.y + {vc}.y * {name}.x)"
        base = ctx.replacement(m, content, UNSAFE, "", _ORIGIN)
        insert = ctx.insert_before_statement(node, declaration)
        fix = Fix(UNSAFE, f"Declare `{declaration}` and replace with `{content}`", tuple(sorted((insert, *base.edits))),
                  base.dead, _ORIGIN)
        code = " ".join(text(node).split())
        message = (f"Rotation from atan2: `{code}` turns a direction into an angle and back; rotating by it is the "
                   f"complex product with the normalized direction")
        return ctx.finding(self, node, message, fix)

    @staticmethod
    def _vec2_type(ctx: FileContext, m: Match, precision: str) -> str:
        function = m.node.child_by_field_name("function")
        assert function is not None  # m matched a `$M(...)` form: a call_expression, which has its function
        ctor = "".join(text(function).split())
        double = precision == "double"
        if ctor.startswith("glm::"):
            return "glm::dvec2" if double or "dmat" in ctor else "glm::vec2"
        if ctx.dialect.name == "hlsl" or ctor.endswith("2x2") and not ctor.startswith(("mat", "dmat")):
            return "double2" if ctor.startswith("double") else "float2"
        return "dvec2" if double or ctor.startswith("dmat") else "vec2"

    def _rotated(self, ctx: FileContext, d: Direction, vec2: str, precision: str) -> str:
        """The direction's vector, turned by the constant offset: (ck x - sk y, sk x + ck y)."""
        x = wrap(text(d.x), precedence(d.x), 13)
        y = wrap(text(d.y), precedence(d.y), 13)
        if d.offset == 0.0:
            whole = _whole_vector(strip_parens(d.x), strip_parens(d.y))
            return whole if whole is not None else f"{vec2}({text(d.x)}, {text(d.y)})"
        ck, sk = self._unit_complex(d, precision)
        folded = _folded(precision)
        return f"{vec2}({combo(ctx, ck, x, -sk, y, folded)}, {combo(ctx, sk, x, ck, y, folded)})"

    @staticmethod
    def _unit_complex(d: Direction, precision: str) -> tuple[float | Decimal, float | Decimal]:
        """cos k and sin k of the offset, folded from its exact value (60 digits) and rounded
        once to the code's precision; for long double code, the exact values (written with
        21 digits, which the compiler rounds to long double), of the offset as written when it
        is a literal (`0.1L` is no double)."""
        offset: float | Decimal
        if precision == "long double":
            offset = _exact_offset(d)
            with localcontext() as c:
                c.prec = 70
                return cos_decimal(offset), cos_decimal(offset - PI / 2)
        folded = _folded(precision)
        offset = f32(d.offset) if d.offset_float32 else d.offset
        return rounded(exact_cos(offset), folded), rounded(exact_sin(offset), folded)

    # -- the hand-rolled rotation ----------------------------------------------------------

    def _hand_rolled(self, ctx: FileContext) -> Iterator[Finding]:
        seen: set[int] = set()
        node: Node | None
        for trig in ctx.calls("cos"):
            node = trig
            # climb: cos(a) -> q * cos(a) -> p * sin(a) + q * cos(a)
            for _ in range(3):
                node = node.parent
                if node is None:
                    break
                while node.type == "parenthesized_expression" and node.parent is not None:
                    node = node.parent
                if node.type == "binary_expression" and binary_operator(node) in ("+", "-") or node is None:
                    break
            if node is None or node.type != "binary_expression" or node.id in seen:
                continue
            seen.add(node.id)
            for form in _HAND_FORMS:
                m = ctx.match(form, node)
                if m is None:
                    continue
                d = direction_of(ctx, m.bindings["a"], m)
                # Without an offset each cos/sin is NT103's own rewrite.
                if d is None or d.offset == 0.0 or angle_needed_elsewhere(ctx, m):
                    break
                finding = self._hand_finding(ctx, m, d)
                if finding is not None:
                    yield finding
                break

    def _hand_finding(self, ctx: FileContext, m: Match, d: Direction) -> Finding | None:
        cos_node = next(n for n, info in m.calls if info.name == "cos")
        sin_node = next(n for n, info in m.calls if info.name == "sin")
        spelling = ctx.matcher.callee(cos_node).spelling
        precision = _precision(ctx, spelling, d)
        ck, sk = self._unit_complex(d, precision)
        folded = _folded(precision)
        x = wrap(text(d.x), precedence(d.x), 13)
        y = wrap(text(d.y), precedence(d.y), 13)
        if ctx.dialect.hypot:
            length = f"{spelled('hypot', spelling, ctx.dialect)}({text(d.x)}, {text(d.y)})"
        else:
            whole = _whole_vector(strip_parens(d.x), strip_parens(d.y))
            vec2 = "double2" if precision == "double" and ctx.dialect.name == "hlsl" else \
                ("dvec2" if precision == "double" else (ctx.dialect.vec2 or "vec2"))
            length = f"length({whole if whole is not None else f'{vec2}({text(d.x)}, {text(d.y)})'})"
        c = f"({combo(ctx, ck, x, -sk, y, folded)}) / {length}"
        s = f"({combo(ctx, sk, x, ck, y, folded)}) / {length}"
        edits = []
        for call, value in ((cos_node, c), (sin_node, s)):
            need = _required(call)
            edits.append(Edit(call.start_byte, call.end_byte, f"({value})" if 13 < need else value))
        base = ctx.replacement(m, text(m.node), UNSAFE, "", _ORIGIN)
        reason = _ORIGIN
        if precision == "long double" and _LONG_LITERAL.search(d.offset_text) and not _LITERAL.fullmatch(d.offset_text):
            reason += "; the offset's long double constants are folded in double before cos and sin of it are taken"
        fix = Fix(UNSAFE, f"Replace cos(a) with `{c}` and sin(a) with `{s}`", tuple(sorted(edits)), base.dead, reason)
        code = " ".join(text(m.node).split())
        message = (f"Rotation from atan2: `{code}` rotates by the angle of a direction plus a constant; "
                   f"cos and sin of it are the direction turned by (cos k, sin k), normalized")
        return ctx.finding(self, m.node, message, fix)


def _read_only_inside(m: Match, node: Node) -> bool:
    """Whether the locals the match went through are read nowhere but inside `node` (or in
    the chain of initializers itself): the angle is not needed for anything else."""
    chain = [(s.value.start_byte, s.value.end_byte) for s in m.through]
    return all(node.start_byte <= r.start_byte < node.end_byte or any(a <= r.start_byte < b for a, b in chain)
               for seen in m.through for r in seen.reads)


def _is_glm_vec2(ctx: FileContext, node: Node) -> bool:
    node = strip_parens(node)
    if node.type != "identifier":
        return False
    var = ctx.facts.variable_of(node)
    return var is not None and bool(re.search(r"\bglm::(?:[df]?vec2|[a-z]*vec2)\b", var.type_text))


def combo(ctx: FileContext, a: float | Decimal, x: str, b: float | Decimal, y: str, precision: str) -> str:
    """`a * x + b * y` with the signs folded into the operators and unit coefficients dropped."""
    def term(coefficient: float | Decimal, operand: str) -> tuple[bool, str]:
        magnitude = cast("float | Decimal", abs(coefficient))  # abs of a float is a float, of a Decimal a Decimal
        if isinstance(magnitude, Decimal):  # long double: 21 digits, rounded by the compiler
            written = f"{magnitude:.21g}"
            written += "" if any(c in written for c in ".e") else ".0"
            body = operand if magnitude == 1 else f"{written}L * {operand}"
            return coefficient < 0, body
        body = operand if magnitude == 1.0 else f"{literal(magnitude, precision, ctx)} * {operand}"
        return coefficient < 0 or (coefficient == 0 and str(coefficient).startswith("-")), body

    neg_a, first = term(a, x)
    neg_b, second = term(b, y)
    return f"{'-' if neg_a else ''}{first} {'-' if neg_b else '+'} {second}"


_LITERAL = re.compile(r"-?\(?-?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?[lL]?\)?")
_LONG_LITERAL = re.compile(r"(?:\d\.?\d*|\.\d+)(?:[eE][-+]?\d+)?[lL]\b")


def _folded(precision: str) -> str:
    return "float" if precision == "float" else "long double" if precision == "long double" else "double"


def _precision(ctx: FileContext, spelling: object, d: Direction) -> str:
    """angles.precision_of, telling long double apart (it counts it as double): `cosl`, or
    std:: overloads of long double operands."""
    found = precision_of(ctx, spelling, d.x)  # type: ignore[arg-type]
    if found != "double":
        return found
    for node in (d.x, d.y):
        for sub in iter_descendants(node):
            var = ctx.facts.variable_of(sub) if sub.type == "identifier" else None
            if var is not None and "long double" in " ".join(var.type_text.split()):
                return "long double" if ctx.dialect.references else found  # C's cos is double
    return found


def _exact_offset(d: Direction) -> Decimal:
    """The offset as the code writes it: a literal exactly (`0.1L`), else its double value."""
    written = d.offset_text.replace(" ", "")
    if _LITERAL.fullmatch(written):
        negative = written.count("-") % 2 == 1
        digits = written.replace("-", "").strip("()").rstrip("lLfF")
        try:
            value = Decimal(digits)
        except ArithmeticError:
            return Decimal(d.offset)
        return -value if negative else value
    return Decimal(d.offset)


def _required(node: Node) -> int:
    return required_precedence(node)


# --- NT204 ------------------------------------------------------------------------------------

_YAW_PITCH = ("atan2($p, $q)", "asin($p)", "atan($p)")


def _vector_base(node: Node) -> str | None:
    """The text of `v` when every field read in `node` is a field of one `v`."""
    bases = {text(argument) for sub in iter_descendants(node)
             if sub.type == "field_expression" and (argument := sub.child_by_field_name("argument")) is not None}
    return bases.pop() if len(bases) == 1 else None


class EulerFromDirection(Rule):
    """## What it does
    Finds yaw and pitch taken from a direction with atan2/asin (`yaw = atan2(d.x, d.z)`,
    `pitch = asin(d.y)`) and passed together to one call that composes a rotation or a basis
    (`glm::eulerAngleYX(yaw, pitch)`, `makeRotation(yaw, pitch)`, `Basis(yaw, pitch)`).

    ## Why is this bad?
    The rotation is a function of the direction alone: an orthonormal basis built from it with
    cross products (`basis_from_direction(normalize(d))` in the reference library) has no
    transcendental calls, no gimbal singularity at the poles (pitch = ±90°, where yaw is
    undefined and atan2 gives an arbitrary heading) and no NaN when |d.y| rounds past 1.

    ## Example
    ```cpp
    float yaw = std::atan2(d.x, d.z);
    float pitch = std::asin(d.y);
    glm::mat4 r = glm::eulerAngleYX(yaw, pitch);
    ```

    ## Use instead
    ```cpp
    glm::mat3 r = trigfree::basis_from_direction(glm::normalize(d));  // columns t, b, n
    ```

    ## Fix safety
    Display-only: which axis is "forward" and "up", the order of the Euler rotations and the
    handedness are conventions of the code's library that notrig cannot read; the basis must be
    built to match them (and its roll about the direction is a choice too).
    """

    code = "NT204"
    name = "euler-from-direction"
    summary = "yaw/pitch from `atan2`/`asin` of a direction fed to a rotation → a basis from cross products"
    needs = (b"atan", b"atan2", b"asin")
    display_only = True

    def check(self, ctx: FileContext) -> Iterator[Finding]:
        for node in ctx.calls(None):
            info = ctx.matcher.callee(node)
            if len(info.args) < 2 or info.constructor and not re.search(r"(?i)basis|quat|rot|mat|euler", info.raw):
                continue
            angles: list[str] = []
            through: list[SeenThrough] = []
            for arg in info.args:
                base = self._angle_base(ctx, arg, through)
                if base is not None:
                    angles.append(base)
            if len(angles) >= 2 and len(set(angles)) == 1 and not self._angles_read_elsewhere(node, through):
                yield self._finding(ctx, node, angles[0])

    @staticmethod
    def _angle_base(ctx: FileContext, arg: Node, through: list[SeenThrough]) -> str | None:
        for form in _YAW_PITCH:
            m = ctx.match(form, arg)
            if m is not None:
                parts = [m.bindings[k] for k in ("p", "q") if k in m.bindings]
                bases = {_vector_base(p) for p in parts}
                if len(bases) == 1 and None not in bases:
                    through.extend(m.through)
                    return bases.pop()
        return None

    @staticmethod
    def _angles_read_elsewhere(node: Node, through: list[SeenThrough]) -> bool:
        """Whether a local holding yaw or pitch is also read outside the call (a pixel
        coordinate, a printed heading): then the angles are wanted as angles."""
        inside = [(node.start_byte, node.end_byte)] + [(s.value.start_byte, s.value.end_byte) for s in through]
        return any(not any(a <= read.start_byte < b for a, b in inside)
                   for s in through for read in s.reads)

    def _finding(self, ctx: FileContext, node: Node, base: str) -> Finding:
        helper = "trigfree::basis_from_direction" if ctx.dialect.name in ("cpp", "cuda") else "basis_from_direction"
        normalize = spelled("normalize", callee(node, ctx.dialect).spelling, ctx.dialect)
        code = " ".join(text(node).split())
        code = code if len(code) <= 80 else code[:79] + "…"
        message = (f"Euler angles from a direction: `{code}` takes yaw and pitch of `{base}` with atan2/asin only to "
                   f"rebuild a rotation; build the basis from the direction with cross products instead "
                   f"(the axis convention must match)")
        fix = ctx.display_only(f"Use `{helper}({normalize}({base}))` (columns t, b, n), matching the code's forward/up axes",
                               "the forward/up axes, the rotation order and the handedness are the code's conventions, which notrig cannot read")
        return ctx.finding(self, node, message, fix)
