"""C, C++ and CUDA-as-C++ fixtures compiled to executables and run on sampled inputs.

A generated driver `#include`s the fixture (the original or the fixed copy) and calls each
function under test once per input point. Inputs come in as raw float64 (both executables read
the same bytes and convert them the same way); every result component goes out as `%a` / `%La`
text with a type tag, so nothing is rounded on the way back and each value is measured in the
epsilon of its own type.

What can be fed: float, double and long double; glm::vec2/3/4; a struct of the fixture whose
members are all of those; a template parameter (run once per float and double); a pointer or
non-const reference to any of those (filled from the inputs, read back after the call); an
integer parameter (given 1: the CUDA kernels' element count, with the host fallback's thread
index 0). Member functions are called on an object built from its members. A function that
prints is compared through the numbers it printed. Anything else is reported as not runnable.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from verify.functions import Function, SourceOutline
from verify.values import EPS, Column
from verify.widen import WIDE, prelude, widen_source

SCALARS = ("float", "double", "long double")
GLM_VECTORS = {"glm::vec2": 2, "glm::vec3": 3, "glm::vec4": 4}
INTEGERS = frozenset({"int", "unsigned", "unsigned int", "size_t", "long", "uint32_t", "int32_t"})
POINTER_ELEMENTS = 4  # elements behind a pointer parameter (the kernels touch d[i], d[n + i])
TEMPLATE_TYPES = ("float", "double")
CUDA_QUALIFIERS = ("-D__global__=", "-D__device__=", "-D__host__=", "-D__forceinline__=inline")
PRINTS = re.compile(r"\b(printf|puts|fprintf|cout)\b")
COMPILE_TIMEOUT_S = 120
EIGEN_INCLUDE = "-I/usr/include/eigen3"  # Debian's libeigen3-dev: the rotation fixtures use Eigen
RUN_TIMEOUT_S = 120
_TAG_EPS = {"f": EPS["float"], "d": EPS["double"], "l": EPS["long double"]}
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?|nan|inf)", re.I)


class ToolMissing(RuntimeError):
    """A compiler or runtime the harness needs is not installed."""


class HarnessError(RuntimeError):
    """Generated code did not compile or run: the message holds the command and its output."""


@dataclass(frozen=True)
class Call:
    """One way to call a function: a template runs once per instantiation type."""

    label: str  # "generic<float>"; the function's name when there is one call
    function: Function
    substitution: tuple[tuple[str, str], ...] = ()  # template parameter -> type

    def resolve(self, type_text: str) -> str:
        for name, concrete in self.substitution:
            if type_text == name:
                return concrete
        return type_text


def tool(name: str) -> str:
    path = shutil.which(name)
    if path is None:
        raise ToolMissing(f"{name} not found on PATH (scripts/install-deps installs it)")
    return path


def calls_for(function: Function) -> list[Call]:
    if not function.template_params:
        return [Call(function.name, function)]
    return [
        Call(f"{function.name}<{t}>", function, tuple((p, t) for p in function.template_params))
        for t in TEMPLATE_TYPES
    ]


def _components(type_text: str, outline: SourceOutline, cpp: bool) -> list[str] | None:
    """The scalar types a value of this type is made of, or None when it is not plain data."""
    if type_text in SCALARS:
        return [type_text]
    if cpp and type_text in GLM_VECTORS:
        return ["float"] * GLM_VECTORS[type_text]
    struct = outline.structs.get(type_text)
    if struct is not None and struct.fields and all(f.type in SCALARS for f in struct.fields):
        return [f.type for f in struct.fields]
    return None


def unsupported(call: Call, outline: SourceOutline, cpp: bool) -> str:
    """Why the driver cannot call this, or "" when it can."""
    function = call.function
    if function.owner:
        fields = _components(function.owner, outline, cpp)
        if fields is None:
            return f"member of {function.owner}, which is not a struct of scalars"
    for param in function.params:
        held = call.resolve(param.type)
        if held in INTEGERS and param.passing == "value":
            continue
        if _components(held, outline, cpp) is None:
            return f"parameter `{param.type} {param.name}` is not a scalar, vector or struct of scalars"
    return ""


def input_width(call: Call, outline: SourceOutline, cpp: bool) -> int:
    """How many float64 inputs one point of this call reads."""
    width = len(_components(call.function.owner, outline, cpp) or []) if call.function.owner else 0
    for param in call.function.params:
        held = call.resolve(param.type)
        if held in INTEGERS and param.passing == "value":
            continue
        count = len(_components(held, outline, cpp) or [])
        width += count * (POINTER_ELEMENTS if param.passing == "pointer" else 1)
    return width


def _held(type_text: str, wide: bool) -> str:
    """The type a driver variable has: a widened fixture takes its scalars as long double."""
    return WIDE if wide and type_text in SCALARS else type_text


def _build(type_text: str, var: str, outline: SourceOutline, cpp: bool, wide: bool) -> list[str]:
    """Statements declaring `var` of this type from the next inputs, read in order. Each
    input is rounded to the original's component type first, so a widened fixture sees
    exactly the values the original saw."""
    parts = _components(type_text, outline, cpp) or []
    lines = [f"    {t} {var}_{k} = ({t})nt_next();" for k, t in enumerate(parts)]
    values = ", ".join(f"{var}_{k}" for k in range(len(parts)))
    if type_text in SCALARS:
        lines.append(f"    {_held(type_text, wide)} {var} = {var}_0;")
    elif type_text in GLM_VECTORS:
        lines.append(f"    {type_text} {var}({values});")
    else:
        lines.append(f"    {type_text} {var} = {{{values}}};")
    return lines


def _call_body(index: int, call: Call, outline: SourceOutline, cpp: bool, wide: bool) -> str:
    function = call.function
    lines: list[str] = []
    args: list[str] = []
    readback: list[str] = []
    if function.owner:
        lines += _build(function.owner, "self", outline, cpp, wide)
    for k, param in enumerate(function.params):
        held = call.resolve(param.type)
        var = f"p{k}"
        if held in INTEGERS and param.passing == "value":
            args.append("1")
            continue
        if param.passing == "pointer":
            lines.append(f"    {_held(held, wide)} {var}[{POINTER_ELEMENTS}];")
            for e in range(POINTER_ELEMENTS):
                lines += _build(held, f"{var}e{e}", outline, cpp, wide)
                lines.append(f"    {var}[{e}] = {var}e{e};")
                readback.append(f"{var}[{e}]")
        else:
            lines += _build(held, var, outline, cpp, wide)
            if param.passing == "reference":
                readback.append(var)
        args.append(var)
    name = function.name.split("::")[-1] if function.owner else call.label
    callee = f"self.{name}" if function.owner else name
    invocation = f"{callee}({', '.join(args)})"
    prints = bool(PRINTS.search(function.text))
    if prints:
        lines.append(f'    printf("\\n@@ {index} %ld\\n", nt_point);')
    returns = call.resolve(function.returns)
    if returns == "void":
        lines.append(f"    {invocation};")
    else:
        lines.append(f"    {'auto' if cpp else f'__typeof__({invocation})'} nt_r = {invocation};")
    if returns != "void":
        lines.append("    nt_put(nt_r);")
    lines += [f"    nt_put({r});" for r in readback]
    if prints:
        lines.append("    fflush(stdout);")
    lines.append('    fputc(\'\\n\', nt_out);')
    body = "\n".join(lines)
    return f"static void nt_call_{index}(long nt_point)\n{{\n{body}\n}}\n"


def _puts(outline: SourceOutline, cpp: bool) -> str:
    """nt_put for every result type: overloads in C++, a _Generic selection in C."""
    plain = [
        'static void nt_put_f(float v) { fprintf(nt_out, " f%a", (double)v); }',
        'static void nt_put_d(double v) { fprintf(nt_out, " d%a", v); }',
        # long double as two exact doubles (53 + 11 bits): Python reads %a fast and exactly.
        "static void nt_put_l(long double v) { double hi = (double)v; double lo = isfinite(hi) ? (double)(v - hi) : 0.0;"
        ' fprintf(nt_out, " l%a,%a", hi, lo); }',
    ]
    structs = [s for s in outline.structs.values() if _components(s.name, outline, cpp)]
    if cpp:
        lines = [
            "static void nt_put(float v) { nt_put_f(v); }",
            "static void nt_put(double v) { nt_put_d(v); }",
            "static void nt_put(long double v) { nt_put_l(v); }",
            "#ifdef GLM_VERSION",
            "static void nt_put(const glm::vec2 &v) { nt_put_f(v.x); nt_put_f(v.y); }",
            "static void nt_put(const glm::vec3 &v) { nt_put_f(v.x); nt_put_f(v.y); nt_put_f(v.z); }",
            "static void nt_put(const glm::vec4 &v) { for (int k = 0; k < 4; ++k) nt_put_f(v[k]); }",
            "#endif",
        ]
        for s in structs:
            fields = " ".join(f"nt_put(v.{f.name});" for f in s.fields)
            lines.append(f"static void nt_put(const {s.name} &v) {{ {fields} }}")
        return "\n".join(plain + lines)
    cases = ["float: nt_put_f", "double: nt_put_d", "long double: nt_put_l"]
    # Members go through the scalar selection: a widened fixture's members are long double.
    lines = [f"#define nt_put_scalar(x) _Generic((x), {', '.join(cases)})(x)"]
    for k, s in enumerate(structs):
        selectors = " ".join(f"nt_put_scalar(v.{f.name});" for f in s.fields)
        lines.append(f"static void nt_put_s{k}({s.name} v) {{ {selectors} }}")
        cases.append(f"{s.name}: nt_put_s{k}")
    lines.append(f"#define nt_put(x) _Generic((x), {', '.join(cases)})(x)")
    return "\n".join(plain + lines)


def driver_source(fixture: Path, calls: list[Call], outline: SourceOutline, cpp: bool, wide: bool = False) -> str:
    """The driver: the fixture, then one function per call, then main reading the inputs.
    `wide`: the fixture is a widened copy (verify/widen.py), `outline` still the original's."""
    bodies = "\n".join(_call_body(k, call, outline, cpp, wide) for k, call in enumerate(calls))
    before = prelude("c" if not cpp else "cpp") if wide else ""
    dispatch = "\n".join(f"        case {k}: nt_call_{k}(i); break;" for k in range(len(calls)))
    return f"""/* Generated by verify/native.py: calls functions of {fixture.name} on inputs from a file. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
{before}#define main nt_fixture_main
#include "{fixture}"
#undef main
#include <stdio.h>
#include <stdlib.h>

static FILE *nt_out;
static const double *nt_in;
static double nt_next(void) {{ return *nt_in++; }}
{_puts(outline, cpp)}

{bodies}
/* argv: input file (float64, the calls' points one after the other), output file, points. */
int main(int argc, char **argv)
{{
    if (argc != 4) return 2;
    FILE *in = fopen(argv[1], "rb");
    if (!in) return 3;
    fseek(in, 0, SEEK_END);
    long bytes = ftell(in);
    fseek(in, 0, SEEK_SET);
    double *data = (double *)malloc(bytes > 0 ? (size_t)bytes : 1);
    if (bytes > 0 && fread(data, 1, (size_t)bytes, in) != (size_t)bytes) return 4;
    fclose(in);
    nt_in = data;
    nt_out = fopen(argv[2], "w");
    if (!nt_out) return 5;
    long points = atol(argv[3]);
    for (int k = 0; k < {len(calls)}; ++k) {{
        for (long i = 0; i < points; ++i) {{
            switch (k) {{
{dispatch}
            }}
        }}
    }}
    fclose(nt_out);
    free(data);
    return 0;
}}
"""


