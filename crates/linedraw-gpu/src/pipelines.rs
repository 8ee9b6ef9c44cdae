//! Compute-pipeline, buffer and bind-group helpers shared by the passes, and the workgroup
//! grid of a dispatch.

use crate::GpuContext;

/// Invocations per workgroup of the compute passes (the shaders' `@workgroup_size`).
pub const WORKGROUP_SIZE: u32 = 64;

/// Workgroup grid for `n` invocations: (x, y, invocations per row), x at most `max_x`.
pub(crate) fn grid(n: u32, max_x: u32) -> (u32, u32, u32) {
    let groups = n.div_ceil(WORKGROUP_SIZE);
    if groups <= max_x {
        (groups, 1, groups * WORKGROUP_SIZE)
    } else {
        (max_x, groups.div_ceil(max_x), max_x * WORKGROUP_SIZE)
    }
}

/// A compute pipeline of WGSL `src`'s entry point `entry`, its layout derived from the shader.
pub(crate) fn compute_pipeline(
    dev: &wgpu::Device,
    label: &str,
    src: &str,
    entry: &str,
) -> wgpu::ComputePipeline {
    let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    });
    dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: None,
        module: &module,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    })
}

/// A read-only storage buffer holding `data` (at least 16 bytes, so that an empty input still
/// binds).
pub(crate) fn input_buffer(ctx: &GpuContext, label: &str, data: &[u8]) -> wgpu::Buffer {
    let buf = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: (data.len() as u64).max(16),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    if !data.is_empty() {
        ctx.queue.write_buffer(&buf, 0, data);
    }
    buf
}

/// A uniform buffer of `size` bytes, written by `queue.write_buffer` before each view.
pub(crate) fn uniform_buffer(dev: &wgpu::Device, label: &str, size: u64) -> wgpu::Buffer {
    dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// A mappable buffer of `size` bytes that copies land in for a read-back.
pub(crate) fn staging_buffer(dev: &wgpu::Device, label: &str, size: u64) -> wgpu::Buffer {
    dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// A bind group of a pipeline's group 0 from buffers in binding order.
pub(crate) fn bind_buffers(
    dev: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    bufs: &[&wgpu::Buffer],
) -> wgpu::BindGroup {
    let entries: Vec<(u32, &wgpu::Buffer)> = bufs
        .iter()
        .enumerate()
        .map(|(i, &b)| (i as u32, b))
        .collect();
    bind_at(dev, label, layout, &entries)
}

/// A bind group with explicit binding numbers.
pub(crate) fn bind_at(
    dev: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    bufs: &[(u32, &wgpu::Buffer)],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = bufs
        .iter()
        .map(|&(binding, b)| wgpu::BindGroupEntry {
            binding,
            resource: b.as_entire_binding(),
        })
        .collect();
    dev.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_covers_every_invocation() {
        assert_eq!(grid(0, 65_535), (0, 1, 0));
        assert_eq!(grid(64, 65_535), (1, 1, 64));
        assert_eq!(grid(65, 65_535), (2, 1, 128));
        // 7 workgroups a row: 1000 invocations need 16 groups, 3 rows of 7 · 64.
        let (x, y, w) = grid(1000, 7);
        assert_eq!((x, y, w), (7, 3, 448));
        assert!(x * y * WORKGROUP_SIZE >= 1000);
        let n = 65_535 * 64 + 1;
        let (x, y, w) = grid(n, 65_535);
        assert_eq!((x, y, w), (65_535, 2, 65_535 * 64));
    }
}
