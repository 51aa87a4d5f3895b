"""Reaching definitions, per use, over one function: what value a name holds where it is read.

`float a; a = atan2f(dy, dx); return cosf(a);` — the `a` read by `cosf` holds `atan2f(dy, dx)`:
one definition reaches it (an assignment, not an initializer), and what that value read (`dy`,
`dx`) still holds the same definitions at the read. Rules look through such a name to its value
(`FunctionFacts.see_through`); this module says when that is sound.

The walk follows the function's statements in order with a state: for each key (a local or
parameter, a global, a field or constant-index element of one, and `memory` — what pointers,
references and unknown calls can reach) the definitions that may reach this point. Branches are
walked from copies and joined; a loop's body starts from the entry state plus every definition
the loop makes (the back edge, over-approximated in one pass); `break`, `continue` and
`return` end a path. A definition records, for each key its value reads, the definitions that
key had where the value was computed: a use is *stable* when they are still the ones there.

Anything that may write is a write: an assignment, `++`, a compound assignment, an argument an
unknown function may write (out/inout/reference parameters, `&x`, an array that decays), the
receiver of a method not known to be const, `in >> x` in C++, and — for what pointers, globals,
members, escaped locals and `extern` names hold — any call not known to be pure. A local whose
address is taken, that a non-const reference binds, or that a lambda captures by reference is
*escaped*: memory writes reach it. `goto`, and nesting too deep for this walk, leave the function
to the conservative model in dataflow.py (assigned once, at its declaration).

Preprocessor branches inside the function are walked as alternatives, and definitions and
declarations inside them are marked: rules never look through them (which branch the build
compiles is not known here).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Iterable, Union

from tree_sitter import Node

from .syntax import PURE, VALUE_TYPE, strip_parens, text

if TYPE_CHECKING:
    from .dataflow import FunctionFacts, Variable

MEMORY = "memory"
Key = Union["Variable", tuple, str]

_LOOPS = frozenset({"for_statement", "while_statement", "do_statement", "for_range_loop"})
_PREPROC_BRANCHES = frozenset({"preproc_if", "preproc_ifdef", "preproc_elif", "preproc_else", "preproc_elifdef"})
_SKIP_EXPRESSIONS = frozenset({"lambda_expression", "sizeof_expression", "alignof_expression", "comment",
                               "string_literal", "raw_string_literal", "char_literal", "number_literal",
                               "concatenated_string", "template_argument_list", "type_descriptor",
                               "primitive_type", "type_identifier", "field_identifier", "this"})
_DECLARATIONS = frozenset({"declaration", "for_range_loop"})
_UPPER = re.compile(r"^[A-Z][A-Z0-9_]*$")
_MAX_STATEMENT_DEPTH = 300


class Unstructured(Exception):
    """The function has control flow this walk does not follow (goto), or is nested too deep."""


@dataclass(eq=False)
class Definition:
    """One place a key gets a value: an initializer, an assignment, or an unknown write."""

    key: Key
    node: Node | None  # the declarator, assignment, call or update that defines it
    value: Node | None  # the expression assigned; None when unknown (`+=`, `++`, an out argument)
    kind: str  # "init", "assign", "unknown", "entry", "loop" (over-approximated back edge)
    statement: Node | None = None  # the expression statement of an assignment standing alone
    deps: dict[Key, frozenset["Definition"]] = field(default_factory=dict)
    conditional: bool = False  # inside a preprocessor branch of the function
    reads: list[Node] = field(default_factory=list)  # uses this definition reaches

    def __repr__(self) -> str:  # pragma: no cover - debugging aid
        where = self.node.start_point if self.node is not None else None
        return f"Definition({self.kind} at {where})"


@dataclass(frozen=True)
class Use:
    """What reaches one read of a key."""

    definitions: frozenset[Definition]
    unstable: frozenset[Key]  # keys a reaching value read whose definitions changed since


State = dict  # Key -> frozenset[Definition]


def _join(a: State | None, b: State | None) -> State | None:
    if a is None:
        return dict(b) if b is not None else None
    if b is None:
        return a
    out = dict(a)
    for key, defs in b.items():
        mine = out.get(key)
        out[key] = defs if mine is None else (mine | defs if mine is not defs else mine)
    return out


class ReachingDefinitions:
    """The walk over one function; `uses` maps a read's node id to what reaches it."""

    def __init__(self, facts: "FunctionFacts") -> None:
        self.facts = facts
        self.file = facts.file
        self.dialect = facts.file.dialect
        self.uses: dict[int, Use] = {}
        self.use_keys: dict[int, Key] = {}
        self.definitions: list[Definition] = []
        self.by_node: dict[int, Definition] = {}  # a defining node (declarator/assignment) -> its definition
        self.escaped: set[int] = set()  # id() of escaped variables
        self._in_memory: dict[Key, bool] = {}
        self.targets: set[int] = set()  # identifiers that are only written (`x` of `x = …`)
        self._preproc = 0
        self._breaks: list[list[State]] = []
        self._continues: list[list[State]] = []
        self._loop_writes: dict[int, list[Key]] = {}
        self._writes_by_position: list[tuple[int, Key]] = []
        self._find_escapes()
        state: State = {MEMORY: frozenset({self._define(MEMORY, None, None, "entry")})}
        for var in facts.variables:
            if var.kind == "parameter":
                state[var] = frozenset({self._define(var, var.node, None, "entry")})
        body = facts.function.child_by_field_name("body")
        if body is not None:
            self._statement(body, state, 0)
        self._attribute_back_edges()

    def _attribute_back_edges(self) -> None:
        """A use a loop's back edge reaches is reached by every definition of its key inside the
        loop: the walk stood one definition in for them all (kind "loop"); give them its reads."""
        for loop_def in (d for d in self.definitions if d.kind == "loop" and d.reads):
            region = loop_def.node
            assert region is not None
            for d in self.definitions:
                if d is loop_def or d.key != loop_def.key or d.node is None:
                    continue
                if region.start_byte <= d.node.start_byte < region.end_byte:
                    d.reads.extend(r for r in loop_def.reads if r not in d.reads)

    # -- keys ------------------------------------------------------------------------------------

    def key_of(self, node: Node) -> Key | None:
        """The key an lvalue or a read names: a variable, a global, a path, or memory."""
        node = strip_parens(node)
        kind = node.type
        if kind == "identifier":
            var = self.facts.resolve(node)
            if var is not None:
                return var
            glob = self.file.globals.get(text(node))
            if glob is not None:
                return None if glob.is_const and glob.value is not None else ("global", text(node))
            return self._undeclared(node)
        if kind == "field_expression":
            base = node.child_by_field_name("argument")
            name = node.child_by_field_name("field")
            op = node.child_by_field_name("operator")
            if base is None or name is None:
                return MEMORY
            if op is not None and op.type == "->":
                return MEMORY
            inner = self.key_of(base)
            if inner is None or inner == MEMORY:
                return inner
            return ("path", inner, "." + text(name))
        if kind == "subscript_expression":
            base = node.child_by_field_name("argument")
            index = node.child_by_field_name("indices") or node.child_by_field_name("index")
            if base is None:
                return MEMORY
            inner = self.key_of(base)
            if inner is None or inner == MEMORY:
                return inner
            raw = text(index).strip("[] \t") if index is not None else ""
            return ("path", inner, f"[{raw}]" if raw.isdigit() else "[*]")
        if kind == "pointer_expression":
            return MEMORY
        return MEMORY

    def _undeclared(self, node: Node) -> Key | None:
        """A name the file does not declare: a macro, a uniform, a member, a global of a header."""
        name = text(node)
        if _UPPER.match(name) or self.dialect.name in ("glsl", "hlsl", "metal"):
            return None  # a macro constant, or a shader's uniform / built-in input: constant here
        return ("global", name)

    def _based_in_memory(self, key: Key) -> bool:
        """Whether memory writes (unknown calls, stores through pointers) may change `key`."""
        # Asked for every key of the state at every unknown call: remembered per key (what it
        # reads, the escapes, is settled before the walk starts).
        known = self._in_memory.get(key)
        if known is None:
            known = self._in_memory[key] = self._based_in_memory_uncached(key)
        return known

    def _based_in_memory_uncached(self, key: Key) -> bool:
        while isinstance(key, tuple) and key[0] == "path":
            key = key[1]
        if isinstance(key, tuple) and key[0] == "global":
            return True
        if key == MEMORY:
            return True
        return id(key) in self.escaped or _is_indirect(key)

    # -- definitions ---------------------------------------------------------------------------

    def _define(self, key: Key, node: Node | None, value: Node | None, kind: str,
                state: State | None = None, statement: Node | None = None) -> Definition:
        d = Definition(key, node, value, kind, statement, conditional=self._preproc > 0)
        if value is not None and state is not None:
            d.deps = self._deps(value, state)
        self.definitions.append(d)
        if node is not None and kind in ("init", "assign"):
            self.by_node[node.id] = d
        return d

    def _deps(self, value: Node, state: State) -> dict[Key, frozenset[Definition]]:
        deps: dict[Key, frozenset[Definition]] = {}
        for key in self._reads(value):
            deps[key] = state.get(key, frozenset())
            if key != MEMORY and self._based_in_memory(key):
                deps[MEMORY] = state.get(MEMORY, frozenset())
        return deps

    def _reads(self, value: Node) -> Iterable[Key]:
        """The keys an expression reads (names, paths; memory for what pointers reach)."""
        stack = [value]
        while stack:
            node = stack.pop()
            kind = node.type
            if kind in ("identifier", "field_expression", "subscript_expression"):
                if kind == "identifier" and _is_callee(node):
                    continue
                key = self.key_of(node)
                if key is not None:
                    yield key
                if kind == "subscript_expression":
                    index = node.child_by_field_name("indices") or node.child_by_field_name("index")
                    if index is not None:
                        stack.append(index)
                if kind != "identifier":
                    continue
                continue
            if kind == "pointer_expression":
                op = node.child_by_field_name("operator")
                if op is not None and op.type == "*":
                    yield MEMORY
            if kind == "call_expression":
                fn = node.child_by_field_name("function")
                if fn is not None and fn.type == "field_expression":
                    receiver = fn.child_by_field_name("argument")
                    if receiver is not None:
                        stack.append(receiver)
                args = node.child_by_field_name("arguments")
                if args is not None:
                    stack.append(args)
                continue
            if kind in _SKIP_EXPRESSIONS:
                continue
            stack.extend(node.named_children)

    def _set(self, state: State, key: Key, d: Definition) -> None:
        state[key] = frozenset({d})
        # A whole that is written changes its parts: `s = t` rewrites `s.x`.
        if not (isinstance(key, tuple) and key[0] == "path"):
            for other in [k for k in state if isinstance(k, tuple) and k[0] == "path" and _root(k) is key]:
                state[other] = frozenset({d})
        else:
            prefix = key
            for other in [k for k in state if isinstance(k, tuple) and k[0] == "path" and k is not key
                          and (_has_prefix(k, prefix) or _has_prefix(prefix, k))]:
                state[other] = frozenset({d})

    def _write(self, state: State, target: Node | None, value: Node | None, node: Node, kind: str,
               statement: Node | None = None) -> None:
        """`target` gets `value` (None: unknown) at `node`."""
        if target is None:
            return
        key = self.key_of(target)
        if key is None:
            return
        if key == MEMORY:
            self._memory_write(state, node)
            return
        d = self._define(key, node, value, kind, state, statement)
        self._set(state, key, d)
        if self._based_in_memory(key):
            # A store through an escaped local, a global or a path of one may be seen through a
            # pointer: memory changes too.
            state[MEMORY] = frozenset({self._define(MEMORY, node, None, "unknown")})

    def _memory_write(self, state: State, node: Node) -> None:
        d = self._define(MEMORY, node, None, "unknown")
        state[MEMORY] = frozenset({d})
        for key in [k for k in state if k != MEMORY and self._based_in_memory(k)]:
            state[key] = frozenset({d})

    # -- uses ------------------------------------------------------------------------------------

    def _use(self, node: Node, state: State) -> None:
        key = self.key_of(node)
        if key is None or key == MEMORY:
            return
        defs = state.get(key)
        if defs is None:
            if self._based_in_memory(key):
                defs = state.get(MEMORY, frozenset())
                state[key] = defs  # from here on, as memory was
            else:
                defs = frozenset()
        unstable: set[Key] = set()
        for d in defs:
            for dep_key, dep_defs in d.deps.items():
                now = state.get(dep_key)
                if now is None and dep_key != MEMORY and self._based_in_memory(dep_key):
                    now = state.get(MEMORY, frozenset())
                if now is None:
                    now = frozenset()
                if now != dep_defs:
                    unstable.add(dep_key)
        self.uses[node.id] = Use(defs, frozenset(unstable))
        self.use_keys[node.id] = key
        for d in defs:
            if d.reads and d.reads[-1].id == node.id:
                continue
            d.reads.append(node)

    # -- escapes ---------------------------------------------------------------------------------

    def _find_escapes(self) -> None:
        facts = self.facts
        for var in facts.variables:
            if "volatile" in var.type_text or _declared_volatile(var):
                self.escaped.add(id(var))
            if var.declarator is not None and _has_array_declarator(var.declarator):
                self.escaped.add(id(var))  # an array decays to a pointer wherever it is passed
        for _node, var in facts.address_taken:
            self.escaped.add(id(var))
        for var in facts.reference_bound:
            self.escaped.add(id(var))

    # -- statements ------------------------------------------------------------------------------

    def _statement(self, node: Node, state: State | None, depth: int) -> State | None:
        if depth > _MAX_STATEMENT_DEPTH:
            raise Unstructured("nested too deeply")
        if state is None:
            state = None  # unreachable code is still walked for its uses, from an empty state
        kind = node.type
        if state is None:
            state = {MEMORY: frozenset()}
        if kind == "compound_statement" or kind == "translation_unit":
            current: State | None = state
            for child in node.named_children:
                current = self._statement(child, current if current is not None else None, depth + 1)
            return current
        if kind == "declaration":
            self._declaration(node, state)
            return state
        if kind == "expression_statement":
            for child in node.named_children:
                if child.type != "comment":
                    self._expression(child, state, statement=node)
            return state
        if kind == "if_statement":
            return self._if(node, state, depth)
        if kind in _LOOPS:
            return self._loop(node, state, depth)
        if kind == "switch_statement":
            return self._switch(node, state, depth)
        if kind == "return_statement":
            for child in node.named_children:
                self._expression(child, state)
            return None
        if kind == "break_statement":
            if self._breaks:
                self._breaks[-1].append(dict(state))
            return None
        if kind == "continue_statement":
            if self._continues:
                self._continues[-1].append(dict(state))
            return None
        if kind in ("goto_statement", "labeled_statement"):
            raise Unstructured("goto")
        if kind in _PREPROC_BRANCHES:
            return self._preprocessor(node, state, depth)
        if kind in ("try_statement", "seh_try_statement"):
            return self._try(node, state, depth)
        if kind in ("comment", "preproc_call", "preproc_def", "preproc_function_def", "preproc_include",
                    "empty_statement", "type_definition", "struct_specifier", "class_specifier",
                    "function_definition", "static_assert_declaration", "alias_declaration",
                    "using_declaration", "namespace_alias_definition", "enum_specifier"):
            return state
        if kind in ("case_statement",):
            return self._case_body(node, state, depth)
        # Anything else (an attributed statement, a GLSL/HLSL-specific form): its expressions.
        for child in node.named_children:
            if child.type.endswith("_statement") or child.type == "compound_statement" or child.type == "declaration":
                result = self._statement(child, state, depth + 1)
                state = result if result is not None else {MEMORY: frozenset()}
            else:
                self._expression(child, state)
        return state

    def _declaration(self, node: Node, state: State) -> None:
        for declarator in node.children_by_field_name("declarator"):
            var = self.facts.variable_at_declarator(declarator)
            value = None
            if declarator.type == "init_declarator":
                value = declarator.child_by_field_name("value")
                if value is not None:
                    self._expression(value, state)
                    value = _initial_value(value)
            if var is None:
                continue
            if declarator.type == "function_declarator" and var.value is not None:
                value = var.value  # `float t(std::acos(c));`, parsed again (dataflow.py)
                self._expression(value, state)
            if declarator.type == "init_declarator" and value is None:
                d = self._define(var, declarator, None, "unknown", state)
            else:
                d = self._define(var, declarator, value, "init" if value is not None else "unknown", state)
            self._set(state, var, d)

    def _if(self, node: Node, state: State, depth: int) -> State | None:
        condition = node.child_by_field_name("condition")
        if condition is not None:
            self._condition(condition, state)
        then = node.child_by_field_name("consequence")
        otherwise = node.child_by_field_name("alternative")
        taken = self._statement(then, dict(state), depth + 1) if then is not None else dict(state)
        if otherwise is not None:
            other_state = dict(state)
            body = otherwise.named_children[-1] if otherwise.type == "else_clause" and otherwise.named_children else otherwise
            other = self._statement(body, other_state, depth + 1)
        else:
            other = state
        return _join(taken, other)

    def _condition(self, node: Node, state: State) -> None:
        if node.type == "condition_clause":
            for child in node.named_children:
                if child.type == "declaration":
                    self._declaration(child, state)
                elif child.type == "init_statement":
                    for sub in child.named_children:
                        if sub.type == "declaration":
                            self._declaration(sub, state)
                        else:
                            self._expression(sub, state)
                else:
                    self._expression(child, state)
        else:
            self._expression(node, state)

    def _loop(self, node: Node, state: State, depth: int) -> State | None:
        kind = node.type
        if kind == "for_statement":
            init = node.child_by_field_name("initializer")
            if init is not None:
                if init.type == "declaration":
                    self._declaration(init, state)
                else:
                    self._expression(init, state)
        elif kind == "for_range_loop":
            right = node.child_by_field_name("right")
            if right is not None:
                self._expression(right, state)
        # The back edge: whatever the loop writes may reach its head.
        head = dict(state)
        for key, d in self._loop_definitions(node):
            head[key] = head.get(key, frozenset()) | {d}
        if kind == "for_range_loop":
            declarator = node.child_by_field_name("declarator")
            var = self.facts.variable_at_declarator(declarator) if declarator is not None else None
            if var is not None:
                self._set(head, var, self._define(var, declarator, None, "unknown"))
        self._breaks.append([])
        self._continues.append([])
        condition = node.child_by_field_name("condition")
        body = node.child_by_field_name("body")
        if kind == "do_statement":
            after_body = self._statement(body, head, depth + 1) if body is not None else head
            after_body = _join(after_body, _join_all(self._continues[-1]))
            current = after_body if after_body is not None else {MEMORY: frozenset()}
            if condition is not None:
                self._condition(condition, current)
            exits: State | None = current
        else:
            if condition is not None:
                self._condition(condition, head)
            exits = dict(head)
            after_body = self._statement(body, dict(head), depth + 1) if body is not None else dict(head)
            after_body = _join(after_body, _join_all(self._continues[-1]))
            update = node.child_by_field_name("update")
            if update is not None and after_body is not None:
                self._expression(update, after_body)
            if condition is None and kind == "for_statement":
                exits = None  # `for (;;)` leaves only through break
        breaks = self._breaks.pop()
        self._continues.pop()
        return _join(exits, _join_all(breaks))

    def _loop_definitions(self, loop: Node) -> list[tuple[Key, Definition]]:
        """One over-approximated definition per key the loop writes (for the back edge)."""
        found: list[tuple[Key, Definition]] = []
        seen: set[Key] = set()
        memory = False
        for target, kind in self.facts.writes_within(loop):
            if kind == "memory":
                memory = True
                continue
            key = self.key_of(target) if target is not None else None
            if key is None:
                continue
            if key == MEMORY:
                memory = True
                continue
            if key in seen:
                continue
            seen.add(key)
            found.append((key, self._define(key, loop, None, "loop")))
            if self._based_in_memory(key):
                memory = True
        if memory or self.facts.calls_impure_within(loop):
            found.append((MEMORY, self._define(MEMORY, loop, None, "loop")))
        return found

    def _switch(self, node: Node, state: State, depth: int) -> State | None:
        condition = node.child_by_field_name("condition")
        if condition is not None:
            self._condition(condition, state)
        body = node.child_by_field_name("body")
        self._breaks.append([])
        current: State | None = None
        has_default = False
        for child in body.named_children if body is not None else ():
            if child.type == "case_statement":
                if child.child_by_field_name("value") is None:
                    has_default = True
                current = _join(current, dict(state))
                current = self._case_body(child, current if current is not None else dict(state), depth + 1)
            else:
                current = self._statement(child, current if current is not None else dict(state), depth + 1)
        breaks = self._breaks.pop()
        out = _join(current, _join_all(breaks))
        return out if has_default else _join(out, state)

    def _case_body(self, node: Node, state: State, depth: int) -> State | None:
        current: State | None = state
        value = node.child_by_field_name("value")
        for child in node.named_children:
            if value is not None and child.id == value.id:
                continue
            current = self._statement(child, current if current is not None else {MEMORY: frozenset()}, depth + 1)
        return current

    def _preprocessor(self, node: Node, state: State, depth: int) -> State | None:
        self._preproc += 1
        try:
            alternative = node.child_by_field_name("alternative")
            condition = node.child_by_field_name("condition")
            name = node.child_by_field_name("name")
            current: State | None = dict(state)
            for child in node.named_children:
                if (alternative is not None and child.id == alternative.id) or \
                        (condition is not None and child.id == condition.id) or (name is not None and child.id == name.id):
                    continue
                current = self._statement(child, current if current is not None else {MEMORY: frozenset()}, depth + 1)
            other = self._preprocessor(alternative, dict(state), depth + 1) if alternative is not None else state
            return _join(current, other)
        finally:
            self._preproc -= 1

    def _try(self, node: Node, state: State, depth: int) -> State | None:
        body = node.child_by_field_name("body")
        after = self._statement(body, dict(state), depth + 1) if body is not None else state
        # A handler may start anywhere in the body: from the join of its start and end.
        handler_entry = _join(dict(state), after) or dict(state)
        out = after
        for child in node.named_children:
            if child.type == "catch_clause":
                handler_body = child.child_by_field_name("body")
                if handler_body is not None:
                    out = _join(out, self._statement(handler_body, dict(handler_entry), depth + 1))
        return out

    # -- expressions -----------------------------------------------------------------------------

    def _expression(self, root: Node, state: State, statement: Node | None = None) -> None:
        """Walk an expression in evaluation order (iteratively: expressions nest deep)."""
        # Tasks: ("e", node) evaluate; ("w", node) the effect of an assignment/update/call after its
        # operands; ("fork",) / ("swap",) / ("join",) for the branches of ?:, && and ||.
        tasks: list[tuple] = [("e", root)]
        forks: list[State] = []
        while tasks:
            task = tasks.pop()
            op = task[0]
            if op == "fork":
                forks.append(dict(state))
                continue
            if op == "swap":
                taken = dict(state)
                state.clear()
                state.update(forks.pop())
                forks.append(taken)
                continue
            if op == "join":
                joined = _join(state, forks.pop()) or {}
                state.clear()
                state.update(joined)
                continue
            node = task[1]
            if op == "w":
                self._effect(node, state, statement if node.id == root.id else None)
                continue
            kind = node.type
            if kind in _SKIP_EXPRESSIONS:
                continue
            if kind == "identifier":
                if not _is_callee(node):
                    self._use(node, state)
                continue
            if kind in ("field_expression", "subscript_expression"):
                self._use(node, state)
                base = node.child_by_field_name("argument")
                index = node.child_by_field_name("indices") or node.child_by_field_name("index")
                follow = [n for n in (base, index) if n is not None]
                tasks.extend(("e", n) for n in reversed(follow))
                continue
            if kind == "assignment_expression":
                left = node.child_by_field_name("left")
                right = node.child_by_field_name("right")
                operator = node.child_by_field_name("operator")
                tasks.append(("w", node))
                if right is not None:
                    tasks.append(("e", right))
                if left is not None:
                    # The lvalue's own parts are read (`a[i] = …` reads i; `x += …` reads x).
                    if operator is not None and operator.type != "=":
                        tasks.append(("e", left))
                    else:
                        if strip_parens(left).type == "identifier":
                            self.targets.add(strip_parens(left).id)
                        tasks.extend(("e", n) for n in reversed(_lvalue_reads(left)))
                continue
            if kind == "update_expression":
                tasks.append(("w", node))
                arg = node.child_by_field_name("argument")
                if arg is not None:
                    tasks.append(("e", arg))
                continue
            if kind == "call_expression":
                tasks.append(("w", node))
                args = node.child_by_field_name("arguments")
                fn = node.child_by_field_name("function")
                if args is not None:
                    tasks.append(("e", args))
                if fn is not None and fn.type == "field_expression":
                    receiver = fn.child_by_field_name("argument")
                    if receiver is not None:
                        tasks.append(("e", receiver))
                elif fn is not None and fn.type not in ("identifier", "qualified_identifier", "template_function"):
                    tasks.append(("e", fn))
                continue
            if kind == "conditional_expression":
                cond = node.child_by_field_name("condition")
                cons = node.child_by_field_name("consequence")
                alt = node.child_by_field_name("alternative")
                tasks.append(("join",))
                if alt is not None:
                    tasks.append(("e", alt))
                tasks.append(("swap",))
                if cons is not None:
                    tasks.append(("e", cons))
                tasks.append(("fork",))
                if cond is not None:
                    tasks.append(("e", cond))
                continue
            if kind == "binary_expression":
                operator = node.child_by_field_name("operator")
                left = node.child_by_field_name("left")
                right = node.child_by_field_name("right")
                if operator is not None and operator.type in ("&&", "||") and right is not None:
                    tasks.extend([("join",), ("swap",), ("e", right), ("fork",)])
                    if left is not None:
                        tasks.append(("e", left))
                    continue
                if operator is not None and operator.type == ">>" and self.dialect.references and right is not None \
                        and strip_parens(right).type == "identifier":
                    tasks.append(("w", node))  # `in >> x`: a stream extraction writes x
                tasks.extend(("e", c) for c in reversed(node.named_children))
                continue
            if kind == "pointer_expression":
                operator = node.child_by_field_name("operator")
                arg = node.child_by_field_name("argument")
                if operator is not None and operator.type == "&":
                    if arg is not None:
                        tasks.append(("w", node))  # the address escapes: it may be written through
                        tasks.extend(("e", n) for n in reversed(_lvalue_reads(arg)))
                    continue
                if arg is not None:
                    tasks.append(("e", arg))
                continue
            tasks.extend(("e", c) for c in reversed(node.named_children))

    def _effect(self, node: Node, state: State, statement: Node | None) -> None:
        kind = node.type
        if kind == "assignment_expression":
            left = node.child_by_field_name("left")
            operator = node.child_by_field_name("operator")
            right = node.child_by_field_name("right")
            if operator is not None and operator.type == "=":
                self._write(state, left, right, node, "assign", statement)
            else:
                self._write(state, left, None, node, "unknown")
            return
        if kind == "update_expression":
            self._write(state, node.child_by_field_name("argument"), None, node, "unknown")
            return
        if kind == "pointer_expression":
            self._write(state, node.child_by_field_name("argument"), None, node, "unknown")
            return
        if kind == "binary_expression":
            self._write(state, node.child_by_field_name("right"), None, node, "unknown")
            return
        if kind == "call_expression":
            for target in self.facts.written_arguments(node):
                if target is not None:
                    self._write(state, target, None, node, "unknown")
            if not self.facts.call_is_pure(node):
                self._memory_write(state, node)


