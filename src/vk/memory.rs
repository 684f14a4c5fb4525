//! Host-visible storage buffers, persistently mapped.
//!
//! Host-visible memory keeps the lab simple: the CPU writes the G-buffer straight into the
//! memory the shader reads and reads results back without staging copies. On lavapipe all
//! memory is host-visible anyway; on a discrete GPU this trades some bandwidth for simplicity.

use super::context::GpuContext;
use super::device::DeviceInner;
use super::error::{usage, GpuError, VkCall};
use ash::vk;
use bytemuck::Pod;
use std::sync::Arc;

pub struct Buffer {
    shared: Arc<DeviceInner>,
    buffer: vk::Buffer,
    memory: vk::DeviceMemory,
    mapped: *mut u8,
    size: u64,
    /// Memory without HOST_COHERENT needs explicit flush (after CPU writes) and invalidate
    /// (before CPU reads).
    coherent: bool,
    label: String,
    /// What backs the memory besides the driver's own allocation.
    host: Host,
}

// SAFETY: the mapping is plain memory owned by this Buffer; writes need `&mut self`, so Rust's
// aliasing rules cover CPU-side access. GPU access only happens inside `dispatch::run`, which
// borrows the buffer and blocks until the GPU is done.
unsafe impl Send for Buffer {}
unsafe impl Sync for Buffer {}

/// Host memory behind an imported buffer.
enum Host {
    /// The driver's own allocation.
    None,
    /// The caller's memory (`import_host`): never written through, never pooled, and it
    /// outlives the buffer.
    Borrowed,
    /// Memory the buffer owns (`import_owned`): unmapped after the device memory is freed
    /// (fields drop after `Drop::drop`).
    Owned(#[allow(dead_code)] crate::base::alloc::PageVec<u8>),
}

impl std::fmt::Debug for Buffer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Buffer").field("label", &self.label).field("size", &self.size).finish()
    }
}

/// Pick a host-visible type allowed by `type_bits`: coherent first (no flushes), then cached
/// (fast CPU readback), then device-local (fast GPU access).
fn choose_memory_type(props: &vk::PhysicalDeviceMemoryProperties, type_bits: u32) -> Option<u32> {
    let f = vk::MemoryPropertyFlags::HOST_VISIBLE;
    (0..props.memory_type_count)
        .filter(|&i| type_bits & (1 << i) != 0)
        .filter(|&i| props.memory_types[i as usize].property_flags.contains(f))
        .max_by_key(|&i| {
            let fl = props.memory_types[i as usize].property_flags;
            (
                fl.contains(vk::MemoryPropertyFlags::HOST_COHERENT),
                fl.contains(vk::MemoryPropertyFlags::HOST_CACHED),
                fl.contains(vk::MemoryPropertyFlags::DEVICE_LOCAL),
                std::cmp::Reverse(i), // among equals, the first (Vulkan orders types by preference)
            )
        })
}

