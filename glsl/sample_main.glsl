// Entry body of samplers' point evaluations: per input (wo, u) the drawn (wi, pdf), w = -1 for
// a lost draw; or with SAMPLE_PDF per input (wo, wi) the density in x. The generated code
// above defines sample_target and pdf_target.
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
    uint s = SAMPLE_VECS * i;
    VEC3 wo = VEC3(samples[s].xyz);
#if SAMPLE_PDF
    radiance[i] = OVEC4(pdf_target(wo, VEC3(samples[s + 1u].xyz)), 0, 0, 0);
#else
    VEC3 wi;
    REAL pdf;
    bool kept = sample_target(wo, SVEC2(samples[s + 1u].xy), wi, pdf);
    radiance[i] = kept ? OVEC4(wi, pdf) : OVEC4(0, 0, 0, -1);
#endif
}
