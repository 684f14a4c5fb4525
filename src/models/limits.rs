//! How many parameters the generated shader can take, checked when a file is read: past the
//! limit glslang fails with "specialization-constant id is too large" for every constant over
//! it, thousands of lines that do not say what to change.
use crate::models::params::Source;
use crate::models::{Instance, Kind, Model};
use crate::pass::shadergen::{MAX_CONSTANT_LIGHTS, SPEC_PARAM_BASE};
use crate::Result;
use std::ops::Range;

/// glslang accepts `layout(constant_id = N)` for N below 0x7FF (TQualifier::
/// layoutSpecConstantIdEnd); scene constant i is id SPEC_PARAM_BASE + i (shadergen).
pub const SHADER_CONSTANTS: usize = 0x7FF - SPEC_PARAM_BASE as usize;

/// Scene constants that are not material parameters: the eye, and nine per light for up to
/// MAX_CONSTANT_LIGHTS lights (more lights are read from the buffer).
const OTHER_CONSTANTS: usize = 3 + 9 * MAX_CONSTANT_LIGHTS;

/// Material parameter values (a number one, a colour three) of a scene that holds a BRDF
/// Explorer file, all its materials together. Such a scene is always specialised, every value
/// a constant: with the eye and 32 lights this leaves 2031 - 1315 = 716 ids to spare.
pub const MAX_SCENE_BRDF_VALUES: usize = 1024;

/// Parameter lines of one `.brdf` file (BRDF Explorer's own have at most 18): 256 colours,
/// 768 values, fit a scene by themselves.
pub const MAX_FILE_PARAMS: usize = 256;

const _: () = assert!(MAX_SCENE_BRDF_VALUES + OTHER_CONSTANTS < SHADER_CONSTANTS);
const _: () = assert!(3 * MAX_FILE_PARAMS <= MAX_SCENE_BRDF_VALUES);

/// The values `i` hands the specialised shader as constants (shadergen's Gen::call): all of a
/// BRDF Explorer file's; a registry model's colours, ranges and shapes (enums and flags are
/// literals).
pub fn shader_values(i: &Instance) -> usize {
    if i.model.snippet.is_some() {
        i.values.len()
    } else {
        registry_values(i.model)
    }
}

fn registry_values(m: &Model) -> usize {
    let width = |k: &Kind| match k {
        Kind::Color => 3,
        Kind::Range | Kind::Shape => 1,
        Kind::Enum(_) | Kind::Bool | Kind::Int => 0,
    };
    m.gpu_kinds().iter().map(width).sum()
}

/// Checks a scene's BRDF entries (`key`, the span of its table, the instance), in any order,
/// against MAX_SCENE_BRDF_VALUES where one of them is a BRDF Explorer file; the error names
/// the entry, in file order, at which the count passes the limit. Scenes of registry models
/// only need no limit: past MAX_SPECIALISED_TERMS terms they take the generic shader, which
/// has no scene constants (the test `registry_scenes_fit` holds the rest).
pub fn check_scene(src: &Source, entries: &mut [(String, Range<usize>, &Instance)]) -> Result<()> {
    if !entries.iter().any(|(_, _, i)| i.model.snippet.is_some()) {
        return Ok(());
    }
    entries.sort_by_key(|(_, span, _)| span.start);
    let mut total = 0;
    for (key, span, i) in entries.iter() {
        total += shader_values(i);
        if total > MAX_SCENE_BRDF_VALUES {
            return Err(src.error(
                span.clone(),
                format!(
                    "{key}: the scene's BRDF parameters pass {MAX_SCENE_BRDF_VALUES} values here ({total} with this entry; a number counts 1, a colour 3): \
                     a scene with a BRDF Explorer file hands each to the shader as a specialization constant, of which it takes {SHADER_CONSTANTS}; \
                     use fewer BRDFs or parameters, or split the materials over several scenes"
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::MODELS;
    use crate::pass::shadergen::MAX_SPECIALISED_TERMS;

    /// A registry-only scene stays specialised up to MAX_SPECIALISED_TERMS terms: that many of
    /// the widest model, with the eye and the constant lights, must fit the shader.
    #[test]
    fn registry_scenes_fit() {
        let widest = MODELS.iter().map(|m| registry_values(m)).max().unwrap();
        assert!(widest > 0 && MAX_SPECIALISED_TERMS * widest + OTHER_CONSTANTS < SHADER_CONSTANTS, "{widest}");
    }
}