impl Buffer {
    /// A storage buffer of `size_bytes` (> 0) in host-visible memory; its contents are
    /// undefined until written. `label` names it in validation messages and errors.
    pub fn new(ctx: &GpuContext, size_bytes: u64, label: &str) -> Result<Buffer, GpuError> {
        if size_bytes == 0 {
            return Err(usage(format!("buffer '{label}' has size 0 (Vulkan forbids empty buffers)")));
        }
        let shared = ctx.shared.clone();
        if shared.max_memory_allocation_size > 0 && size_bytes > shared.max_memory_allocation_size {
            return Err(GpuError::TooLarge {
                what: format!("buffer '{label}'"),
                size: size_bytes,
                limit: shared.max_memory_allocation_size,
            });
        }
        let dev = &shared.device;
        // Any buffer may be bound as a uniform buffer too (the shading pass's light values).
        let usage = vk::BufferUsageFlags::STORAGE_BUFFER
            | vk::BufferUsageFlags::UNIFORM_BUFFER
            | vk::BufferUsageFlags::TRANSFER_SRC
            | vk::BufferUsageFlags::TRANSFER_DST
            | address_usage(&shared);
        let info = vk::BufferCreateInfo::default().size(size_bytes).usage(usage).sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: valid device and create info. Each later failure destroys what exists.
        let buffer = unsafe { dev.create_buffer(&info, None) }.map_err(|r| out_of_memory(r, "vkCreateBuffer", label, size_bytes))?;
        let req = unsafe { dev.get_buffer_memory_requirements(buffer) };
        let Some(type_index) = choose_memory_type(&shared.memory_properties, req.memory_type_bits) else {
            unsafe { dev.destroy_buffer(buffer, None) };
            return Err(GpuError::MissingFeature {
                feature: "host-visible memory for storage buffers".into(),
                device: ctx.info().name.clone(),
            });
        };
        let mut flags = address_flags();
        let alloc =
            with_address(&shared, vk::MemoryAllocateInfo::default().allocation_size(req.size).memory_type_index(type_index), &mut flags);
        // SAFETY: a valid allocate info for this buffer's requirements.
        let (memory, mapped, coherent) = unsafe { bind_new_memory(&shared, buffer, &alloc, type_index, label, false) }?;
        Ok(Buffer { shared, buffer, memory, mapped, size: size_bytes, coherent, label: label.to_string(), host: Host::None })
    }

    /// A read-only storage buffer over `bytes` themselves (VK_EXT_external_memory_host): no
    /// allocation, no copy, no page faults. None where the device cannot import or `bytes` is
    /// not aligned to its import granularity (start and length).
    ///
    /// # Safety
    /// `bytes` must stay alive and unchanged until the buffer is dropped, and the device must
    /// only read it (the caller binds it to a `readonly` shader buffer).
    pub unsafe fn import_host(ctx: &GpuContext, bytes: &[u8], used: u64, label: &str) -> Result<Option<Buffer>, GpuError> {
        unsafe { Self::import(ctx, bytes, used, label, true) }
    }

    /// A storage buffer of `used` bytes over memory it owns from now on (a page-aligned
    /// `PageVec`, e.g. prefaulted beside the device's start-up); `Err(mem)` hands the memory
    /// back where the device cannot import it.
    pub fn import_owned(
        ctx: &GpuContext,
        mem: crate::base::alloc::PageVec<u8>,
        used: u64,
        label: &str,
    ) -> Result<Result<Buffer, crate::base::alloc::PageVec<u8>>, GpuError> {
        // SAFETY: the buffer keeps `mem` alive until after its memory is freed, and nothing
        // else can reach `mem` any more.
        match unsafe { Self::import(ctx, mem.page_bytes(), used, label, false) }? {
            Some(mut b) => {
                b.host = Host::Owned(mem);
                Ok(Ok(b))
            }
            None => Ok(Err(mem)),
        }
    }

