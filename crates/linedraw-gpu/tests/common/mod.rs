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
