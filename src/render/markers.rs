//! Point markers and arrowheads as signed-distance fields: [`MarkerRenderer`].
//!
//! Each marker is one instanced quad around its centre; the fragment shader
//! evaluates the distance to the shape outline (cross, circle, square, diamond,
//! triangle), rotated so that `+y` of the shape points along the instance's
//! rotation, and turns distance into coverage with a one-pixel ramp. Filled shapes
//! use `0.5 − d`, outlines `stroke/2 + 0.5 − |d|`. Arrowheads are filled triangles
//! whose rotation is the direction of travel along a curve.

use crate::render::data::MarkerShape;
use crate::render::gpu::{
    PipelineSpec, PreparedQuads, TargetFormat, render_pipeline, shader_module, viewport_layout,
};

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

/// GPU buffers of one [`MarkerDrawData`], ready to draw.
pub type PreparedMarkers = PreparedQuads;

impl MarkerRenderer {
    pub fn new(device: &wgpu::Device, target: &TargetFormat) -> Self {
        let shader = shader_module(
            device,
            "markers",
            include_str!("../../shaders/markers.wgsl"),
        );
        let layout = viewport_layout(device, "markers globals");
        let attrs = wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x4, 2 => Float32x4];
        let pipeline = render_pipeline(
            device,
            target,
            PipelineSpec {
                label: "markers",
                shader: &shader,
                bind_group: &layout,
                vertices: Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<MarkerInstance>() as u64,
                    step_mode: wgpu::VertexStepMode::Instance,
                    attributes: &attrs,
                }),
                topology: wgpu::PrimitiveTopology::TriangleStrip,
                depth_test: false,
            },
        );
        Self { pipeline, layout }
    }

    pub fn prepare(
        &self,
        device: &wgpu::Device,
        data: &MarkerDrawData,
        viewport_px: [f32; 2],
    ) -> PreparedMarkers {
        PreparedQuads::new(device, "markers", &data.markers, &self.layout, viewport_px)
    }

    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, prepared: &PreparedMarkers) {
        prepared.draw(pass, &self.pipeline);
    }
}
