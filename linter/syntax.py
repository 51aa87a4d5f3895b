"""The language-neutral view of expressions over tree-sitter nodes.

C, C++, CUDA, GLSL and HLSL grammars share C's node types (`call_expression`,
`binary_expression`, `identifier`, ...), so one view serves all of them. What differs is how
functions are spelled; `callee()` folds every spelling into one canonical name (`acosf`,
`std::acos`, `glm::acos` and GLSL `acos` are all `acos`; GLSL's `atan(y, x)` is `atan2`;
`a.dot(b)` is `dot(a, b)`).

Every walk here is iterative: files may nest expressions thousands deep.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, Iterator, Mapping

from functools import lru_cache

from tree_sitter import Language, Node, Query, QueryCursor

from .languages import Dialect, Spelling

if TYPE_CHECKING:
    from .knowledge import Function

# --- precedence (C's table; the shading languages inherit it) -------------------------------

PREC_COMMA = 1
PREC_ASSIGN = 2
PREC_CONDITIONAL = 3
PREC_UNARY = 14
PREC_POSTFIX = 15
PREC_PRIMARY = 16

BINARY_PRECEDENCE: dict[str, int] = {
    "||": 4, "&&": 5, "|": 6, "^": 7, "&": 8,
    "==": 9, "!=": 9, "<": 10, ">": 10, "<=": 10, ">=": 10, "<=>": 10,
    "<<": 11, ">>": 11, "+": 12, "-": 12, "*": 13, "/": 13, "%": 13,
}

_POSTFIX_TYPES = frozenset(
    {"call_expression", "field_expression", "subscript_expression", "update_expression"}
)
_PRIMARY_TYPES = frozenset(
    {
        "identifier", "number_literal", "string_literal", "char_literal", "true", "false",
        "null", "nullptr", "parenthesized_expression", "qualified_identifier", "this",
        "concatenated_string", "field_identifier", "sizeof_expression",
    }
)


def binary_operator(node: Node) -> str:
    op = node.child_by_field_name("operator")
    return op.type if op is not None else ""


def precedence(node: Node) -> int:
    """How tightly an expression binds, on C's scale (higher binds tighter)."""
    kind = node.type
    if kind in _PRIMARY_TYPES:
        return PREC_PRIMARY
    if kind in _POSTFIX_TYPES:
        # `x++` is postfix, `++x` is unary; both bind tighter than any binary operator.
        return PREC_POSTFIX
    if kind == "binary_expression":
        return BINARY_PRECEDENCE.get(binary_operator(node), PREC_ASSIGN)
    if kind in ("unary_expression", "pointer_expression", "cast_expression"):
        return PREC_UNARY
    if kind == "conditional_expression":
        return PREC_CONDITIONAL
    if kind == "assignment_expression":
        return PREC_ASSIGN
    if kind == "comma_expression":
        return PREC_COMMA
    return PREC_COMMA  # unknown: treat as loosest, so it always gets parentheses


def required_precedence(node: Node) -> int:
    """The least precedence an expression put in `node`'s place needs to keep its meaning."""
    parent = node.parent
    if parent is None:
        return PREC_COMMA
    kind = parent.type
    if kind == "binary_expression":
        prec = BINARY_PRECEDENCE.get(binary_operator(parent), PREC_PRIMARY)
        left = parent.child_by_field_name("left")
        # C's binary operators group left to right: the right operand must bind tighter.
        return prec if left is not None and left.id == node.id else prec + 1
    if kind in ("unary_expression", "pointer_expression", "cast_expression", "sizeof_expression"):
        return PREC_UNARY
    if kind in ("field_expression", "subscript_expression", "update_expression"):
        arg = parent.child_by_field_name("argument")
        if arg is not None and arg.id == node.id:
            return PREC_POSTFIX
        return PREC_COMMA + 1
    if kind == "call_expression":
        fn = parent.child_by_field_name("function")
        return PREC_POSTFIX if fn is not None and fn.id == node.id else PREC_ASSIGN
    if kind == "conditional_expression":
        cond = parent.child_by_field_name("condition")
        return PREC_CONDITIONAL + 1 if cond is not None and cond.id == node.id else PREC_ASSIGN
    if kind in ("argument_list", "initializer_list", "init_declarator", "assignment_expression",
                "return_statement", "subscript_argument_list", "initializer_pair"):
        return PREC_ASSIGN
    if kind in ("parenthesized_expression", "expression_statement", "comma_expression",
                "condition_clause", "for_statement", "while_statement", "do_statement",
                "if_statement", "switch_statement"):
        return PREC_COMMA
    return PREC_PRIMARY