    /// # Safety
    /// As `import_host`; with `read_only` false the caller also gives up every other access.
    unsafe fn import(ctx: &GpuContext, bytes: &[u8], used: u64, label: &str, read_only: bool) -> Result<Option<Buffer>, GpuError> {
        let shared = ctx.shared.clone();
        let align = ctx.info().host_import_alignment;
        let Some(ext) = shared.host_memory.as_ref() else { return Ok(None) };
        let (ptr, size) = (bytes.as_ptr(), bytes.len() as u64);
        if align == 0 || used == 0 || used > size || !(ptr as u64).is_multiple_of(align) || !size.is_multiple_of(align) {
            return Ok(None);
        }
        let dev = &shared.device;
        let handle = vk::ExternalMemoryHandleTypeFlags::HOST_ALLOCATION_EXT;
        let mut props = vk::MemoryHostPointerPropertiesEXT::default();
        // SAFETY: the pointer is aligned host memory of `size` bytes (checked above).
        unsafe { (ext.fp().get_memory_host_pointer_properties_ext)(ext.device(), handle, ptr.cast(), &mut props) }
            .result()
            .vk("vkGetMemoryHostPointerPropertiesEXT")?;
        let mut external = vk::ExternalMemoryBufferCreateInfo::default().handle_types(handle);
        let info = vk::BufferCreateInfo::default()
            .size(used)
            .usage(
                vk::BufferUsageFlags::STORAGE_BUFFER
                    | vk::BufferUsageFlags::TRANSFER_SRC
                    | vk::BufferUsageFlags::TRANSFER_DST
                    | address_usage(&shared),
            )
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .push_next(&mut external);
        let buffer = unsafe { dev.create_buffer(&info, None) }.map_err(|r| out_of_memory(r, "vkCreateBuffer", label, used))?;
        let req = unsafe { dev.get_buffer_memory_requirements(buffer) };
        let Some(type_index) = choose_memory_type(&shared.memory_properties, req.memory_type_bits & props.memory_type_bits) else {
            unsafe { dev.destroy_buffer(buffer, None) };
            return Ok(None);
        };
        let mut import = vk::ImportMemoryHostPointerInfoEXT::default().handle_type(handle).host_pointer(ptr as *mut std::ffi::c_void);
        let mut flags = address_flags();
        let alloc = vk::MemoryAllocateInfo::default().allocation_size(size).memory_type_index(type_index).push_next(&mut import);
        let alloc = with_address(&shared, alloc, &mut flags);
        // Mapped like any buffer, so that flushes and reads follow the usual rules.
        // SAFETY: the import info names aligned host memory of `size` bytes (checked above).
        let (memory, mapped, coherent) = unsafe { bind_new_memory(&shared, buffer, &alloc, type_index, label, true) }?;
        Ok(Some(Buffer {
            shared,
            buffer,
            memory,
            mapped,
            size: used,
            coherent,
            label: label.to_string(),
            host: if read_only { Host::Borrowed } else { Host::None },
        }))
    }

    /// The buffer's device address, where the device has bufferDeviceAddress
    /// (DeviceInfo::buffer_device_address).
    pub fn device_address(&self) -> Option<u64> {
        if !self.shared.buffer_device_address {
            return None;
        }
        let info = vk::BufferDeviceAddressInfo::default().buffer(self.buffer);
        // SAFETY: a live buffer created with SHADER_DEVICE_ADDRESS usage on a device with the
        // feature enabled.
        Some(unsafe { self.shared.device.get_buffer_device_address(&info) })
    }

    /// Backed by the caller's host memory (`import_host`).
    pub fn is_imported(&self) -> bool {
        matches!(self.host, Host::Borrowed)
    }

    pub fn size(&self) -> u64 {
        self.size
    }
    pub fn handle(&self) -> vk::Buffer {
        self.buffer
    }
    pub fn label(&self) -> &str {
        &self.label
    }

    pub(crate) fn same_device(&self, shared: &Arc<DeviceInner>) -> bool {
        Arc::ptr_eq(&self.shared, shared)
    }

    fn check_writable(&self, op: &str) -> Result<(), GpuError> {
        if self.is_imported() {
            return Err(usage(format!("{op} of buffer '{}', which is imported host memory (read-only)", self.label)));
        }
        Ok(())
    }

    fn check_range(&self, offset: u64, len: u64, op: &str) -> Result<(), GpuError> {
        match offset.checked_add(len) {
            Some(end) if end <= self.size => Ok(()),
            _ => Err(usage(format!("{op} of {len} bytes at offset {offset} overruns buffer '{}' of {} bytes", self.label, self.size))),
        }
    }

    /// Flush or invalidate `[offset, offset+len)` rounded out to nonCoherentAtomSize.
    fn sync_range(&self, offset: u64, len: u64, flush: bool) -> Result<(), GpuError> {
        if self.coherent || len == 0 {
            return Ok(());
        }
        let atom = self.shared.non_coherent_atom_size;
        let start = offset / atom * atom;
        let end = (offset + len).div_ceil(atom) * atom;
        // Rounded up past the allocation end is not allowed: use WHOLE_SIZE there.
        let size = if end >= self.size { vk::WHOLE_SIZE } else { end - start };
        let range = vk::MappedMemoryRange::default().memory(self.memory).offset(start).size(size);
        // SAFETY: memory is mapped for its whole size.
        unsafe {
            if flush {
                self.shared.device.flush_mapped_memory_ranges(&[range]).vk("vkFlushMappedMemoryRanges")
            } else {
                self.shared.device.invalidate_mapped_memory_ranges(&[range]).vk("vkInvalidateMappedMemoryRanges")
            }
        }
    }

