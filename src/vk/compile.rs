//! GLSL -> SPIR-V with shaderc, from sources embedded in the binary, with a disk cache.
//!
//! Sources come from a table of (file name, text) that the caller fills with include_str!, so
//! the binary needs no shader files at run time and `#include "x.glsl"` resolves inside the
//! table. A compile costs 100+ ms; a cache hit costs well under 1 ms.

use super::error::GpuError;
use crate::base::cache::{self, decode_entry_as};
use crate::base::timing::ms;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub const SPIRV_MAGIC: u32 = 0x0723_0203;
/// Bump when compile options change, so old cache entries are not reused.
const OPTIONS_TAG: &str = "glsl-compute main vulkan1.1 opt=performance v1";

pub type SourceTable = &'static [(&'static str, &'static str)];

#[derive(Debug, Clone)]
pub struct Compiled {
    pub spirv: Vec<u32>,
    pub from_cache: bool,
    /// Wall time of this call: a cache read or a full shaderc compile.
    pub compile_ms: f64,
}

pub struct ShaderCompiler {
    compiler: shaderc::Compiler,
    sources: SourceTable,
    cache_dir: Option<PathBuf>,
}

impl std::fmt::Debug for ShaderCompiler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<&str> = self.sources.iter().map(|s| s.0).collect();
        f.debug_struct("ShaderCompiler").field("sources", &names).field("cache_dir", &self.cache_dir).finish()
    }
}

/// `a/b/../c.glsl` -> `a/c.glsl`, so relative includes match table keys.
fn normalize(path: &str) -> String {
    let mut parts: Vec<&str> = Vec::new();
    for p in path.split('/') {
        match p {
            "" | "." => {}
            ".." => {
                parts.pop();
            }
            p => parts.push(p),
        }
    }
    parts.join("/")
}

/// First glslang error as (file, line, message); the rest of the log is appended to the
/// message. glslang writes `file:line: error: text` (or `file: error: text`).
fn parse_glslang_error(log: &str, entry: &str) -> (String, u32, String) {
    let mut first: Option<(String, u32, String)> = None;
    let mut rest = Vec::new();
    for line in log.lines().map(str::trim).filter(|l| !l.is_empty()) {
        if first.is_none() {
            if let Some(pos) = line.find(": error: ") {
                let (loc, msg) = (&line[..pos], &line[pos + ": error: ".len()..]);
                let parsed = match loc.rsplit_once(':') {
                    Some((file, ln)) if ln.chars().all(|c| c.is_ascii_digit()) && !ln.is_empty() => {
                        (file.to_string(), ln.parse().unwrap_or(0))
                    }
                    _ => (loc.to_string(), 0),
                };
                first = Some((parsed.0, parsed.1, msg.trim().to_string()));
                continue;
            }
        }
        rest.push(line);
    }
    match first {
        Some((file, line, mut msg)) => {
            let others: Vec<&str> = rest.into_iter().filter(|l| !l.ends_with("compilation errors.  No code generated.")).collect();
            if !others.is_empty() {
                msg.push('\n');
                msg.push_str(&others.join("\n"));
            }
            (file, line, msg)
        }
        None => (entry.to_string(), 0, log.trim().to_string()),
    }
}

/// A cache file is valid SPIR-V if it is whole words, has at least the 5-word header and
/// starts with the magic number.
fn decode_spirv(bytes: &[u8]) -> Option<Vec<u32>> {
    if !bytes.len().is_multiple_of(4) || bytes.len() < 20 {
        return None;
    }
    let words: Vec<u32> = bytes.chunks_exact(4).map(|c| u32::from_le_bytes(c.try_into().unwrap())).collect();
    (words[0] == SPIRV_MAGIC).then_some(words)
}

/// First bytes of a cache entry: the format, then the sha256 of (key, SPIR-V), then the SPIR-V.
const ENTRY_MAGIC: &[u8; 16] = b"shadelab-spv v1\n";

/// A SPIR-V cache entry for `key` (tests write damaged and foreign ones).
#[cfg(test)]
pub(crate) fn encode_entry(key: &str, spirv: &[u8]) -> Vec<u8> {
    cache::encode_entry_as(ENTRY_MAGIC, key, spirv)
}

/// The SPIR-V of a cache entry for `key`, or None for anything else (old format, damaged,
/// truncated, another key's). Public for the fuzz target.
pub fn decode_entry(key: &str, bytes: &[u8]) -> Option<Vec<u32>> {
    decode_entry_as(ENTRY_MAGIC, key, bytes).and_then(decode_spirv)
}