def strip_parens(node: Node) -> Node:
    while node.type == "parenthesized_expression":
        inner = [c for c in node.named_children if c.type != "comment"]
        if len(inner) != 1:
            break
        node = inner[0]
    return node


def text(node: Node) -> str:
    return node.text.decode("utf-8", "surrogateescape") if node.text is not None else ""


# --- numbers ----------------------------------------------------------------------------------

_NUMBER_SUFFIX = re.compile(r"(?i)(?:lf|hf|f|h|l|u|ul|ull|ll)$")


def number_value(node: Node) -> float | None:
    """The value of a numeric literal (`2`, `2.0`, `2.f`, `0.5h`, `2.0lf`), None if not one."""
    node = strip_parens(node)
    sign = 1.0
    if node.type == "unary_expression" and binary_operator(node) in ("-", "+"):
        if binary_operator(node) == "-":
            sign = -1.0
        arg = node.child_by_field_name("argument")
        if arg is None:
            return None
        node = strip_parens(arg)
    if node.type != "number_literal":
        return None
    raw = text(node).replace("'", "")
    if raw.lower().startswith("0x"):
        try:
            return sign * float(int(_NUMBER_SUFFIX.sub("", raw), 16))
        except ValueError:
            return None
    try:
        return sign * float(_NUMBER_SUFFIX.sub("", raw))
    except ValueError:
        return None


# --- callees ----------------------------------------------------------------------------------

# C's math functions: each also spelled with an `f` (float) or `l` (long double) suffix.
C_MATH = frozenset(
    {
        "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sqrt", "hypot", "fabs", "fmin",
        "fmax", "floor", "ceil", "round", "lround", "llround", "lrint", "rint", "trunc", "exp",
        "exp2", "log", "log2", "pow", "sinh", "cosh", "tanh", "fma", "copysign", "sincos", "cbrt",
        "fmod", "sinpi", "cospi", "nearbyint", "llrint",
    }
)

# Other spellings of the canonical names.
ALIASES: dict[str, str] = {
    "fabs": "abs", "fmin": "min", "fmax": "max", "rsqrt": "inversesqrt", "lerp": "mix",
    "dotProduct": "dot", "crossProduct": "cross", "normalisedCopy": "normalize",
    "Vector2DotProduct": "dot", "Vector3DotProduct": "dot", "Vector3CrossProduct": "cross",
    "Vector2Normalize": "normalize", "Vector3Normalize": "normalize",
    "Vector2Length": "length", "Vector3Length": "length",
    "FVector::DotProduct": "dot", "FVector::CrossProduct": "cross",
    "FVector2D::DotProduct": "dot", "FVector2D::CrossProduct": "cross",
    "XMVector2Dot": "dot", "XMVector3Dot": "dot", "XMVector4Dot": "dot",
    "XMVector2Cross": "cross", "XMVector3Cross": "cross",
    "XMVector2Normalize": "normalize", "XMVector3Normalize": "normalize",
    "XMVector2Length": "length", "XMVector3Length": "length",
    "__sinf": "sin", "__cosf": "cos", "__tanf": "tan", "__fsqrt_rn": "sqrt",
}