    pub fn write_bytes(&mut self, offset: u64, bytes: &[u8]) -> Result<(), GpuError> {
        self.check_writable("write")?;
        self.check_range(offset, bytes.len() as u64, "write")?;
        // SAFETY: range checked; the mapping is valid for `size` bytes and not aliased (&mut).
        unsafe { std::ptr::copy_nonoverlapping(bytes.as_ptr(), self.mapped.add(offset as usize), bytes.len()) };
        self.sync_range(offset, bytes.len() as u64, true)
    }

    /// Fills the whole buffer in place as `[T]` (its size a multiple of `T`'s): no staging
    /// copy, the producer writes straight into the mapping.
    pub fn fill_with<T: Pod>(&mut self, fill: impl FnOnce(&mut [T])) -> Result<(), GpuError> {
        self.check_writable("fill")?;
        // SAFETY: the mapping is valid for `size` bytes and not aliased (&mut self).
        let bytes = unsafe { std::slice::from_raw_parts_mut(self.mapped, self.size as usize) };
        let items: &mut [T] =
            bytemuck::try_cast_slice_mut(bytes).map_err(|e| usage(format!("buffer '{}' cannot be viewed as items: {e:?}", self.label)))?;
        fill(items);
        self.sync_range(0, self.size, true)
    }

    /// Reads the whole buffer in place as `[T]`.
    pub fn with_contents<T: Pod, R>(&self, f: impl FnOnce(&[T]) -> R) -> Result<R, GpuError> {
        self.sync_range(0, self.size, false)?;
        // SAFETY: the mapping is valid for `size` bytes; the GPU is idle on this buffer.
        let bytes = unsafe { std::slice::from_raw_parts(self.mapped as *const u8, self.size as usize) };
        let items: &[T] =
            bytemuck::try_cast_slice(bytes).map_err(|e| usage(format!("buffer '{}' cannot be viewed as items: {e:?}", self.label)))?;
        Ok(f(items))
    }

    /// Writes `data` at byte 0.
    pub fn write<T: Pod>(&mut self, data: &[T]) -> Result<(), GpuError> {
        self.write_bytes(0, bytemuck::cast_slice(data))
    }

    /// Writes `data` at byte `offset`.
    pub fn write_at<T: Pod>(&mut self, offset: u64, data: &[T]) -> Result<(), GpuError> {
        self.write_bytes(offset, bytemuck::cast_slice(data))
    }

    /// Copies `out.len()` elements starting at byte `offset` into `out`.
    pub fn read_into<T: Pod>(&self, offset: u64, out: &mut [T]) -> Result<(), GpuError> {
        let bytes: &mut [u8] = bytemuck::cast_slice_mut(out);
        self.check_range(offset, bytes.len() as u64, "read")?;
        self.sync_range(offset, bytes.len() as u64, false)?;
        // SAFETY: range checked; the GPU is not running on this buffer (see Send/Sync note).
        unsafe { std::ptr::copy_nonoverlapping(self.mapped.add(offset as usize), bytes.as_mut_ptr(), bytes.len()) };
        Ok(())
    }

    /// `count` elements from byte 0.
    pub fn read<T: Pod>(&self, count: usize) -> Result<Vec<T>, GpuError> {
        self.read_at(0, count)
    }

    /// `count` elements from byte `offset` (no alignment requirement: the data is copied).
    pub fn read_at<T: Pod>(&self, offset: u64, count: usize) -> Result<Vec<T>, GpuError> {
        let mut v = vec![T::zeroed(); count];
        self.read_into(offset, &mut v)?;
        Ok(v)
    }
}

/// SHADER_DEVICE_ADDRESS where the device has bufferDeviceAddress (every buffer is made
/// addressable there).
fn address_usage(shared: &DeviceInner) -> vk::BufferUsageFlags {
    if shared.buffer_device_address {
        vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS
    } else {
        vk::BufferUsageFlags::empty()
    }
}

