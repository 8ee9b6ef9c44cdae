//! Shared by the GPU tests.

use linedraw_gpu::GpuContext;

/// The GPU context, or None (after saying so) where no adapter exists: the tests then pass
/// without checking anything.
pub fn context() -> Option<GpuContext> {
    match GpuContext::new() {
        Ok(c) => {
            eprintln!(
                "adapter: {} ({:?})",
                c.adapter_info.name, c.adapter_info.backend
            );
            Some(c)
        }
        Err(e) => {
            eprintln!("skipping: no GPU adapter ({e})");
            None
        }
    }
}

/// [`context`] where the GPU is expected to give the CPU's bits: on wgpu's primary backends
/// (Vulkan, Metal, DX12). Where the adapter is the OpenGL fallback (Mesa's llvmpipe GL when
/// lavapipe is not installed), whose results differ from the CPU's in the last bits, None
/// (after saying so).
#[allow(dead_code)] // not every test binary holds the GPU to the CPU's bits
pub fn exact_context() -> Option<GpuContext> {
    let c = context()?;
    if c.adapter_info.backend == wgpu::Backend::Gl {
        eprintln!("skipping: the OpenGL backend's results differ from the CPU's in the last bits");
        return None;
    }
    Some(c)
}
