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
from typing import Callable

from tree_sitter import Language, Node

from .languages import Dialect
from .syntax import (
    METHODS, PURE, VALUE_TYPE, Callee, binary_operator, callee, is_pure, iter_descendants, nodes_of_types,
    number_value, pure_accessor, reparse_expression, strip_parens, text,
)
from .values import Definition, ReachingDefinitions, Unstructured

_SCOPE_TYPES = frozenset(
    {
        "compound_statement", "for_statement", "for_range_loop", "while_statement",
        "if_statement", "switch_statement", "lambda_expression", "catch_clause",
        "function_definition", "do_statement",
    }
)
_FACTS_CACHE = 256  # functions whose facts are kept at once
_UNRESOLVED = object()
_INCLUDE = re.compile(rb"^[ \t]*#[ \t]*include\b", re.MULTILINE)
_FUNCTION_TYPES = frozenset({"function_definition", "lambda_expression"})
_LOOP_TYPES = frozenset({"for_statement", "while_statement", "do_statement", "for_range_loop"})
_SCANNED_TYPES = _LOOP_TYPES | {"identifier", "parameter_declaration", "declaration", "assignment_expression",
                                "update_expression", "pointer_expression", "call_expression", "lambda_expression"}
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
    """A read resolved to the value it holds there (linter/values.py): the value of the one
    definition that reaches it (or of several that agree)."""

    value: Node
    variable: Variable
    # The definitions that reach the read (empty: the conservative model, assigned once at
    # the declaration). Several only when their values are the same expression.
    definitions: tuple["Definition", ...] = ()
    # Keys the value read whose definitions changed between the definition and the read
    # (`t = asin(t); … cos(t)`: the `t` inside is another value at the read). A rule may use
    # the value only when the fix removes that definition too, else it reports without a fix.
    unstable: frozenset[object] = frozenset()
    # Reads of the variable this value reaches (what a rule asks: "is every read undone?");
    # None: every read of the variable.
    reached: tuple[Node, ...] | None = None
    # The value calls something impure (`acos(1 - 2*rand01())`): a fix may not evaluate it again,
    # only move the impure part into a local of its own (see FileContext.hoist).
    impure: bool = False
    # The read sees the value clamped by if-statements that assign the bounds (`if (d > 1) d = 1;`):
    # (lower, upper), either None when that side is not clamped (FunctionFacts.clamped_through).
    clamp: tuple[float | None, float | None] | None = None

    @property
    def reads(self) -> list[Node]:
        """The reads of the variable that see this value."""
        return list(self.reached) if self.reached is not None else self.variable.reads

    @property
    def assignment(self) -> Node | None:
        """The statement `x = value;` when the value comes from one assignment standing alone."""
        if len(self.definitions) == 1 and self.definitions[0].kind == "assign":
            return self.definitions[0].statement
        return None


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
                 callees: dict[int, Callee] | None = None,
                 resolve: "Callable[[Node], Callee] | None" = None) -> None:
        self.root = root
        self.dialect = dialect
        self.language = language  # the tree-sitter language, for queries
        self._callees: dict[int, Callee] = {} if callees is None else callees  # shared with the rules' context
        self._resolve = resolve  # the context's callee(), which knows the project's functions
        # Rules walk the file in order, so recent functions are the ones asked about again;
        # keeping every function's facts would hold the whole file's nodes in memory.
        self._functions: OrderedDict[int, FunctionFacts] = OrderedDict()
        self.globals: dict[str, Variable] = {}
        self.writing_params: dict[str, set[int]] = {}
        self._scan_file()

    @cached_property
    def _definitions(self) -> tuple[dict[str, str], dict[str, str]]:
        """Object-like macros (name -> body text) and typedefs (name -> underlying type) of the
        file, the last definition of each name."""
        macros: dict[str, str] = {}
        typedefs: dict[str, str] = {}
        for node in nodes_of_types(self.language, self.root, frozenset({"preproc_def", "type_definition"})):
            if node.type == "preproc_def":
                name = node.child_by_field_name("name")
                value = node.child_by_field_name("value")
                if name is not None and value is not None:
                    body = re.sub(r"//.*$|/\*.*?\*/", "", text(value), flags=re.S).strip()
                    if body:
                        macros[text(name)] = body
            else:
                type_node = node.child_by_field_name("type")
                for declarator in node.children_by_field_name("declarator"):
                    if declarator.type in ("type_identifier", "primitive_type") and type_node is not None:
                        typedefs[text(declarator)] = " ".join(text(type_node).split())
        return macros, typedefs

    def macro(self, name: str) -> Node | None:
        """The expression an object-like macro of the file expands to, parsed on its own (its
        nodes are of another tree: read them, do not look them up in this file)."""
        cache = self._macro_nodes
        if name not in cache:
            body = self._definitions[0].get(name)
            cache[name] = _parse_expression(body, self.language) if body is not None else None
        return cache[name]

    def macro_body(self, name: str) -> str | None:
        return self._definitions[0].get(name)

    def typedef(self, name: str) -> str | None:
        """The type a `typedef` of the file names: `typedef float Float;` -> "float"."""
        seen: set[str] = set()
        found = self._definitions[1].get(name)
        while found is not None and found in self._definitions[1] and found not in seen:
            seen.add(found)
            found = self._definitions[1][found]
        return found

    @cached_property
    def _macro_nodes(self) -> dict[str, Node | None]:
        return {}

    @cached_property
    def includes(self) -> bool:
        """Whether the file includes another (a shader's helpers may then live elsewhere)."""
        return _INCLUDE.search(self.root.text or b"") is not None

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
        sub: Node | None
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

    def functions_holding(self, *words: bytes) -> list[Node]:
        """The outermost functions whose text holds one of `words` (cheap: a byte search)."""
        (_, outers), _ = self._function_index
        return [fn for fn in outers if any(w in (fn.text or b"") for w in words)]

    def callee(self, call: Node) -> Callee:
        """`syntax.callee(call)`, worked out once per call of the file."""
        info = self._callees.get(call.id)
        if info is None:
            info = self._resolve(call) if self._resolve is not None else callee(call, self.dialect)
            self._callees[call.id] = info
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

    def see_through(self, ident: Node, impure: bool = False, stale: bool = False) -> SeenThrough | None:
        """The value `ident` holds where it is read (FunctionFacts.see_through)."""
        if ident.type not in ("identifier", "field_expression", "subscript_expression"):
            return None
        facts = self.facts_for(ident)
        if facts is None:
            var = self.globals.get(text(ident)) if ident.type == "identifier" else None
            if var is not None and var.is_const and var.value is not None:
                return SeenThrough(var.value, var)
            return None
        return facts.see_through(ident, impure, stale)

    def clamped_through(self, ident: Node) -> SeenThrough | None:
        """The value `ident` holds clamped by if-statements (FunctionFacts.clamped_through)."""
        facts = self.facts_for(ident) if ident.type == "identifier" else None
        return facts.clamped_through(ident) if facts is not None else None