def compile_command(language: str, driver: Path, exe: Path, include_dirs: list[Path]) -> list[str]:
    includes = [f"-I{d}" for d in include_dirs]
    # A fixture may declare a function it never defines (a random source, a foreign acos);
    # the functions that call it are never called, so the linker drops them with their
    # undefined references (one section per function, unreferenced sections collected).
    link = ["-ffunction-sections", "-fdata-sections", "-Wl,--gc-sections", "-lm"]
    if language == "c":
        return [tool("gcc"), "-std=c11", "-O2", "-w", *includes, "-x", "c", str(driver), "-o", str(exe), *link]
    common = [tool("g++"), "-std=c++17", "-O2", "-w", *includes, EIGEN_INCLUDE]
    if language == "cuda":
        common += list(CUDA_QUALIFIERS)
    return [*common, "-x", "c++", str(driver), "-o", str(exe), *link]


def _parse_column(tokens: list[str]) -> Column:
    """One output column from its tagged `%a` tokens (`f0x1p-1`, `l<hi>,<lo>`)."""
    tag = tokens[0][0]
    if tag == "l":
        pairs = [t[1:].split(",") for t in tokens]
        hi = np.array([float.fromhex(p[0]) for p in pairs], dtype=np.longdouble)
        lo = np.array([float.fromhex(p[1]) for p in pairs], dtype=np.longdouble)
        return Column(values=hi + lo, eps=_TAG_EPS["l"])
    values = np.array([float.fromhex(t[1:]) for t in tokens], dtype=np.longdouble)
    return Column(values=values, eps=_TAG_EPS[tag])