def _join_all(states: list[State]) -> State | None:
    out: State | None = None
    for s in states:
        out = _join(out, s)
    return out


def _root(key: tuple) -> Key:
    while isinstance(key, tuple) and key[0] == "path":
        key = key[1]
    return key


def _has_prefix(key: tuple, prefix: tuple) -> bool:
    """Whether path `key` lies inside path `prefix` (`s.a.b` in `s.a`)."""
    while isinstance(key, tuple) and key[0] == "path":
        if key == prefix:
            return True
        key = key[1]
    return False


def _is_indirect(var: object) -> bool:
    """A pointer or a reference: what it designates is memory."""
    type_text = getattr(var, "type_text", "")
    declarator = getattr(var, "declarator", None)
    if declarator is None:
        return False
    raw = text(declarator)
    name = getattr(var, "name", "")
    head = raw.split("=", 1)[0]
    return "*" in head or "&" in head.replace("&&", "") or "inout" in type_text or type_text.startswith("out ") \
        or name == "this"


def _declared_volatile(var: object) -> bool:
    declaration = getattr(var, "declaration", None)
    if declaration is None:
        return False
    return any(c.type == "type_qualifier" and text(c) == "volatile" for c in declaration.children)


def _has_array_declarator(node: Node) -> bool:
    while node is not None:
        if node.type == "array_declarator":
            return True
        if node.type in ("init_declarator", "pointer_declarator", "reference_declarator", "parenthesized_declarator",
                         "attributed_declarator"):
            inner = node.child_by_field_name("declarator")
            if inner is None:
                inner = next((c for c in node.named_children if c.type.endswith("declarator")), None)
            node = inner  # type: ignore[assignment]
            continue
        return False
    return False


