"""The original fixture rewritten to compute in long double: the reference a run is judged by.

An original that goes through an angle can be far from exact by itself (tan(atan(x)) for
x = 982 is 459 eps off in double: the angle's last bit is worth that much there), and glibc's
double functions ignore the rounding mode, so its error cannot be seen by rerunning it. The
same code with every float and double widened to long double (11 more bits) shows where the
exact answer lies, so a rewrite that moved toward it is not counted as disagreeing.

The rewrite is textual, on the tree: `float`/`double` become a typedef of long double (a
typedef, so functional casts `float(x)` stay valid), floating literals get an `L` suffix (so
`std::clamp(x, -1.0f, 1.0f)` still deduces one type), and the precision-suffixed math names
(`acosf`, `__sinf` through the CUDA fallbacks) are redirected by macros to their long double
spellings (in C every spelling, `acos` too: C has no overloads). Inputs still go through the original parameter
types first, so both see the same values.
"""

from __future__ import annotations

import re

from notrig.linter.languages import LANGUAGES

WIDE = "nt_wide"
_MATH = (
    "sin cos tan asin acos atan atan2 sqrt hypot fmin fmax fabs exp log pow sinh cosh tanh "
    "asinh acosh atanh fmod floor ceil"
).split()
_FLOAT_LITERAL = re.compile(r"^(?!0[xX])(?=.*[.eE])[0-9.eE+-]+[fFlL]?$")


def widen_source(source: str, language: str) -> str:
    """The source with its float and double arithmetic in long double."""
    data = source.encode()
    tree = LANGUAGES[language].parser().parse(data)
    edits: list[tuple[int, int, bytes]] = []
    stack = [tree.root_node]
    while stack:
        node = stack.pop()
        if node.type == "primitive_type" and node.text in (b"float", b"double"):
            if node.parent is None or node.parent.type != "sized_type_specifier":
                edits.append((node.start_byte, node.end_byte, WIDE.encode()))
        elif node.type == "sized_type_specifier" and node.text.split() == [b"long", b"double"]:
            edits.append((node.start_byte, node.end_byte, WIDE.encode()))
            continue
        elif node.type == "number_literal" and _FLOAT_LITERAL.match(node.text.decode()):
            edits.append((node.start_byte, node.end_byte, node.text.rstrip(b"fFlL") + b"L"))
        stack.extend(node.children)
    for start, end, text in sorted(edits, reverse=True):
        data = data[:start] + text + data[end:]
    return data.decode()


def prelude(language: str) -> str:
    """What the driver puts before a widened fixture: the headers, then the redirections
    (after the headers, so their own declarations keep their names)."""
    if language == "c":  # C has no overloads: every spelling goes to the long double one
        lines = ["#include <math.h>"]
        lines += [f"#define {name}{suffix} {name}l" for name in _MATH for suffix in ("", "f")]
    else:
        lines = ["#include <cmath>", "#include <math.h>", "#include <algorithm>"]
        lines += [f"#define {name}f {name}l" for name in _MATH]
    return "\n".join([*lines, f"typedef long double {WIDE};"]) + "\n"
