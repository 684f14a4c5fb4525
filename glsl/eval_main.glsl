// Entry body of point evaluations (`shadelab eval`, stress sweeps): getRadiance of one BRDF
// for each (V, L, N) sample. The generated code above defines
// VEC3 eval_brdf(Geometry g).
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
    VEC3 v = VEC3(samples[3u * i].xyz);
    VEC3 l = VEC3(samples[3u * i + 1u].xyz);
    VEC3 n = VEC3(samples[3u * i + 2u].xyz);
    radiance[i] = OVEC4(eval_brdf(directions_geometry(v, l, n)), 0);
}
