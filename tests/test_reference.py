"""The trig-free reference library (rules/reference/): it compiles in every language and every
form it offers, and it meets the catalog's pitfalls as measured properties.

Each language runs all eight functions over the same points (tests/reference_cases.py: random,
near and exactly parallel and anti-parallel, along and near the axes, snap ties) and the same
long-double checks bound the results: R*from = to, det R = +1, R^T R = I, R equal to the minimal
rotation, unit quaternions that map u onto v, orthonormal right-handed bases, accurate angles,
and snap4 / snap8 equal to snapping the atan2 angle (ties excluded) for vectors of lengths 1e-30
to 1e30, and (1, 0) for (0, 0).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
import reference_cases as cases
from notrig.rules import reference
from tools import REPO, missing, notrig_command, require_tool

LIBRARY = REPO / "rules" / "reference"
PROGRAMS = REPO / "tests" / "reference"
POINTS = 4000  # per family: 32,000 points per language
# llvmpipe's atan is less accurate than glibc's atan2 (measured: 25 eps absolute in f32).
SHADER_BOUNDS = {"angle_between_3d": 32, "angle_between_2d": 32}


@pytest.fixture(scope="module")
def inputs() -> np.ndarray:
    return cases.points(POINTS)


def _write_inputs(inputs: np.ndarray, path: Path) -> None:
    path.write_bytes(np.concatenate([[inputs.shape[0]], inputs.ravel()]).astype(np.float64).tobytes())


def _compile(command: list[str]) -> None:
    done = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, f"$ {' '.join(command)}\n{done.stdout}{done.stderr}"


def _run(exe: Path, inputs: np.ndarray, tmp_path: Path) -> tuple[np.ndarray, str]:
    _write_inputs(inputs, tmp_path / "in.bin")
    done = subprocess.run([str(exe), str(tmp_path / "in.bin"), str(tmp_path / "out.bin")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return np.fromfile(tmp_path / "out.bin", dtype=np.float64).reshape(-1, cases.OUT), done.stdout


def _assert_properties(inputs: np.ndarray, outputs: np.ndarray, dtype: type, bounds: dict | None = None) -> None:
    found = cases.check(inputs, outputs, dtype)
    print({k: round(v, 2) for k, v in found.items()})
    assert not cases.violations(found, bounds), cases.violations(found, bounds)
    assert found["snap8_checked"] > 0.5 * inputs.shape[0] and found["snap4_checked"] > 0.5 * inputs.shape[0]
    assert found["snap8_zero_checked"] > 0.05 * inputs.shape[0]


# --- C and C++ ------------------------------------------------------------------------------


def test_header_is_generated_from_its_template() -> None:
    done = subprocess.run([sys.executable, str(REPO / "scripts" / "gen-reference"), "--check"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


@pytest.mark.parametrize("real", ["float", "double"])
def test_c99_api(real: str, inputs: np.ndarray, tmp_path: Path) -> None:
    gcc = require_tool("gcc")
    exe = tmp_path / "run"
    flags = ["-DREAL=double", "-DTF_DOUBLE"] if real == "double" else ["-DREAL=float"]
    _compile([gcc, "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O2", *flags, f"-I{LIBRARY}",
              str(PROGRAMS / "run.c"), "-lm", "-o", str(exe)])
    outputs, _ = _run(exe, inputs, tmp_path)
    _assert_properties(inputs, outputs, np.float32 if real == "float" else np.float64)


def test_c_api_compiles_as_cpp(tmp_path: Path) -> None:
    gpp = require_tool("g++")
    _compile([gpp, "-std=c++17", "-Wall", "-Wextra", "-Werror", "-x", "c++", f"-I{LIBRARY}", "-fsyntax-only",
              str(PROGRAMS / "run.c")])


@pytest.mark.parametrize("real", ["float", "double"])
@pytest.mark.parametrize("form", ["PLAIN", "GLM", "EIGEN"])
def test_cpp_forms(form: str, real: str, inputs: np.ndarray, tmp_path: Path) -> None:
    """The generic templates over our own structs, the glm and the Eigen overloads: each agrees
    bit for bit with the C core (the program counts disagreements) and meets the bounds."""
    gpp = require_tool("g++")
    if form == "GLM" and not Path("/usr/include/glm/glm.hpp").is_file():
        missing("glm headers not installed (scripts/install-deps installs libglm-dev)")
    if form == "EIGEN" and not Path("/usr/include/eigen3/Eigen/Core").is_file():
        missing("Eigen headers not installed (scripts/install-deps installs libeigen3-dev)")
    exe = tmp_path / "run"
    _compile([gpp, "-std=c++17", "-Wall", "-Wextra", "-Werror", "-O2", f"-DTF_{form}", f"-DREAL={real}",
              f"-I{LIBRARY}", "-I/usr/include/eigen3", str(PROGRAMS / "run.cpp"), "-o", str(exe)])
    outputs, printed = _run(exe, inputs, tmp_path)
    assert printed.strip() == "mismatches 0"
    _assert_properties(inputs, outputs, np.float32 if real == "float" else np.float64)


def test_glm_and_eigen_overloads_come_with_a_second_include(tmp_path: Path) -> None:
    """trigfree.h first, glm after, trigfree.h again: the overloads appear then."""
    gpp = require_tool("g++")
    source = tmp_path / "twice.cpp"
    source.write_text('#include "trigfree.h"\n#include <glm/glm.hpp>\n#include <Eigen/Core>\n#include "trigfree.h"\n'
                      "int main() { glm::mat3 r = trigfree::rotation_align(glm::vec3(0, 0, 1), glm::vec3(1, 0, 0));\n"
                      "  Eigen::Matrix3f e = trigfree::rotation_align(Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(1, 0, 0));\n"
                      "  return (r * glm::vec3(0, 0, 1)).x == 1.0f && (e * Eigen::Vector3f(0, 0, 1)).x() == 1.0f ? 0 : 1; }\n")
    _compile([gpp, "-std=c++17", "-Wall", "-Werror", f"-I{LIBRARY}", "-I/usr/include/eigen3", str(source),
              "-o", str(tmp_path / "twice")])
    assert subprocess.run([str(tmp_path / "twice")]).returncode == 0


# --- GLSL and HLSL on llvmpipe --------------------------------------------------------------


def test_glsl_on_llvmpipe(inputs: np.ndarray) -> None:
    import reference_shaders as shaders

    from verify.native import ToolMissing

    try:
        outputs = shaders.run(shaders.glsl_program(reference.text("glsl")), inputs)
    except ToolMissing as exc:
        missing(str(exc))
    _assert_properties(inputs, outputs, np.float32, SHADER_BOUNDS)


def test_hlsl_on_llvmpipe(inputs: np.ndarray, tmp_path: Path) -> None:
    import reference_shaders as shaders

    from verify.native import ToolMissing

    require_tool("glslangValidator")
    require_tool("spirv-cross")
    try:
        glsl = shaders.hlsl_program(reference.text("hlsl"), tmp_path)
        outputs = shaders.run(glsl, inputs, ("tf_in", "tf_out"))
    except ToolMissing as exc:
        missing(str(exc))
    _assert_properties(inputs, outputs, np.float32, SHADER_BOUNDS)


def _shader_compiles(language: str, text: str, tmp_path: Path, name: str = "t") -> None:
    tool = require_tool("glslangValidator")
    if language == "glsl":
        path = tmp_path / f"{name}.comp"
        path.write_text("#version 430\nlayout(local_size_x = 1) in;\n" + text + "\nvoid main() {}\n")
        command = [tool, "-S", "comp", str(path)]
    else:
        path = tmp_path / f"{name}.hlsl"
        path.write_text(text + "\n[numthreads(1, 1, 1)]\nvoid main() {}\n")
        command = [tool, "-D", "-V", "-S", "comp", "-e", "main", str(path), "-o", str(tmp_path / f"{name}.spv")]
    _compile(command)


_CALLS = {
    "glsl": {
        "rotation_align": "mat3 r = rotation_align(vec3(0, 0, 1), vec3(1, 0, 0));",
        "quat_from_to_unit": "vec4 r = quat_from_to_unit(vec3(0, 0, 1), vec3(1, 0, 0));",
        "quat_from_to": "vec4 r = quat_from_to(vec3(0, 0, 2), vec3(1, 0, 0));",
        "rotation_from_direction": "mat2 r = rotation_from_direction(vec2(3, 4));",
        "basis_from_direction": "mat3 r = basis_from_direction(vec3(0, 0, 1));",
        "angle_between": "float r = angle_between(vec3(0, 0, 1), vec3(1, 0, 0)) + angle_between(vec2(1, 0), vec2(0, 1));",
        "snap4": "vec2 r = snap4(vec2(0.6, 0.8));",
        "snap8": "vec2 r = snap8(vec2(0.6, 0.8));",
    },
}
_CALLS["hlsl"] = {k: v.replace("mat3", "float3x3").replace("mat2", "float2x2").replace("vec", "float")
                  for k, v in _CALLS["glsl"].items()}


@pytest.mark.parametrize("language", reference.PASTED)
@pytest.mark.parametrize("name", reference.FUNCTIONS)
def test_each_definition_compiles_on_its_own(language: str, name: str, tmp_path: Path) -> None:
    """What a fix pastes for one function is complete: it compiles alone, called once."""
    text = reference.definition(language, name)
    assert f"trigfree:begin {name}" in text
    call = _CALLS[language][name]
    entry = "void main()" if language == "glsl" else "[numthreads(1, 1, 1)]\nvoid main()"
    _shader_compiles(language, text + f"\nvoid tf_use()\n{{\n    {call}\n}}\n", tmp_path)
    assert entry  # both entries are added by _shader_compiles


@pytest.mark.parametrize("language", reference.PASTED)
def test_definitions_pasted_together_do_not_collide(language: str, tmp_path: Path) -> None:
    """Two fixes paste two definitions that share helpers: the guards keep one copy of each."""
    text = "\n".join(reference.definition(language, name) for name in reference.FUNCTIONS)
    assert text.count("trigfree:begin trigfree_perpendicular") > 1  # shared, so really pasted twice
    _shader_compiles(language, text, tmp_path)


def test_definition_lists_helpers_first() -> None:
    text = reference.definition("glsl", "quat_from_to")
    order = re.findall(r"trigfree:begin (\w+)", text)
    assert order == ["trigfree_perpendicular", "trigfree_quat", "quat_from_to"]
    assert re.findall(r"trigfree:begin (\w+)", reference.definition("hlsl", "snap8")) == ["snap8"]


def test_every_function_is_delimited_in_both_shader_files() -> None:
    for language in reference.PASTED:
        assert set(reference.FUNCTIONS) <= set(reference.blocks(language)), language


def test_unknown_names_are_refused() -> None:
    with pytest.raises(reference.UnsupportedLanguage):
        reference.text("metal")
    with pytest.raises(reference.UnsupportedLanguage):
        reference.definition("c", "snap8")  # C-like languages include the header
    with pytest.raises(KeyError):
        reference.definition("glsl", "slerp")
    assert reference.text("c") == reference.text("cpp") == reference.text("cuda") == (LIBRARY / reference.HEADER).read_text()


# --- the checks themselves can fail ------------------------------------------------------------


def test_the_checks_catch_a_transposed_matrix_and_the_direct_formula(inputs: np.ndarray) -> None:
    """R^T in place of R (the GLSL/glm column trap) and the direct formula near anti-parallel
    (float32, evaluated here in numpy) both fail the bounds the library meets."""
    x = cases.rounded(inputs, np.float32).astype(np.float32)
    a, b = x[:, 0:3], x[:, 3:6]
    v = np.cross(a, b)
    c = (a * b).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.float32(1) / (np.float32(1) + c)
    direct = (v[:, :, None] * v[:, None, :] * k[:, None, None]
              + c[:, None, None] * np.eye(3, dtype=np.float32)
              + np.array([[[0, -1, 0], [1, 0, 0], [0, 0, 0]]], dtype=np.float32) * v[:, 2, None, None]
              + np.array([[[0, 0, 1], [0, 0, 0], [-1, 0, 0]]], dtype=np.float32) * v[:, 1, None, None]
              + np.array([[[0, 0, 0], [0, 0, -1], [0, 1, 0]]], dtype=np.float32) * v[:, 0, None, None])
    out = np.zeros((len(x), cases.OUT))
    out[:, 0:9] = direct.reshape(-1, 9)
    found = cases.check(inputs, out, np.float32)
    assert found["align_orthogonality"] > 1e3  # NaN or huge: inf when 1 + c rounds to 0
    nice = (c > 0.5)
    transposed = out.copy()
    transposed[:, 0:9] = direct.transpose(0, 2, 1).reshape(-1, 9)
    assert cases.check(inputs[nice], transposed[nice], np.float32)["align_maps_from_to"] > 1e5


# --- the command and the wheel ---------------------------------------------------------------


@pytest.mark.parametrize(("lang", "file"), [("glsl", "trigfree.glsl"), ("hlsl", "trigfree.hlsl"),
                                            ("c", "trigfree.h"), ("cpp", "trigfree.h"), ("CUDA", "trigfree.h")])
def test_reference_command_prints_the_file(lang: str, file: str, tmp_path: Path) -> None:
    done = subprocess.run([*notrig_command(), "reference", "--lang", lang], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout == (LIBRARY / file).read_text(encoding="utf-8")
    if file == "trigfree.h":
        gcc = require_tool("gcc")
        (tmp_path / "trigfree.h").write_text(done.stdout)
        (tmp_path / "t.c").write_text('#include "trigfree.h"\nint main(void) { float v[2] = {0.6f, 0.8f}; '
                                      "trigfree_snap8(v); return v[0] > 0.7f ? 0 : 1; }\n")
        _compile([gcc, "-std=c99", "-Wall", "-Werror", f"-I{tmp_path}", str(tmp_path / "t.c"), "-lm", "-o", str(tmp_path / "t")])
    else:
        _shader_compiles(lang, done.stdout, tmp_path)


def test_reference_command_refuses_an_unknown_language() -> None:
    done = subprocess.run([*notrig_command(), "reference", "--lang", "metal"], capture_output=True, text=True)
    assert done.returncode == 2
    assert "no trig-free reference library for 'metal'" in done.stderr and "glsl" in done.stderr
    assert done.stdout == ""


def test_wheel_ships_the_library(tmp_path: Path) -> None:
    """Built from a clean copy of the tree (no stale build/), offline."""
    source = tmp_path / "src"
    shutil.copytree(REPO, source, ignore=shutil.ignore_patterns(".git", ".venv", "build", "dist", "*.egg-info",
                                                                "__pycache__", ".notrig_cache", ".pytest_cache"))
    done = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                           "-w", str(tmp_path / "dist"), str(source)], capture_output=True, text=True, timeout=300)
    if done.returncode != 0 and "No module named" in done.stderr:
        missing(f"cannot build a wheel here: {done.stderr.strip()[-200:]}")
    assert done.returncode == 0, done.stderr
    wheel = next((tmp_path / "dist").glob("notrig-*.whl"))
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
        for file in ("trigfree.h", "trigfree.glsl", "trigfree.hlsl", "__init__.py"):
            member = f"notrig/rules/reference/{file}"
            assert member in names
            assert archive.read(member) == (LIBRARY / file).read_bytes()


# --- the benchmark runs ----------------------------------------------------------------------


def test_bench_quick_writes_finite_studies(tmp_path: Path) -> None:
    """A smoke test, not a measurement: no timing threshold, only finite positive ratios and the
    study format rules/measurements.py reads."""
    require_tool("g++")
    out = tmp_path / "reference.json"
    done = subprocess.run([sys.executable, str(REPO / "bench" / "reference.py"), "--quick", "--json", str(out)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    import json

    found = json.loads(out.read_text())
    assert [s["rule"] for s in found] == ["NT201", "NT202", "NT302"]
    for study in found:
        assert set(study) == {"rule", "title", "command", "lines", "data"} and study["lines"]
        assert study["lines"][0] in done.stdout
    speeds = [found[0]["data"]["align_speed"], found[1]["data"]["quat_speed"], found[2]["data"]["angle_speed"]]
    for speed in speeds:
        for t in ("float", "double"):
            assert 0 < speed[t]["ratio"] < float("inf")
    # The accuracy figures are not timings: they must show the pitfalls, whatever the load.
    assert found[0]["data"]["align_near_antiparallel"]["float"]["rewrite_orthogonality_eps"] < 10
    assert found[1]["data"]["quat_near_antiparallel_rad"]["float"]["fixed_1e-6"] > 1e-4
    assert found[2]["data"]["angle_near_0_rad"]["float"]["rewrite"] < 1e-6


def test_documented_edge_cases(tmp_path: Path) -> None:
    gcc = require_tool("gcc")
    exe = tmp_path / "edges"
    _compile([gcc, "-std=gnu99", "-Wall", "-Werror", "-O2", f"-I{LIBRARY}", str(PROGRAMS / "edges.c"), "-lm", "-o", str(exe)])
    done = subprocess.run([str(exe)], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout


@pytest.mark.parametrize("language", ["c", "c++"])
def test_header_is_clean_under_strict_warnings(language: str, tmp_path: Path) -> None:
    """Users build with more than -Wall: the header must not be what breaks their -Werror."""
    compiler = require_tool("gcc" if language == "c" else "g++")
    source = tmp_path / ("t.c" if language == "c" else "t.cpp")
    prefix = "" if language == "c" else "#include <glm/glm.hpp>\n#include <Eigen/Core>\n"
    source.write_text(prefix + '#include "trigfree.h"\nint main(void) { return 0; }\n')
    standard = "-std=c99" if language == "c" else "-std=c++17"
    _compile([compiler, standard, "-Wall", "-Wextra", "-pedantic", "-Wshadow", "-Wconversion", "-Wdouble-promotion",
              "-Wfloat-equal", "-Werror", f"-I{LIBRARY}", "-I/usr/include/eigen3", "-c", str(source),
              "-o", str(tmp_path / "t.o")])
