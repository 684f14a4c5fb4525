//! End-to-end tests of the GPU layer on lavapipe: compile -> pipeline -> dispatch -> readback,
//! the SPIR-V cache, compile-error mapping, f64, validation, RAII and the error paths.
//! Tests that change Vulkan environment variables hold `vulkan_env_lock()` while doing so.

use super::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Instant;

const MAIN: &str = r#"#version 450
#include "common/helper.glsl"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer In { float xs[]; };
layout(std430, binding = 1) writeonly buffer Out { float ys[]; };
layout(push_constant) uniform Pc { float offset; uint count; } pc;
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
    ys[i] = scale(xs[i]) + pc.offset;
}
"#;
// Included from the entry; includes a sibling by a path relative to itself.
const HELPER: &str = "#include \"consts.glsl\"\nfloat scale(float x) { return x * SCALE * ONE; }\n";
const CONSTS: &str = "const float ONE = 1.0;\n";
const BROKEN_MAIN: &str = "#version 450\nlayout(local_size_x = 1) in;\n#include \"common/broken.glsl\"\nvoid main() { f(); }\n";
// The error is on line 3 of this file.
const BROKEN: &str = "// helper with a typo\nvoid f() {\n    float y = undefined_thing;\n}\n";
const F64: &str = r#"#version 450
layout(local_size_x = 64) in;
layout(std430, binding = 0) buffer Data { double v[]; };
layout(push_constant) uniform Pc { uint count; } pc;
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i < pc.count) v[i] = v[i] * v[i] / 3.0lf;
}
"#;

static SOURCES: &[(&str, &str)] = &[
    ("double.comp", MAIN),
    ("common/helper.glsl", HELPER),
    ("common/consts.glsl", CONSTS),
    ("broken.comp", BROKEN_MAIN),
    ("common/broken.glsl", BROKEN),
    ("f64.comp", F64),
];

const LOCAL: u32 = 64;

fn scale_define() -> Vec<(String, String)> {
    vec![("SCALE".into(), "2.0".into())]
}

/// A fresh temporary directory, removed by the guard.
pub(crate) struct TempDir(pub PathBuf);
impl TempDir {
    pub fn new(tag: &str) -> TempDir {
        static N: AtomicU32 = AtomicU32::new(0);
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().subsec_nanos();
        let p =
            std::env::temp_dir().join(format!("shadelab-gpu-{tag}-{}-{nanos}-{}", std::process::id(), N.fetch_add(1, Ordering::Relaxed)));
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }
}
impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Default context (lavapipe pinned), Mesa's shader cache off so tests never touch $HOME.
fn context(validation: Validation) -> GpuContext {
    context_with(ContextOptions { validation, ..Default::default() })
}

fn context_with(opts: ContextOptions) -> GpuContext {
    let lock = vulkan_env_lock();
    std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true");
    let ctx = GpuContext::new_with_env_lock(&opts, &lock).expect("lavapipe context");
    assert!(ctx.info().is_cpu, "tests expect lavapipe, got {:?}", ctx.info());
    ctx
}

fn compile_main() -> Vec<u32> {
    let sc = ShaderCompiler::new(SOURCES, None).unwrap();
    sc.compile("double.comp", &scale_define()).unwrap().spirv
}

fn push(offset: f32, count: u32) -> Vec<u8> {
    [offset.to_bits(), count].iter().flat_map(|w| w.to_le_bytes()).collect()
}

fn groups(count: u32) -> [u32; 3] {
    [count.div_ceil(LOCAL), 1, 1]
}