# Built-ins and library functions known to have no side effects.
PURE = frozenset(
    set(C_MATH) | set(ALIASES.values())
    | {
        "abs", "min", "max", "clamp", "saturate", "inversesqrt", "dot", "cross", "normalize",
        "length", "distance", "degrees", "radians", "mix", "sign", "step", "smoothstep",
        "fract", "mod", "reflect", "refract", "faceforward", "transpose", "inverse",
        "determinant", "length_squared", "rcp", "roundEven",
    }
)

# Method spellings: `a.dot(b)` is dot(a, b) in Eigen, Godot, Bullet, Ogre; `a.DotProduct(b)` in Urho3D.
METHODS: dict[str, str] = {
    "dot": "dot", "cross": "cross", "normalized": "normalize", "norm": "length",
    "length": "length", "dotProduct": "dot", "crossProduct": "cross",
    "normalisedCopy": "normalize", "DotProduct": "dot", "CrossProduct": "cross", "Normalized": "normalize",
}

_TEMPLATE_ARGS = re.compile(r"<[^<>]*>$")
_SPACES = re.compile(r"\s+")


@dataclass(frozen=True)
class Callee:
    """What a call calls: its canonical name (None when unknown), spelling and arguments."""

    name: str | None
    raw: str  # the callee's own text, e.g. "std::acos", "vec2"
    spelling: Spelling
    args: tuple[Node, ...]
    constructor: bool = False  # `vec2(...)`, `float2(...)`: a type called as a function
    # The knowledge-table entry the call was resolved through (a library's function), when its
    # meaning is more than a rename: `btAcos` computes acos(clamp($0, -1, 1)). `name` is then
    # the outermost canonical function of that meaning (or None for an expression).
    entry: "Function | None" = None

    @property
    def expanded(self) -> bool:
        """Whether the call means more than `name(args)`: the matcher reads `entry.expands`."""
        return self.entry is not None and self.entry.means is None


def call_arguments(call: Node) -> tuple[Node, ...]:
    args = call.child_by_field_name("arguments")
    if args is None:
        return ()
    return tuple(c for c in args.named_children if c.type != "comment")


ProjectFunctions = Mapping[str, tuple["Function", Spelling]]


def callee(call: Node, dialect: Dialect, project: ProjectFunctions | None = None) -> Callee:
    """What `call` calls: the language's functions, the project's (`project`: its wrappers and
    macros, linter/summaries.py) and the libraries' (linter/knowledge), in that order."""
    fn = call.child_by_field_name("function")
    args = call_arguments(call)
    name: str | None  # a method's name, else the canonical name (None: not a known function)
    if fn is None:
        return Callee(None, "", Spelling(), args)
    if fn.type == "field_expression":
        field = fn.child_by_field_name("field")
        receiver = fn.child_by_field_name("argument")
        name = text(field) if field is not None else ""
        canonical = METHODS.get(name)
        if canonical == "length" and not dialect.length_method:
            canonical = None
        if canonical is not None and receiver is not None:
            return Callee(canonical, name, Spelling(method=True), (receiver, *args))
        entry = _known_method(name, dialect)
        if entry is not None and receiver is not None and \
                (entry.arity is None or entry.arity == len(args) + 1):
            return Callee(entry.head if entry.transparent else None, name, Spelling(method=True, family=entry.family),
                          (receiver, *args), entry=entry if entry.means is None else None)
        return Callee(None, name, Spelling(method=True), args)
    if fn.type in ("primitive_type", "type_identifier", "sized_type_specifier"):
        raw = _SPACES.sub("", text(fn))
        entry = _known_function(raw, dialect)
        if entry is not None and (entry.arity is None or entry.arity == len(args)):
            # An angle type called as a function (Ogre's `Radian(x)`): a conversion.
            return Callee(entry.head if entry.transparent else None, raw, Spelling(family=entry.family), args,
                          constructor=True, entry=entry if entry.means is None else None)
        return Callee(None, text(fn), Spelling(), args, constructor=True)
    raw = _SPACES.sub("", text(fn))
    raw = _TEMPLATE_ARGS.sub("", raw)
    name, raw, spelling = canonical_name(raw, len(args), dialect)
    if name is None and project:
        known = project.get(raw)
        if known is not None and (known[0].arity is None or known[0].arity == len(args)):
            entry, like = known
            library = _known_function(raw, dialect)
            if library is not None and library.transparent and entry.transparent and library.head == entry.head and \
                    (library.arity is None or library.arity == len(args)):
                # The file defines a library's function as the library does (a stand-in, an
                # amalgamated header): the library's entry, so that fixes use its spelling.
                qualifier = raw[: len(raw) - len(library.name)] if raw.endswith(library.name) else ""
                return Callee(library.head, raw, Spelling(prefix=qualifier, family=library.family), args)
            return Callee(entry.head if entry.transparent else None, raw, like, args,
                          entry=entry if entry.means is None else None)
    if name is None:
        entry = _known_function(raw, dialect)
        if entry is not None and (entry.arity is None or entry.arity == len(args)):
            qualifier = raw[: len(raw) - len(entry.name)] if raw.endswith(entry.name) else ""
            return Callee(entry.head if entry.transparent else None, raw, Spelling(prefix=qualifier, family=entry.family),
                          args, entry=entry if entry.means is None else None)
    return Callee(name, raw, spelling, args)


