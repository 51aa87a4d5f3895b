"""Per-function facts: variables and their scopes, what is written, what can be seen through.

A rule may look through a local to its initializer (`float a = acos(c); ... cos(a)`) only when
the local is assigned once and never written again, and every variable its initializer reads
is equally stable and still means the same declaration where the local is used. Writes are
counted generously, since a missed write would make a fix wrong: assignment, `++`/`--`, `&x`,
a non-const reference bound to it, and an argument position that may write (`out`/`inout`
parameters of functions in the file or of built-ins; in C++-like languages, any argument of
a function whose signature we cannot see, and the receiver of a method not known to be const).

Facts are computed lazily, per function, the first time a rule asks.
"""

from __future__ import annotations

import re
from bisect import bisect_right
from collections import OrderedDict
from dataclasses import dataclass, field
from functools import cached_property

from tree_sitter import Language, Node

from .languages import Dialect
from .syntax import METHODS, PURE, Callee, callee, is_pure, iter_descendants, nodes_of_types, strip_parens, text

_SCOPE_TYPES = frozenset(
    {
        "compound_statement", "for_statement", "for_range_loop", "while_statement",
        "if_statement", "switch_statement", "lambda_expression", "catch_clause",
        "function_definition", "do_statement",
    }
)
_FACTS_CACHE = 256  # functions whose facts are kept at once
_FUNCTION_TYPES = frozenset({"function_definition", "lambda_expression"})
_LOOP_TYPES = frozenset({"for_statement", "while_statement", "do_statement", "for_range_loop"})
_SCANNED_TYPES = _LOOP_TYPES | {"identifier", "parameter_declaration", "declaration", "assignment_expression",
                                "update_expression", "pointer_expression", "call_expression"}
_CONST_METHODS = frozenset(METHODS) | {
    "x", "y", "z", "w", "size", "squaredNorm", "lengthSquared", "length2", "transpose",
    "inverse", "eval", "cast", "get", "at", "begin", "end", "cbegin", "cend", "empty", "rows",
    "cols", "angle", "axis", "normal", "data",
}
# Calls in C++-like code that take their arguments by value or const reference, although
# we cannot see their signatures: constructors of value types (`glm::vec3(x, y, z)`, `Vec2(a, b)`,
# CUDA's `make_float2`) and the glm and standard libraries, but for the few that write.
_CONSTRUCTOR_NAME = re.compile(r"^(?:[A-Z]\w*|[a-z]?(?:vec|mat|quat)\d\w*|(?:float|double|half|int|uint|bool)\d(?:x\d)?|make_\w+)$")
_VALUE_NAMESPACES = ("std::", "glm::")
_WRITING_STD = frozenset({"swap", "exchange", "iter_swap", "getline", "iota", "fill", "sort", "reverse",
                          "shuffle", "tie", "modf", "frexp", "remquo", "sincos", "move", "forward"})
_DECLARATOR_WRAPPERS = frozenset(
    {"pointer_declarator", "reference_declarator", "array_declarator", "parenthesized_declarator",
     "init_declarator", "attributed_declarator"}
)


@dataclass(eq=False)
class Variable:
    """One declared name: a parameter, a local or a file-level variable."""

    name: str
    node: Node  # the declarator's identifier
    declaration: Node  # the whole `declaration` or `parameter_declaration`
    declarator: Node  # the part naming this variable (`a = acos(c)` in `float a = acos(c), b;`)
    value: Node | None  # the initializer, when there is one
    scope_start: int
    scope_end: int
    kind: str  # "local", "parameter" or "global"
    type_text: str
    is_const: bool
    written: bool = False
    is_static: bool = False  # initialized once, by the first call: never the current value
    reads: list[Node] = field(default_factory=list)


@dataclass(frozen=True)
class Loop:
    """A loop and, for `for` loops of the usual shape, its counter, start, bound and step."""

    node: Node
    body: Node | None
    counter: str | None = None
    start: Node | None = None
    condition: Node | None = None
    step: Node | None = None  # None with a counter means `++`/`--`


@dataclass(frozen=True)
class SeenThrough:
    """An identifier resolved to the value it was initialized with."""

    value: Node
    variable: Variable


