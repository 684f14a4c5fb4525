//! Deliberately wrong samplers, for tests that a sampling check rejects them.
use shadelab::models::{self, Sampler};

/// The GGX lobe with its pdf missing the 1/(4 <wo,h>) Jacobian.
pub const GGX_NO_JACOBIAN: Sampler = Sampler {
    sample: models::ggx::sample::SAMPLER.sample,
    pdf: |v, wo, wi| {
        let h = (wo + wi).normalize();
        (models::ggx::sample::SAMPLER.pdf)(v, wo, wi) * 4.0 * wo.dot(h)
    },
    lobe: "wrong",
    ..models::ggx::sample::SAMPLER
};
