//! The man pages: shadelab(1) and one page per subcommand, shadelab-COMMAND(1), as
//! clap_mangen writes them plus the EXIT STATUS, ENVIRONMENT and SEE ALSO sections it does not.

/// Every environment variable shadelab reads (`grep -rn 'env::var\|env_flag' src`; the test
/// `man_pages_name_every_variable_the_code_reads` holds this list to the code), with its effect.
pub const ENVIRONMENT: &[(&str, &str)] = &[
    ("SHADELAB_CACHE_DIR", "Directory of the on-disk cache (compiled SPIR-V, driver shader binaries, parsed meshes). Empty or \"off\" disables the cache. Default: $XDG_CACHE_HOME/shadelab/spirv (~/.cache/shadelab/spirv)."),
    ("SHADELAB_CACHE_MAX_MB", "Size cap of that cache in MiB (least recently used entries are removed past it). Default 64."),
    ("SHADELAB_VALIDATION", "1, true, yes or on: enable the Khronos validation layer, as --validate does."),
    ("SHADELAB_SYSTEM_MESA", "1, true, yes or on: pin the system's lavapipe (/usr/share/vulkan/icd.d) instead of the project-local Mesa in target/mesa25 beside the executable."),
    ("SHADELAB_NO_ROBUST_ACCESS", "1, true, yes or on: leave the device's robustBufferAccess off (to measure what its bounds checks cost; the other walls around .brdf code hold without it)."),
    ("SHADELAB_COMPUTE_PIPELINES", "1, true, yes or on: dispatch through compute pipelines instead of shader objects (VK_EXT_shader_object)."),
    ("VK_DRIVER_FILES", "The Vulkan loader's list of driver manifests. Unset (and VK_ICD_FILENAMES unset): shadelab pins lavapipe itself, unless --gpu names a device."),
    ("VK_ICD_FILENAMES", "The loader's older name for VK_DRIVER_FILES, read where that is unset."),
    ("MESA_SHADER_CACHE_DISABLE", "Mesa's own switch of its driver shader cache; shadelab reads it only to say in `bench --energy`'s report whether the driver's cache was off (true, or anything but 0 and false), as most of a device table's time is then compilation."),
    ("NODEVICE_SELECT", "Set by shadelab to 1 when it runs on lavapipe alone (Mesa's device-select layer is not loaded); an existing value is kept."),
];

/// 0, 1, 2 (usage) and 130: what every subcommand may exit with.
const COMMON: &[(&str, &str)] = &[
    ("0", "Success."),
    ("1", "An error (unreadable or invalid input, an output that cannot be written, no Vulkan device, out of memory); the message is on stderr."),
    ("2", "A usage error: an unknown option, a missing or malformed argument (the message and usage are on stderr)."),
    ("130", "Interrupted by SIGINT, SIGTERM or SIGHUP: the files being written were not replaced."),
];

/// The exit statuses of `sub` (None: the top level), in order.
pub fn exit_status(sub: Option<&str>) -> Vec<(&'static str, &'static str)> {
    let own: &[(&str, &str)] = match sub {
        Some("compare") => &[
            ("0", "Pass: no more than --fail-percent of the pixels exceed --fail (and no more than --warn-percent exceed --warn)."),
            ("1", "Warn: more than --warn-percent of the pixels exceed --warn; also any other error (an error map that cannot be written)."),
            ("2", "Fail: more than --fail-percent of the pixels exceed --fail; also a usage error."),
            ("3", "The two images differ in size."),
            ("4", "An image cannot be read or decoded."),
        ],
        Some("diff") => &[
            ("1", "NaN or Inf in the device's result or the f64 reference, or another error."),
            ("2", "The largest relative error exceeds --tolerance (also a usage error)."),
        ],
        Some("stress") => &[
            ("1", "Built-in models: some output was NaN or Inf; or another error."),
            ("2", "Built-in models: a documented error bound (well-conditioned region, default parameters) is exceeded (also a usage error). With FILES the report is the result: 0 once it is written, whatever it finds."),
        ],
        Some("sampling") => &[
            ("0", "Every test passed (chi-square at the Sidak-corrected level, pdf mass, sample/pdf consistency, furnace against quadrature)."),
            ("1", "An error: unknown model, a model or file without a sampler, a view angle outside [0, 90], bad --samples or --bins, too much work."),
            ("2", "A test failed (the report is written and names why); also a usage error."),
        ],
        _ => &[],
    };
    let mut v: Vec<(&str, &str)> = COMMON.iter().filter(|(code, _)| !own.iter().any(|(c, _)| c == code)).copied().collect();
    v.extend_from_slice(own);
    v.sort_by_key(|(code, _)| code.parse::<u32>().unwrap_or(u32::MAX));
    v
}

