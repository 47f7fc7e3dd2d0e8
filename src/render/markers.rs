//! Point markers and arrowheads as signed-distance fields: [`MarkerRenderer`].
//!
//! Each marker is one instanced quad around its centre; the fragment shader
//! evaluates the distance to the shape outline (cross, circle, square, diamond,
//! triangle), rotated so that `+y` of the shape points along the instance's
//! rotation, and turns distance into coverage with a one-pixel ramp. Filled shapes
//! use `0.5 − d`, outlines `stroke/2 + 0.5 − |d|`. Arrowheads are filled triangles
//! whose rotation is the direction of travel along a curve.

use wgpu::util::DeviceExt as _;

use crate::render::data::MarkerShape;
use crate::render::gpu::{TargetFormat, viewport_bind_group, viewport_layout};

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MarkerInstance {
    pub center: [f32; 2],
    /// radius px, rotation rad, shape id, stroke px (0 = filled)
    pub params: [f32; 4],
    /// Linear, premultiplied.
    pub color: [f32; 4],
}

impl MarkerInstance {
    pub fn new(
        center: [f32; 2],
        radius: f32,
        rotation: f32,
        shape: u32,
        stroke: f32,
        color: [f32; 4],
    ) -> Self {
        Self {
            center,
            params: [radius, rotation, shape as f32, stroke],
            color,
        }
    }
}

/// Shader id of a shape.
pub fn shape_id(shape: MarkerShape) -> u32 {
    match shape {
        MarkerShape::Cross => 0,
        MarkerShape::Circle => 1,
        MarkerShape::Square => 2,
        MarkerShape::Diamond => 3,
        MarkerShape::Triangle => 4,
    }
}

#[derive(Clone, Debug, Default)]
pub struct MarkerDrawData {
    pub markers: Vec<MarkerInstance>,
}

pub struct MarkerRenderer {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
}

pub struct PreparedMarkers {
    instances: Option<wgpu::Buffer>,
    count: u32,
    bind_group: wgpu::BindGroup,
}

impl MarkerRenderer {
    pub fn new(device: &wgpu::Device, target: &TargetFormat) -> Self {
        let shader = device.create_shader_module(wgpu::include_wgsl!("../../shaders/markers.wgsl"));
        let layout = viewport_layout(device, "markers globals");
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("markers"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let attrs = wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x4, 2 => Float32x4];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("markers"),
            layout: Some(&pl),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<MarkerInstance>() as u64,
                    step_mode: wgpu::VertexStepMode::Instance,
                    attributes: &attrs,
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleStrip,
                ..Default::default()
            },
            depth_stencil: target.depth_state(false),
            multisample: target.multisample(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: target.compilation_options(),
                targets: &target.color_target(),
            }),
            multiview_mask: None,
            cache: None,
        });
        Self { pipeline, layout }
    }

    pub fn prepare(
        &self,
        device: &wgpu::Device,
        data: &MarkerDrawData,
        viewport_px: [f32; 2],
    ) -> PreparedMarkers {
        let instances = (!data.markers.is_empty()).then(|| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("markers"),
                contents: bytemuck::cast_slice(&data.markers),
                usage: wgpu::BufferUsages::VERTEX,
            })
        });
        PreparedMarkers {
            instances,
            count: data.markers.len() as u32,
            bind_group: viewport_bind_group(device, &self.layout, viewport_px),
        }
    }

    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, prepared: &PreparedMarkers) {
        let Some(buf) = &prepared.instances else {
            return;
        };
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &prepared.bind_group, &[]);
        pass.set_vertex_buffer(0, buf.slice(..));
        pass.draw(0..4, 0..prepared.count);
    }
}