/// Two chunks with aligned offsets into the same buffers, then a dependent pass; exact values.
fn run_scale(ctx: &GpuContext, pipe: &ComputePipeline) {
    let n = 1000usize;
    let xs: Vec<f32> = (0..n).map(|i| i as f32 * 0.25 - 17.0).collect();
    let mut input = Buffer::new(ctx, (n * 4) as u64, "xs").unwrap();
    input.write(&xs).unwrap();
    let out = Buffer::new(ctx, (n * 4) as u64, "ys").unwrap();
    let out2 = Buffer::new(ctx, (n * 4) as u64, "zs").unwrap();

    // Chunk boundary on a multiple of the offset alignment (in elements).
    let align = (ctx.info().min_storage_buffer_offset_alignment as usize).div_ceil(4);
    let split = (n / 2) / align * align;
    fn chunk(buf: &Buffer, start: usize, len: usize) -> BufferRange<'_> {
        BufferRange::new(buf, (start * 4) as u64, (len * 4) as u64)
    }
    let d = |start: usize, len: usize| Dispatch {
        bindings: vec![chunk(&input, start, len).read_only(), chunk(&out, start, len)],
        push: push(1.5, len as u32),
        groups: groups(len as u32),
    };
    let t = run(ctx, pipe, &[d(0, split), d(split, n - split)]).unwrap();
    assert_eq!(t.barriers, 0, "independent chunks need no barrier");
    assert!(t.gpu_ns.unwrap() > 0.0 && t.submit_wait_ns > 0.0, "{t:?}");
    let ys: Vec<f32> = out.read(n).unwrap();
    for (i, (&x, &y)) in xs.iter().zip(&ys).enumerate() {
        assert_eq!(y, x * 2.0 + 1.5, "element {i}");
    }
    // Offsetted readback agrees with the full one.
    assert_eq!(out.read_at::<f32>((split * 4) as u64, 3).unwrap(), ys[split..split + 3]);

    // Pass 2 reads what pass 1 writes: one barrier between them.
    let whole = BufferRange::whole;
    let p1 = Dispatch { bindings: vec![whole(&input), whole(&out)], push: push(0.5, n as u32), groups: groups(n as u32) };
    let p2 = Dispatch { bindings: vec![whole(&out), whole(&out2)], push: push(0.5, n as u32), groups: groups(n as u32) };
    let t = run(ctx, pipe, &[p1, p2]).unwrap();
    assert_eq!(t.barriers, 1);
    let zs: Vec<f32> = out2.read(n).unwrap();
    for (&x, &z) in xs.iter().zip(&zs) {
        assert_eq!(z, (x * 2.0 + 0.5) * 2.0 + 0.5);
    }
}

#[test]
fn compile_pipeline_dispatch_exact_values() {
    let ctx = context(Validation::IfAvailable);
    let pipe = ComputePipeline::new(&ctx, &compile_main(), 2, 8, &[(0, LOCAL)]).unwrap();
    run_scale(&ctx, &pipe);
    let msgs = ctx.take_validation_messages();
    assert!(msgs.is_empty(), "validation messages: {msgs:#?}");
}