fn address_flags() -> vk::MemoryAllocateFlagsInfo<'static> {
    vk::MemoryAllocateFlagsInfo::default().flags(vk::MemoryAllocateFlags::DEVICE_ADDRESS)
}

/// `alloc` with the DEVICE_ADDRESS allocate flag chained where buffers are addressable.
fn with_address<'a>(
    shared: &DeviceInner,
    alloc: vk::MemoryAllocateInfo<'a>,
    flags: &'a mut vk::MemoryAllocateFlagsInfo<'static>,
) -> vk::MemoryAllocateInfo<'a> {
    if shared.buffer_device_address {
        alloc.push_next(flags)
    } else {
        alloc
    }
}

/// Allocates `alloc`'s memory, binds `buffer` to it and maps it whole: (memory, mapping,
/// coherent). On failure everything, `buffer` included, is destroyed; `import`: the memory
/// imports host memory (said in the error).
///
/// # Safety
/// `buffer` is a fresh buffer of `shared`'s device and `alloc` valid for it.
/// A failed call as the error a user can act on: out of (host or device) memory, or a failed
/// mapping, names the buffer and its size; other results stay Vulkan errors.
fn out_of_memory(result: vk::Result, call: &'static str, label: &str, bytes: u64) -> GpuError {
    match result {
        vk::Result::ERROR_OUT_OF_HOST_MEMORY | vk::Result::ERROR_OUT_OF_DEVICE_MEMORY | vk::Result::ERROR_MEMORY_MAP_FAILED => {
            GpuError::OutOfHostMemory { what: format!("the device buffer '{label}'"), bytes: usize::try_from(bytes).unwrap_or(usize::MAX) }
        }
        _ => GpuError::Vulkan { call, result },
    }
}

unsafe fn bind_new_memory(
    shared: &DeviceInner,
    buffer: vk::Buffer,
    alloc: &vk::MemoryAllocateInfo,
    type_index: u32,
    label: &str,
    import: bool,
) -> Result<(vk::DeviceMemory, *mut u8, bool), GpuError> {
    let dev = &shared.device;
    let memory = match unsafe { dev.allocate_memory(alloc, None) } {
        Ok(m) => m,
        Err(result) => {
            unsafe { dev.destroy_buffer(buffer, None) };
            let call = if import { "vkAllocateMemory (host pointer import)" } else { "vkAllocateMemory" };
            return Err(out_of_memory(result, call, label, alloc.allocation_size));
        }
    };
    let mapped = unsafe {
        dev.bind_buffer_memory(buffer, memory, 0).and_then(|_| dev.map_memory(memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty()))
    };
    // A null mapping is memory the driver could not map (seen under an address-space limit):
    // viewed as items it read as a misalignment.
    let mapped = match mapped.and_then(|p| if p.is_null() { Err(vk::Result::ERROR_MEMORY_MAP_FAILED) } else { Ok(p) }) {
        Ok(p) => p as *mut u8,
        Err(result) => {
            unsafe {
                dev.destroy_buffer(buffer, None);
                dev.free_memory(memory, None);
            }
            return Err(out_of_memory(result, "vkBindBufferMemory/vkMapMemory", label, alloc.allocation_size));
        }
    };
    let coherent =
        shared.memory_properties.memory_types[type_index as usize].property_flags.contains(vk::MemoryPropertyFlags::HOST_COHERENT);
    shared.set_name(buffer, label);
    shared.set_name(memory, label);
    Ok((memory, mapped, coherent))
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // A wait that ran out: the shader may still read or write this memory (timeout.rs).
        if super::timeout::is_abandoned() {
            return;
        }
        // SAFETY: dispatch::run waits for its fence before returning, so the GPU is done with
        // this buffer; the device is alive because we hold an Arc to it.
        unsafe {
            self.shared.device.destroy_buffer(self.buffer, None);
            self.shared.device.free_memory(self.memory, None); // implicitly unmaps
        }
    }
}