def _printed_columns(stdout: str, index: int, points: int) -> list[Column]:
    """The numbers a printing call wrote, one column per position in its output."""
    per_point: list[list[tuple[float, int]]] = [[] for _ in range(points)]
    chunks = re.split(r"\n@@ (\d+) (\d+)\n", "\n" + stdout)
    for k in range(1, len(chunks) - 1, 3):
        if int(chunks[k]) != index:
            continue
        text = chunks[k + 2]
        numbers = []
        for match in _NUMBER.finditer(text):
            token = match.group(0)
            decimals = len(token.split(".")[1].split("e")[0].split("E")[0]) if "." in token else 0
            numbers.append((float(token), decimals))
        per_point[int(chunks[k + 1])] = numbers
    width = max((len(n) for n in per_point), default=0)
    columns = []
    for j in range(width):
        values = np.array([n[j][0] if j < len(n) else np.nan for n in per_point], dtype=np.longdouble)
        decimals = min((n[j][1] for n in per_point if j < len(n)), default=0)
        columns.append(Column(values=values, eps=EPS["double"], slack=10.0**-decimals))
    return columns


def parse_outputs(text: str, stdout: str, calls: list[Call], points: int) -> list[list[Column]]:
    lines = text.split("\n")
    results = []
    for k, call in enumerate(calls):
        rows = [line.split() for line in lines[k * points : (k + 1) * points]]
        width = len(rows[0]) if rows else 0
        columns = [_parse_column([row[j] for row in rows]) for j in range(width)]
        if PRINTS.search(call.function.text):
            columns += _printed_columns(stdout, k, points)
        results.append(columns)
    return results