#[test]
fn dispatch_rejects_misuse() {
    let ctx = context(Validation::IfAvailable);
    let pipe = ComputePipeline::new(&ctx, &compile_main(), 2, 8, &[(0, LOCAL)]).unwrap();
    let a = Buffer::new(&ctx, 4096, "a").unwrap();
    let b = Buffer::new(&ctx, 4096, "b").unwrap();
    let ok = || Dispatch { bindings: vec![BufferRange::whole(&a), BufferRange::whole(&b)], push: push(0.0, 1), groups: [1, 1, 1] };
    let err = |d: Dispatch| run(&ctx, &pipe, &[d]).unwrap_err().to_string();

    let align = ctx.info().min_storage_buffer_offset_alignment;
    if align > 1 {
        let e = err(Dispatch { bindings: vec![BufferRange::new(&a, 1, 16), BufferRange::whole(&b)], ..ok() });
        assert!(e.contains("minStorageBufferOffsetAlignment"), "{e}");
    }
    let e = err(Dispatch { push: vec![0; 4], ..ok() });
    assert!(e.contains("push"), "{e}");
    let e = err(Dispatch { bindings: vec![BufferRange::whole(&a)], ..ok() });
    assert!(e.contains("binds 1 buffers"), "{e}");
    let e = err(Dispatch { bindings: vec![BufferRange::new(&a, 0, 8192), BufferRange::whole(&b)], ..ok() });
    assert!(e.contains("outside"), "{e}");
    let e = err(Dispatch { bindings: vec![BufferRange::whole(&a), BufferRange::whole(&b).uniform()], ..ok() });
    assert!(e.contains("binding 1: the pipeline declares a storage buffer"), "{e}");
    let e = err(Dispatch { bindings: vec![BufferRange::whole(&a), BufferRange::whole(&b), BufferRange::whole(&b).uniform()], ..ok() });
    assert!(e.contains("2 storage-buffer and 0 uniform-buffer"), "{e}");
    let huge = Buffer::new(&ctx, ctx.info().max_uniform_buffer_range + 16, "huge").unwrap();
    let upipe = ComputePipeline::with_uniforms(&ctx, &compile_main(), 2, 1, 8, &[(0, LOCAL)]).unwrap();
    let bindings = vec![BufferRange::whole(&a), BufferRange::whole(&b), BufferRange::whole(&huge).uniform()];
    let e = run(&ctx, &upipe, &[Dispatch { bindings, ..ok() }]);
    assert!(matches!(e, Err(GpuError::TooLarge { .. })), "a uniform range past maxUniformBufferRange: {e:?}");
    let max = ctx.info().max_compute_workgroup_count[0];
    assert!(matches!(run(&ctx, &pipe, &[Dispatch { groups: [max + 1, 1, 1], ..ok() }]), Err(GpuError::TooLarge { .. })));
    assert!(matches!(Buffer::new(&ctx, 0, "empty"), Err(GpuError::Usage { .. })));
    assert!(matches!(ComputePipeline::new(&ctx, &[1, 2, 3, 4, 5], 2, 8, &[]), Err(GpuError::Usage { .. })));
    assert!(matches!(ComputePipeline::new(&ctx, &compile_main(), 2, 6, &[]), Err(GpuError::Usage { .. })));
    // Nothing invalid reached the driver.
    let msgs = ctx.take_validation_messages();
    assert!(msgs.is_empty(), "validation messages: {msgs:#?}");
}

#[test]
fn spirv_disk_cache_hits_and_survives_corruption() {
    let dir = TempDir::new("spvcache");
    let sc = ShaderCompiler::new(SOURCES, Some(dir.0.clone())).unwrap();
    let first = sc.compile("double.comp", &scale_define()).unwrap();
    let second = sc.compile("double.comp", &scale_define()).unwrap();
    eprintln!("shaderc compile {:.1} ms, cache hit {:.3} ms", first.compile_ms, second.compile_ms);
    assert!(!first.from_cache && second.from_cache);
    assert_eq!(first.spirv, second.spirv);
    assert_eq!(first.spirv[0], compile::SPIRV_MAGIC);

    // A different define is a different entry.
    let other = sc.compile("double.comp", &[("SCALE".into(), "3.0".into())]).unwrap();
    assert!(!other.from_cache);
    assert_ne!(other.spirv, first.spirv);

    // A file at an entry's name that the cache did not write (no entry header) is never
    // used, and never written over: the shader is compiled afresh each time.
    let file = dir.0.join(format!("{}.spv", sc.cache_key("double.comp", MAIN, &scale_define())));
    for junk in [vec![1u8, 2, 3], vec![0u8; 64]] {
        std::fs::write(&file, &junk).unwrap();
        let again = sc.compile("double.comp", &scale_define()).unwrap();
        assert!(!again.from_cache);
        assert_eq!(again.spirv, first.spirv);
        assert_eq!(std::fs::read(&file).unwrap(), junk, "a file that is not the cache's is left as it is");
    }
    std::fs::remove_file(&file).unwrap();
    assert!(!sc.compile("double.comp", &scale_define()).unwrap().from_cache);
    // A flipped bit in a valid entry, a truncated one, and another shader's valid entry filed
    // under this key: each is discarded, recompiled and rewritten, never used.
    let good = std::fs::read(&file).unwrap();
    let mut flipped = good.clone();
    let n = flipped.len();
    flipped[n - 8] ^= 1;
    let other_file = dir.0.join(format!("{}.spv", sc.cache_key("double.comp", MAIN, &[("SCALE".into(), "3.0".into())])));
    for bad in [flipped, good[..n - 4].to_vec(), std::fs::read(&other_file).unwrap()] {
        std::fs::write(&file, bad).unwrap();
        let again = sc.compile("double.comp", &scale_define()).unwrap();
        assert!(!again.from_cache);
        assert_eq!(again.spirv, first.spirv);
        assert_eq!(std::fs::read(&file).unwrap(), good, "the entry is rewritten");
    }
    assert!(sc.compile("double.comp", &scale_define()).unwrap().from_cache);
    // Only finished files remain (no temporaries).
    let names: Vec<String> = std::fs::read_dir(&dir.0).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    assert!(names.iter().all(|n| n.ends_with(".spv")), "{names:?}");
}

