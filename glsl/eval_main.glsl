// Entry body of point evaluations (`shadelab eval`, stress sweeps): getRadiance of one BRDF
// for each (V, L, N) sample and its tangent frame (X, Y). The generated code above defines
// VEC3 eval_target(Geometry g): one BRDF's getRadiance, or one material lit by one light.
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
    uint s = SAMPLE_VECS * i;
    VEC3 v = VEC3(samples[s].xyz);
    VEC3 l = VEC3(samples[s + 1u].xyz);
    VEC3 n = VEC3(samples[s + 2u].xyz);
    VEC3 x = VEC3(samples[s + 3u].xyz);
    VEC3 y = VEC3(samples[s + 4u].xyz);
    CVEC3 r = eval_target(directions_geometry(v, l, n, x, y));
    // w carries the guards that fired (exact as a float for these few bits).
    radiance[i] = OVEC4(r, float(guards_fired));
}
