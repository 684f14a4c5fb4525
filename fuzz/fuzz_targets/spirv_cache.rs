//! SPIR-V cache entries: any file content is either the module filed under its key or
//! rejected, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Some(words) = shadelab::vk::compile::decode_entry("fuzz-key", data) {
        assert_eq!(words[0], shadelab::vk::compile::SPIRV_MAGIC);
    }
});