def build_driver(
    language: str, fixture: Path, calls: list[Call], outline: SourceOutline, include_dirs: list[Path],
    workdir: Path, wide: bool = False,
) -> Path:  # fmt: skip
    """Write and compile the driver for `fixture` (for a long double copy of it when `wide`);
    returns the executable."""
    workdir.mkdir(parents=True, exist_ok=True)
    if wide:
        widened = workdir / fixture.name
        widened.write_text(widen_source(fixture.read_text(encoding="utf-8"), language), encoding="utf-8")
        fixture = widened
    driver = workdir / ("driver.c" if language == "c" else "driver.cpp")
    driver.write_text(driver_source(fixture.resolve(), calls, outline, language != "c", wide), encoding="utf-8")
    exe = workdir / "driver"
    command = compile_command(language, driver, exe, include_dirs)
    built = subprocess.run(command, capture_output=True, text=True, timeout=COMPILE_TIMEOUT_S)
    if built.returncode != 0:
        raise HarnessError(f"driver does not compile\n$ {' '.join(command)}\n{built.stdout}{built.stderr}")
    return exe


def run_driver(exe: Path, calls: list[Call], inputs: list[np.ndarray]) -> list[list[Column]]:
    """Run a driver on the inputs (one (points, width) array per call); returns each call's
    output columns."""
    points = inputs[0].shape[0] if inputs else 0
    blob = exe.parent / "inputs.f64"
    blob.write_bytes(b"".join(np.ascontiguousarray(x, dtype=np.float64).tobytes() for x in inputs))
    out = exe.parent / "outputs.txt"
    ran = subprocess.run(
        [str(exe), str(blob), str(out), str(points)],
        capture_output=True, text=True, timeout=RUN_TIMEOUT_S,
    )  # fmt: skip
    if ran.returncode != 0:
        raise HarnessError(f"driver exited with {ran.returncode}\n{ran.stdout[-2000:]}{ran.stderr[-2000:]}")
    return parse_outputs(out.read_text(encoding="utf-8"), ran.stdout, calls, points)