#[test]
fn compile_error_names_the_included_file_and_line() {
    let sc = ShaderCompiler::new(SOURCES, None).unwrap();
    match sc.compile("broken.comp", &[]) {
        Err(GpuError::Compile { file, line, message }) => {
            assert_eq!(file, "common/broken.glsl");
            assert_eq!(line, 3);
            assert!(message.contains("undefined_thing"), "{message}");
        }
        other => panic!("expected a compile error, got {other:?}"),
    }
    // A missing include and a missing entry are compile errors too, with a clear text.
    let e = sc.compile("nosuch.comp", &[]).unwrap_err().to_string();
    assert!(e.contains("nosuch.comp") && e.contains("double.comp"), "{e}");
    // Without the define SCALE is undeclared: the error is in the helper, line 2.
    match sc.compile("double.comp", &[]) {
        Err(GpuError::Compile { file, line, .. }) => {
            assert_eq!((file.as_str(), line), ("common/helper.glsl", 2))
        }
        other => panic!("expected a compile error, got {other:?}"),
    }
}

#[test]
fn f64_shader_when_supported() {
    let ctx = context(Validation::IfAvailable);
    if !ctx.info().supports_f64 {
        eprintln!("skipping: {} lacks shaderFloat64", ctx.info().name);
        return;
    }
    let sc = ShaderCompiler::new(SOURCES, None).unwrap();
    let pipe = ComputePipeline::new(&ctx, &sc.compile("f64.comp", &[]).unwrap().spirv, 1, 4, &[]).unwrap();
    let n = 257usize;
    let v: Vec<f64> = (0..n).map(|i| 1.0 / 3.0 + i as f64 * 1e-3).collect();
    let mut buf = Buffer::new(&ctx, (n * 8) as u64, "f64").unwrap();
    buf.write(&v).unwrap();
    let d = Dispatch { bindings: vec![BufferRange::whole(&buf)], push: (n as u32).to_le_bytes().to_vec(), groups: groups(n as u32) };
    run(&ctx, &pipe, &[d]).unwrap();
    let got: Vec<f64> = buf.read(n).unwrap();
    for (i, (&x, &g)) in v.iter().zip(&got).enumerate() {
        let want = x * x / 3.0;
        assert!((g - want).abs() <= want * 2.0 * f64::EPSILON, "element {i}: {g} vs {want}");
    }
    assert!(ctx.take_validation_messages().is_empty());
}

#[test]
fn validation_messenger_reports_errors() {
    let ctx = context(Validation::IfAvailable);
    if !ctx.validation_enabled() {
        eprintln!("skipping: VK_LAYER_KHRONOS_validation is not installed");
        return;
    }
    let dev = ctx.ash_device();
    // A zero-size buffer violates VUID-VkBufferCreateInfo-size-00912; lavapipe tolerates it.
    let info = ash::vk::BufferCreateInfo::default().size(0).usage(ash::vk::BufferUsageFlags::STORAGE_BUFFER);
    // SAFETY: the handle, if any, is destroyed right away.
    unsafe {
        if let Ok(b) = dev.create_buffer(&info, None) {
            dev.destroy_buffer(b, None);
        }
    }
    let msgs = ctx.take_validation_messages();
    assert!(msgs.iter().any(|m| m.contains("00912")), "{msgs:#?}");
    assert!(ctx.take_validation_messages().is_empty(), "take drains");
}

