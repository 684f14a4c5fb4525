//! Every skip switch and math variant renders the same image as the default pass, within the
//! error the variant is documented to cost: switches change speed, not results.
mod common;
use common::*;
use shadelab::compare::compare;
use shadelab::output::Quantize;
use shadelab::pipeline::prepare;
use shadelab::shadergen::{MathVariant, Precision};

#[test]
fn every_variant_matches_the_reference_within_its_cost() {
    let gpu = lavapipe();
    let mut scenes = vec![std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/demo.toml"))];
    if let Some(d) = seed_dir() {
        scenes.push(d.join("scenes/cook-torrance-lambert.toml"));
    }
    for path in scenes {
        let p = prepare(&path).unwrap();
        let reference = shadelab::cpu::render(&p.scene, &p.gbuffer);
        for (label, o) in shadelab::bench::switch_variants() {
            let (got, t) = gpu.render_with(&p.scene, &p.gbuffer, Precision::F32, &o).unwrap();
            let m = compare(&got, &reference, &p.gbuffer, Quantize::Floor);
            let seed = p.scene.convention == shadelab::scene::Convention::Seed;
            let limit = if o.packed {
                // Octahedral normals lose the raw normal's length (the seed <L,N> weight).
                if seed { 0.3 } else { 5e-2 }
            } else if o.math != MathVariant::Accurate {
                1e-4
            } else {
                1e-5
            };
            eprintln!("{} {label}: {:.3e} ({} invocations)", path.display(), m.overall.max_rel_significant, t.invocations);
            assert_eq!(m.overall.nan + m.overall.inf, 0);
            assert!(m.overall.max_rel_significant <= limit, "{label}: {:.3e} > {limit:e}", m.overall.max_rel_significant);
            let all = p.gbuffer.pixel_count();
            if o.compact {
                assert_eq!(t.invocations, p.gbuffer.covered_count(), "{label}");
            } else {
                assert_eq!(t.invocations, all, "{label}");
            }
        }
    }
    finish(&gpu);
}