impl ShaderCompiler {
    /// `cache_dir`: where compiled SPIR-V is kept; `None` disables the disk cache. Use
    /// `crate::base::cache::default_dir()` for the standard location.
    pub fn new(sources: SourceTable, cache_dir: Option<PathBuf>) -> Result<ShaderCompiler, GpuError> {
        let compiler = shaderc::Compiler::new().map_err(|e| GpuError::Compile {
            file: "<shaderc>".into(),
            line: 0,
            message: format!("cannot initialise shaderc: {e}"),
        })?;
        Ok(ShaderCompiler { compiler, sources, cache_dir })
    }

    pub fn cache_dir(&self) -> Option<&Path> {
        self.cache_dir.as_deref()
    }

    fn source(&self, name: &str) -> Option<&'static str> {
        self.sources.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
    }

    /// Hex sha256 over everything that can change the output.
    pub fn cache_key(&self, entry: &str, entry_text: &str, defines: &[(String, String)]) -> String {
        let (v, r) = shaderc::get_spirv_version();
        let compiler = format!("shaderc-rs 0.10 spirv {v}.{r}");
        let mut d: Vec<&(String, String)> = defines.iter().collect();
        d.sort();
        let mut fields: Vec<&[u8]> = vec![
            compiler.as_bytes(),
            concat!("shadelab ", env!("CARGO_PKG_VERSION")).as_bytes(),
            OPTIONS_TAG.as_bytes(),
            entry.as_bytes(),
            entry_text.as_bytes(),
        ];
        fields.extend(self.sources.iter().flat_map(|(name, text)| [name.as_bytes(), text.as_bytes()]));
        fields.extend(d.iter().flat_map(|(k, val)| [k.as_bytes(), val.as_bytes()]));
        cache::key_of(&fields)
    }

    /// Removes the cache entry of this shader (a module the driver refused); returns its path.
    pub fn evict(&self, entry: &str, text: &str, defines: &[(String, String)]) -> Option<PathBuf> {
        let file = self.cache_dir.as_ref()?.join(format!("{}.spv", self.cache_key(entry, text, defines)));
        std::fs::remove_file(&file).ok().map(|_| file)
    }

    /// Compile `entry` (a table key) as a compute shader with `#define k v` for each define.
    pub fn compile(&self, entry: &str, defines: &[(String, String)]) -> Result<Compiled, GpuError> {
        let text = self.source(entry).ok_or_else(|| GpuError::Compile {
            file: entry.to_string(),
            line: 0,
            message: format!("no such shader in the embedded source table (known: {})", self.known()),
        })?;
        self.compile_source(entry, text, defines)
    }

    /// Compile a generated entry point named `entry` (for messages) whose `#include`s resolve
    /// from the table.
    pub fn compile_source(&self, entry: &str, text: &str, defines: &[(String, String)]) -> Result<Compiled, GpuError> {
        self.compile_at(entry, text, defines, shaderc::OptimizationLevel::Performance)
    }

    /// `compile_source` without the optimiser: every operation of the source stays in the
    /// module (explorer::confine checks what a `.brdf` file's code does, not what is left of
    /// it after dead code is removed).
    pub fn compile_unoptimized(&self, entry: &str, text: &str) -> Result<Compiled, GpuError> {
        self.compile_at(entry, text, &[], shaderc::OptimizationLevel::Zero)
    }

    fn compile_at(
        &self,
        entry: &str,
        text: &str,
        defines: &[(String, String)],
        level: shaderc::OptimizationLevel,
    ) -> Result<Compiled, GpuError> {
        let start = Instant::now();
        // shaderc takes C strings: a NUL would end them (and panics its Rust binding).
        if let Some(at) = text.find('\0').or_else(|| entry.find('\0').map(|_| 0)) {
            let message = format!("the shader text holds a NUL character (byte {at})");
            return Err(GpuError::Compile { file: entry.replace('\0', "?"), line: 0, message });
        }
        let mut key = self.cache_key(entry, text, defines);
        if level == shaderc::OptimizationLevel::Zero {
            key = cache::key_of(&[key.as_bytes(), b"unoptimized"]);
        }
        let cache_file = self.cache_dir.as_ref().map(|d| d.join(format!("{key}.spv")));
        // A damaged entry is discarded and rewritten below (the cache heals itself).
        if let Some(spirv) = cache_file.as_ref().and_then(|p| cache::read(p, ENTRY_MAGIC, &key)).and_then(|b| decode_spirv(&b)) {
            return Ok(Compiled { spirv, from_cache: true, compile_ms: ms(start) });
        }

        let mut opts = shaderc::CompileOptions::new().map_err(|e| GpuError::Compile {
            file: entry.into(),
            line: 0,
            message: format!("cannot create shaderc options: {e}"),
        })?;
        opts.set_target_env(shaderc::TargetEnv::Vulkan, shaderc::EnvVersion::Vulkan1_1 as u32);
        opts.set_optimization_level(level);
        for (k, v) in defines {
            opts.add_macro_definition(k, Some(v));
        }
        opts.set_include_callback(|requested, kind, requester, _depth| {
            let dir = requester.rsplit_once('/').map_or("", |(d, _)| d);
            let relative = normalize(&format!("{dir}/{requested}"));
            let candidates = match kind {
                shaderc::IncludeType::Relative => vec![relative, normalize(requested)],
                shaderc::IncludeType::Standard => vec![normalize(requested)],
            };
            candidates
                .into_iter()
                .find_map(|name| self.source(&name).map(|t| (name, t)))
                .map(|(name, t)| shaderc::ResolvedInclude { resolved_name: name, content: t.to_string() })
                .ok_or_else(|| format!("'{requested}' is not in the embedded shader table (known: {})", self.known()))
        });
        let artifact = self.compiler.compile_into_spirv(text, shaderc::ShaderKind::Compute, entry, "main", Some(&opts)).map_err(|e| {
            let log = match &e {
                shaderc::Error::CompilationError(_, log) => log.clone(),
                other => other.to_string(),
            };
            let (file, line, message) = parse_glslang_error(&log, entry);
            GpuError::Compile { file, line, message }
        })?;
        let spirv = artifact.as_binary().to_vec();
        if let Some(p) = &cache_file {
            // Best effort: a read-only cache must not fail the compile.
            cache::store(p, ENTRY_MAGIC, &key, artifact.as_binary_u8());
        }
        Ok(Compiled { spirv, from_cache: false, compile_ms: ms(start) })
    }

    fn known(&self) -> String {
        self.sources.iter().map(|s| s.0).collect::<Vec<_>>().join(", ")
    }
}