#[test]
fn raii_any_drop_order_without_leaks() {
    let ctx = context(Validation::IfAvailable);
    let sink = ctx.message_sink();
    let pipe = ComputePipeline::new(&ctx, &compile_main(), 2, 8, &[(0, LOCAL)]).unwrap();
    let mut a = Buffer::new(&ctx, 256, "a").unwrap();
    let b = Buffer::new(&ctx, 256, "b").unwrap();
    a.write(&[1.0f32; 64]).unwrap();
    let d = Dispatch { bindings: vec![BufferRange::whole(&a), BufferRange::whole(&b)], push: push(1.0, 64), groups: [1, 1, 1] };
    run(&ctx, &pipe, &[d]).unwrap();
    // Context first: buffers and pipeline keep the device alive and stay usable.
    drop(ctx);
    assert_eq!(b.read::<f32>(64).unwrap(), vec![3.0f32; 64]);
    drop(pipe);
    drop(a);
    drop(b);
    // The device and instance are gone now; leak reports would have arrived at vkDestroyDevice.
    if let Some(sink) = sink {
        let msgs = sink.lock().unwrap();
        assert!(msgs.is_empty(), "validation messages: {msgs:#?}");
    }
}

#[test]
fn pipeline_cache_file_round_trip() {
    let dir = TempDir::new("plcache");
    let path = dir.0.join("sub/pipelines.bin");
    let opts = ContextOptions { pipeline_cache: Some(path.clone()), ..Default::default() };
    {
        let ctx = context_with(opts.clone());
        let _p = ComputePipeline::new(&ctx, &compile_main(), 2, 8, &[(0, LOCAL)]).unwrap();
        ctx.save_pipeline_cache().unwrap();
    }
    let data = std::fs::read(&path).unwrap();
    assert!(data.len() >= 32, "header present");
    // A file that is no pipeline cache is ignored and left as it is (not the cache's to
    // replace); the context still works.
    std::fs::write(&path, vec![0xab; 100]).unwrap();
    {
        let ctx = context_with(opts.clone());
        let pipe = ComputePipeline::new(&ctx, &compile_main(), 2, 8, &[(0, LOCAL)]).unwrap();
        run_scale(&ctx, &pipe);
        ctx.save_pipeline_cache().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), vec![0xab; 100]);
    }
    // Valid file: loaded; another device's cache: ignored, then replaced by this device's.
    for bytes in [data.clone(), {
        let mut d = data.clone();
        d[16] ^= 0xff; // wrong pipelineCacheUUID
        d
    }] {
        std::fs::write(&path, bytes).unwrap();
        let ctx = context_with(opts.clone());
        let pipe = ComputePipeline::new(&ctx, &compile_main(), 2, 8, &[(0, LOCAL)]).unwrap();
        run_scale(&ctx, &pipe);
        ctx.save_pipeline_cache().unwrap();
        assert!(pipeline_cache_matches_device(&ctx, &std::fs::read(&path).unwrap()));
        // An unchanged cache is not written again (the atomic write would be a new inode).
        use std::os::unix::fs::MetadataExt;
        let inode = std::fs::metadata(&path).unwrap().ino();
        if std::fs::read(&path).unwrap() == unsafe { ctx.ash_device().get_pipeline_cache_data(ctx.pipeline_cache) }.unwrap() {
            ctx.save_pipeline_cache().unwrap();
            assert_eq!(std::fs::metadata(&path).unwrap().ino(), inode, "an unchanged pipeline cache was rewritten");
        }
    }
}

fn pipeline_cache_matches_device(ctx: &GpuContext, data: &[u8]) -> bool {
    let props = unsafe { ctx.ash_instance().get_physical_device_properties(ctx.physical_device()) };
    data.len() >= 32 && data[16..32] == props.pipeline_cache_uuid
}