def identifier_of_declarator(node: Node | None) -> Node | None:
    while node is not None and node.type in _DECLARATOR_WRAPPERS:
        inner = node.child_by_field_name("declarator")
        if inner is None:  # C++'s reference_declarator has no field name for its child
            inner = next((c for c in node.named_children if c.type not in ("type_qualifier", "ms_pointer_modifier")), None)
        node = inner
    if node is not None and node.type in ("identifier", "field_identifier"):
        return node
    return None


def lvalue_base(node: Node) -> Node | None:
    """The variable an lvalue writes into: `v` for `v`, `v.x`, `v[i]`, `*v`, `(v)`."""
    node = strip_parens(node)
    while node.type in ("field_expression", "subscript_expression", "pointer_expression",
                        "parenthesized_expression"):
        inner = node.child_by_field_name("argument") if node.type != "parenthesized_expression" \
            else (node.named_children[0] if node.named_children else None)
        if inner is None:
            return None
        node = inner
    return node if node.type == "identifier" else None


def _scope_of(node: Node) -> Node | None:
    parent = node.parent
    while parent is not None and parent.type not in _SCOPE_TYPES:
        parent = parent.parent
    return parent


def _is_const(declaration: Node) -> bool:
    for child in declaration.children:
        if child.type == "type_qualifier" and text(child) in ("const", "constexpr"):
            return True
        if child.type in ("const", "constexpr"):
            return True
    return False


def _is_static(declaration: Node) -> bool:
    return any(c.type == "storage_class_specifier" and text(c) == "static" for c in declaration.children)


def _declarators(declaration: Node) -> list[Node]:
    return [c for c in declaration.children_by_field_name("declarator")]


def _param_writes(param: Node, references: bool) -> bool:
    """Whether a parameter may write into the caller's argument."""
    for child in param.children:
        if child.type in ("out", "inout") or (child.type == "type_qualifier" and text(child) in ("out", "inout")):
            return True
    if references:
        declarator = param.child_by_field_name("declarator")
        if declarator is not None and declarator.type == "reference_declarator" and not _is_const(param):
            return True
    return False


