// Types, bindings and parameter access shared by every generated shading entry point.
// The entry defines PRECISION_F16, PRECISION_F32 or PRECISION_F64, SEED (0/1), LIGHT_COUNT
// and EVAL_ENTRY (1 for point evaluations of one BRDF, 0 for shading a G-buffer).
// REAL/VEC3: the arithmetic of directions, cosines and BRDF shape terms.
// CREAL/CVEC3: colours, albedos and other range quantities (the <L,N> weight of raw normals,
// Beckmann D, the 1/<V,N> of Cook-Torrance). The same type except in f16 mode, where they
// stay f32 because they exceed f16's range (65504) in ordinary scenes.
#if PRECISION_F64
#define REAL double
#define VEC3 dvec3
#define CREAL double
#define CVEC3 dvec3
#define PREAL double
#define OVEC4 dvec4
#define GEOM_REAL double
#define GEOM_VEC3 dvec3
#elif PRECISION_F16
#define REAL float16_t
#define VEC3 f16vec3
#define CREAL float
#define CVEC3 vec3
#define PREAL float
#define OVEC4 vec4
// Directions are formed in f32 (distances overflow f16); the formulas then run in f16.
#define GEOM_REAL float
#define GEOM_VEC3 vec3
#else
#define REAL float
#define VEC3 vec3
#define CREAL float
#define CVEC3 vec3
#define PREAL float
#define OVEC4 vec4
#define GEOM_REAL float
#define GEOM_VEC3 vec3
#endif

layout(local_size_x_id = 0) in;

// One covered pixel: position.xyz + depth, raw normal.xyz + material id bits (gbuffer.rs Texel).
struct Texel {
    vec4 pd;
    vec4 nm;
};

#if EVAL_ENTRY
// (V, L, N, X, Y) per sample, SAMPLE_VECS vec4s (xyz used; dvec4 at f64, so that an f64
// evaluation reads f64 inputs): the point evaluations of eval and stress.
#if PRECISION_F64
layout(std430, binding = 0) readonly buffer Samples { dvec4 samples[]; };
#else
layout(std430, binding = 0) readonly buffer Samples { vec4 samples[]; };
#endif
#elif PACKED
// 16-byte texels: position.xyz, w = octahedral normal (2 x 16 bit unorm) as bits.
layout(std430, binding = 0) readonly buffer Texels { vec4 packed_texels[]; };
#else
layout(std430, binding = 0) readonly buffer Texels { Texel texels[]; };
#endif
// eye (3), then per light position (3), color (3), ambient (3), then material parameters at
// the offsets the generated code names.
layout(std430, binding = 1) readonly buffer Params { PREAL prm[]; };
layout(std430, binding = 2) writeonly buffer Radiance { OVEC4 radiance[]; };

#if DEVICE_ADDRESS
// The same texels and radiance through their device addresses (PassOptions::device_addresses):
// lavapipe gathers these loads, where it reads the storage buffers lane by lane.
layout(buffer_reference, std430, buffer_reference_align = 16) readonly buffer TexelRef { Texel t[]; };
layout(buffer_reference, std430, buffer_reference_align = 16) writeonly buffer RadianceRef { OVEC4 r[]; };
layout(buffer_reference, std430, buffer_reference_align = 4) readonly buffer IndexRef { uint v[]; };
// indexed: item i is texels[index[i]] (a material's bin of the G-buffer, read in place).
layout(push_constant) uniform Push {
    uint count;
    uint indexed;
    TexelRef texels;
    RadianceRef radiance;
    IndexRef index;
} pc;
#else
layout(push_constant) uniform Push {
    uint count;
} pc;
#endif

REAL P(uint i) { return REAL(prm[i]); }
CREAL C(uint i) { return CREAL(prm[i]); }
CVEC3 C3(uint i) { return CVEC3(prm[i], prm[i + 1u], prm[i + 2u]); }
GEOM_VEC3 G3(uint i) { return GEOM_VEC3(prm[i], prm[i + 1u], prm[i + 2u]); }

GEOM_VEC3 eye_position() { return G3(0u); }
GEOM_VEC3 light_position(int i) { return G3(LIGHT_BASE + LIGHT_STRIDE * uint(i)); }
CVEC3 light_color(int i) { return C3(LIGHT_BASE + 3u + LIGHT_STRIDE * uint(i)); }
CVEC3 light_ambient(int i) { return C3(LIGHT_BASE + 6u + LIGHT_STRIDE * uint(i)); }