/// Restores an environment variable when dropped (tests hold the env lock meanwhile).
struct EnvRestore(&'static str, Option<std::ffi::OsString>);
impl EnvRestore {
    fn set(key: &'static str, value: Option<&str>) -> EnvRestore {
        let old = std::env::var_os(key);
        match value {
            Some(v) => std::env::set_var(key, v),
            None => std::env::remove_var(key),
        }
        EnvRestore(key, old)
    }
}
impl Drop for EnvRestore {
    fn drop(&mut self) {
        match &self.1 {
            Some(v) => std::env::set_var(self.0, v),
            None => std::env::remove_var(self.0),
        }
    }
}

#[test]
fn no_driver_and_no_such_device_errors() {
    {
        let lock = vulkan_env_lock();
        let _a = EnvRestore::set("VK_DRIVER_FILES", Some("/nonexistent/icd.json"));
        let _b = EnvRestore::set("VK_ICD_FILENAMES", None);
        let r = GpuContext::new_with_env_lock(&ContextOptions::default(), &lock);
        let e = r.expect_err("no driver must fail");
        assert!(matches!(e, GpuError::NoDriver { .. }), "{e:?}");
        let text = e.to_string();
        for needle in ["mesa-vulkan-drivers", "--device cpu", "/nonexistent/icd.json"] {
            assert!(text.contains(needle), "{needle:?} missing in: {text}");
        }
    }
    let lock = vulkan_env_lock();
    let opts = ContextOptions { gpu: Some("nosuchdevice".into()), ..Default::default() };
    let lvp_index = match GpuContext::new_with_env_lock(&opts, &lock) {
        Err(GpuError::NoSuchDevice { wanted, available }) => {
            assert_eq!(wanted, "nosuchdevice");
            assert!(available.iter().any(|d| d.to_lowercase().contains("llvmpipe")), "{available:?}");
            assert!(available[0].starts_with("0: "), "{available:?}");
            let text = GpuError::NoSuchDevice { wanted, available: available.clone() }.to_string();
            assert!(text.contains("llvmpipe"), "{text}");
            available.iter().position(|d| d.contains("llvmpipe")).unwrap()
        }
        other => panic!("expected NoSuchDevice, got {other:?}"),
    };
    // Selecting by name substring (any case) and by index both work.
    drop(lock);
    for wanted in ["LLVMPIPE".to_string(), lvp_index.to_string()] {
        let ctx = context_with(ContextOptions { gpu: Some(wanted), ..Default::default() });
        assert!(ctx.info().is_cpu);
    }
}

#[test]
fn device_info_and_timings() {
    let t = Instant::now();
    let ctx = context(Validation::Off);
    let wall = t.elapsed().as_secs_f64() * 1e3;
    let i = ctx.info();
    eprintln!("instance+device creation {:.1} ms (wall {wall:.1} ms): {i:#?}", ctx.creation_ms());
    assert!(i.subgroup_size >= 1 && i.max_storage_buffer_range > 0);
    assert!(i.min_storage_buffer_offset_alignment.is_power_of_two());
    assert!(i.max_compute_workgroup_count[0] > 0 && i.max_push_constants_size >= 128);
    assert!(!i.driver.is_empty() && i.api_version.starts_with("1."));
    assert!(i.timestamps_supported && i.timestamp_period > 0.0);
}

#[test]
fn leaked_objects_are_reported_at_device_destruction() {
    // Shows that the RAII test above is meaningful: a leak does produce a message.
    let ctx = context(Validation::IfAvailable);
    let Some(sink) = ctx.message_sink() else {
        eprintln!("skipping: VK_LAYER_KHRONOS_validation is not installed");
        return;
    };
    let info = ash::vk::BufferCreateInfo::default().size(64).usage(ash::vk::BufferUsageFlags::STORAGE_BUFFER);
    // SAFETY: deliberately leaked; the driver reclaims it with the device.
    let _leak = unsafe { ctx.ash_device().create_buffer(&info, None) }.unwrap();
    drop(ctx);
    let msgs = sink.lock().unwrap();
    assert!(msgs.iter().any(|m| m.contains("VkBuffer") || m.contains("BUFFER")), "{msgs:#?}");
}

#[test]
fn lavapipe_only_driver_lists() {
    let _lock = vulkan_env_lock();
    let _b = EnvRestore::set("VK_ICD_FILENAMES", None);
    let cases = [
        (Some("/a/lvp_icd.json"), true),
        (Some("/usr/share/vulkan/icd.d/lvp_icd.x86_64.json:/b/lvp_icd.json"), true),
        (Some("/a/lvp_icd.json:/usr/share/vulkan/icd.d/intel_icd.x86_64.json"), false),
        (Some("/usr/share/vulkan/icd.d/radeon_icd.x86_64.json"), false),
        (Some(""), false),
        (None, false),
    ];
    for (files, want) in cases {
        let _a = EnvRestore::set("VK_DRIVER_FILES", files);
        assert_eq!(super::instance::lavapipe_only(), want, "VK_DRIVER_FILES={files:?}");
    }
}

/// The `.sob` files of a directory.
fn kept_binaries(dir: &std::path::Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> =
        std::fs::read_dir(dir).unwrap().flatten().map(|e| e.path()).filter(|p| p.extension().is_some_and(|x| x == "sob")).collect();
    v.sort();
    v
}

#[test]
fn shader_objects_compute_what_pipelines_compute_and_keep_their_binaries() {
    let dir = TempDir::new("sob");
    // The installed validation layer predates shader objects: these contexts run without it.
    let objects =
        || context_with(ContextOptions { validation: Validation::Never, shader_binaries: Some(dir.0.clone()), ..Default::default() });
    let ctx = objects();
    if !ctx.info().shader_objects {
        eprintln!("skipping: {} offers no VK_EXT_shader_object", ctx.info().name);
        return;
    }
    let spirv = compile_main();
    let make = |ctx: &GpuContext, local: u32| ComputePipeline::new(ctx, &spirv, 2, 8, &[(0, local)]).unwrap();
    let first = make(&ctx, LOCAL);
    assert!(!first.from_kept_binary());
    run_scale(&ctx, &first);
    assert_eq!(kept_binaries(&dir.0).len(), 1, "the binary is kept");

    // A later context (a later process) makes it from the kept binary: the same exact values.
    let ctx2 = objects();
    let again = make(&ctx2, LOCAL);
    assert!(again.from_kept_binary());
    run_scale(&ctx2, &again);
    // Other specialization constants are another shader: a binary of their own.
    assert!(!make(&ctx2, 32).from_kept_binary());
    assert_eq!(kept_binaries(&dir.0).len(), 2);

    // Damaged binaries (a flipped byte, a truncation) are dropped and made anew from SPIR-V.
    for damage in [|b: &mut Vec<u8>| *b.last_mut().unwrap() ^= 1, |b: &mut Vec<u8>| b.truncate(b.len() / 2)] {
        for p in kept_binaries(&dir.0) {
            let mut bytes = std::fs::read(&p).unwrap();
            damage(&mut bytes);
            std::fs::write(&p, bytes).unwrap();
        }
        let remade = make(&objects(), LOCAL);
        assert!(!remade.from_kept_binary(), "a damaged binary was used");
        run_scale(&ctx2, &make(&ctx2, LOCAL));
        assert!(make(&objects(), LOCAL).from_kept_binary(), "the remade binary serves the next context");
    }

    // Asked for (by the option or the environment), or with the validation layer on: compute
    // pipelines.
    let piped = context_with(ContextOptions { validation: Validation::Never, compute_pipelines: true, ..Default::default() });
    assert!(!piped.info().shader_objects);
    run_scale(&piped, &make(&piped, LOCAL));
    {
        let lock = vulkan_env_lock();
        let _env = EnvRestore::set("SHADELAB_COMPUTE_PIPELINES", Some("1"));
        let opts = ContextOptions { validation: Validation::Never, ..Default::default() };
        assert!(!GpuContext::new_with_env_lock(&opts, &lock).unwrap().info().shader_objects);
    }
    let validated = context(Validation::IfAvailable);
    assert!(!(validated.validation_enabled() && validated.info().shader_objects), "shader objects under a layer that predates them");
}