class FunctionFacts:
    """Variables, reads, writes and loops of one function."""

    def __init__(self, function: Node, file: FileFacts) -> None:
        self.function = function
        self.file = file
        self.variables: list[Variable] = []
        self._by_name: dict[str, list[Variable]] = {}
        self.loops: list[Loop] = []
        self.write_sites: list[tuple[Node, Variable]] = []  # where each variable is written
        self.write_targets: list[Node] = []  # every lvalue written (for loops' back edges)
        self.address_taken: list[tuple[Node, Variable]] = []  # `&x`
        self.reference_bound: list[Variable] = []  # bound to a non-const reference, captured by reference
        self.impure_calls: list[Node] = []
        self._by_declarator: dict[int, Variable] = {}
        self._resolved: dict[int, Variable | None] = {}
        self._uses: list[Node] = []  # only while scanning
        self._bound_references: list[Node] = []  # only while scanning
        self._vexing: list[tuple[Node, Node, int, str, bool, bool]] = []  # only while scanning
        self._scan()

    # -- building ---------------------------------------------------------------------------

    def _scan(self) -> None:
        writes: list[Node | None] = []
        addressed: list[Node | None] = []
        lambdas: list[Node] = []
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
            elif kind == "pointer_expression" and (operator := node.child_by_field_name("operator")) is not None \
                    and operator.type == "&":
                writes.append(node.child_by_field_name("argument"))
                addressed.append(node.child_by_field_name("argument"))
            elif kind == "call_expression":
                writes.extend(self._written_arguments(node))
                if not self.call_is_pure(node):
                    self.impure_calls.append(node)
            elif kind == "lambda_expression":
                lambdas.append(node)
            if kind in _LOOP_TYPES:
                self.loops.append(_loop(node))
        var: Variable | None
        for var in self.variables:
            self._by_name.setdefault(var.name, []).append(var)
        for vars_ in self._by_name.values():
            vars_.sort(key=lambda v: v.scope_start)
        if self._vexing:
            self._direct_initializations()
        declared_ids = {v.node.id for v in self.variables}
        uses, self._uses = self._uses, []
        for use in uses:
            if use.id in declared_ids:
                continue
            var = self.resolve(use)
            if var is not None:
                var.reads.append(use)
        for target in writes:
            if target is None:
                continue
            self.write_targets.append(target)
            base = lvalue_base(target)
            if base is None:
                continue
            var = self.resolve(base) or self.file.globals.get(text(base))
            if var is not None:
                var.written = True
                self.write_sites.append((base, var))
        for value in self._bound_references:
            base = lvalue_base(value)
            bound = self.resolve(base) if base is not None else None
            if bound is not None:
                self.reference_bound.append(bound)
        for target in addressed:
            base = lvalue_base(target) if target is not None else None
            var = self.resolve(base) if base is not None else None
            if var is not None:
                self.address_taken.append((base, var))  # type: ignore[arg-type]
        for var in self.variables:
            self._by_declarator[var.declarator.id] = var
        self._capture_escapes(lambdas)

    def _direct_initializations(self) -> None:
        """`float t(std::acos(c));` at block scope is a variable initialized with `std::acos(c)`,
        which the grammar cannot tell from a function declaration: it reads as one when what
        stands in its parentheses parses as an expression that reads a variable in scope or
        calls a known function. Its value is parsed again at the same byte offsets."""
        src = self.file.root.text or b""
        added: list[Variable] = []
        for declaration, declarator, scope_end, type_text, is_const, is_static in self._vexing:
            name_node = declarator.child_by_field_name("declarator")
            params = declarator.child_by_field_name("parameters")
            if name_node is None or name_node.type != "identifier" or params is None:
                continue
            value = reparse_expression(src, params.start_byte + 1, params.end_byte - 1, self.file.language)
            if value is None or not self._reads_something_known(value, declaration.start_byte):
                continue
            var = Variable(text(name_node), name_node, declaration, declarator, value, name_node.end_byte, scope_end,
                           "local", type_text, is_const, is_static=is_static)
            added.append(var)
            self._uses.extend(n for n in iter_descendants(value) if n.type == "identifier")
        for var in added:
            self.variables.append(var)
            self._by_name.setdefault(var.name, []).append(var)
            self._by_name[var.name].sort(key=lambda v: v.scope_start)

    def reached_reads(self, defining: Node, var: Variable) -> list[Node]:
        """The reads the definition made at `defining` (a declarator or an assignment) reaches;
        every read of `var` when reaching definitions are not known here."""
        reaching = self.reaching
        definition = reaching.by_node.get(defining.id) if reaching is not None else None
        if definition is None or reaching is None:
            return list(var.reads)
        # Reads the walk did not visit (inside a lambda, unreachable code) count as reached.
        return [r for r in var.reads if r.id not in reaching.targets and
                (r.id not in reaching.uses or definition in reaching.uses[r.id].definitions)]

    @property
    def direct_initializations(self) -> list[Variable]:
        """Variables whose value was parsed again (`float t(std::acos(c));`)."""
        return [v for v in self.variables if v.value is not None and v.declarator.type == "function_declarator"]

    def _reads_something_known(self, value: Node, position: int) -> bool:
        for sub in iter_descendants(value):
            if sub.type == "identifier" and self._resolve_at(text(sub), position) is not None:
                return True
            if sub.type == "call_expression" and self.file.callee(sub).name is not None:
                return True
            if sub.type == "number_literal":
                return True
        return False

    def _capture_escapes(self, lambdas: list[Node]) -> None:
        """Variables a lambda captures by reference: a call may run it and write them."""
        for lam in lambdas:
            captures = lam.child_by_field_name("captures")
            if captures is None or "&" not in text(captures):
                continue
            explicit = {text(c).lstrip("&").strip() for c in captures.named_children if text(c).startswith("&")}
            everything = text(captures).replace(" ", "") in ("[&]",) or text(captures).replace(" ", "").startswith("[&,")
            body = lam.child_by_field_name("body")
            names = {text(n) for n in iter_descendants(body) if n.type == "identifier"} if body is not None else set()
            for var in self.variables:
                if var.scope_start <= lam.start_byte < var.scope_end and \
                        (var.name in explicit or (everything and var.name in names)):
                    self.reference_bound.append(var)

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

    def _add_declaration(self, declaration: Node, writes: list[Node | None]) -> None:
        scope = _scope_of(declaration) if declaration.type != "for_range_loop" else declaration
        scope_end = scope.end_byte if scope is not None else self.function.end_byte
        type_node = declaration.child_by_field_name("type")
        type_text = text(type_node) if type_node is not None else ""
        is_const = _is_const(declaration)
        is_static = _is_static(declaration)
        for declarator in _declarators(declaration):
            ident = identifier_of_declarator(declarator)
            if ident is None:
                if declarator.type == "function_declarator" and declaration.type == "declaration":
                    self._vexing.append((declaration, declarator, scope_end, type_text, is_const, is_static))
                continue
            value = None
            if declarator.type == "init_declarator":
                value = declarator.child_by_field_name("value")
                inner = declarator.child_by_field_name("declarator")
                if inner is not None and inner.type == "reference_declarator" and value is not None:
                    writes.append(value)  # a reference aliases its target
                    if not is_const:
                        self._bound_references.append(value)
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
        if info.entry is not None or (info.name is not None and info.spelling.family):
            return []  # a library function the knowledge table describes: it reads its arguments
        if name in self.file.writing_params:
            positions = self.file.writing_params[name]
            return [a for i, a in enumerate(args) if i in positions]
        if not dialect.references and dialect.helper_style == "paste" and self.file.includes and \
                not _CONSTRUCTOR_NAME.match(name):
            # A shader that includes other files may call a helper of theirs with `inout`
            # parameters; one that includes nothing defines every function it calls.
            return [a for a in args if lvalue_base(a) is not None]
        if not dialect.references or _CONSTRUCTOR_NAME.match(name):
            return []
        if info.raw.startswith(_VALUE_NAMESPACES) and name not in _WRITING_STD:
            return []
        return args

    # -- queries ----------------------------------------------------------------------------

    def resolve(self, ident: Node) -> Variable | None:
        """The declaration an identifier refers to at its position, None if not in this function."""
        known = self._resolved.get(ident.id, _UNRESOLVED)
        if known is not _UNRESOLVED:
            return known  # type: ignore[return-value]
        var = self._resolve_at(text(ident), ident.start_byte, ident)
        if self._by_name:  # only once the scan has declared everything
            self._resolved[ident.id] = var
        return var

    def variable_at_declarator(self, declarator: Node) -> Variable | None:
        """The variable a declarator (of a declaration or a range-for) declares."""
        return self._by_declarator.get(declarator.id)

    def written_arguments(self, call: Node) -> list[Node]:
        """The arguments (and receiver) a call may write."""
        return self._written_arguments(call)

    def unseen_writer(self, site: Node) -> Node | None:
        """The call whose argument `site` (a write site: an identifier) is counted as written
        only because the call's signature is not in view (`obj.set(j, v)`, `f(j)` in C++: a
        non-const reference parameter is possible, not known); None for any other write (an
        assignment, `++`, `&j`, an `out` parameter the file or a built-in declares)."""
        node = site
        while node.parent is not None and node.parent.type == "parenthesized_expression":
            node = node.parent
        args = node.parent
        if args is None or args.type != "argument_list" or args.parent is None or args.parent.type != "call_expression":
            return None
        call = args.parent
        name = self.file.callee(call).raw.split("::")[-1]
        if name in self.file.dialect.out_builtins or name in self.file.writing_params:
            return None
        if not any(a.id == node.id for a in self._written_arguments(call)):
            return None
        return call

    def value_is_pure(self, value: Node) -> bool:
        """is_pure, or every call in `value` is one call_is_pure accepts (a project function the
        summaries read as a pure wrapper: `aux::clamp`, `pcl::ihs::clamp`)."""
        if is_pure(value, self.file.dialect):
            return True
        for sub in iter_descendants(value):
            if sub.type in ("assignment_expression", "update_expression", "comma_expression", "ERROR") or \
                    sub.is_missing or (sub.type == "call_expression" and
                                       (not self.call_is_pure(sub) or self._written_arguments(sub))):
                return False  # (a method that may write its receiver, `v.normalize()`, is no pure value)
        return True

    def call_is_pure(self, call: Node) -> bool:
        """Whether a call cannot change anything the function reads: a pure built-in or library
        function, a value type's constructor, a conversion."""
        info = self.file.callee(call)
        if info.constructor:
            return True
        if info.entry is not None or (info.name is not None and info.name in PURE and
                                      info.name not in self.file.dialect.out_builtins):
            return True
        if info.name is not None and info.spelling.family:
            return True  # a library's function the knowledge table describes
        fn = call.child_by_field_name("function")
        if info.raw == "static_cast" and fn is not None and "&" not in text(fn):
            return True
        if pure_accessor(call, info):
            return True
        if fn is not None and fn.type == "field_expression" and not info.args and \
                (receiver := fn.child_by_field_name("argument")) is not None and receiver.type == "identifier" and \
                (var := self.resolve(receiver)) is not None and var.kind == "local" and \
                (var.declarator.type == "identifier" or (inner := var.declarator.child_by_field_name("declarator")) is not None
                 and inner.type == "identifier") and VALUE_TYPE.match("".join(var.type_text.split())):
            return True  # `v.normalize()` on a local vector: it may write v (written_arguments), nothing else
        return bool(VALUE_TYPE.match(info.raw)) or info.raw in ("float", "double", "int", "uint", "half", "bool")

    def writes_within(self, region: Node) -> list[tuple[Node | None, str]]:
        """Every lvalue written inside `region`, and "memory" for unknown calls there."""
        out: list[tuple[Node | None, str]] = [
            (t, "lvalue") for t in self.write_targets if region.start_byte <= t.start_byte < region.end_byte]
        return out

    def calls_impure_within(self, region: Node) -> bool:
        return any(region.start_byte <= c.start_byte < region.end_byte for c in self.impure_calls)

    @cached_property
    def reaching(self) -> ReachingDefinitions | None:
        """Reaching definitions of the function, or None when it has control flow the walk does
        not follow (then the conservative model applies)."""
        try:
            return ReachingDefinitions(self)
        except (Unstructured, RecursionError):
            return None

    def see_through(self, ident: Node, impure: bool = False, stale: bool = False) -> SeenThrough | None:
        """The value `ident` holds, when one definition (or several that agree) reaches it and
        what the value read still holds; `impure`: also a value that calls something impure;
        `stale`: also where what the value read has changed since (`unstable` says what): the
        value as computed where it stands, to evaluate, not to be written at the use."""
        if ident.type == "identifier" and self.resolve(ident) is None:
            # Not a local or parameter: the walk keys it as a global (or not at all), whose
            # definitions are never looked through, so only its declaration can answer (a
            # constant global). No walk is needed to say so: constants.constant_of asks this of
            # every name an expression reads, in functions no rule looks into.
            return self._see_through_declaration(ident)
        reaching = self.reaching
        if reaching is not None and ident.id in reaching.uses:
            return self._see_through_definitions(ident, reaching, impure, stale)
        if ident.type != "identifier":
            return None
        return self._see_through_declaration(ident)

    def sole_definition(self, ident: Node) -> Definition | None:
        """The one definition that reaches `ident`, of the variable itself (not a part of it),
        outside preprocessor branches, of a local that is neither static nor escaped: what a
        rule may read where `see_through` has no value (`v.normalize();`, `Vec3 v(x, y, z);`)."""
        reaching = self.reaching
        use = reaching.uses.get(ident.id) if reaching is not None else None
        if reaching is None or use is None or len(use.definitions) != 1:
            return None
        (d,) = use.definitions
        var = d.key if isinstance(d.key, Variable) else None
        if d.conditional or d.node is None or var is None or reaching.use_keys.get(ident.id) is not var or \
                var.is_static or id(var) in reaching.escaped:
            return None
        return d

    def method_update(self, ident: Node) -> tuple[str, Node] | None:
        """`v.normalize(); … v`: where the one definition reaching `ident` is a statement calling
        a method on it without arguments (an update in place), the method's name and the
        receiver as that call reads it (the dataflow follows its value). The rule says what the
        method does."""
        d = self.sole_definition(ident)
        call = d.node if d is not None and d.kind == "unknown" else None
        if call is None or call.type != "call_expression" or call.parent is None or \
                call.parent.type != "expression_statement":
            return None
        fn, args = call.child_by_field_name("function"), call.child_by_field_name("arguments")
        if fn is None or fn.type != "field_expression" or args is None or \
                any(c.type != "comment" for c in args.named_children):
            return None
        receiver, field = fn.child_by_field_name("argument"), fn.child_by_field_name("field")
        reaching = self.reaching
        if receiver is None or field is None or receiver.type != "identifier" or reaching is None or \
                reaching.use_keys.get(receiver.id) is not d.key:  # type: ignore[union-attr]
            return None
        return text(field), receiver

    def clamped_through(self, ident: Node) -> SeenThrough | None:
        """The value `ident` holds when it is one value clamped by if-statements assigning the
        bounds: `d = dot(a, b); if (d > 1) d = 1; else if (d < -1) d = -1; … acos(d)` reads
        clamp(dot(a, b), -1, 1). The SeenThrough is the value's own definition, with `clamp` set."""
        reaching = self.reaching
        if reaching is None or ident.id not in reaching.uses:
            return None
        use = reaching.uses[ident.id]
        key = reaching.use_keys[ident.id]
        var = _root_variable(key)
        if var is None or not isinstance(key, Variable) or var.is_static or id(var) in reaching.escaped or \
                self._declared_conditionally(var) or use.unstable - {key}:
            return None
        values: list[Definition] = []
        bounds: dict[str, float] = {}
        for d in use.definitions:
            if d.value is None or d.key != key or d.conditional or d.kind not in ("init", "assign"):
                return None
            side = self._clamp_side(d, var, reaching)
            if side is None:
                values.append(d)
            elif side[0] in bounds:
                return None
            else:
                bounds[side[0]] = side[1]
        if len(values) != 1 or not bounds or values[0].value is None:
            return None
        value = values[0].value
        if not self.value_is_pure(value) or not self._same_names(value, ident) or \
                value.start_byte <= ident.start_byte < value.end_byte:
            return None
        lower, upper = bounds.get("lower"), bounds.get("upper")
        if lower is not None and upper is not None and lower > upper:
            return None
        reached = tuple(r for r in var.reads if r.id not in reaching.targets and
                        (r.id not in reaching.uses or values[0] in reaching.uses[r.id].definitions))
        return SeenThrough(value, var, (values[0],), frozenset(), reached, False, (lower, upper))

    def _clamp_side(self, d: Definition, var: Variable, reaching: ReachingDefinitions) -> tuple[str, float] | None:
        """("upper", K) for `if (x > K) x = K;` (>=, K < x alike), ("lower", K) for `if (x < K) x = K;`:
        the assignment alone in the branch of an if whose condition compares x with that K."""
        if d.kind != "assign" or d.statement is None or d.value is None:
            return None
        bound = number_value(d.value)
        if bound is None:
            return None
        branch = d.statement
        if branch.parent is not None and branch.parent.type == "compound_statement" and \
                len([c for c in branch.parent.named_children if c.type != "comment"]) == 1:
            branch = branch.parent
        statement = branch.parent
        if statement is None or statement.type != "if_statement" or \
                (consequence := statement.child_by_field_name("consequence")) is None or consequence.id != branch.id:
            return None
        condition = statement.child_by_field_name("condition")
        while condition is not None and condition.type in ("condition_clause", "parenthesized_expression"):
            inner = condition.child_by_field_name("value") if condition.type == "condition_clause" else None
            condition = inner if inner is not None else (condition.named_children[0] if condition.named_children else None)
        if condition is None or condition.type != "binary_expression":
            return None
        op = binary_operator(condition)
        left, right = condition.child_by_field_name("left"), condition.child_by_field_name("right")
        if left is None or right is None or op not in ("<", "<=", ">", ">="):
            return None
        left, right = strip_parens(left), strip_parens(right)
        if right.type == "identifier" and left.type != "identifier":
            left, right, op = right, left, {"<": ">", ">": "<", "<=": ">=", ">=": "<="}[op]
        if left.type != "identifier" or self.resolve(left) is not var or number_value(right) != bound:
            return None
        if left.id in reaching.uses and any(x.key != d.key for x in reaching.uses[left.id].definitions):
            return None
        return ("upper", bound) if op in (">", ">=") else ("lower", bound)

    def _see_through_definitions(self, node: Node, reaching: ReachingDefinitions,
                                 allow_impure: bool = False, stale: bool = False) -> SeenThrough | None:
        use = reaching.uses[node.id]
        key = reaching.use_keys[node.id]
        defs = sorted(use.definitions, key=lambda d: d.node.start_byte if d.node is not None else -1)
        if not defs or any(d.value is None or d.key != key or d.conditional or d.kind not in ("init", "assign")
                           for d in defs):
            return None
        var = _root_variable(key)
        if var is None or var.is_static or id(var) in reaching.escaped or self._declared_conditionally(var):
            return None
        first = defs[0]
        value = first.value
        assert value is not None
        if len(defs) > 1 and not all(_same_tokens(d.value, value) for d in defs[1:]):  # type: ignore[arg-type]
            return None
        if any(d.value is not None and d.value.start_byte <= node.start_byte < d.value.end_byte for d in defs):
            return None
        if not self._same_names(value, node):
            return None
        impure = not self.value_is_pure(value)
        if impure and (not allow_impure or len(defs) > 1):
            # `float a = acos(rand01()); ... cos(a)`: writing the value at the use would call the
            # function a second time (another random number, another side effect).
            return None
        if use.unstable and use.unstable != {key} and not impure and not stale:
            # What the value read has changed since (only `t = f(t)` is undone by a fix). An
            # impure value is computed once where it stands by the fix that moves it into a local
            # of its own, so what it read may change later (FileContext.hoist checks the rest).
            return None
        reached = tuple(r for r in (var.reads if isinstance(key, Variable) else ())
                        if r.id not in reaching.targets and
                        (r.id not in reaching.uses or any(d in reaching.uses[r.id].definitions for d in defs)))
        if not isinstance(key, Variable):
            reached = tuple(n for d in defs for n in d.reads)
        return SeenThrough(value, var, tuple(defs), use.unstable, reached, impure)

    def _declared_conditionally(self, var: Variable) -> bool:
        """Whether the declaration sits in a preprocessor branch inside the function."""
        node = var.declaration.parent
        while node is not None and node.id != self.function.id:
            if node.type in ("preproc_if", "preproc_ifdef", "preproc_else", "preproc_elif", "preproc_elifdef"):
                return True
            node = node.parent
        return False

    def _same_names(self, value: Node, use: Node) -> bool:
        """Every name `value` reads means the same declaration at `use` (no shadowing between)."""
        for sub in iter_descendants(value):
            if sub.type != "identifier":
                continue
            parent = sub.parent
            if parent is not None and parent.type == "call_expression" and \
                    (function := parent.child_by_field_name("function")) is not None and \
                    function.id == sub.id:
                continue
            if self.resolve(sub) is not self._resolve_at(text(sub), use.start_byte):
                return False
        return True

    def _see_through_declaration(self, ident: Node) -> SeenThrough | None:
        """The conservative model: a local assigned once, at its declaration."""
        var = self.resolve(ident)
        if var is None:
            glob = self.file.globals.get(text(ident))
            if glob is not None and glob.is_const and glob.value is not None:
                return SeenThrough(glob.value, glob)
            return None
        if var.kind != "local" or var.value is None or var.written or var.is_static:
            return None
        if not self.value_is_pure(var.value):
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
                    (function := parent.child_by_field_name("function")) is not None and \
                    function.id == sub.id:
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


def _parse_expression(body: str, language: Language) -> Node | None:
    from tree_sitter import Parser

    tree = Parser(language).parse(f"void __notrig_macro(void) {{ ({body}); }}".encode("utf-8", "surrogateescape"))
    if tree.root_node.has_error:
        return None
    for node in iter_descendants(tree.root_node):
        if node.type == "expression_statement" and node.named_children:
            return strip_parens(node.named_children[0])
    return None


def _root_variable(key: object) -> Variable | None:
    while isinstance(key, tuple) and key and key[0] == "path":
        key = key[1]
    return key if isinstance(key, Variable) else None


def _same_tokens(a: Node, b: Node) -> bool:
    from .patterns import same_expression

    return same_expression(a, b)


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
