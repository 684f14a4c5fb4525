// Twin of src/models/guards.rs. The thresholds arrive as defines generated from the Rust
// constants, so both sides cut at the same values.

// normalize(v), or zero where |v| < NORMALIZE_MIN_LEN (0/0 otherwise).
GEOM_VEC3 safe_normalize(GEOM_VEC3 v) {
    GEOM_REAL len = length(v);
    return (len > GEOM_REAL(0) && len >= GEOM_REAL(NORMALIZE_MIN_LEN)) ? v / len : GEOM_VEC3(0);
}