class FileFacts:
    """What the file as a whole says: its globals and which calls write their arguments."""

    def __init__(self, root: Node, dialect: Dialect, language: Language,
                 callees: dict[int, Callee] | None = None) -> None:
        self.root = root
        self.dialect = dialect
        self.language = language  # the tree-sitter language, for queries
        self._callees: dict[int, Callee] = {} if callees is None else callees  # shared with the rules' context
        # Rules walk the file in order, so recent functions are the ones asked about again;
        # keeping every function's facts would hold the whole file's nodes in memory.
        self._functions: OrderedDict[int, FunctionFacts] = OrderedDict()
        self.globals: dict[str, Variable] = {}
        self.writing_params: dict[str, set[int]] = {}
        self._scan_file()

    def _scan_file(self) -> None:
        stack = [self.root]
        while stack:
            node = stack.pop()
            for child in node.named_children:
                if child.type == "declaration":
                    self._add_globals(child)
                elif child.type in ("namespace_definition", "linkage_specification",
                                    "declaration_list", "preproc_ifdef", "preproc_if",
                                    "preproc_else", "preproc_elif"):
                    stack.append(child)
                if child.type in ("function_definition", "declaration", "field_declaration"):
                    self._add_signature(child)

    def _add_globals(self, declaration: Node) -> None:
        is_const = _is_const(declaration)
        type_node = declaration.child_by_field_name("type")
        for declarator in _declarators(declaration):
            ident = identifier_of_declarator(declarator)
            if ident is None or declarator.type == "function_declarator":
                continue
            value = declarator.child_by_field_name("value") if declarator.type == "init_declarator" else None
            self.globals[text(ident)] = Variable(
                text(ident), ident, declaration, declarator, value, 0, self.root.end_byte,
                "global", text(type_node) if type_node is not None else "", is_const,
            )

    def _add_signature(self, node: Node) -> None:
        for sub in node.children_by_field_name("declarator"):
            while sub is not None and sub.type != "function_declarator" and sub.type in _DECLARATOR_WRAPPERS | {"function_declarator"}:
                sub = sub.child_by_field_name("declarator")
            if sub is None or sub.type != "function_declarator":
                continue
            name_node = sub.child_by_field_name("declarator")
            params = sub.child_by_field_name("parameters")
            if name_node is None or params is None:
                continue
            positions = {
                i for i, p in enumerate(c for c in params.named_children if c.type == "parameter_declaration")
                if _param_writes(p, self.dialect.references)
            }
            self.writing_params.setdefault(text(name_node).split("::")[-1], set()).update(positions)

    def function_of(self, node: Node) -> Node | None:
        """The innermost function or lambda holding `node`, found by byte range: walking
        `.parent` costs the depth at each step in tree-sitter, quadratic in deep nesting."""
        outer, nested = self._function_index
        i = bisect_right(outer[0], node.start_byte) - 1
        if i < 0 or node.end_byte > outer[1][i].end_byte:
            return None
        best: Node = outer[1][i]
        for fn in nested[i]:  # sorted by start: a later one that holds the node is deeper
            if fn.start_byte > node.start_byte:
                break
            if node.end_byte <= fn.end_byte and fn.id != node.id:
                best = fn
        return best if best.id != node.id else None

    @cached_property
    def _function_index(self) -> tuple[tuple[list[int], list[Node]], list[list[Node]]]:
        """Outermost functions (disjoint, by start) and, for each, the functions inside it."""
        found = nodes_of_types(self.language, self.root, _FUNCTION_TYPES)
        found.sort(key=lambda n: (n.start_byte, -n.end_byte))
        starts: list[int] = []
        outers: list[Node] = []
        nested: list[list[Node]] = []
        for fn in found:
            if outers and fn.end_byte <= outers[-1].end_byte:
                nested[-1].append(fn)
            else:
                starts.append(fn.start_byte)
                outers.append(fn)
                nested.append([])
        return (starts, outers), nested

    def callee(self, call: Node) -> Callee:
        """`syntax.callee(call)`, worked out once per call of the file."""
        info = self._callees.get(call.id)
        if info is None:
            info = self._callees[call.id] = callee(call, self.dialect)
        return info

    def facts(self, function: Node) -> FunctionFacts:
        facts = self._functions.get(function.id)
        if facts is None:
            facts = FunctionFacts(function, self)
            self._functions[function.id] = facts
            if len(self._functions) > _FACTS_CACHE:
                self._functions.popitem(last=False)
        else:
            self._functions.move_to_end(function.id)
        return facts

    def facts_for(self, node: Node) -> FunctionFacts | None:
        function = self.function_of(node)
        return self.facts(function) if function is not None else None

    def variable_of(self, ident: Node) -> Variable | None:
        """The variable an identifier names: a local or parameter of its function, else a
        file-level one; None for names the file does not declare."""
        facts = self.facts_for(ident)
        var = facts.resolve(ident) if facts is not None else None
        return var or self.globals.get(text(ident))

    def see_through(self, ident: Node) -> SeenThrough | None:
        """The initializer of a stable variable, if `ident` names one and the value still holds."""
        if ident.type != "identifier":
            return None
        facts = self.facts_for(ident)
        if facts is None:
            var = self.globals.get(text(ident))
            if var is not None and var.is_const and var.value is not None:
                return SeenThrough(var.value, var)
            return None
        return facts.see_through(ident)


