// The entry point's body: one invocation per pixel of the list (the compacted covered pixels,
// or the whole G-buffer when COMPACT is 0). The generated code above defines
// CVEC3 shade_pixel(uint material, GEOM_VEC3 p, GEOM_VEC3 raw_n); with MATERIAL_PIPELINES
// the material is this pipeline's specialisation constant and the argument is unused.
#if PACKED
vec3 octahedral_decode(uint bits) {
    vec2 e = unpackUnorm2x16(bits) * 2.0 - 1.0;
    vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    if (n.z < 0.0) n.xy = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
    return normalize(n);
}
#endif

#if DEVICE_ADDRESS
#define STORE_RADIANCE(i, v) pc.radiance.r[i] = v
#else
#define STORE_RADIANCE(i, v) radiance[i] = v
#endif

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
#if PACKED
    vec4 t = packed_texels[i];
    CVEC3 c = shade_pixel(0u, GEOM_VEC3(t.xyz), GEOM_VEC3(octahedral_decode(floatBitsToUint(t.w))));
#else
#if DEVICE_ADDRESS
    uint k = i;
    if (pc.indexed != 0u) k = pc.index.v[i];
    Texel t = pc.texels.t[k];
#else
    Texel t = texels[i];
#endif
    uint material = floatBitsToUint(t.nm.w);
#if !COMPACT
    if (material == 0xFFFFFFFFu) {
        STORE_RADIANCE(i, OVEC4(0));
        return;
    }
#endif
    CVEC3 c = shade_pixel(material, GEOM_VEC3(t.pd.xyz), GEOM_VEC3(t.nm.xyz));
#endif
    STORE_RADIANCE(i, OVEC4(c, 0));
}