def _known_function(raw: str, dialect: Dialect) -> "Function | None":
    from .knowledge import for_language

    return for_language(dialect.name).function(raw)


def _known_method(name: str, dialect: Dialect) -> "Function | None":
    from .knowledge import for_language

    return for_language(dialect.name).method(name)


def canonical_name(raw: str, nargs: int, dialect: Dialect) -> tuple[str | None, str, Spelling]:
    """`std::acosf` -> ("acos", raw, Spelling(prefix="std::", suffix="f"))."""
    if raw.startswith("__") and raw in ALIASES:
        # CUDA's fast float intrinsics: written back as the ordinary float functions.
        return ALIASES[raw], raw, Spelling(suffix="f", fast=True)
    prefix = ""
    base = raw
    for ns in dialect.namespaces:
        if raw.startswith(ns):
            prefix, base = ns, raw[len(ns):]
            break
    suffix = ""
    if base in ALIASES:
        name = ALIASES[base]
    elif "::" in base:
        return None, raw, Spelling(prefix=prefix)  # a class's static function we don't know
    elif base in C_MATH or base in PURE:
        name = base
    elif dialect.c_suffixes and base[-1:] in ("f", "l") and base[:-1] in C_MATH:
        name, suffix = base[:-1], base[-1]
        if name == "fabs":
            name = "abs"  # like `fabs` itself: fabsf is the float abs
    else:
        return None, raw, Spelling(prefix=prefix)
    if name == "atan" and nargs == 2:
        name = "atan2"  # GLSL's two-argument atan
    return name, raw, Spelling(prefix=prefix, suffix=suffix)


# Functions a C++ math namespace lacks, and where to take them from instead.
_NAMESPACE_GAPS = {"glm::": {"hypot": "std::hypot"}}
# Namespaces that have inversesqrt although the language's C library does not.
_NAMESPACE_INVERSESQRT = {"glm::": "glm::inversesqrt", "sycl::": "sycl::rsqrt", "cl::sycl::": "cl::sycl::rsqrt"}


