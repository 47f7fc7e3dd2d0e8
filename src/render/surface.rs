//! Lit height-field surfaces: [`SurfaceRenderer`], the orbit camera, and the
//! mapping from surface coordinates into the normalized box.
//!
//! # Technique
//!
//! The grid `heights[j·nx + i]` becomes an indexed triangle mesh in a normalized
//! box `x, y ∈ [−1, 1]`, `z ∈ [−0.5, 0.5]` (z up), so the camera defaults work for
//! any units. Normals come from central differences on the CPU. Each vertex carries
//! its grid parameter `(u, v) ∈ [0,1]²` and normalized height; the fragment shader
//!
//! ```text
//!   colour  = colormap(height)          (256-texel sRGB lookup, linear light)
//!   shade   = 0.38 + 0.62·max(n·l, 0)   + a faint Blinn highlight
//!   grid    = darken where fract(u·Nu) or fract(v·Nv) is within ~1 px (fwidth)
//!   contour = lighten where fract(height·Nc) is within ~1 px
//! ```
//!
//! with a depth buffer for occlusion. Cells with a non-finite corner are left out.
//! Axes, tick labels and 3D curves are projected on the CPU with the very same
//! [`OrbitCamera::view_proj`] matrix and drawn on top by egui and the
//! [`crate::render::LineRenderer`].

use glam::{Mat4, Vec3};
use wgpu::util::DeviceExt as _;

use crate::render::Colormap;
use crate::render::data::{OrbitCamera, Surface3D};
use crate::render::gpu::{
    PipelineSpec, TargetFormat, linear_sampler, lut_texture, render_pipeline, sampler_entry,
    shader_module, texture_entry, uniform_entry,
};

/// Half-extents of the normalized box the surface is drawn in.
pub const BOX: [f32; 3] = [1.0, 1.0, 0.5];

impl OrbitCamera {
    /// Camera position in the normalized box.
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vec3::from(self.target) + self.distance * Vec3::new(cp * cy, cp * sy, sp)
    }

    /// Projection × view for a viewport of `aspect = width / height`, with wgpu's
    /// 0..1 depth range.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let view = Mat4::look_at_rh(self.eye(), Vec3::from(self.target), Vec3::Z);
        let proj = Mat4::perspective_rh(self.fov_y, aspect.max(1e-3), 0.1, 100.0);
        proj * view
    }

    /// Keeps the camera usable: pitch within ±89°, distance positive.
    pub fn clamped(mut self) -> Self {
        self.pitch = self.pitch.clamp(-1.55, 1.55);
        self.distance = self.distance.clamp(1.5, 50.0);
        self
    }
}

/// Finite height range of a surface, or its explicit `z_range`.
pub fn height_range(s: &Surface3D) -> (f64, f64) {
    if let Some(r) = s.z_range {
        return r;
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for h in s.heights.iter().filter(|h| h.is_finite()) {
        lo = lo.min(f64::from(*h));
        hi = hi.max(f64::from(*h));
    }
    if lo > hi {
        (0.0, 1.0)
    } else if hi - lo < 1e-12 {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    }
}

/// Surface coordinates `(x, y, height)` → normalized box.
pub fn to_box(s: &Surface3D, z_range: (f64, f64), p: [f64; 3]) -> Vec3 {
    let n = |v: f64, r: (f64, f64)| crate::render::colormap::normalize(v, r) as f32;
    Vec3::new(
        (n(p[0], s.x_range) * 2.0 - 1.0) * BOX[0],
        (n(p[1], s.y_range) * 2.0 - 1.0) * BOX[1],
        (n(p[2], z_range) * 2.0 - 1.0) * BOX[2],
    )
}

/// How far above or below its box a 3-D curve may go, in units of the box's
/// height: a little, for a line's width at the top and bottom of the surface.
pub const CURVE_Z_SLACK: f32 = 0.02;

/// A 3-D curve's point in the box, or `None` where it leaves the box's height (or
/// is not finite): the curve then breaks there. The box's height is the surface's
/// range, which its 160 columns sample; a trajectory drawn at every sample had
/// risen far out of the box through an amplitude's spike next to a transition
/// point that the columns missed (an unseen 2-DOF u case).
pub fn curve_point(s: &Surface3D, z_range: (f64, f64), p: [f64; 3]) -> Option<Vec3> {
    let b = to_box(s, z_range, p);
    let inside = b.is_finite() && b.z.abs() <= BOX[2] * (1.0 + 2.0 * CURVE_Z_SLACK);
    inside.then_some(b)
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SurfaceVertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uvh: [f32; 3],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct SurfaceUniform {
    view_proj: [[f32; 4]; 4],
    light_dir: [f32; 4],
    eye: [f32; 4],
    params: [f32; 4],
}

/// CPU mesh of one surface.
#[derive(Clone, Debug, Default)]
pub struct SurfaceDrawData {
    pub vertices: Vec<SurfaceVertex>,
    pub indices: Vec<u32>,
    pub colormap: Colormap,
    pub view_proj: Mat4,
    pub eye: Vec3,
    /// Grid lines across u and v, contour count across the height range.
    pub grid: [f32; 3],
}

impl SurfaceDrawData {
    /// Builds the mesh; an empty mesh when `nx`, `ny` < 2 or the heights do not
    /// match `nx·ny`.
    pub fn build(s: &Surface3D, camera: &OrbitCamera, aspect: f32) -> Self {
        let (nx, ny) = (s.nx, s.ny);
        let mut out = Self {
            colormap: s.colormap,
            view_proj: camera.view_proj(aspect),
            eye: camera.eye(),
            grid: [10.0, 10.0, 10.0],
            ..Default::default()
        };
        if nx < 2 || ny < 2 || nx.checked_mul(ny) != Some(s.heights.len()) {
            return out;
        }
        let zr = height_range(s);
        let at = |i: usize, j: usize| -> Option<Vec3> {
            let h = f64::from(s.heights[j * nx + i]);
            h.is_finite().then(|| {
                let x = s.x_range.0 + (s.x_range.1 - s.x_range.0) * i as f64 / (nx - 1) as f64;
                let y = s.y_range.0 + (s.y_range.1 - s.y_range.0) * j as f64 / (ny - 1) as f64;
                to_box(s, zr, [x, y, h])
            })
        };
        out.vertices.reserve(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let p = at(i, j).unwrap_or(Vec3::ZERO);
                let dx = match (at(i.saturating_sub(1), j), at((i + 1).min(nx - 1), j)) {
                    (Some(a), Some(b)) => b - a,
                    _ => Vec3::X,
                };
                let dy = match (at(i, j.saturating_sub(1)), at(i, (j + 1).min(ny - 1))) {
                    (Some(a), Some(b)) => b - a,
                    _ => Vec3::Y,
                };
                let n = dx.cross(dy).normalize_or(Vec3::Z);
                out.vertices.push(SurfaceVertex {
                    position: p.to_array(),
                    normal: n.to_array(),
                    uvh: [
                        i as f32 / (nx - 1) as f32,
                        j as f32 / (ny - 1) as f32,
                        (p.z / BOX[2] + 1.0) * 0.5,
                    ],
                });
            }
        }
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let corners = [(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)];
                if corners.iter().any(|&(a, b)| at(a, b).is_none()) {
                    continue;
                }
                let idx = |a: usize, b: usize| (b * nx + a) as u32;
                out.indices.extend_from_slice(&[
                    idx(i, j),
                    idx(i + 1, j),
                    idx(i + 1, j + 1),
                    idx(i, j),
                    idx(i + 1, j + 1),
                    idx(i, j + 1),
                ]);
            }
        }
        out
    }
}