/// Text for roff: backslashes and hyphens escaped, no line read as a request.
fn escape(text: &str) -> String {
    let t = text.replace('\\', "\\e").replace('-', "\\-");
    if t.starts_with(['.', '\'']) {
        format!("\\&{t}")
    } else {
        t
    }
}

/// A section of tagged paragraphs (`.TP`), the tag in bold.
fn tagged_section(title: &str, items: &[(&str, &str)]) -> String {
    let mut s = format!(".SH \"{title}\"\n");
    for (tag, text) in items {
        s += &format!(".TP\n\\fB{}\\fR\n{}\n", escape(tag), escape(text));
    }
    s
}

/// One page: clap_mangen's sections, then exit status, environment and the related pages.
fn page(cmd: &clap::Command, sub: Option<&str>, see_also: &[String]) -> std::io::Result<Vec<u8>> {
    let man = clap_mangen::Man::new(cmd.clone()).source(format!("shadelab {}", env!("CARGO_PKG_VERSION")));
    let mut w = Vec::new();
    man.render_title(&mut w)?;
    // Each render_* call repeats roff's two-line quote prelude: kept once, after the title.
    let mut rest = Vec::new();
    man.render_name_section(&mut rest)?;
    man.render_synopsis_section(&mut rest)?;
    man.render_description_section(&mut rest)?;
    man.render_options_section(&mut rest)?;
    if cmd.has_subcommands() {
        man.render_subcommands_section(&mut rest)?;
    }
    let prelude = |l: &&str| l.starts_with(".ie \\n(.g .ds Aq") || l.starts_with(".el .ds Aq");
    for line in String::from_utf8_lossy(&rest).lines().filter(|l| !prelude(l)) {
        w.extend(line.bytes().chain([b'\n']));
    }
    w.extend(tagged_section("EXIT STATUS", &exit_status(sub)).bytes());
    w.extend(tagged_section("ENVIRONMENT", ENVIRONMENT).bytes());
    let refs: Vec<String> = see_also.iter().map(|p| format!("\\fB{}\\fR(1)", escape(p))).collect();
    w.extend(format!(".SH \"SEE ALSO\"\n{}\n", refs.join(",\n")).bytes());
    // Subcommands carry no version of their own (clap_mangen's version section needs one).
    w.extend(format!(".SH VERSION\nv{}\n", env!("CARGO_PKG_VERSION")).bytes());
    Ok(w)
}

/// Every page as (file name, roff): `shadelab.1` first, then `shadelab-COMMAND.1` for each
/// visible subcommand of `cmd` (the CLI's clap command; its `help` subcommand left out).
pub fn pages(cmd: clap::Command) -> std::io::Result<Vec<(String, Vec<u8>)>> {
    let mut cmd = cmd.disable_help_subcommand(true);
    cmd.build();
    let top = cmd.get_name().to_string();
    let subs: Vec<clap::Command> = cmd.get_subcommands().filter(|s| !s.is_hide_set()).cloned().collect();
    let names: Vec<String> = subs.iter().map(|s| format!("{top}-{}", s.get_name())).collect();
    let mut out = vec![(format!("{top}.1"), page(&cmd, None, &names)?)];
    for (s, name) in subs.iter().zip(&names) {
        out.push((format!("{name}.1"), page(s, Some(s.get_name()), std::slice::from_ref(&top))?));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exit_statuses_are_sorted_and_unique() {
        for sub in [None, Some("compare"), Some("diff"), Some("stress"), Some("render")] {
            let codes: Vec<u32> = exit_status(sub).iter().map(|(c, _)| c.parse().unwrap()).collect();
            assert!(codes.windows(2).all(|w| w[0] < w[1]), "{sub:?}: {codes:?}");
            assert_eq!(codes[0], 0);
        }
        assert_eq!(exit_status(Some("compare")).len(), 6, "0-4 and 130");
    }

    #[test]
    fn roff_text_cannot_start_a_request() {
        assert_eq!(escape(".hidden -x"), "\\&.hidden \\-x");
        assert_eq!(escape("a\\b"), "a\\eb");
    }
}
