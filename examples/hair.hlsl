// Pixel shader for hair strands: Kajiya-Kay diffuse and specular terms.
cbuffer Material : register(b0)
{
    float3 lightDir;
    float3 eyeDir;
    float3 hairColor;
    float shininess;
};

struct PSInput
{
    float4 position : SV_Position;
    float3 tangent : TANGENT;
};

float4 main(PSInput input) : SV_Target
{
    float3 t = normalize(input.tangent);
    float3 h = normalize(lightDir + eyeDir);
    float tl = dot(t, lightDir);
    float th = dot(t, h);
    float diffuse = sin(acos(tl));
    float specular = pow(saturate(sin(acos(th))), shininess);
    // The light's elevation over the strand, halved, for a softer back-light.
    float backLight = sin(acos(tl) * 0.5);
    return float4(hairColor * (diffuse + backLight) + specular.xxx, 1.0);
}
