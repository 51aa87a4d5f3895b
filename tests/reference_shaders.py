"""The reference library's GLSL and HLSL files run as compute shaders on Mesa's llvmpipe, with
the machinery of verify/gpu.py (its GL context, its HLSL -> SPIR-V -> GLSL path, its binding
reader); one invocation per point of tests/reference_cases.py, the same 36 results as the C
programs write."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from reference_cases import IN, OUT

from verify import gpu

GROUP = 64

GLSL_MAIN = """
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer TfIn { float tf_in[]; };
layout(std430, binding = 1) writeonly buffer TfOut { float tf_out[]; };
uniform uint tf_count;
void main()
{
    uint g = gl_GlobalInvocationID.x;
    if (g >= tf_count) return;
    uint i = g * 14u, o = g * 36u;
    vec3 a = vec3(tf_in[i], tf_in[i + 1u], tf_in[i + 2u]);
    vec3 b = vec3(tf_in[i + 3u], tf_in[i + 4u], tf_in[i + 5u]);
    vec2 p = vec2(tf_in[i + 8u], tf_in[i + 9u]);
    vec2 q = vec2(tf_in[i + 10u], tf_in[i + 11u]);
    mat3 r = rotation_align(a, b);
    vec4 qu = quat_from_to_unit(a, b);
    vec4 qg = quat_from_to(a * tf_in[i + 6u], b * tf_in[i + 7u]);
    mat3 m = basis_from_direction(a);
    mat2 d = rotation_from_direction(p);
    vec2 rs = vec2(tf_in[i + 12u], tf_in[i + 13u]);  // the snaps' input: any length
    vec2 s4 = snap4(rs);
    vec2 s8 = snap8(rs);
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j) {
            tf_out[o + uint(3 * k + j)] = r[j][k];          // GLSL: r[column][row]
            tf_out[o + 17u + uint(3 * k + j)] = m[j][k];
        }
    tf_out[o + 9u] = qu.w; tf_out[o + 10u] = qu.x; tf_out[o + 11u] = qu.y; tf_out[o + 12u] = qu.z;
    tf_out[o + 13u] = qg.w; tf_out[o + 14u] = qg.x; tf_out[o + 15u] = qg.y; tf_out[o + 16u] = qg.z;
    tf_out[o + 26u] = angle_between(a, b);
    tf_out[o + 27u] = d[0][0]; tf_out[o + 28u] = d[1][0]; tf_out[o + 29u] = d[0][1]; tf_out[o + 30u] = d[1][1];
    tf_out[o + 31u] = angle_between(p, q);
    tf_out[o + 32u] = s4.x; tf_out[o + 33u] = s4.y; tf_out[o + 34u] = s8.x; tf_out[o + 35u] = s8.y;
}
"""

HLSL_MAIN = """
RWStructuredBuffer<float> tf_in : register(u0);
RWStructuredBuffer<float> tf_out : register(u1);
cbuffer TfParams : register(b0) { uint tf_count; };
[numthreads(64, 1, 1)]
void tf_entry(uint3 id : SV_DispatchThreadID)
{
    uint g = id.x;
    if (g >= tf_count) return;
    uint i = g * 14, o = g * 36;
    float3 a = float3(tf_in[i], tf_in[i + 1], tf_in[i + 2]);
    float3 b = float3(tf_in[i + 3], tf_in[i + 4], tf_in[i + 5]);
    float2 p = float2(tf_in[i + 8], tf_in[i + 9]);
    float2 q = float2(tf_in[i + 10], tf_in[i + 11]);
    float3x3 r = rotation_align(a, b);
    float4 qu = quat_from_to_unit(a, b);
    float4 qg = quat_from_to(a * tf_in[i + 6], b * tf_in[i + 7]);
    float3x3 m = basis_from_direction(a);
    float2x2 d = rotation_from_direction(p);
    float2 rs = float2(tf_in[i + 12], tf_in[i + 13]);  // the snaps' input: any length
    float2 s4 = snap4(rs);
    float2 s8 = snap8(rs);
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j) {
            tf_out[o + 3 * k + j] = r[k][j];                // HLSL: r[row][column]
            tf_out[o + 17 + 3 * k + j] = m[k][j];
        }
    tf_out[o + 9] = qu.w; tf_out[o + 10] = qu.x; tf_out[o + 11] = qu.y; tf_out[o + 12] = qu.z;
    tf_out[o + 13] = qg.w; tf_out[o + 14] = qg.x; tf_out[o + 15] = qg.y; tf_out[o + 16] = qg.z;
    tf_out[o + 26] = angle_between(a, b);
    tf_out[o + 27] = d[0][0]; tf_out[o + 28] = d[0][1]; tf_out[o + 29] = d[1][0]; tf_out[o + 30] = d[1][1];
    tf_out[o + 31] = angle_between(p, q);
    tf_out[o + 32] = s4.x; tf_out[o + 33] = s4.y; tf_out[o + 34] = s8.x; tf_out[o + 35] = s8.y;
}
"""


def glsl_program(library: str) -> str:
    return "#version 430\n" + library + GLSL_MAIN


def hlsl_program(library: str, workdir: Path) -> str:
    """The HLSL library and main, as GLSL 4.30 through glslangValidator -D -V and spirv-cross."""
    return gpu.hlsl_to_glsl(library + HLSL_MAIN, "tf_entry", [], workdir)


def run(glsl: str, inputs: np.ndarray, names: tuple[str, str] = ("TfIn", "TfOut")) -> np.ndarray:
    """Dispatch one invocation per input point; returns the float32 results, one row per point."""
    ctx = gpu.context()
    bindings = gpu.buffer_bindings(glsl)
    shader = gpu._program(glsl)  # noqa: SLF001 - the harness's own compile step, with its error report
    count = inputs.shape[0]
    source = ctx.buffer(inputs.astype(np.float32).tobytes())
    target = ctx.buffer(np.full(count * OUT, np.nan, dtype=np.float32).tobytes())
    source.bind_to_storage_buffer(bindings[names[0]])
    target.bind_to_storage_buffer(bindings[names[1]])
    uniform = "tf_count" if "tf_count" in shader else None
    if uniform:
        shader[uniform].value = count
    else:  # spirv-cross puts the HLSL cbuffer into a uniform block
        block = ctx.buffer(np.array([count, 0, 0, 0], dtype=np.uint32).tobytes())
        block.bind_to_uniform_block(0)
    shader.run(group_x=-(-count // GROUP))
    gpu._check(ctx)  # noqa: SLF001
    out = np.frombuffer(target.read(), dtype=np.float32).reshape(count, OUT)
    source.release()
    target.release()
    shader.release()
    return out.astype(np.float64)


assert IN == 14 and OUT == 36  # the layouts written above
