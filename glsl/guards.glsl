// Twin of src/models/guards.rs. The thresholds arrive as defines generated from the Rust
// constants, so both sides cut at the same values.

// Which guards fired for this invocation (FIRED_* bits); point evaluations report it, the
// shading pass ignores it and the compiler drops the stores.
uint guards_fired = 0u;

// normalize(v), or zero where |v| < NORMALIZE_MIN_LEN (0/0 otherwise).
GEOM_VEC3 safe_normalize(GEOM_VEC3 v) {
    GEOM_REAL len = length(v);
    if (len > GEOM_REAL(0) && len >= GEOM_REAL(NORMALIZE_MIN_LEN)) return v / len;
    guards_fired |= FIRED_NORMALIZE_MIN_LEN;
    return GEOM_VEC3(0);
}
