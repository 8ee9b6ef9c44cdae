//! The render passes' pipelines and bind group layouts.

/// Colour texture format: 8-bit unorm, blended in sRGB values like the CPU path.
pub(super) const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Depth texture format.
pub(super) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A bind group layout of a uniform at binding 0 and `storage` read-only storage buffers after
/// it, visible to both stages.
pub(super) fn layout(dev: &wgpu::Device, label: &str, storage: u32) -> wgpu::BindGroupLayout {
    let vf = wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT;
    let mut entries = vec![wgpu::BindGroupLayoutEntry {
        binding: 0,
        visibility: vf,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }];
    for b in 1..=storage {
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: b,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        });
    }
    dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &entries,
    })
}

/// Slope-scale factor of pass 1's depth bias when the options' is the default.
pub(super) const DEFAULT_SLOPE: f32 = linedraw_core::raster::DEFAULT_DEPTH_BIAS;

/// Pass 1's pipelines (depth only, and shaded) with the depth bias' slope-scale factor
/// `slope`, in pixels of the surface's own depth change as the CPU path's `depth_bias`.
pub(super) fn mesh_pipelines(
    dev: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    slope: f32,
) -> (wgpu::RenderPipeline, wgpu::RenderPipeline) {
    // Reversed depth: the bias pushes the mesh away, towards 0, so it is negative.
    let bias = wgpu::DepthBiasState {
        constant: 0,
        slope_scale: -slope,
        clamp: 0.0,
    };
    let targets = [Some(wgpu::ColorTargetState {
        format: COLOR_FORMAT,
        blend: None,
        write_mask: wgpu::ColorWrites::ALL,
    })];
    // The depth-only pipeline has no fragment stage: depth is all it writes.
    let make = |label: &str, shaded: bool| {
        dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Greater),
                stencil: Default::default(),
                bias,
            }),
            multisample: Default::default(),
            fragment: shaded.then(|| wgpu::FragmentState {
                module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &targets,
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    (make("mesh depth", false), make("mesh shaded", true))
}

/// Pass 2's pipelines: visible pieces (depth test ≥) and hidden pieces (<), each blended
/// over (index 0) and by per-channel minimum (index 1; see [`super::GpuRenderer::render`]).
pub(super) fn line_pipelines(
    dev: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
) -> ([wgpu::RenderPipeline; 2], [wgpu::RenderPipeline; 2]) {
    let pipeline =
        |label: &str, fs: &str, compare: wgpu::CompareFunction, blend: wgpu::BlendState| {
            let m = module;
            dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: m,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(false),
                    depth_compare: Some(compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: m,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: COLOR_FORMAT,
                        blend: Some(blend),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
    let (ge, less) = (
        wgpu::CompareFunction::GreaterEqual,
        wgpu::CompareFunction::Less,
    );
    let over = wgpu::BlendState::ALPHA_BLENDING;
    let min = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Min,
    };
    let min = wgpu::BlendState {
        color: min,
        alpha: min,
    };
    let lines_visible = [
        pipeline("lines visible", "fs_visible", ge, over),
        pipeline("lines visible (min)", "fs_visible", ge, min),
    ];
    let lines_hidden = [
        pipeline("lines hidden", "fs_hidden", less, over),
        pipeline("lines hidden (min)", "fs_hidden", less, min),
    ];
    (lines_visible, lines_hidden)
}
