// Entry body of point evaluations (`shadelab eval`, stress sweeps): getRadiance of one BRDF
// for each (V, L, N) sample. The generated code above defines
// VEC3 eval_target(Geometry g): one BRDF's getRadiance, or one material lit by one light.
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
    VEC3 v = VEC3(samples[3u * i].xyz);
    VEC3 l = VEC3(samples[3u * i + 1u].xyz);
    VEC3 n = VEC3(samples[3u * i + 2u].xyz);
    CVEC3 r = eval_target(directions_geometry(v, l, n));
    // w carries the guards that fired (exact as a float for these few bits).
    radiance[i] = OVEC4(r, float(guards_fired));
}
