"""The functions of a fixture, found with notrig's own tree-sitter grammars.

The run harness calls a fixture's functions from generated code, so it needs, for each one,
the name to call it by, its parameters (type, by value or written through) and its result
type — as text, exactly as the source spells them; the harness decides what it can feed.
Lambdas bound to a name (`auto f = [](float x) {...};`) count as functions: a fix inside one
changes what `f(x)` computes. Member functions carry the struct they belong to, so the
harness can build an object from its fields and call the method on it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import tree_sitter

from notrig.linter.languages import Language

# Words that change how a parameter is passed or stored, not what it holds.
_QUALIFIERS = frozenset(
    "const volatile restrict __restrict __restrict__ in uniform highp mediump lowp precise "
    "static inline constexpr extern __device__ __host__ __global__ __forceinline__".split()
)
_WRITTEN = frozenset({"out", "inout"})  # GLSL/HLSL parameters the callee writes


@dataclass(frozen=True)
class Param:
    type: str  # the held type, qualifiers removed: "float", "glm::vec2", "struct vec2f"
    name: str
    passing: str  # "value", "pointer" (T *) or "reference" (T &, out, inout)


@dataclass(frozen=True)
class Function:
    name: str  # what a caller writes: "plain::unqualified", "lambda_identity"
    returns: str  # result type as spelled ("auto" for a lambda or a deduced return)
    params: tuple[Param, ...]
    start_row: int  # 0-based rows of the whole definition, inclusive
    end_row: int
    text: str  # the definition's source text (for change detection)
    template_params: tuple[str, ...] = ()  # `template <typename T>`: T
    owner: str = ""  # the struct of a member function
    calls: frozenset[str] = frozenset()  # plain names of everything it calls


@dataclass(frozen=True)
class Struct:
    name: str  # as a type is spelled: "Dir", or "struct vec2f" in C
    fields: tuple[Param, ...]  # data members, in declaration order


@dataclass(frozen=True)
class SourceOutline:
    functions: tuple[Function, ...]
    structs: dict[str, Struct]

    def by_name(self) -> dict[str, Function]:
        return {f.name: f for f in self.functions}


def _text(node: tree_sitter.Node | None) -> str:
    return node.text.decode("utf-8", errors="replace") if node is not None and node.text else ""


def parse_param(text: str) -> Param | None:
    """One parameter from its source text; None for `void` or `...`."""
    text = re.sub(r":\s*\w+\s*$", "", text.strip())  # an HLSL semantic (`: SV_DispatchThreadID`)
    text = re.sub(r"=.*$", "", text)  # a default argument
    tokens = re.findall(r"[A-Za-z_][\w:]*(?:<[^>]*>)?|\*|&", text)
    if not tokens or tokens == ["void"] or "..." in text:
        return None
    words = [t for t in tokens if t not in ("*", "&")]
    # The last word is the name, even when it is spelled like a qualifier (`struct v *out`).
    name = words.pop() if len(words) >= 2 else "_unnamed"
    passing = "value"
    if "*" in tokens:
        passing = "pointer"
    elif "&" in tokens and "const" not in words:
        passing = "reference"
    elif any(t in _WRITTEN for t in words):
        passing = "reference"
    words = [t for t in words if t not in _QUALIFIERS and t not in _WRITTEN]
    return Param(type=" ".join(words), name=name, passing=passing)


def _params(parameter_list: tree_sitter.Node | None) -> tuple[Param, ...]:
    if parameter_list is None:
        return ()
    found = []
    for child in parameter_list.named_children:
        if child.type in ("parameter_declaration", "optional_parameter_declaration"):
            param = parse_param(_text(child))
            if param is not None:
                found.append(param)
    return tuple(found)


def _function_declarator(node: tree_sitter.Node | None) -> tree_sitter.Node | None:
    """The function_declarator under pointer/reference declarators (`float *f(...)`)."""
    while node is not None and node.type != "function_declarator":
        node = node.child_by_field_name("declarator")
    return node


def _calls(node: tree_sitter.Node) -> frozenset[str]:
    names: set[str] = set()
    stack = [node]
    while stack:
        current = stack.pop()
        if current.type == "call_expression":
            callee = current.child_by_field_name("function")
            name = _text(callee).split("::")[-1].split(".")[-1].split("<")[0]
            if name:
                names.add(name)
        stack.extend(current.children)
    return frozenset(names)


def _scope(node: tree_sitter.Node) -> tuple[str, str, tuple[str, ...]]:
    """(namespace prefix, owning struct, template parameters) from the enclosing nodes."""
    namespaces: list[str] = []
    owner = ""
    template: tuple[str, ...] = ()
    parent = node.parent
    while parent is not None:
        if parent.type == "namespace_definition":
            name = _text(parent.child_by_field_name("name"))
            if name:
                namespaces.insert(0, name)
        elif parent.type in ("struct_specifier", "class_specifier") and not owner:
            owner = _text(parent.child_by_field_name("name"))
        elif parent.type == "template_declaration" and not template:
            params = parent.child_by_field_name("parameters")
            template = tuple(
                _text(p.child_by_field_name("name")) or _text(p).split()[-1]
                for p in (params.named_children if params else [])
            )
        parent = parent.parent
    return "".join(n + "::" for n in namespaces), owner, template


def _function(node: tree_sitter.Node) -> Function | None:
    declarator = _function_declarator(node.child_by_field_name("declarator"))
    if declarator is None:
        return None
    name = _text(declarator.child_by_field_name("declarator"))
    prefix, owner, template = _scope(node)
    return Function(
        name=prefix + (f"{owner}::{name}" if owner else name),
        returns=_text(node.child_by_field_name("type")),
        params=_params(declarator.child_by_field_name("parameters")),
        start_row=node.start_point[0],
        end_row=node.end_point[0],
        text=_text(node),
        template_params=template,
        owner=owner,
        calls=_calls(node),
    )


def _lambda(node: tree_sitter.Node) -> Function | None:
    """`auto name = [...](params) {...};` as a function called `name`."""
    declarator = node.child_by_field_name("declarator")
    if declarator is None or declarator.type != "init_declarator":
        return None
    value = declarator.child_by_field_name("value")
    if value is None or value.type != "lambda_expression":
        return None
    signature = value.child_by_field_name("declarator")
    prefix, _, _ = _scope(node)
    return Function(
        name=prefix + _text(declarator.child_by_field_name("declarator")),
        returns="auto",
        params=_params(signature.child_by_field_name("parameters") if signature else None),
        start_row=node.start_point[0],
        end_row=node.end_point[0],
        text=_text(node),
        calls=_calls(node),
    )


def _struct(node: tree_sitter.Node, c_language: bool) -> Struct | None:
    name = _text(node.child_by_field_name("name"))
    body = node.child_by_field_name("body")
    if not name or body is None:
        return None
    fields = []
    for member in body.named_children:
        if member.type != "field_declaration":
            continue
        type_text = _text(member.child_by_field_name("type"))
        for declarator in member.children_by_field_name("declarator"):
            if declarator.type != "field_identifier":  # an array or pointer member: not plain data
                return None
            fields.append(Param(type=type_text, name=_text(declarator), passing="value"))
    return Struct(name=f"struct {name}" if c_language else name, fields=tuple(fields))


def outline(source: bytes, language: Language) -> SourceOutline:
    """Every function definition, named lambda and struct of one source."""
    tree = language.parser().parse(source)
    functions: list[Function] = []
    structs: dict[str, Struct] = {}
    stack = [tree.root_node]
    while stack:
        node = stack.pop()
        found: Function | None = None
        if node.type == "function_definition":
            found = _function(node)
        elif node.type == "declaration":
            found = _lambda(node)
        elif node.type in ("struct_specifier", "class_specifier"):
            struct = _struct(node, language.name == "c")
            if struct is not None:
                structs[struct.name] = struct
        if found is not None:
            functions.append(found)
        stack.extend(reversed(node.children))
    functions.sort(key=lambda f: f.start_row)
    return SourceOutline(functions=tuple(functions), structs=structs)


def outline_file(path: Path, language: Language) -> SourceOutline:
    return outline(path.read_bytes(), language)