pub struct SurfaceRenderer {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
}

pub struct PreparedSurface {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
    bind_group: wgpu::BindGroup,
}

impl SurfaceRenderer {
    pub fn new(device: &wgpu::Device, target: &TargetFormat) -> Self {
        let shader = shader_module(
            device,
            "surface",
            include_str!("../../shaders/surface.wgsl"),
        );
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("surface"),
            entries: &[uniform_entry(0), texture_entry(1, true), sampler_entry(2)],
        });
        let attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3];
        let pipeline = render_pipeline(
            device,
            target,
            PipelineSpec {
                label: "surface",
                shader: &shader,
                bind_group: &layout,
                vertices: Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<SurfaceVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attrs,
                }),
                topology: wgpu::PrimitiveTopology::TriangleList,
                depth_test: true,
            },
        );
        Self {
            pipeline,
            layout,
            sampler: linear_sampler(device),
        }
    }

    /// `None` for an empty mesh.
    pub fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        data: &SurfaceDrawData,
    ) -> Option<PreparedSurface> {
        if data.indices.is_empty() {
            return None;
        }
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("surface vertices"),
            contents: bytemuck::cast_slice(&data.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("surface indices"),
            contents: bytemuck::cast_slice(&data.indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        // Light from above, over the viewer's left shoulder.
        let to_eye = (data.eye).normalize_or(Vec3::Z);
        let light =
            (to_eye + Vec3::new(0.0, 0.0, 1.6) + to_eye.cross(Vec3::Z) * 0.6).normalize_or(Vec3::Z);
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("surface uniform"),
            contents: bytemuck::bytes_of(&SurfaceUniform {
                view_proj: data.view_proj.to_cols_array_2d(),
                light_dir: light.extend(0.0).to_array(),
                eye: data.eye.extend(1.0).to_array(),
                params: [data.grid[0], data.grid[1], data.grid[2], 0.0],
            }),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let lut = lut_texture(device, queue, data.colormap);
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("surface"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&lut),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
            ],
        });
        Some(PreparedSurface {
            vertices,
            indices,
            count: data.indices.len() as u32,
            bind_group,
        })
    }

    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, prepared: &PreparedSurface) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &prepared.bind_group, &[]);
        pass.set_vertex_buffer(0, prepared.vertices.slice(..));
        pass.set_index_buffer(prepared.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..prepared.count, 0, 0..1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_curve_breaks_where_it_leaves_the_box() {
        let s = Surface3D {
            x_range: (0.0, 10.0),
            y_range: (0.0, 1.0),
            ..Default::default()
        };
        let zr = (-1.0, 1.0);
        let top = curve_point(&s, zr, [5.0, 0.5, 1.0]).unwrap();
        assert!((top.z - BOX[2]).abs() < 1e-6);
        assert!(
            curve_point(&s, zr, [5.0, 0.5, 1.03]).is_some(),
            "within the slack"
        );
        assert!(curve_point(&s, zr, [5.0, 0.5, 1.2]).is_none());
        assert!(curve_point(&s, zr, [5.0, 0.5, -40.0]).is_none());
        assert!(curve_point(&s, zr, [5.0, f64::NAN, 0.0]).is_none());
    }
}