#[cfg(test)]
mod unit {
    use super::*;

    #[test]
    fn parses_included_file_errors() {
        let log = "helper.glsl:3: error: 'undefined_thing' : undeclared identifier\n\
                   helper.glsl:3: error: '' : compilation terminated\n2 errors generated.\n";
        let (f, l, m) = parse_glslang_error(log, "main.comp");
        assert_eq!((f.as_str(), l), ("helper.glsl", 3));
        assert!(m.starts_with("'undefined_thing' : undeclared identifier"), "{m}");
        let (f, l, _) = parse_glslang_error("main.comp: error: linking failed", "main.comp");
        assert_eq!((f.as_str(), l), ("main.comp", 0));
        let (f, l, m) = parse_glslang_error("something odd", "main.comp");
        assert_eq!((f.as_str(), l, m.as_str()), ("main.comp", 0, "something odd"));
    }

    #[test]
    fn cache_entries_reject_damage_truncation_and_other_keys() {
        let mut spirv = SPIRV_MAGIC.to_le_bytes().to_vec();
        spirv.extend((0u8..64).collect::<Vec<u8>>());
        let e = encode_entry("key-a", &spirv);
        assert_eq!(decode_entry("key-a", &e).unwrap().len(), spirv.len() / 4);
        assert!(decode_entry("key-b", &e).is_none(), "a module filed under another key");
        assert!(decode_entry("key-a", &e[..e.len() - 4]).is_none(), "truncated");
        let mut flipped = e.clone();
        let last = flipped.len() - 1;
        flipped[last] ^= 0x10;
        assert!(decode_entry("key-a", &flipped).is_none(), "a flipped bit");
        assert!(decode_entry("key-a", &spirv).is_none(), "bare SPIR-V (the old format)");
    }

    #[test]
    fn normalizes_paths_and_rejects_bad_spirv() {
        assert_eq!(normalize("models/../common.glsl"), "common.glsl");
        assert_eq!(normalize("/a/./b.glsl"), "a/b.glsl");
        assert!(decode_spirv(&[1, 2, 3]).is_none());
        assert!(decode_spirv(&[0u8; 20]).is_none());
        let mut ok = SPIRV_MAGIC.to_le_bytes().to_vec();
        ok.extend([0u8; 16]);
        assert_eq!(decode_spirv(&ok).unwrap()[0], SPIRV_MAGIC);
    }
}
