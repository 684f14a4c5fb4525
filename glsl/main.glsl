// The entry point's body: one invocation per covered pixel of the compacted list. The
// generated code above defines VEC3 shade_pixel(GEOM_VEC3 p, GEOM_VEC3 raw_n) for the material
// this pipeline is specialised for (all pixels of one dispatch share it).
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
    Texel t = texels[i];
    CVEC3 c = shade_pixel(GEOM_VEC3(t.pd.xyz), GEOM_VEC3(t.nm.xyz));
    radiance[i] = OVEC4(c, 0);
}
