//! Colour-mapped scalar grids: [`HeatmapRenderer`].
//!
//! The grid goes to the GPU as an `R32Float` texture (read with `textureLoad`, so
//! no float-filtering feature is needed) and the colormap as a 256-texel sRGB
//! texture. One quad covers the data extent, half a cell beyond the outer cell
//! centres; the fragment shader interpolates the four neighbouring values
//! bilinearly, normalizes, and looks up the colour in linear light. Non-finite
//! values are transparent.

use wgpu::util::DeviceExt as _;

use crate::render::Colormap;
use crate::render::gpu::{
    PipelineSpec, TargetFormat, linear_sampler, lut_texture, render_pipeline, sampler_entry,
    shader_module, texture_entry, uniform_entry,
};

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct HeatmapUniform {
    viewport_px: [f32; 2],
    value_map: [f32; 2],
    rect_px: [f32; 4],
}

/// One heatmap for one frame, in physical pixels relative to the viewport.
#[derive(Clone, Debug)]
pub struct HeatmapDrawData {
    pub nx: u32,
    pub ny: u32,
    pub values: Vec<f32>,
    /// `[x0, y0_top, x1, y1_bottom]`, the outer edges of the cells.
    pub rect_px: [f32; 4],
    pub value_range: (f32, f32),
    pub colormap: Colormap,
}

pub struct HeatmapRenderer {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
}

pub struct PreparedHeatmap {
    bind_group: wgpu::BindGroup,
}

impl HeatmapRenderer {
    pub fn new(device: &wgpu::Device, target: &TargetFormat) -> Self {
        let shader = shader_module(
            device,
            "heatmap",
            include_str!("../../shaders/heatmap.wgsl"),
        );
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("heatmap"),
            entries: &[
                uniform_entry(0),
                texture_entry(1, false),
                texture_entry(2, true),
                sampler_entry(3),
            ],
        });
        let pipeline = render_pipeline(
            device,
            target,
            PipelineSpec {
                label: "heatmap",
                shader: &shader,
                bind_group: &layout,
                vertices: None,
                topology: wgpu::PrimitiveTopology::TriangleStrip,
                depth_test: false,
            },
        );
        Self {
            pipeline,
            layout,
            sampler: linear_sampler(device),
        }
    }

    /// `None` when the grid is empty or its size does not match `nx·ny`.
    pub fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        data: &HeatmapDrawData,
        viewport_px: [f32; 2],
    ) -> Option<PreparedHeatmap> {
        let n = (data.nx as usize).checked_mul(data.ny as usize)?;
        let max = device.limits().max_texture_dimension_2d;
        if n == 0 || data.values.len() != n || data.nx > max || data.ny > max {
            return None;
        }
        let values = device.create_texture_with_data(
            queue,
            &wgpu::TextureDescriptor {
                label: Some("heatmap values"),
                size: wgpu::Extent3d {
                    width: data.nx,
                    height: data.ny,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::R32Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            bytemuck::cast_slice(&data.values),
        );
        let (lo, hi) = data.value_range;
        let inv = if (hi - lo).abs() > f32::MIN_POSITIVE {
            1.0 / (hi - lo)
        } else {
            0.0
        };
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("heatmap uniform"),
            contents: bytemuck::bytes_of(&HeatmapUniform {
                viewport_px,
                value_map: [lo, inv],
                rect_px: data.rect_px,
            }),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let lut = lut_texture(device, queue, data.colormap);
        let values_view = values.create_view(&wgpu::TextureViewDescriptor::default());
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("heatmap"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&values_view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(&lut),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
            ],
        });
        Some(PreparedHeatmap { bind_group })
    }

    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, prepared: &PreparedHeatmap) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &prepared.bind_group, &[]);
        pass.draw(0..4, 0..1);
    }
}
