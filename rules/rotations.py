"""NT2: rotations built through an angle that two vectors already hold (NT201, NT202).

A rotation taking `a` onto `b` is often written `builder(acos(dot(a, b)), normalize(cross(a, b)))`
or spelled out from `cos(θ/2)`, `sin(θ/2)·axis` (a quaternion) or `cos θ`, `sin θ` (Rodrigues'
matrix). The cosine is the dot product and the sine the length of the cross product, so the
angle only goes in to come back out.

How the rules decide (one smell, one finding):
- the angle and the axis are found across the statements of one function, through the
  single-assignment locals the dataflow lets us see through;
- what a candidate computes is checked numerically: the expression is evaluated (a small
  interpreter over the tree: + - * /, unary minus, the math built-ins, dot/cross/normalize,
  vector constructors, component access, locals, and calls of functions defined in the file)
  with the two vectors of `acos(dot(a, b))` bound to fixed unit vectors. It must equal the
  rotation taking a onto b (or b onto a): as a 3x3 matrix row by row or column by column, or
  as a quaternion in w,x,y,z or x,y,z,w order. An opaque library builder is checked by its
  arguments instead: the angle must be acos(a·b) (in the builder's unit) and the axis parallel
  to ±a×b — the sign says which way it turns. So signs, operand orders, clamps, degrees and
  normalizations are all taken care of at once, and an axis that is not the cross product of
  the same vectors (or an angle from anywhere else) is simply not a match;
- NT202 reports what yields a quaternion (quaternion builders, quaternions by hand), NT201
  everything else (matrix builders, Eigen's AngleAxis, Rodrigues' matrix by hand).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar, TypeAlias, cast

from types import ModuleType
from notrig.linter import edits
from notrig.linter.dataflow import FunctionFacts, SeenThrough, Variable
from notrig.linter.fixes import Applicability, Edit, Fix, declaration_removal
from notrig.linter.patterns import same_expression
from notrig.linter.rule import FileContext, Finding, Rule
from notrig.linter.syntax import (
    PREC_UNARY,
    VALUE_TYPE,
    iter_descendants,
    nodes_of_types,
    number_value,
    precedence,
    strip_parens,
    text,
)
from tree_sitter import Node


class _LazyNumpy(ModuleType):
    """numpy, imported on first use: it costs about 0.1 s, which every `notrig check` would
    pay at start-up, and only files holding a rotation candidate evaluate anything."""

    def __getattr__(self, name: str) -> object:
        import numpy

        return getattr(numpy, name)


if TYPE_CHECKING:
    import numpy as np
else:
    np = _LazyNumpy("numpy")

UNSAFE, DISPLAY = Applicability.UNSAFE, Applicability.DISPLAY_ONLY

# --- what the configuration may add --------------------------------------------------------

_SPEC = re.compile(r"^\s*(?:(quat|quaternion|matrix)\s+)?([A-Za-z_][\w:]*)\s*\(([^()]*)\)\s*$")
_PARAM_WORD = re.compile(r"^[A-Za-z_]\w*$")


class AxisAngleFunctions(tuple):
    """The `axis-angle-functions` option: builders the user names, one string each,

        "[quat|matrix] NAME(PARAM, PARAM, ...)"

    where exactly one parameter is spelled `axis`, exactly one `angle` (radians) or `degrees`,
    and the others are any other words: "myrot(axis, angle)", "quat make_q(angle, axis)",
    "matrix rotate_deg(m, degrees, axis)". `quat` makes a finding NT202, `matrix` (the default)
    NT201."""

    @classmethod
    def from_config(cls, value: object) -> AxisAngleFunctions:
        if not isinstance(value, (list, tuple)):
            raise ValueError("must be a list of strings like \"myrot(axis, angle)\"")  # noqa: TRY004 - config reports ValueError
        for item in value:
            problem = spec_problem(item)
            if problem:
                raise ValueError(problem)
        return cls(value)


def spec_problem(item: object) -> str:
    """Why an `axis-angle-functions` entry is invalid, or ""."""
    example = 'e.g. "myrot(axis, angle)" or "quat make_q(degrees, axis)"'
    if not isinstance(item, str):
        return f"entries must be strings ({example}), not {type(item).__name__}"
    m = _SPEC.match(item)
    if m is None:
        return f"{item!r} is not `[quat|matrix] NAME(PARAM, ...)` ({example})"
    params = [p.strip() for p in m.group(3).split(",")]
    if not all(_PARAM_WORD.match(p) for p in params):
        return f"{item!r}: parameters must be single words ({example})"
    angles = [p for p in params if p in ("angle", "degrees")]
    if params.count("axis") != 1 or len(angles) != 1:
        return f"{item!r} needs exactly one parameter `axis` and one `angle` or `degrees` ({example})"
    return ""


# --- builders -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Builder:
    """A function that builds a rotation from an angle and an axis."""

    name: str  # the last word of the callee as written (`angleAxis`, `AngleAxisf`)
    nargs: int
    angle: int  # argument positions
    axis: int
    quaternion: bool  # what it returns: a quaternion (NT202) or a matrix / generic (NT201)
    library: str  # "glm", "eigen", ..., "file" (defined in this file), "config"
    degrees: bool = False
    definition: Node | None = field(default=None, compare=False, hash=False)
    normalizes: bool = False  # it divides the axis by its length itself (the knowledge table says)

    @property
    def code(self) -> str:
        return "NT202" if self.quaternion else "NT201"


def known_builders(ctx: FileContext) -> list[Builder]:
    """The axis-angle builders of the knowledge table (linter/knowledge, `[[builders]]`) for
    the file's language. `Quaternion` is Ogre's (angle, axis) and Godot's (axis, angle): both are
    tried, and the arguments say which one fits."""
    from notrig.linter.knowledge import for_language

    out = []
    for kb in for_language(ctx.dialect.name).builders:
        params = kb.shape.params[1:] if kb.shape.method else kb.shape.params
        angle = next((i for i, p in enumerate(params) if p in ("angle", "degrees")), None)
        if angle is None or "axis" not in params:
            continue
        out.append(Builder(kb.shape.name, len(params), angle, params.index("axis"), kb.result == "quaternion",
                           kb.family, params[angle] == "degrees", normalizes=kb.normalizes_axis))
    return out


def library_from_to(ctx: FileContext, library: str) -> tuple[str, str] | None:
    """The library's own trig-free rotation from a onto b (`[[from_to]]` in the knowledge
    table): its call, written with `a` and `b`, and what was checked about it; ("", why) when the
    library is known to have none."""
    from notrig.linter.knowledge import for_language

    known = for_language(ctx.dialect.name)
    ft = known.from_to.get(library)
    if ft is None:
        if any(lib.name == library for lib in known.libraries):
            return "", f"{library} has no from-to rotation in the knowledge table"
        return None
    shape = ft.shape
    if shape.method:
        receiver, *rest = shape.params
        call = f"{receiver}.{shape.callee}({', '.join(rest)})"
    else:
        call = f"{shape.callee}({', '.join(shape.params)})"
    unit = "; it needs unit inputs" if ft.unit_inputs else ""
    return call, f"{ft.checked}{unit}"


_HEADER = "trigfree.h"
_NEEDS = (b"acos", b"atan", b"atan2", b"asin")  # a rule can fire only where one of these is called

# --- numbers: what an expression computes ---------------------------------------------------


class _Unknown(Exception):
    """The interpreter met something it does not model: the candidate is not judged."""


_SWIZZLE = {c: i for group in ("xyzw", "rgba", "stpq") for i, c in enumerate(group)}
_GETTERS = {"x": 0, "y": 1, "z": 2, "w": 3, "getX": 0, "getY": 1, "getZ": 2, "getW": 3}
_MAX_DEPTH = 40

Value: TypeAlias = "float | np.ndarray"


def _normalize(v: np.ndarray) -> np.ndarray:
    with np.errstate(all="ignore"):
        return v / np.linalg.norm(v)


# The `type: ignore[misc]`s: mypy cannot infer a lambda of fixed arity beside the *args ones in
# one dict display ("Cannot infer type of lambda"); each alone type-checks.
_MATH: dict[str, Callable[..., Value]] = {
    "acos": lambda x: np.arccos(x),  # type: ignore[misc]
    "atan2": lambda *args: np.arctan2(*args),
    "asin": lambda x: np.arcsin(x),  # type: ignore[misc]
    "cos": lambda *args: np.cos(*args),
    "sin": lambda *args: np.sin(*args),
    "tan": lambda *args: np.tan(*args),
    "sqrt": lambda *args: np.sqrt(*args),
    "inversesqrt": lambda x: 1 / np.sqrt(x),  # type: ignore[misc]
    "abs": lambda *args: np.abs(*args),
    "dot": lambda a, b: float(np.dot(a, b)),  # type: ignore[misc]
    "cross": lambda a, b: np.cross(a, b),  # type: ignore[misc]
    "normalize": _normalize,
    "length": lambda v: float(np.linalg.norm(v)),  # type: ignore[misc]
    "clamp": lambda x, lo, hi: np.minimum(np.maximum(x, lo), hi),  # type: ignore[misc]
    "saturate": lambda x: np.minimum(np.maximum(x, 0.0), 1.0),  # type: ignore[misc]
    "min": lambda *args: np.minimum(*args),
    "max": lambda *args: np.maximum(*args),
    "fmin": lambda *args: np.minimum(*args),
    "fmax": lambda *args: np.maximum(*args),
    "fabs": lambda *args: np.abs(*args),
    "radians": lambda *args: np.radians(*args),
    "degrees": lambda *args: np.degrees(*args),
}
_COMPARE: dict[str, Callable[[float, float], bool]] = {
    "==": lambda x, y: x == y, "!=": lambda x, y: x != y, "<": lambda x, y: x < y,
    "<=": lambda x, y: x <= y, ">": lambda x, y: x > y, ">=": lambda x, y: x >= y,
    "&&": lambda x, y: bool(x) and bool(y), "||": lambda x, y: bool(x) or bool(y),
}
# Methods that normalize their receiver in place where called alone (Eigen, Bullet, Irrlicht,
# OpenSceneGraph, Godot `v.normalize()`, Unreal `v.Normalize()`).
_IN_PLACE_NORMALIZE = frozenset({"normalize", "Normalize", "normalise"})
_PASS_THROUGH = frozenset({"Radian", "Ogre::Radian", "static_cast", "float", "double"})


class Evaluator:
    """Evaluates expressions of one file numerically, with some of them bound to values."""

    def __init__(self, ctx: FileContext, bound: list[tuple[Node, np.ndarray]]) -> None:
        self.ctx = ctx
        self.bound = bound
        self.through: list[SeenThrough] = []
        self.depth = 0
        self.stale = False  # a value was read where what it reads has changed since

    def value(self, node: Node | None, env: dict[str, Value] | None = None) -> Value:
        if node is None:
            raise _Unknown("missing node")
        self.depth += 1
        try:
            if self.depth > _MAX_DEPTH:
                raise _Unknown("too deep")
            return self._value(strip_parens(node), env)
        except (TypeError, ValueError, IndexError, AttributeError, ZeroDivisionError) as error:
            # Shapes that do not fit (a vector where a scalar goes, a broken tree): not judged.
            raise _Unknown(str(error)) from None
        finally:
            self.depth -= 1

    def _value(self, node: Node, env: dict[str, Value] | None) -> Value:
        if env is None:
            for bound, vector in self.bound:
                if same_expression(bound, node):
                    return vector
        kind = node.type
        if kind == "number_literal" or (kind == "unary_expression" and number_value(node) is not None):
            value = number_value(node)
            if value is None:
                raise _Unknown(text(node))
            return value
        if kind == "identifier":
            return self._identifier(node, env)
        if kind == "unary_expression":
            op = node.child_by_field_name("operator")
            arg = self.value(node.child_by_field_name("argument"), env)
            if op is not None and op.type == "-":
                return -np.asarray(arg) if isinstance(arg, np.ndarray) else -float(arg)
            if op is not None and op.type == "+":
                return arg
            raise _Unknown(text(node))
        if kind == "binary_expression":
            return self._binary(node, env)
        if kind == "field_expression":
            return self._field(node, env)
        if kind == "subscript_expression":
            base = self.value(node.child_by_field_name("argument"), env)
            index = node.child_by_field_name("indices") or node.child_by_field_name("index")
            k = number_value(index.named_children[0] if index is not None and index.type == "subscript_argument_list"
                             and index.named_children else index) if index is not None else None
            if not isinstance(base, np.ndarray) or k is None or not 0 <= int(k) < base.size:
                raise _Unknown(text(node))
            return float(base[int(k)])
        if kind == "call_expression":
            return self._call(node, env)
        if kind in ("compound_literal_expression",):
            init = node.child_by_field_name("value") or next(
                (c for c in node.named_children if c.type == "initializer_list"), None)
            if init is None:
                raise _Unknown(text(node))
            return self.value(init, env)
        if kind == "initializer_list":
            return _concat([self.value(c, env) for c in node.named_children if c.type != "comment"])
        if kind == "cast_expression":
            return self.value(node.child_by_field_name("value"), env)
        if kind == "conditional_expression":
            # A guard (`parallel ? UnitY() : cross(n, x).normalized()`): the branch the sample takes.
            condition = self.value(node.child_by_field_name("condition"), env)
            if isinstance(condition, np.ndarray):
                raise _Unknown(text(node))
            return self.value(node.child_by_field_name("consequence" if condition else "alternative"), env)
        raise _Unknown(kind)

    def _identifier(self, node: Node, env: dict[str, Value] | None) -> Value:
        name = text(node)
        if env is not None:
            if name in env:
                return env[name]
            raise _Unknown(name)
        seen = self.ctx.facts.see_through(node)
        if seen is None:
            # What the value read changed since (`float t = asin(axis.norm()); axis.normalize();`):
            # the value where it stands, unless the vectors bound by their text are what changed.
            seen = self.ctx.facts.see_through(node, stale=True)
            bound_names = {text(n) for b, _ in self.bound for n in iter_descendants(b) if n.type == "identifier"}
            if seen is not None and not any(getattr(_variable_of_key(k), "name", None) in bound_names
                                            for k in seen.unstable):
                self.stale = True
            else:
                seen = None
        if seen is None:
            # `axis.normalize();` just before: the value the call normalized.
            facts = self.ctx.facts.facts_for(node)
            update = facts.method_update(node) if facts is not None else None
            if update is not None and update[0] in _IN_PLACE_NORMALIZE:
                vector = self.value(update[1])
                if isinstance(vector, np.ndarray):
                    return _normalize(vector)
            parts = _constructed(facts, node) if facts is not None else None
            if parts is not None:
                return _concat([self.value(p) for p in parts])
            raise _Unknown(name)
        self.through.append(seen)
        return self.value(seen.value)

    def _binary(self, node: Node, env: dict[str, Value] | None) -> Value:
        op = node.child_by_field_name("operator")
        left = self.value(node.child_by_field_name("left"), env)
        right = self.value(node.child_by_field_name("right"), env)
        kind = op.type if op is not None else ""
        if kind in _COMPARE:
            if isinstance(left, np.ndarray) or isinstance(right, np.ndarray):
                raise _Unknown(kind)
            return float(_COMPARE[kind](float(left), float(right)))
        with np.errstate(all="ignore"):
            if kind == "+":
                return np.add(left, right)
            if kind == "-":
                return np.subtract(left, right)
            if kind == "*":
                return np.multiply(left, right)
            if kind == "/":
                return np.divide(left, right)
        raise _Unknown(kind)

    def _field(self, node: Node, env: dict[str, Value] | None) -> Value:
        base = self.value(node.child_by_field_name("argument"), env)
        field = node.child_by_field_name("field")
        assert field is not None  # a field_expression always has its field (the grammar requires it)
        name = text(field)
        if not isinstance(base, np.ndarray) or not name or any(c not in _SWIZZLE for c in name):
            raise _Unknown(name)
        picks = [_SWIZZLE[c] for c in name]
        if max(picks) >= base.size:
            raise _Unknown(name)
        return float(base[picks[0]]) if len(picks) == 1 else base[picks].astype(float)

    def _call(self, node: Node, env: dict[str, Value] | None) -> Value:
        info = self.ctx.matcher.callee(node)
        fn = node.child_by_field_name("function")
        if info.name in _MATH:
            args = [self.value(a, env) for a in info.args]
            with np.errstate(all="ignore"):
                return _MATH[info.name](*args)
        raw = " ".join(text(fn).split()) if fn is not None else ""
        if fn is not None and fn.type == "field_expression" and info.raw in _GETTERS and not info.args:
            base = self.value(fn.child_by_field_name("argument"), env)
            if isinstance(base, np.ndarray) and _GETTERS[info.raw] < base.size:
                return float(base[_GETTERS[info.raw]])
            raise _Unknown(raw)
        if (raw in _PASS_THROUGH or re.fullmatch(r"static_cast\s*<\s*(?:float|double|long double|Real|Scalar)\s*>", raw)) \
                and len(info.args) == 1:
            return self.value(info.args[0], env)
        if raw in ("Degree", "Ogre::Degree") and len(info.args) == 1:
            return np.radians(self.value(info.args[0], env))
        definition = self.ctx_functions().get(raw.split("::")[-1])
        if definition is not None:
            return self._inline(definition, [self.value(a, env) for a in info.args])
        if info.constructor or VALUE_TYPE.match(raw) or re.match(r"^(?:\w+::)*[A-Z]\w*$", raw):
            if not info.args:
                raise _Unknown(raw)
            parts = [self.value(a, env) for a in info.args]
            if len(parts) == 1 and not isinstance(parts[0], np.ndarray):
                raise _Unknown(raw)  # vec3(s): a splat, whose size the call does not say
            return _concat(parts)
        raise _Unknown(raw)

    def ctx_functions(self) -> dict[str, Node]:
        return file_functions(self.ctx)

    def _inline(self, definition: Node, args: list[Value]) -> Value:
        """The value a call of a function of this file returns: its body is declarations
        and one return."""
        names = [p for _, p, _ in parameters(definition)]
        if len(names) != len(args):
            raise _Unknown("arity")
        env: dict[str, Value] = dict(zip(names, args))
        body = definition.child_by_field_name("body")
        for statement in body.named_children if body is not None else ():
            if statement.type == "comment":
                continue
            if statement.type == "declaration":
                for declarator in statement.children_by_field_name("declarator"):
                    if declarator.type != "init_declarator":
                        raise _Unknown("declaration without a value")
                    target = declarator.child_by_field_name("declarator")
                    assert target is not None  # an init_declarator always has its declarator (grammar)
                    name = text(target)
                    value = declarator.child_by_field_name("value")
                    env[name] = self.value(value, env)
                continue
            if statement.type == "return_statement":
                expr = next((c for c in statement.named_children if c.type != "comment"), None)
                if expr is None:
                    raise _Unknown("return")
                return self.value(expr, env)
            raise _Unknown(statement.type)
        raise _Unknown("no return")


def _constructed(facts: FunctionFacts, ident: Node) -> list[Node] | None:
    """The arguments of `Vec3 v(x, y, z);`, the one definition reaching `ident`, where the type is
    a vector type and nothing the arguments read is written anywhere in the function."""
    d = facts.sole_definition(ident)
    if d is None or d.node is None or d.node.type != "init_declarator":
        return None
    value = d.node.child_by_field_name("value")
    declaration = d.node.parent
    type_node = declaration.child_by_field_name("type") if declaration is not None else None
    if value is None or value.type != "argument_list" or type_node is None or \
            not VALUE_TYPE.match("".join(text(type_node).split())):
        return None
    args = [c for c in value.named_children if c.type != "comment"]
    for sub in (n for a in args for n in iter_descendants(a) if n.type == "identifier"):
        var = facts.resolve(sub)
        if var is not None and var.written:
            return None
    return args if len(args) >= 2 else None


def _variable_of_key(key: object) -> Variable | None:
    """The variable a reaching-definitions key is (or is a part of)."""
    while isinstance(key, tuple) and key and key[0] == "path":
        key = key[1]
    return key if isinstance(key, Variable) else None


def _concat(parts: list[Value]) -> np.ndarray:
    return np.concatenate([np.atleast_1d(np.asarray(p, dtype=float)).ravel() for p in parts])


def file_functions(ctx: FileContext) -> dict[str, Node]:
    """Functions defined in the file, by plain name (the first definition of each)."""

    def scan() -> dict[str, Node]:
        found: dict[str, Node] = {}
        for node in nodes_of_types(ctx.tree.language, ctx.root, frozenset({"function_definition"})):
            name = function_name(node)
            if name:
                found.setdefault(name.split("::")[-1], node)
        return found

    return ctx.shared("rotations.file_functions", scan)


def function_name(definition: Node) -> str:
    declarator = definition.child_by_field_name("declarator")
    while declarator is not None and declarator.type != "function_declarator":
        declarator = declarator.child_by_field_name("declarator")
    name = declarator.child_by_field_name("declarator") if declarator is not None else None
    return text(name) if name is not None else ""


def parameters(definition: Node) -> list[tuple[str, str, Node]]:
    """(type, name, node) of each parameter of a function definition."""
    declarator = definition.child_by_field_name("declarator")
    while declarator is not None and declarator.type != "function_declarator":
        declarator = declarator.child_by_field_name("declarator")
    params = declarator.child_by_field_name("parameters") if declarator is not None else None
    out = []
    for p in params.named_children if params is not None else ():
        if p.type != "parameter_declaration":
            continue
        type_node = p.child_by_field_name("type")
        ident = p.child_by_field_name("declarator")
        while ident is not None and ident.type != "identifier":
            ident = ident.child_by_field_name("declarator") or next(
                (c for c in ident.named_children if c.type == "identifier"), None)
        out.append((text(type_node) if type_node is not None else "", text(ident) if ident is not None else "", p))
    return out


def return_type(definition: Node) -> str:
    type_node = definition.child_by_field_name("type")
    return " ".join(text(type_node).split()) if type_node is not None else ""


# --- the rotation a candidate should compute ------------------------------------------------

# Pairs of vectors (normalized) a candidate is evaluated on, with distinct components, so that
# a layout or sign mistake cannot match by accident, and at angles of both hemispheres: acute
# (72.6, 81.1 degrees), obtuse (132.3, 167.8), within 1e-3 rad of parallel and of anti-parallel.
# An angle capped by `min(acos(d), pi/2)` agrees with acos(d) only below pi/2, an unnormalized
# `cross` axis is unit only at pi/2: no sample of one hemisphere can tell them apart.
_PAIRS = (
    ([0.3, -0.5, 0.8], [-0.6, 0.2, 0.7]),
    ([0.9, 0.1, -0.4], [0.2, 0.95, 0.3]),
    ([0.5, 0.7, -0.2], [-0.8, -0.1, 0.55]),
    ([-0.2, 0.9, 0.3], [0.25, -0.85, -0.1]),
)
_NEAR = 1e-3  # rad from parallel and from anti-parallel
_TOLERANCE = 1e-9


def _unit_pairs() -> list[tuple[np.ndarray, np.ndarray]]:
    pairs = [(_normalize(np.array(a)), _normalize(np.array(b))) for a, b in _PAIRS]
    a, b = pairs[0]
    w = _normalize(np.cross(a, b))  # turn a about w (perpendicular to a) by NEAR and by pi - NEAR
    for angle in (_NEAR, np.pi - _NEAR):
        turned = a * np.cos(angle) + np.cross(w, a) * np.sin(angle)  # Rodrigues, w . a = 0
        pairs.append((a, _normalize(turned)))
    return pairs


# Exactly anti-parallel: the angle is pi, the axis any perpendicular (a x b = 0, so no axis to
# compare). A builder's angle is checked there too; a value, whose rotation is not defined
# there, is not.
def _opposite_pair() -> tuple[np.ndarray, np.ndarray]:  # not a constant: numpy loads on first use
    return np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, -1.0])

def rotation_matrix(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """R with R·a = b, about a×b (Rodrigues)."""
    n = _normalize(np.cross(a, b))
    theta = np.arccos(np.dot(a, b))
    k = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
    return np.eye(3) + np.sin(theta) * k + (1 - np.cos(theta)) * (k @ k)


def quaternion_wxyz(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    n = _normalize(np.cross(a, b))
    half = np.arccos(np.dot(a, b)) / 2
    return np.concatenate([[np.cos(half)], np.sin(half) * n])


# What a flat list of components can equal: the rotation taking a onto b as a matrix row by
# row or column by column, or as a quaternion w first or last.
_LAYOUTS: dict[str, Callable[[np.ndarray, np.ndarray], np.ndarray]] = {
    "rows": lambda a, b: rotation_matrix(a, b).ravel(),
    "cols": lambda a, b: rotation_matrix(a, b).T.ravel(),
    "wxyz": quaternion_wxyz,
    "xyzw": lambda a, b: np.roll(quaternion_wxyz(a, b), -1),
}


def _layout(values: list[np.ndarray], pairs: list[tuple[np.ndarray, np.ndarray]],
            forward_first: bool = True) -> tuple[str, bool] | None:
    """(layout, forward): what the values are, the rotation taking a onto b (forward) or b
    onto a. R(b→a) is R(a→b) transposed, so a matrix matches both ways: the direction
    tried first wins (the axis' sign, where a builder's arguments say it)."""
    for forward in (forward_first, not forward_first):
        for name, expected in _LAYOUTS.items():
            if all(_close(v, expected(a, b) if forward else expected(b, a)) for v, (a, b) in zip(values, pairs)):
                return name, forward
    return None


def _close(value: np.ndarray, expected: np.ndarray) -> bool:
    return value.shape == expected.shape and bool(np.allclose(value, expected, atol=_TOLERANCE, rtol=0))


# --- finding acos(dot(a, b)) ----------------------------------------------------------------


# The angle between two vectors, as code computes it: acos of their dot, or the accurate
# atan2(length(cross), dot) NT302 writes (so a rotation stays found after that fix).
_ANGLES = frozenset({"acos", "atan2"})


def _find_call(ctx: FileContext, node: Node, names: frozenset[str], budget: list[int]) -> Node | None:
    """The first call of a canonical name in `names` in `node`, looking through stable locals."""
    stack = [node]
    while stack and budget[0] > 0:
        budget[0] -= 1
        current = stack.pop()
        if current.type == "call_expression" and ctx.matcher.callee(current).name in names:
            return current
        if current.type == "identifier":
            seen = ctx.facts.see_through(current) or ctx.facts.see_through(current, stale=True)
            if seen is not None:
                stack.append(seen.value)
            continue
        stack.extend(reversed(current.named_children))
    return None


def acos_dot_operands(ctx: FileContext, node: Node) -> tuple[Node, Node] | None:
    """The vectors a, b of an `acos(dot(a, b))` (or `atan2(…, dot(a, b))`) that `node`
    computes from, if any."""
    budget = [400]
    angle = _find_call(ctx, node, _ANGLES, budget)
    if angle is None:
        return None
    args = ctx.matcher.callee(angle).args
    dot = _find_call(ctx, args[-1], frozenset({"dot"}), budget) if args else None
    if dot is None:
        return None
    operands = ctx.matcher.callee(dot).args
    return (operands[0], operands[1]) if len(operands) == 2 else None


def asin_cross_operands(ctx: FileContext, node: Node) -> tuple[Node, Node] | None:
    """The vectors a, b of an `asin(length(cross(a, b)))` that `node` computes from: the angle
    between unit a and b where a·b ≥ 0 (its supplement beyond)."""
    budget = [400]
    angle = _find_call(ctx, node, frozenset({"asin"}), budget)
    args = ctx.matcher.callee(angle).args if angle is not None else []
    cross = _find_call(ctx, args[0], frozenset({"cross"}), budget) if len(args) == 1 else None
    operands = ctx.matcher.callee(cross).args if cross is not None else []
    return (operands[0], operands[1]) if len(operands) == 2 else None


def acos_component_operand(ctx: FileContext, node: Node) -> tuple[Node, int] | None:
    """The vector n and the index k of an `acos(n.z)` (`n.z()`, `n[2]`) that `node` computes
    from: the angle between unit n and the k-th coordinate axis, acos(n·e_k)."""
    angle = _find_call(ctx, node, frozenset({"acos"}), [400])
    args = ctx.matcher.callee(angle).args if angle is not None else []
    if len(args) != 1:
        return None
    arg = ctx.matcher.resolved(args[0])
    if arg.type == "field_expression" and (field := arg.child_by_field_name("field")) is not None \
            and text(field) in ("x", "y", "z"):
        base, k = arg.child_by_field_name("argument"), _SWIZZLE[text(field)]
    elif arg.type == "call_expression" and (fn := arg.child_by_field_name("function")) is not None and \
            fn.type == "field_expression" and not ctx.matcher.callee(arg).args and \
            ctx.matcher.callee(arg).raw in ("x", "y", "z", "getX", "getY", "getZ"):
        base, k = fn.child_by_field_name("argument"), _GETTERS[ctx.matcher.callee(arg).raw]
    elif arg.type == "subscript_expression":
        index = arg.child_by_field_name("indices") or arg.child_by_field_name("index")
        if index is not None and index.type == "subscript_argument_list":
            index = index.named_children[0] if len(index.named_children) == 1 else None
        value = number_value(index) if index is not None else None
        if value is None or value not in (0, 1, 2):
            return None
        base, k = arg.child_by_field_name("argument"), int(value)
    else:
        return None
    return (base, k) if base is not None else None


def _onto_axis(pairs: list[tuple[np.ndarray, np.ndarray]], k: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """The sample pairs turned so that b is the k-th coordinate axis (the angles are kept)."""
    e = np.zeros(3)
    e[k] = 1.0
    out = []
    for a, b in pairs:
        if np.allclose(b, -e):
            out.append((-a, e))  # a half turn about any perpendicular axis
            continue
        q = rotation_matrix(b, e) if not np.allclose(b, e) else np.eye(3)
        out.append((q @ a, e))
    return out


def _contains_acos(ctx: FileContext, node: Node) -> bool:
    return _find_call(ctx, node, _ANGLES | {"asin"}, [400]) is not None


# --- what was found -------------------------------------------------------------------------


@dataclass
class Candidate:
    code: str
    node: Node  # the expression replaced
    a: Node
    b: Node
    layout: str  # "rows"/"cols"/"wxyz"/... for values; "builder" for opaque builders
    forward: bool  # the rotation takes a onto b (else b onto a)
    through: list[SeenThrough]
    builder: Builder | None = None
    type_text: str = ""  # the result type a generic rewrite builds
    acute: bool = False  # the angle is asin(length(cross(a, b))): a onto b only where a·b ≥ 0
    stale: bool = False  # read through a value whose inputs changed before the rotation is built
    component: int | None = None  # acos(a.z): b is that coordinate axis (b is a's node again)

    @property
    def source(self) -> Node:
        return self.a if self.forward else self.b

    @property
    def target(self) -> Node:
        return self.b if self.forward else self.a


def _angle_vars(ctx: FileContext, through: list[SeenThrough]) -> list[Variable]:
    found: list[Variable] = []
    for seen in through:
        if seen.variable not in found and _contains_acos(ctx, seen.value):
            found.append(seen.variable)
    return found


def angle_used_elsewhere(ctx: FileContext, node: Node, through: list[SeenThrough]) -> bool:
    """Whether a local holding the angle (or a function of it) is read outside the rotation:
    returned, stored, printed, or fed to something else (a slerp). Then the angle is wanted
    as an angle and the trigonometry is legitimate."""
    inside = [(node.start_byte, node.end_byte)] + [(s.value.start_byte, s.value.end_byte) for s in through]
    for var in _angle_vars(ctx, through):
        for read in var.reads:
            if not any(a <= read.start_byte < b for a, b in inside):
                return True
    return False


# --- the rule -------------------------------------------------------------------------------


def _builder_tail(ctx: FileContext, call: Node) -> str:
    fn = call.child_by_field_name("function")
    if fn is None:
        return ""
    if fn.type == "field_expression":
        field = fn.child_by_field_name("field")
        assert field is not None  # a field_expression always has its field (the grammar requires it)
        return text(field)
    raw = re.sub(r"<[^<>]*>$", "", " ".join(text(fn).split()).replace(" ", ""))
    return raw.split("::")[-1]


def _angle_param_index(params: list[tuple[str, str, Node]]) -> tuple[int, int, bool] | None:
    """(angle, axis, degrees) positions of a file function named for an axis and an angle."""
    scalars = [i for i, (t, _, _) in enumerate(params) if re.search(r"\b(?:float|double|half|Real|real|btScalar|f32|f64)\b", t)]
    vectors = [i for i, (t, _, _) in enumerate(params) if i not in scalars]
    if len(scalars) != 1 or len(vectors) != 1:
        return None
    name = params[scalars[0]][1].lower()
    return scalars[0], vectors[0], "deg" in name


def _config_builders(ctx: FileContext, rule: type[Rule]) -> list[Builder]:
    out = []
    # The option is an AxisAngleFunctions (a tuple: config validates it) or the default ().
    for spec in cast("tuple[object, ...]", ctx.option(rule, "axis-angle-functions")) or ():
        m = _SPEC.match(spec) if isinstance(spec, str) and not spec_problem(spec) else None
        if m is None:
            continue
        params = [p.strip() for p in m.group(3).split(",")]
        angle = next(i for i, p in enumerate(params) if p in ("angle", "degrees"))
        name = m.group(2).split("::")[-1]
        quaternion = (m.group(1) or "matrix").startswith("quat")
        out.append(Builder(name, len(params), angle, params.index("axis"), quaternion, "config",
                           params[angle] == "degrees", file_functions(ctx).get(name)))
    return out


_SCALAR_TYPE = re.compile(r"\b(?:float|double|half|Real|real|btScalar|f32|f64)\b")
_ANGLE_PARAM = re.compile(r"(?i)^(?:angle|theta|phi|ang|rad|radians|deg|degrees|\w*_angle|angle_\w*)$")


def _named_positions(params: list[tuple[str, str, Node]]) -> tuple[int, int, bool] | None:
    """(angle, axis, degrees) positions of a file function whose parameters say it: one
    floating-point parameter named for an angle (`angle`, `theta`, `deg`), one other named for
    an axis (`rotate_vector(axis, angle, v, out)`); the others are anything."""
    angles = [i for i, (t, n, _) in enumerate(params) if _SCALAR_TYPE.search(t) and _ANGLE_PARAM.match(n)]
    axes = [i for i, (t, n, _) in enumerate(params) if "axis" in n.lower() and not _SCALAR_TYPE.search(t)]
    if len(angles) != 1 or len(axes) != 1:
        return None
    return angles[0], axes[0], "deg" in params[angles[0]][1].lower()


def _file_builders(ctx: FileContext) -> list[Builder]:
    out = []
    for name, definition in file_functions(ctx).items():
        lower = name.lower()
        params = parameters(definition)
        if "axis" in lower and "angle" in lower:
            positions = _angle_param_index(params) or _named_positions(params)
        else:
            positions = _named_positions(params)
        if positions is None:
            continue
        angle, axis, degrees = positions
        quaternion = bool(re.search(r"quat", return_type(definition), re.IGNORECASE))
        out.append(Builder(name, len(params), angle, axis, quaternion, "file", degrees, definition))
    return out


def candidates(ctx: FileContext, rule: type[Rule]) -> list[Candidate]:
    """Every rotation built through an angle in the file (both codes), computed once."""
    return ctx.shared("rotations.candidates",
                      lambda: list(_scan(ctx, rule)) if any(n in ctx.src for n in _NEEDS) else [])


def _scan(ctx: FileContext, rule: type[Rule]) -> Iterator[Candidate]:
    builders: dict[str, list[Builder]] = {}
    for b in (*_config_builders(ctx, rule), *_file_builders(ctx), *known_builders(ctx)):
        builders.setdefault(b.name, []).append(b)
    taken: list[Candidate] = []
    for call in ctx.calls(None):
        options = builders.get(_builder_tail(ctx, call))
        if not options:
            continue
        for builder in options:
            found = _builder_call(ctx, call, builder)
            if found is not None:
                taken.append(found)
                break
    for tail, args, node in _constructor_declarations(ctx):
        for builder in builders.get(tail, ()):
            if builder.definition is None:
                found = _builder_call(ctx, node, builder, args)
                if found is not None:
                    taken.append(found)
                    break
    for node in _value_candidates(ctx):
        if any(c.node.start_byte <= node.start_byte and node.end_byte <= c.node.end_byte for c in taken):
            continue
        found = _by_value(ctx, node)
        if found is not None:
            taken = [c for c in taken if not (node.start_byte <= c.node.start_byte and c.node.end_byte <= node.end_byte)]
            taken.append(found)
    taken.sort(key=lambda c: c.node.start_byte)
    yield from (c for c in taken if not angle_used_elsewhere(ctx, c.node, c.through))


def _constructor_declarations(ctx: FileContext) -> Iterator[tuple[str, list[Node], Node]]:
    """`Eigen::AngleAxisf r(angle, axis);`: a variable built by its type's constructor, as
    (the type's last word, the arguments, the parenthesized list). The grammar reads the list as
    arguments where one is a call, and as parameters (a function declaration) where all are
    names or types: those are the values the dataflow parsed again (dataflow.py, direct
    initializations), whose calls are given too, as (the callee's last word, arguments, call)."""
    if "std::" not in ctx.dialect.namespaces:
        return
    for declaration in nodes_of_types(ctx.tree.language, ctx.root, frozenset({"declaration"})):
        type_node = declaration.child_by_field_name("type")
        if type_node is None:
            continue
        tail = re.sub(r"<[^<>]*>$", "", "".join(text(type_node).split())).split("::")[-1]
        for declarator in declaration.children_by_field_name("declarator"):
            value = declarator.child_by_field_name("value") if declarator.type == "init_declarator" else None
            if value is not None and value.type == "argument_list":
                yield tail, [c for c in value.named_children if c.type != "comment"], value
            elif declarator.type == "function_declarator" and (params := declarator.child_by_field_name("parameters")):
                facts = ctx.facts.facts_for(declaration)
                var = facts.variable_at_declarator(declarator) if facts is not None else None
                if var is not None and var.value is not None:
                    yield tail, _comma_operands(var.value), params
                    # `Eigen::Affine3f t(Eigen::AngleAxisf(angle, axis));`: calls only the value parsed again holds.
                    for call in (n for n in iter_descendants(var.value) if n.type == "call_expression"):
                        yield _builder_tail(ctx, call), list(ctx.matcher.callee(call).args), call


def _comma_operands(node: Node) -> list[Node]:
    out: list[Node] = []
    while node.type == "comma_expression":
        left, right = node.child_by_field_name("left"), node.child_by_field_name("right")
        if left is None or right is None:
            break
        out.append(left)
        node = right
    return [*out, node]


def _builder_call(ctx: FileContext, call: Node, builder: Builder, arguments: list[Node] | None = None) -> Candidate | None:
    args = ctx.matcher.callee(call).args if arguments is None else arguments
    if len(args) != builder.nargs:
        return None
    operands = acos_dot_operands(ctx, args[builder.angle])
    acute = False  # the angle is asin(|a×b|): the angle between a and b only where a·b ≥ 0
    if operands is None:
        operands = asin_cross_operands(ctx, args[builder.angle])
        acute = True
    component: int | None = None  # acos(n.z): the angle between n and the z axis
    if operands is None:
        found_component = acos_component_operand(ctx, args[builder.angle])
        if found_component is None:
            return None
        acute = False
        operands = (found_component[0], found_component[0])
        component = found_component[1]
    pairs = _unit_pairs()
    opposite = _opposite_pair()
    if component is not None:
        pairs, (opposite,) = _onto_axis(pairs, component), _onto_axis([opposite], component)

    def bind(a: np.ndarray, b: np.ndarray) -> list[tuple[Node, np.ndarray]]:
        return [(operands[0], a)] if component is not None else [(operands[0], a), (operands[1], b)]

    through: list[SeenThrough] = []
    signs = set()
    stale = False
    # A file's own builder (with a definition) is judged by what it returns, below.
    normalizes = builder.definition is not None or builder.normalizes
    for a, b in [*pairs, opposite]:
        ev = Evaluator(ctx, bind(a, b))
        try:
            angle = ev.value(args[builder.angle])
            axis = ev.value(args[builder.axis])
        except _Unknown:
            return None
        if acute:
            expected = np.arcsin(np.clip(np.linalg.norm(np.cross(a, b)), -1.0, 1.0))
        else:
            expected = np.arccos(np.clip(np.dot(a, b), -1.0, 1.0))
        if builder.degrees:
            expected = np.degrees(expected)
        if not isinstance(axis, np.ndarray) or axis.shape != (3,) or np.size(angle) != 1:
            return None
        turn = float(np.asarray(angle).ravel()[0])
        if np.isclose(turn, expected, atol=1e-9):
            sign = 1.0
        elif acute and np.isclose(turn, -expected, atol=1e-9):
            # `-asin(length(cross(a, b)))` about a×b: the angle about the opposite axis (reported
            # without a fix; a negated acos stays quiet, as before).
            sign = -1.0
        else:
            return None  # not the angle between a and b (capped, offset, scaled): another rotation
        if a is opposite[0]:
            continue  # a x b = 0: any perpendicular axis is right
        direction = sign * _normalize(np.cross(a, b))
        with np.errstate(all="ignore"):
            length = np.linalg.norm(axis)
            unit = axis / length
        if not normalizes and not np.isclose(length, 1.0, atol=1e-9):
            return None  # a longer axis builds another rotation (a scaled quaternion) there
        stale = stale or ev.stale
        if np.allclose(unit, direction, atol=1e-9):
            signs.add(True)
        elif np.allclose(unit, -direction, atol=1e-9):
            signs.add(False)
        else:
            return None
        through = ev.through
    if len(signs) != 1:
        return None
    forward = signs.pop()
    layout = "builder"
    type_text = ""
    code = builder.code
    if builder.definition is not None:
        # A function of this file: what it returns decides the layout of the rewrite.
        values = []
        for a, b in pairs:
            ev = Evaluator(ctx, bind(a, b))
            try:
                values.append(np.atleast_1d(np.asarray(ev.value(call), dtype=float)))
            except _Unknown:
                values = []
                break
        found = _layout(values, pairs, forward) if values else None
        if found is not None:
            layout, forward = found
            code = "NT202" if layout in ("wxyz", "xyzw") else "NT201"
        else:
            layout = "opaque"
        type_text = return_type(builder.definition)
    return Candidate(code, call, operands[0], operands[1], layout, forward, through, builder, type_text, acute, stale,
                     component)


def _value_candidates(ctx: FileContext) -> Iterator[Node]:
    """Expressions that may build a rotation by hand: constructors and brace lists."""
    for call in ctx.calls(None):
        info = ctx.matcher.callee(call)
        function = call.child_by_field_name("function")
        assert function is not None  # a call_expression always has its function (the grammar requires it)
        raw = " ".join(text(function).split())
        if len(info.args) >= 2 and (info.constructor or VALUE_TYPE.match(raw)) and raw not in file_functions(ctx):
            yield call
    kinds = frozenset({"compound_literal_expression", "initializer_list"})
    for node in nodes_of_types(ctx.tree.language, ctx.root, kinds):
        if node.type == "initializer_list" and (node.parent is None or node.parent.type not in ("return_statement", "init_declarator")):
            continue
        yield node


def _value_type(ctx: FileContext, node: Node) -> str:
    """The type a hand-built value has, as written (`Quat`, `glm::quat`, `Mat3`)."""
    if node.type == "call_expression":
        function = node.child_by_field_name("function")
        assert function is not None  # a call_expression always has its function (the grammar requires it)
        return " ".join(text(function).split())
    if node.type == "compound_literal_expression":
        t = node.child_by_field_name("type")
        return " ".join(text(t).split()) if t is not None else ""
    parent = node.parent
    if parent is not None and parent.type == "return_statement":
        function = ctx.facts.function_of(node)
        return return_type(function) if function is not None else ""
    if parent is not None and parent.type == "init_declarator" and parent.parent is not None:
        t = parent.parent.child_by_field_name("type")
        return " ".join(text(t).split()) if t is not None else ""
    return ""


def _by_value(ctx: FileContext, node: Node) -> Candidate | None:
    operands = acos_dot_operands(ctx, node)
    if operands is None:
        return None
    pairs = _unit_pairs()
    values = []
    through: list[SeenThrough] = []
    stale = False
    for a, b in pairs:
        ev = Evaluator(ctx, [(operands[0], a), (operands[1], b)])
        try:
            values.append(np.atleast_1d(np.asarray(ev.value(node), dtype=float)))
        except _Unknown:
            return None
        through = ev.through
        stale = stale or ev.stale
    found = _layout(values, pairs)
    if found is None:
        return None
    layout, forward = found
    code = "NT202" if layout in ("wxyz", "xyzw") else "NT201"
    return Candidate(code, node, operands[0], operands[1], layout, forward, through, None, _value_type(ctx, node),
                     stale=stale)


# --- fixes ----------------------------------------------------------------------------------

_ANTIPARALLEL = ("the rotation is rebuilt from dot and cross alone: near anti-parallel vectors it "
                 "turns about another axis perpendicular to both (any is right, the original's is "
                 "noise there), and it assumes unit vectors, as acos(dot(a, b)) does")


def _is_unit(ctx: FileContext, node: Node) -> bool:
    """Whether the value is known to be unit length: a normalize() (maybe through locals)."""
    resolved = ctx.matcher.resolved(node)
    if resolved.type != "call_expression":
        return False
    info = ctx.matcher.callee(resolved)
    # `Eigen::Vector3f::UnitY()`: a coordinate axis.
    return info.name == "normalize" or (not info.args and re.search(r"::Unit[XYZW]$", info.raw) is not None)


def _reference_definition(ctx: FileContext, name: str) -> str | None:
    try:
        from notrig.rules.reference import definition
    except ImportError:
        return None
    try:
        text_ = definition(ctx.language.name, name)
    except (KeyError, ValueError):
        return None
    # Helpers another pasted function already brought in are not pasted twice.
    blocks = re.findall(r"^// trigfree:begin (\w+)\n.*?^// trigfree:end \1\n", text_, re.MULTILINE | re.DOTALL)
    if not blocks:
        return text_
    kept = [m.group(0) for m in re.finditer(r"^// trigfree:begin (\w+)\n.*?^// trigfree:end \1\n", text_, re.MULTILINE | re.DOTALL)
            if f"// trigfree:begin {m.group(1)}\n".encode() not in ctx.src]
    return "\n".join(kept)


def _include_edit(ctx: FileContext, header: str, near: Node, after: re.Pattern[str] | None = None) -> Edit | None:
    """`#include "trigfree.h"` for the use `near` (linter/edits.py places it); with `after`,
    an include of it that comes before the library's own (glm, Eigen) does not count: the
    header adds that library's overloads only when it comes after it."""
    return edits.include(ctx, header, near, after)


def _dead(ctx: FileContext, through: list[SeenThrough]) -> tuple:
    dead = []
    seen: set[int] = set()
    for s in through:
        if id(s.variable) in seen:
            continue
        seen.add(id(s.variable))
        removal = declaration_removal(s.variable, ctx.src, ctx.dialect)
        if removal is not None:
            dead.append(removal)
    return tuple(dead)


@dataclass(frozen=True)
class Rewrite:
    content: str
    applicability: Applicability
    reason: str
    helper: Edit | None = None


def _rewrite(ctx: FileContext, c: Candidate) -> Rewrite:
    src, dst = text(c.source), text(c.target)
    if c.acute:
        return Rewrite("", DISPLAY, f"asin(|a×b|) is the angle between `{src}` and `{dst}` only where their dot is "
                                    "≥ 0, beyond it the rotation turns by π minus it: where the rotation taking one "
                                    "onto the other is meant, build it from the vectors (`notrig reference`); "
                                    "else build it from cos = |a·b| and sin = |a×b| without the angle")
    if c.component is not None:
        axis = "xyz"[c.component]
        return Rewrite("", DISPLAY, f"acos of a coordinate of `{src}` is its angle to the {axis} axis: build the "
                                    f"rotation between `{src}` and the {axis} axis from the vectors (the reference "
                                    "function, `notrig reference`), with the axis written in the library's type")
    if c.stale:
        return Rewrite("", DISPLAY, "the angle or the axis is computed from values changed before the rotation "
                                    "is built: build the rotation from the vectors where they are computed")
    unit = _is_unit(ctx, c.source) and _is_unit(ctx, c.target)
    library = c.builder.library if c.builder is not None else _library_of_type(c.type_text)
    cpp = "std::" in ctx.dialect.namespaces
    if library == "glm" and cpp:
        return _glm_rewrite(ctx, c, src, dst, unit)
    if library == "eigen" and cpp:
        return _eigen_rewrite(ctx, c, src, dst, unit)
    from_to = library_from_to(ctx, library) if library else None
    if from_to is not None:
        api, checked = from_to
        if not api:
            return Rewrite("", DISPLAY, f"{checked}: build the rotation with the reference function "
                                         "(`notrig reference`)")
        call = api.replace("a", src, 1).replace("b", dst, 1) if api.startswith("a.") else \
            api.replace("(a, b)", f"({src}, {dst})")
        return Rewrite(call, DISPLAY, f"{checked}; the library is not installed here, so the rewrite "
                                      "cannot be compiled and run")
    if c.layout in ("builder", "opaque"):
        why = "its body could not be evaluated" if c.layout == "opaque" else "it is not defined in this file"
        return Rewrite("", DISPLAY, f"the layout and sign convention of `{c.builder.name if c.builder else ''}` "
                                    f"cannot be known ({why}): use the reference function that matches it")
    if ctx.dialect.helper_style == "paste":
        return _shader_rewrite(ctx, c, src, dst, unit)
    if ctx.dialect.references and not cpp:
        return Rewrite("", DISPLAY, "the reference library has no version for this language")
    if not cpp or not c.type_text:
        return Rewrite("", DISPLAY, "the C reference functions write into an array "
                                    "(`trigfree_rotation_align(from, to, out)`): declare one and call it")
    quat = "quat_from_to_unit" if unit else "quat_from_to"
    function = {"rows": "rotation_align_rows", "cols": "rotation_align_cols",
                "wxyz": f"{quat}_wxyz", "xyzw": f"{quat}_xyzw"}[c.layout]
    content = f"trigfree::{function}<{c.type_text}>({src}, {dst})"
    return Rewrite(content, UNSAFE, _ANTIPARALLEL + "; needs trigfree.h", _include_edit(ctx, _HEADER, c.node))


def _library_of_type(type_text: str) -> str:
    if type_text.startswith("glm::"):
        return "glm"
    if type_text.startswith("Eigen::"):
        return "eigen"
    return ""


def _glm_rewrite(ctx: FileContext, c: Candidate, src: str, dst: str, unit: bool) -> Rewrite:
    """glm code gets the reference library's glm overloads, not glm::rotation: near anti-parallel
    vectors glm::rotation returns a quaternion that is not unit (its w = sqrt(2(1 + a·b))/2 has
    the rounding of 1 + a·b, its vector part does not), so the matrix it casts to is scaled:
    wrong by up to 1.7e7 eps near anti-parallel in float (bench/rotations.py)."""
    reason = ("the reference function (trigfree.h's glm overload) is used instead of glm::rotation, which "
              "returns a non-unit quaternion near anti-parallel vectors; " + _ANTIPARALLEL)
    helper = _include_edit(ctx, _HEADER, c.node, re.compile(r"^glm/"))
    quat = f"trigfree::{'quat_from_to_unit' if unit else 'quat_from_to'}({src}, {dst})"
    matrix = f"trigfree::rotation_align({src}, {dst})"
    if c.layout in ("wxyz", "builder") and (c.builder is None or c.builder.quaternion):
        return Rewrite(quat, UNSAFE, reason, helper)
    if c.builder is not None and c.builder.name == "rotate":
        args = ctx.matcher.callee(c.node).args
        if len(args) == 3:
            base = args[0]
            if re.search(r"quat", _type_of(ctx, base)):
                return Rewrite(f"{_operand(base)} * {quat}", UNSAFE, reason, helper)
            return Rewrite(f"{_operand(base)} * glm::mat4({matrix})", UNSAFE, reason, helper)
        return Rewrite(f"glm::mat4({matrix})", UNSAFE, reason, helper)
    if c.layout == "cols" and c.type_text.startswith("glm::mat3"):  # glm's mat3(...) takes columns
        return Rewrite(matrix, UNSAFE, reason, helper)
    if c.layout == "rows" and c.type_text.startswith("glm::mat3"):
        return Rewrite(f"glm::transpose({matrix})", UNSAFE, reason, helper)
    return Rewrite("", DISPLAY, "a glm value in an unusual layout: build it with trigfree::quat_from_to_unit(a, b)")


def _eigen_rewrite(ctx: FileContext, c: Candidate, src: str, dst: str, unit: bool) -> Rewrite:
    """Eigen code gets the reference library's Eigen overload, a quaternion (usable where an
    AngleAxis is: `q * v`, `q.toRotationMatrix()`, `q.matrix()`), not Quaternion::FromTwoVectors:
    FromTwoVectors does not normalize the quaternion it builds (s/2, a×b/s), so the rounding of
    1 + a·b scales the rotation, and below a·b = -1 + dummy_precision its SVD axis has either
    sign, which maps a onto b only up to twice π minus the angle (bench/rotations.py)."""
    reason = ("the reference function (trigfree.h's Eigen overload) is used instead of "
              "Quaternion::FromTwoVectors, which is off by up to 1.7e4 eps in float where a·b nears -1; "
              + _ANTIPARALLEL)
    helper = _include_edit(ctx, _HEADER, c.node, re.compile(r"^(?:Eigen|eigen3)/"))
    if c.builder is not None or c.layout == "wxyz":
        return Rewrite(f"trigfree::{'quat_from_to_unit' if unit else 'quat_from_to'}({src}, {dst})", UNSAFE, reason, helper)
    return Rewrite("", DISPLAY, "an Eigen value in an unusual layout: build it with trigfree::quat_from_to_unit(a, b)")


def _operand(node: Node) -> str:
    """`node` as the left operand of `*`."""
    return text(node) if precedence(node) >= PREC_UNARY else f"({text(node)})"


def _type_of(ctx: FileContext, node: Node) -> str:
    node = strip_parens(node)
    if node.type == "identifier":
        var = ctx.facts.variable_of(node)
        return var.type_text if var is not None else ""
    if node.type == "call_expression":
        function = node.child_by_field_name("function")
        assert function is not None  # a call_expression always has its function (the grammar requires it)
        return text(function)
    return ""


def _shader_rewrite(ctx: FileContext, c: Candidate, src: str, dst: str, unit: bool) -> Rewrite:
    columns = ctx.dialect.matrix_columns
    if c.layout in ("rows", "cols"):
        name = "rotation_align"
        direct = (c.layout == "cols") == columns  # the written list is the mathematical R
        content = f"{name}({src}, {dst})" if direct else f"transpose({name}({src}, {dst}))"
    else:
        name = "quat_from_to_unit" if unit else "quat_from_to"
        content = f"{name}({src}, {dst})" + ("" if c.layout == "xyzw" else ".wxyz")
    definition = _reference_definition(ctx, name)
    if definition is None:
        return Rewrite(content, DISPLAY, "the reference library's text is not available in this installation "
                                         "(`notrig reference`)")
    reason = _ANTIPARALLEL + f"; pastes the reference function {name} once"
    return Rewrite(content, UNSAFE, reason, ctx.helper(name, definition, _HEADER, c.node))


def _finding(rule: Rule, ctx: FileContext, c: Candidate) -> Finding:
    rewrite = _rewrite(ctx, c)
    shown = c.node
    if c.node.type in ("argument_list", "parameter_list"):
        # `Eigen::AngleAxisf r(angle, axis)`: the constructor's arguments are replaced by the value.
        if rewrite.content:
            rewrite = Rewrite(f"({rewrite.content})", rewrite.applicability, rewrite.reason, rewrite.helper)
        while shown.parent is not None and shown.type != "declaration":
            shown = shown.parent
    what = f"`{' '.join(text(shown).split())[:70]}`"
    if rewrite.content:
        message = f"Replace with `{rewrite.content}`"
    else:
        message = "Build the rotation from dot and cross"
    if rewrite.applicability is DISPLAY or not rewrite.content:
        fix = ctx.display_only(message, rewrite.reason)
    else:
        edits: tuple[Edit, ...] = (Edit(c.node.start_byte, c.node.end_byte, rewrite.content),)
        if rewrite.helper is not None:
            edits += (rewrite.helper,)
            if ctx.dialect.helper_style == "include":
                message += f" (adds `#include \"{_HEADER}\"`; `notrig reference --lang {ctx.language.name}` prints it)"
        fix = Fix(rewrite.applicability, message, edits, _dead(ctx, c.through), rewrite.reason)
    kind = "quaternion" if c.code == "NT202" else "rotation"
    suggestion = f", use `{rewrite.content}`" if rewrite.content else ""
    through_ = "asin(length(cross(…)))" if c.acute else "acos of a coordinate" if c.component is not None else \
        "acos(dot(…))"
    text_ = f"A {kind} built through {through_}: {what} only undoes the angle{suggestion}"
    claims = [(s.value.start_byte, s.value.end_byte) for s in c.through if _contains_acos(ctx, s.value)]
    return ctx.finding(rule, c.node, text_, fix, claims)


_DOC_COMMON = """

    **How it is found.** Across the statements of one function, through single-assignment locals: the angle and
    the axis may be separate variables, clamped or not (`clamp`, `saturate`, `min(max(…))`),
    normalized or not, the dot and cross operands in either order or negated, in degrees or
    radians (`degrees(acos(…))` fed to a builder taking degrees). What the code computes is
    checked numerically on fixed unit vectors (see rules/rotations.py), so an axis that is not
    the cross product of the same vectors, or an angle from elsewhere, is not a finding. The
    rule is quiet when a local holding the angle is also read elsewhere (returned, stored,
    printed, passed to a slerp): the angle is then wanted as an angle.

    Builders: the catalog's list (glm `angleAxis`, `rotate`; Eigen `AngleAxis{f,d}`; Ogre
    `Quaternion(angle, axis)`, `FromAngleAxis`; raylib `QuaternionFromAxisAngle`,
    `MatrixRotate`; Godot `Quaternion(axis, angle)`, `Basis`; Unreal `FQuat`; DirectXMath
    `XMQuaternionRotationAxis/Normal`, `XMMatrixRotationAxis/Normal`; Bullet `btQuaternion`,
    `setRotation`; three.js `setFromAxisAngle`), any function of the same file whose name holds
    "axis" and "angle" (its one floating-point parameter is the angle, in degrees when its name
    holds "deg"), and the option `axis-angle-functions`:

    ```toml
    [tool.notrig]
    axis-angle-functions = ["myrot(axis, angle)", "quat make_q(degrees, axis)"]
    ```
    one string per builder, `[quat|matrix] NAME(PARAM, ...)` with one parameter `axis` and
    one `angle` (radians) or `degrees`; `quat` reports NT202, `matrix` (default) NT201.

    NT202 takes what yields a quaternion (quaternion builders, `vec4`/`quat` built from
    cos(θ/2) and sin(θ/2)·axis), NT201 the rest (matrix builders, Eigen's AngleAxis, Rodrigues'
    matrix written out): one smell, one finding. The NT1 round trips inside such a rotation
    (`cos(acos(d))` in Rodrigues' matrix, `cos(acos(d)/2)` in a quaternion) are left to it.
    """

_FIX_SAFETY = """

    ## Fix safety
    Unsafe, always: the rewrite assumes unit vectors (as `acos(dot(a, b))` does) and differs
    where the vectors are nearly opposite, where any axis perpendicular to both is right and
    the original's axis is rounding noise; it also needs the reference library
    (`#include "trigfree.h"`, or the function pasted once in a shader).
    - glm and Eigen code get the reference library's overloads for their types:
      `trigfree::quat_from_to_unit(a, b)` (a glm::quat / Eigen::Quaternionf; `quat_from_to`
      when the inputs are not normalize() calls) and `trigfree::rotation_align(a, b)` (a
      glm::mat3); `glm::rotate(m, angle, axis)` becomes `m * glm::mat4(trigfree::rotation_align(a, b))`.
      Not the libraries' own functions, though both are trig-free: glm::rotation
      (gtx/quaternion.inl, checked: Stan Melax's (s/2, a×b/s), s = sqrt(2(1 + a·b)), identity
      when a·b ≥ 1 - eps, a π turn about z×a when a·b < -1 + eps) and Eigen's
      Quaternion::FromTwoVectors (Geometry/Quaternion.h, checked: setFromTwoVectors normalizes
      its inputs, then the same construction, and below a·b = -1 + dummy_precision an axis from
      a JacobiSVD of [a; b]) leave the quaternion unnormalized, so the rounding of 1 + a·b scales
      the rotation: over uniform directions in float they are off by 1.4e4 and 1.7e4 eps where
      the acos form is within 74 and the reference within 9; near anti-parallel 1.7e7 (glm) and
      2.8e6 (Eigen, whose SVD axis also has either sign) where the acos form is within 4.1e5
      and the reference 3.2e5, the axis' own conditioning (bench/rotations.py, rules/studies/rotations.json).
    - Ogre `a.getRotationTo(b)`, raylib `QuaternionFromVector3ToVector3(a, b)`, Bullet
      `shortestArcQuat(a, b)` (each checked in its source: trig-free, the same Melax
      construction; raylib's and Bullet's need unit inputs), Godot `Quaternion(a, b)` and
      Unreal `FQuat::FindBetweenNormals(a, b)` (not checked in their own sources): suggested,
      display-only, since none is installed here to compile and run the rewrite.
    - A function of the file (or a hand-built value): its layout is measured by evaluating it,
      and the rewrite reproduces it: `trigfree::rotation_align_rows<M>(a, b)` / `_cols`,
      `trigfree::quat_from_to_unit_wxyz<Q>(a, b)` / `_xyzw` (`quat_from_to_…` for inputs not
      known unit) in C++; in shaders `rotation_align(a, b)` or `transpose(rotation_align(a, b))`
      (GLSL's mat3 takes columns, HLSL's float3x3 rows) and `quat_from_to_unit(a, b)` or
      `quat_from_to(a, b)`, with `.wxyz` for a w-first vec4. Display-only where the body cannot
      be evaluated, for builders named only in the configuration, and in C, whose reference
      functions write into an array.
    """


class AxisAngleFromVectors(Rule):
    code: ClassVar[str] = "NT201"
    name: ClassVar[str] = "axis-angle-from-vectors"
    # The round trips and the angle inside the rotation are its parts: the fix removes them all.
    supersedes: ClassVar[tuple[str, ...]] = ("NT101", "NT102", "NT103", "NT104", "NT302")
    summary: ClassVar[str] = "`rotate(acos(dot(a,b)), cross(a,b))` → the from-to rotation (`rotation_align(a, b)`)"
    needs: ClassVar[tuple[bytes, ...]] = _NEEDS
    options: ClassVar[dict[str, tuple[type, object]]] = {"axis-angle-functions": (AxisAngleFunctions, ())}
    __doc__ = """## What it does
    Finds a rotation matrix (or Eigen's generic AngleAxis) built from an angle `acos(dot(a, b))`
    and an axis `cross(a, b)`: an axis-angle builder fed both, or Rodrigues' matrix written out
    from cos θ and sin θ of that angle.""" + _DOC_COMMON + """
    ## Why is this bad?
    cos θ is `dot(a, b)` and sin θ is `length(cross(a, b))`: the angle only goes in to come
    back out. acos costs a transcendental call and, near parallel vectors, loses half the
    digits (its derivative is infinite at 1), and the builder pays sin and cos back. The
    rotation taking a onto b is R = c·I + [v]× + v·vᵀ/(1 + c), v = a×b, c = a·b.

    **Against the catalog.** Near parallel vectors the acos form is off by 3.9e3 eps in float
    (and NaN for 0.8% of unit pairs, 16% when they come out of a float normalize), the fix by
    1.5: the catalog's 4.2e3 vs 1.3, reproduced. The speed is not: 2.1× (plain structs, unit
    inputs, g++ -O2, a loop that turns a point with the matrix in both versions), not 5.6×;
    the catalog does not say how its figure was timed. glm code gains nothing (0.98×):
    `glm::rotate(m, …)` keeps its 4x4 product, which dominates both versions. The figures are
    the study below (bench/rotations.py, with the reference library of commit 27e456e).

    ## Example
    ```cpp
    float angle = std::acos(glm::dot(a, b));
    glm::vec3 axis = glm::normalize(glm::cross(a, b));
    glm::mat4 r = glm::rotate(glm::mat4(1.0f), angle, axis);
    ```

    ## Use instead
    ```cpp
    glm::mat4 r = glm::mat4(1.0f) * glm::mat4(trigfree::rotation_align(a, b));
    ```
    Shaders get the reference function: `mat3 r = rotation_align(a, b);`.
    """ + _FIX_SAFETY

    def check(self, ctx: FileContext) -> Iterator[Finding]:
        for c in candidates(ctx, type(self)):
            if c.code == self.code:
                yield _finding(self, ctx, c)


class QuaternionFromVectors(Rule):
    code: ClassVar[str] = "NT202"
    name: ClassVar[str] = "quaternion-from-vectors"
    supersedes: ClassVar[tuple[str, ...]] = ("NT101", "NT102", "NT103", "NT104", "NT302")
    summary: ClassVar[str] = "`quat(cos(θ/2), sin(θ/2)·axis)` with θ = acos(dot(u,v)) → `quat_from_to(u, v)`"
    needs: ClassVar[tuple[bytes, ...]] = _NEEDS
    options: ClassVar[dict[str, tuple[type, object]]] = {"axis-angle-functions": (AxisAngleFunctions, ())}
    __doc__ = """## What it does
    Finds a quaternion built from `cos(θ/2)` and `sin(θ/2)·axis` with θ = acos(dot(u, v)) and
    axis = normalize(cross(u, v)) — by hand (components, `vec4`/`quat` constructors,
    `glm::quat(w, x, y, z)`) or through an axis-angle quaternion builder (`glm::angleAxis`,
    `QuaternionFromAxisAngle`, …).""" + _DOC_COMMON + """
    ## Why is this bad?
    The half-angle formulas give the quaternion from the vectors directly:
    q = normalize(1 + u·v, u×v) for unit u, v — one square root instead of acos, sin, cos and
    the normalization of the axis, and no loss of digits near parallel vectors.

    **Against the catalog.** The fix is 1.5× faster than the acos form on uniform directions
    and 1.2× where u·v ≥ 0 (plain structs, unit inputs, g++ -O2; glm and Eigen alike), not
    3.5×: the reference quaternion stays exact up to anti-parallel vectors (a projection on the
    u·v < 0 side, the flip the catalog asks for) and normalizes, and the loop turns a point in
    both versions. Near parallel vectors the acos form is off by 3.9e3 eps, the fix by 0.41.

    ## Example
    ```glsl
    float t = acos(dot(u, v));
    vec3 axis = normalize(cross(u, v));
    vec4 q = vec4(axis * sin(t * 0.5), cos(t * 0.5));
    ```

    ## Use instead
    ```glsl
    vec4 q = quat_from_to_unit(u, v);
    ```
    with the reference function pasted once; glm and Eigen code gets the same function's
    overload for their types, `trigfree::quat_from_to_unit(u, v)`.
    """ + _FIX_SAFETY

    def check(self, ctx: FileContext) -> Iterator[Finding]:
        for c in candidates(ctx, AxisAngleFromVectors):
            if c.code == self.code:
                yield _finding(self, ctx, c)