class FunctionFacts:
    """Variables, reads, writes and loops of one function."""

    def __init__(self, function: Node, file: FileFacts) -> None:
        self.function = function
        self.file = file
        self.variables: list[Variable] = []
        self._by_name: dict[str, list[Variable]] = {}
        self.loops: list[Loop] = []
        self.write_sites: list[tuple[Node, Variable]] = []  # where each variable is written
        self._uses: list[Node] = []  # only while scanning
        self._scan()

    # -- building ---------------------------------------------------------------------------

    def _scan(self) -> None:
        writes: list[Node] = []
        # Only the node types below matter: a query finds them in C, in document order, rather
        # than a Python loop visiting every node (most of them punctuation and literals).
        found = nodes_of_types(self.file.language, self.function, _SCANNED_TYPES)
        found.sort(key=lambda n: (n.start_byte, -n.end_byte))
        for node in found:
            kind = node.type
            if kind == "identifier":
                self._uses.append(node)
            elif kind == "parameter_declaration":
                self._add_parameter(node)
            elif kind == "declaration" or kind == "for_range_loop":
                self._add_declaration(node, writes)
            elif kind == "assignment_expression":
                writes.append(node.child_by_field_name("left"))
            elif kind == "update_expression":
                writes.append(node.child_by_field_name("argument"))
            elif kind == "pointer_expression" and node.child_by_field_name("operator") is not None \
                    and node.child_by_field_name("operator").type == "&":
                writes.append(node.child_by_field_name("argument"))
            elif kind == "call_expression":
                writes.extend(self._written_arguments(node))
            if kind in _LOOP_TYPES:
                self.loops.append(_loop(node))
        for var in self.variables:
            self._by_name.setdefault(var.name, []).append(var)
        for vars_ in self._by_name.values():
            vars_.sort(key=lambda v: v.scope_start)
        declared_ids = {v.node.id for v in self.variables}
        uses, self._uses = self._uses, []
        for use in uses:
            if use.id in declared_ids:
                continue
            var = self.resolve(use)
            if var is not None:
                var.reads.append(use)
        for target in writes:
            base = lvalue_base(target) if target is not None else None
            if base is None:
                continue
            var = self.resolve(base) or self.file.globals.get(text(base))
            if var is not None:
                var.written = True
                self.write_sites.append((base, var))

    def _add_parameter(self, param: Node) -> None:
        ident = identifier_of_declarator(param.child_by_field_name("declarator"))
        if ident is None:
            return
        type_node = param.child_by_field_name("type")
        self.variables.append(Variable(
            text(ident), ident, param, param, None, self.function.start_byte,
            self.function.end_byte, "parameter",
            text(type_node) if type_node is not None else "", _is_const(param),
        ))

    def _add_declaration(self, declaration: Node, writes: list[Node]) -> None:
        scope = _scope_of(declaration) if declaration.type != "for_range_loop" else declaration
        scope_end = scope.end_byte if scope is not None else self.function.end_byte
        type_node = declaration.child_by_field_name("type")
        type_text = text(type_node) if type_node is not None else ""
        is_const = _is_const(declaration)
        is_static = _is_static(declaration)
        for declarator in _declarators(declaration):
            ident = identifier_of_declarator(declarator)
            if ident is None:
                continue
            value = None
            if declarator.type == "init_declarator":
                value = declarator.child_by_field_name("value")
                inner = declarator.child_by_field_name("declarator")
                if inner is not None and inner.type == "reference_declarator" and value is not None:
                    writes.append(value)  # a reference aliases its target
            elif declaration.type == "for_range_loop" and declarator.type == "reference_declarator":
                right = declaration.child_by_field_name("right")
                if right is not None:
                    writes.append(right)
            self.variables.append(Variable(
                text(ident), ident, declaration, declarator, value, ident.end_byte, scope_end,
                "local", type_text, is_const, is_static=is_static,
            ))

    def _written_arguments(self, call: Node) -> list[Node]:
        dialect = self.file.dialect
        info = self.file.callee(call)
        args = list(info.args)
        fn = call.child_by_field_name("function")
        if info.constructor:
            return []
        if fn is not None and fn.type == "template_function" and info.raw == "static_cast" and "&" not in text(fn):
            return []  # a cast to a value type reads its operand
        if fn is not None and fn.type == "field_expression":
            if info.name is not None:
                return []
            receiver = fn.child_by_field_name("argument")
            written = [receiver] if receiver is not None and info.raw not in _CONST_METHODS else []
            return written + (args if dialect.references else [])
        if info.name is not None and info.name in PURE and info.name not in dialect.out_builtins:
            return []
        name = info.raw.split("::")[-1]
        if name in dialect.out_builtins:
            return args
        if name in self.file.writing_params:
            positions = self.file.writing_params[name]
            return [a for i, a in enumerate(args) if i in positions]
        if not dialect.references or _CONSTRUCTOR_NAME.match(name):
            return []
        if info.raw.startswith(_VALUE_NAMESPACES) and name not in _WRITING_STD:
            return []
        return args

    # -- queries ----------------------------------------------------------------------------

    def resolve(self, ident: Node) -> Variable | None:
        """The declaration an identifier refers to at its position, None if not in this function."""
        return self._resolve_at(text(ident), ident.start_byte, ident)

    def see_through(self, ident: Node) -> SeenThrough | None:
        var = self.resolve(ident)
        if var is None:
            glob = self.file.globals.get(text(ident))
            if glob is not None and glob.is_const and glob.value is not None:
                return SeenThrough(glob.value, glob)
            return None
        if var.kind != "local" or var.value is None or var.written or var.is_static:
            return None
        if not is_pure(var.value, self.file.dialect):
            # `float a = acos(rand01()); ... cos(a)`: writing the initializer at the use would
            # call the function a second time (another random number, another side effect).
            return None
        if var.value.start_byte <= ident.start_byte < var.value.end_byte:
            return None
        if not self._same_meaning(var.value, ident):
            return None
        return SeenThrough(var.value, var)

    def _same_meaning(self, value: Node, use: Node) -> bool:
        """Every variable `value` reads is stable and still the same declaration at `use`."""
        for sub in iter_descendants(value):
            if sub.type != "identifier":
                continue
            parent = sub.parent
            if parent is not None and parent.type == "call_expression" and \
                    parent.child_by_field_name("function") is not None and \
                    parent.child_by_field_name("function").id == sub.id:
                continue  # a function name
            at_def = self.resolve(sub)
            name = text(sub)
            if at_def is None:
                glob = self.file.globals.get(name)
                if glob is not None and glob.written:
                    return False
                # A name declared nowhere in the file (a uniform, a built-in input) is taken as
                # constant unless the function writes it or shadows it before the use.
                if self._resolve_at(name, use.start_byte) is not None:
                    return False
                continue
            if at_def.written:
                return False
            if self._resolve_at(name, use.start_byte) is not at_def:
                return False
        return True

    def _resolve_at(self, name: str, pos: int, ident: Node | None = None) -> Variable | None:
        """The innermost declaration of `name` in scope at `pos` (not `ident`'s own)."""
        best: Variable | None = None
        for var in self._by_name.get(name, ()):
            if var.scope_start <= pos < var.scope_end and (ident is None or var.node.id != ident.id):
                if best is None or var.scope_start >= best.scope_start:
                    best = var
        return best

    def written_within(self, var: Variable, region: Node) -> bool:
        """Whether `var` is written anywhere inside `region` (a loop, a block)."""
        return any(v is var and region.start_byte <= n.start_byte < region.end_byte for n, v in self.write_sites)

    def invariant_in(self, expr: Node, region: Node) -> bool:
        """Whether `expr` reads nothing that `region` writes and calls nothing impure."""
        if not is_pure(expr, self.file.dialect):
            return False
        for sub in iter_descendants(expr):
            if sub.type == "identifier":
                var = self.resolve(sub) or self.file.globals.get(text(sub))
                if var is not None and self.written_within(var, region):
                    return False
                if var is not None and region.start_byte <= var.node.start_byte < region.end_byte:
                    return False  # declared inside: a new value each time round
        return True

    def enclosing_loops(self, node: Node) -> list[Loop]:
        return [loop for loop in self.loops
                if loop.node.start_byte <= node.start_byte and node.end_byte <= loop.node.end_byte]


def _loop(node: Node) -> Loop:
    body = node.child_by_field_name("body")
    if node.type != "for_statement":
        return Loop(node, body, condition=node.child_by_field_name("condition"))
    init = node.child_by_field_name("initializer")
    counter = start = None
    if init is not None and init.type == "declaration":
        decls = _declarators(init)
        if len(decls) == 1 and decls[0].type == "init_declarator":
            ident = identifier_of_declarator(decls[0])
            counter = text(ident) if ident is not None else None
            start = decls[0].child_by_field_name("value")
    elif init is not None and init.type == "assignment_expression":
        left = init.child_by_field_name("left")
        if left is not None and left.type == "identifier":
            counter, start = text(left), init.child_by_field_name("right")
    update = node.child_by_field_name("update")
    step = None
    if update is not None and update.type == "assignment_expression":
        step = update.child_by_field_name("right")
    return Loop(node, body, counter, start, node.child_by_field_name("condition"), step)


__all__ = ["FileFacts", "FunctionFacts", "Loop", "SeenThrough", "Variable", "lvalue_base"]
