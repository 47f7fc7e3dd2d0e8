//! What all pipelines share: the target they render into, blending, and the small
//! "viewport in pixels" uniform of the 2D pipelines.

use wgpu::util::DeviceExt as _;

/// The render pass the pipelines draw into. It must match the pass exactly, which
/// is why the host (headless or the explorer) states it once when it calls
/// [`crate::render::install`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TargetFormat {
    /// Colour format; use an `*Srgb` format so that shaders work in linear light.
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
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    })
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
