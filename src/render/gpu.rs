//! What all pipelines share: the target they render into, blending, the pipeline
//! construction itself ([`PipelineSpec`]: a renderer says only what differs), the
//! bind-group entries, and the small "viewport in pixels" uniform and instanced
//! quads of the 2D pipelines.

use wgpu::util::DeviceExt as _;

/// The render pass the pipelines draw into. It must match the pass exactly, which
/// is why the host (headless or the explorer) states it once when it calls
/// [`crate::render::install`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TargetFormat {
    /// Colour format. Either kind works for the wgpu layers (they encode sRGB
    /// themselves where the target does not); egui wants a non-sRGB one.
    pub color: wgpu::TextureFormat,
    /// Depth attachment of the pass. The 3D surface needs one to hide its back
    /// parts; without it the surface is drawn without depth test.
    pub depth: Option<wgpu::TextureFormat>,
    /// MSAA sample count of the pass (1 = off).
    pub sample_count: u32,
}

/// Depth format the headless renderer uses and the explorer should use.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

impl TargetFormat {
    pub(crate) fn depth_state(&self, test: bool) -> Option<wgpu::DepthStencilState> {
        self.depth.map(|format| wgpu::DepthStencilState {
            format,
            depth_write_enabled: Some(test),
            depth_compare: Some(if test {
                wgpu::CompareFunction::Less
            } else {
                wgpu::CompareFunction::Always
            }),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        })
    }

    /// The fragment shaders' override constants: `SRGB_ENCODE` = 1 when the target
    /// does not encode sRGB itself.
    pub(crate) fn compilation_options(&self) -> wgpu::PipelineCompilationOptions<'static> {
        const ENCODE: [(&str, f64); 1] = [("SRGB_ENCODE", 1.0)];
        const LINEAR: [(&str, f64); 1] = [("SRGB_ENCODE", 0.0)];
        wgpu::PipelineCompilationOptions {
            constants: if self.color.is_srgb() {
                &LINEAR
            } else {
                &ENCODE
            },
            ..Default::default()
        }
    }

    pub(crate) fn multisample(&self) -> wgpu::MultisampleState {
        wgpu::MultisampleState {
            count: self.sample_count.max(1),
            mask: !0,
            alpha_to_coverage_enabled: false,
        }
    }

    pub(crate) fn color_target(&self) -> [Option<wgpu::ColorTargetState>; 1] {
        [Some(wgpu::ColorTargetState {
            format: self.color,
            // Shaders output premultiplied alpha.
            blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
            write_mask: wgpu::ColorWrites::ALL,
        })]
    }
}

/// Uniform of the line and marker pipelines.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct ViewportUniform {
    pub viewport_px: [f32; 2],
    pub _pad: [f32; 2],
}

pub(crate) fn viewport_layout(device: &wgpu::Device, label: &str) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &[uniform_entry(0)],
    })
}

/// A uniform buffer at `binding`, seen by both stages.
pub(crate) fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A 2D float texture at `binding`, read by the fragment stage.
pub(crate) fn texture_entry(binding: u32, filterable: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

/// A filtering sampler at `binding`, for the fragment stage.
pub(crate) fn sampler_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        count: None,
    }
}

/// How every fragment shader writes its output (`encode_output`, with the
/// `SRGB_ENCODE` override of [`TargetFormat::compilation_options`]). WGSL has no
/// include, so [`shader_module`] appends it to each pipeline's own file.
pub(crate) const OUTPUT_WGSL: &str = include_str!("../../shaders/shared/output.wgsl");

/// A pipeline's shader: its own WGSL file (first, so that the line numbers of a
/// compile error are the file's) followed by [`OUTPUT_WGSL`].
pub(crate) fn shader_module(device: &wgpu::Device, label: &str, wgsl: &str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(format!("{wgsl}\n{OUTPUT_WGSL}").into()),
    })
}