def _is_callee(node: Node) -> bool:
    parent = node.parent
    if parent is None:
        return False
    if parent.type == "call_expression":
        fn = parent.child_by_field_name("function")
        return fn is not None and fn.id == node.id
    if parent.type in ("qualified_identifier", "template_function"):
        return _is_callee(parent) or parent.type == "qualified_identifier"
    return False


def _lvalue_reads(node: Node) -> list[Node]:
    """What evaluating an lvalue reads besides what it designates: `a[i]` reads i, `*p` reads p."""
    node = strip_parens(node)
    out: list[Node] = []
    while True:
        if node.type == "subscript_expression":
            index = node.child_by_field_name("indices") or node.child_by_field_name("index")
            if index is not None:
                out.append(index)
            base = node.child_by_field_name("argument")
        elif node.type == "field_expression":
            op = node.child_by_field_name("operator")
            base = node.child_by_field_name("argument")
            if op is not None and op.type == "->" and base is not None:
                out.append(base)
                return out
        elif node.type == "pointer_expression":
            arg = node.child_by_field_name("argument")
            if arg is not None:
                out.append(arg)
            return out
        else:
            return out
        if base is None:
            return out
        node = strip_parens(base)


def _initial_value(value: Node) -> Node | None:
    """The expression an initializer gives: `= x`, `(x)` (direct), `{x}` (brace); None when it is
    several values (an aggregate) or none."""
    if value.type in ("argument_list", "initializer_list"):
        inner = [c for c in value.named_children if c.type != "comment"]
        if len(inner) != 1 or inner[0].type == "initializer_pair":
            return None
        return inner[0]
    return value


def constructor_like(raw: str) -> bool:
    return bool(VALUE_TYPE.match(raw))


__all__ = ["Definition", "MEMORY", "PURE", "ReachingDefinitions", "Unstructured", "Use"]