def spell(name: str, like: Spelling, dialect: Dialect) -> str | None:
    """How the dialect writes the canonical function `name` in code spelled like `like`.

    None when the language has no such function (a rule then writes another form)."""
    if like.family:
        # A library's code gets the library's function (linter/knowledge), with the qualifier
        # its call used; a library without it gets no rewrite in that form.
        from .knowledge import for_language

        return for_language(dialect.name).spelling(like.family, like.prefix, name)
    gap = _NAMESPACE_GAPS.get(like.prefix, {}).get(name)
    if gap is not None:
        return gap + (like.suffix if dialect.c_suffixes else "")
    if name == "inversesqrt" and like.prefix in _NAMESPACE_INVERSESQRT:
        return _NAMESPACE_INVERSESQRT[like.prefix]
    if name == "inversesqrt":
        if not dialect.inversesqrt:
            return None
        return like.prefix + dialect.inversesqrt
    if (name == "hypot" and not dialect.hypot) or (name == "fma" and not dialect.fma):
        return None
    if name == "atan2":
        name = dialect.atan2_spelling
    suffix = like.suffix if dialect.c_suffixes and name in C_MATH else ""
    prefix = like.prefix
    if prefix in ("std::", "::") and name not in C_MATH:
        prefix = ""  # <cmath> has sqrt and hypot, not length or normalize
    return prefix + name + suffix


def spelled(name: str, like: Spelling, dialect: Dialect) -> str:
    """`spell`, falling back to the canonical name, with the C++ namespaces' own gaps: glm spells
    atan2 as the two-argument atan, and a bare abs(float) in C++ may be C's int abs."""
    if name == "atan2" and like.prefix == "glm::":
        return "glm::atan"
    if name == "abs" and like.prefix in ("std::", "glm::"):
        return like.prefix + "abs"
    out = spell(name, like, dialect)
    return out if out is not None else name


def wrap(code: str, prec: int, need: int) -> str:
    """`code` parenthesized when its precedence is below what its place needs."""
    return f"({code})" if prec < need else code


# --- purity -----------------------------------------------------------------------------------

_SCALAR_CONVERSIONS = frozenset({"float", "double", "int", "uint", "half", "bool"})
_IMPURE_TYPES = frozenset({"assignment_expression", "update_expression", "comma_expression"})
# Value types whose constructors compute nothing but their components (`glm::vec3(x, y, z)`,
# `float2(a, b)`, `Eigen::Vector3f(...)`, CUDA's `make_float3`).
VALUE_TYPE = re.compile(
    r"^(?:\w+::)*(?:[bdiu]?(?:vec|mat)\d(?:x\d)?|[df]?quat|(?:float|double|half|int|uint|bool|min16float)\d(?:x\d)?"
    r"|make_(?:float|double|int|uint)\d|Vec(?:tor)?\d[fdi]?|Vector\d[fdi]?|Matrix\d[fdi]?|Quaternion[fd]?"
    r"|FVector(?:2D|4)?|FQuat|btVector3|btQuaternion)$")


def iter_descendants(node: Node) -> Iterator[Node]:
    """Every node below `node` (itself included), depth first, without recursion."""
    cursor = node.walk()  # a cursor made from a node never climbs above it
    while True:
        yield cursor.node  # type: ignore[misc]  # the stub says Node | None; a cursor made from a node is always on one
        if cursor.goto_first_child():
            continue
        while not cursor.goto_next_sibling():
            if not cursor.goto_parent():
                return


def nodes_of_types(tree_language: "Language", root: Node, types: frozenset[str]) -> list[Node]:
    """The nodes of the given types in `root`, found by a tree-sitter query (in C, fast)."""
    query = _types_query(tree_language, types)
    if query is None:
        return []
    captures = QueryCursor(query).captures(root)
    return [n for nodes in captures.values() for n in nodes]


@lru_cache(maxsize=None)
def _types_query(tree_language: "Language", types: frozenset[str]) -> "Query | None":
    known = sorted(t for t in types if tree_language.id_for_node_kind(t, True) is not None)
    if not known:
        return None
    return Query(tree_language, " ".join(f"({t}) @n" for t in known))