/// What one renderer's pipeline says of itself. The rest is common to all of them:
/// entry points `vs_main` and `fs_main`, one bind group (index 0), and the target's
/// colour format, blending, sRGB override and multisampling ([`TargetFormat`]).
pub(crate) struct PipelineSpec<'a> {
    pub label: &'a str,
    pub shader: &'a wgpu::ShaderModule,
    pub bind_group: &'a wgpu::BindGroupLayout,
    /// The one vertex buffer, or `None` where the vertex shader makes its vertices
    /// from their index.
    pub vertices: Option<wgpu::VertexBufferLayout<'a>>,
    pub topology: wgpu::PrimitiveTopology,
    /// Depth-tested and written (the 3D surface), or drawn over what is there.
    pub depth_test: bool,
}

pub(crate) fn render_pipeline(
    device: &wgpu::Device,
    target: &TargetFormat,
    spec: PipelineSpec<'_>,
) -> wgpu::RenderPipeline {
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(spec.label),
        bind_group_layouts: &[Some(spec.bind_group)],
        immediate_size: 0,
    });
    let buffers = [spec.vertices];
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(spec.label),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: spec.shader,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: if buffers[0].is_some() { &buffers } else { &[] },
        },
        primitive: wgpu::PrimitiveState {
            topology: spec.topology,
            ..Default::default()
        },
        depth_stencil: target.depth_state(spec.depth_test),
        multisample: target.multisample(),
        fragment: Some(wgpu::FragmentState {
            module: spec.shader,
            entry_point: Some("fs_main"),
            compilation_options: target.compilation_options(),
            targets: &target.color_target(),
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// One frame's instances of a renderer that draws a quad (a four-vertex strip) per
/// instance, with the viewport uniform: the lines and the markers.
pub struct PreparedQuads {
    instances: Option<wgpu::Buffer>,
    count: u32,
    bind_group: wgpu::BindGroup,
}

impl PreparedQuads {
    pub(crate) fn new<T: bytemuck::Pod>(
        device: &wgpu::Device,
        label: &str,
        instances: &[T],
        layout: &wgpu::BindGroupLayout,
        viewport_px: [f32; 2],
    ) -> Self {
        let buffer = (!instances.is_empty()).then(|| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(instances),
                usage: wgpu::BufferUsages::VERTEX,
            })
        });
        Self {
            instances: buffer,
            count: instances.len() as u32,
            bind_group: viewport_bind_group(device, layout, viewport_px),
        }
    }

    /// Nothing for no instances.
    pub(crate) fn draw(&self, pass: &mut wgpu::RenderPass<'_>, pipeline: &wgpu::RenderPipeline) {
        let Some(buf) = &self.instances else {
            return;
        };
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, buf.slice(..));
        pass.draw(0..4, 0..self.count);
    }
}

pub(crate) fn viewport_bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    viewport_px: [f32; 2],
) -> wgpu::BindGroup {
    let buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("viewport uniform"),
        contents: bytemuck::bytes_of(&ViewportUniform {
            viewport_px,
            _pad: [0.0; 2],
        }),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("viewport bind group"),
        layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: buf.as_entire_binding(),
        }],
    })
}

/// A 256×1 sRGB lookup texture of a colormap with its linear sampler.
pub(crate) fn lut_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    colormap: crate::render::Colormap,
) -> wgpu::TextureView {
    let texels = colormap.lut(256);
    let tex = device.create_texture_with_data(
        queue,
        &wgpu::TextureDescriptor {
            label: Some("colormap lut"),
            size: wgpu::Extent3d {
                width: 256,
                height: 1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        bytemuck::cast_slice(&texels),
    );
    tex.create_view(&wgpu::TextureViewDescriptor::default())
}

pub(crate) fn linear_sampler(device: &wgpu::Device) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("lut sampler"),
        address_mode_u: wgpu::AddressMode::ClampToEdge,
        address_mode_v: wgpu::AddressMode::ClampToEdge,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    })
}