# A value type's static constants (Eigen's `Vector3f::UnitX()`, `Matrix3f::Identity()`).
_STATIC_FACTORY = re.compile(r"^(.+)::(?:Unit[XYZW]|Zero|Ones|Identity)$")
_EIGEN_TYPE = re.compile(r"^Eigen::[A-Z]\w*$")


def pure_accessor(call: Node, info: Callee) -> bool:
    """A call that only reads: a component getter (`n.y()`), a value type's static constant
    (`Eigen::Vector3f::UnitX()`, `Eigen::Isometry3f::Identity()`) or the constructor of one of
    Eigen's geometry types (`Eigen::Translation3f(x, y, z)`, whose capitalized names are all types)."""
    if _EIGEN_TYPE.match(info.raw):
        return True
    if info.args:
        return False
    fn = call.child_by_field_name("function")
    if info.raw in ("x", "y", "z", "w") and fn is not None and fn.type == "field_expression":
        return True
    factory = _STATIC_FACTORY.match(info.raw)
    return factory is not None and (VALUE_TYPE.match(factory.group(1)) is not None or
                                    _EIGEN_TYPE.match(factory.group(1)) is not None)


def is_pure(node: Node, dialect: Dialect) -> bool:
    """True when evaluating `node` twice, or not at all, cannot change what the program does."""
    for sub in iter_descendants(node):
        if sub.type in _IMPURE_TYPES or sub.type == "ERROR" or sub.is_missing:
            return False
        if sub.type == "call_expression":
            info = callee(sub, dialect)
            if info.constructor or VALUE_TYPE.match(info.raw):
                continue
            if pure_accessor(sub, info):
                continue
            fn = sub.child_by_field_name("function")
            if info.raw == "static_cast" and fn is not None and "&" not in text(fn):
                continue  # a cast to a value type
            if info.raw in _SCALAR_CONVERSIONS:
                continue  # GLSL's and HLSL's `float(i)`
            if info.name is None or info.name not in PURE:
                return False
    return True


def reparse_expression(src: bytes, start: int, end: int, language: "Language") -> Node | None:
    """`src[start:end]` parsed as one expression, its nodes at the same byte offsets as in
    `src` (everything else blanked): for text the grammar parsed as something else, such as
    the initializer of `float t(std::acos(c));`, which it reads as a function declaration."""
    prefix = b"void __notrig_reparse(void){"
    if start < len(prefix) + 1 or end <= start:
        return None
    buffer = bytearray(b" " * end)
    buffer[: len(prefix)] = prefix
    buffer[start - 1] = ord("(")
    buffer[start:end] = src[start:end]
    buffer += b");}"
    from tree_sitter import Parser

    tree = Parser(language).parse(bytes(buffer))
    if tree.root_node.has_error:
        return None
    for node in iter_descendants(tree.root_node):
        if node.start_byte == start and node.end_byte == end and node.type != "parenthesized_expression" \
                and node.is_named:
            return node
    return None


def error_count(root: Node) -> int:
    """How many ERROR and MISSING nodes a tree holds (only erroneous subtrees are visited)."""
    count = 0
    stack = [root]
    while stack:
        node = stack.pop()
        if node.type == "ERROR" or node.is_missing:
            count += 1
        stack.extend(c for c in node.children if c.has_error or c.is_missing)
    return count


def template_parameters(node: Node) -> frozenset[str]:
    """The type parameters of the templates around `node` (`template <class T>`)."""
    names: set[str] = set()
    parent = node.parent
    while parent is not None:
        if parent.type == "template_declaration":
            params = parent.child_by_field_name("parameters")
            for p in params.named_children if params is not None else ():
                for c in p.named_children:
                    if c.type == "type_identifier":
                        names.add(text(c))
                    elif c.type == "class_specifier" and (name := c.child_by_field_name("name")) is not None:
                        names.add(text(name))  # `class T` read as a declaration (a preprocessor line follows it)
        parent = parent.parent
    return frozenset(names)
