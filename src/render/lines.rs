//! Thick, anti-aliased polylines: [`LineRenderer`] and its per-frame [`LineDrawData`].
//!
//! # Technique: one instanced quad per segment, capsule coverage in the fragment shader
//!
//! The CPU turns each polyline into *segments* in physical pixels (after clipping
//! and decimation, see below). Each segment is one instance; the vertex shader
//! expands the 4 vertices of a triangle strip around it, out to half the width
//! plus one pixel of anti-aliasing fringe on every side:
//!
//! ```text
//!        2 ─────────────────────────── 3        ▲
//!        │  ╭───────────────────────╮  │        │ half width + 1 px
//!        │  │ p0 ●━━━━━━━━━━━━━● p1 │  │  ──────┼──
//!        │  ╰───────────────────────╯  │        │
//!        0 ─────────────────────────── 1        ▼
//!         ◄─►                         ◄─►
//!     half width + 1 px (room for the round cap)
//! ```
//!
//! The fragment shader knows its position in segment coordinates (along, across)
//! and computes the distance to the segment `p0–p1`; coverage is
//! `clamp(half_width + 0.5 − distance, 0, 1)`. A segment is therefore a *capsule*,
//! and consecutive capsules overlap in a disc at their shared point: that disc is a
//! round join, with no join geometry and no miter spikes at sharp turns (root
//! branches turn sharply near coalescence points). Dashes use the arc length at
//! `p0`, carried per instance, so the pattern runs on across segments.
//! Per-vertex colour (a colormap over time) is interpolated along each segment.
//!
//! All colours are linear premultiplied, blended with premultiplied alpha into an
//! sRGB target.
//!
//! # Clipping and decimation (CPU)
//!
//! Points are mapped data → screen in `f64` and clipped to the viewport (plus a
//! margin) before they become `f32`, so a value that blows up to 1e30 neither
//! loses precision nor makes giant quads. A point closer than
//! [`DECIMATE_PX`] to the last kept one is skipped: a 200 000-sample curve becomes
//! at most a few thousand segments on screen, which keeps uploads small enough for
//! 60 fps without touching the shape.

use crate::render::gpu::{
    PipelineSpec, PreparedQuads, TargetFormat, render_pipeline, shader_module, viewport_layout,
};
use crate::render::markers::MarkerInstance;

/// Points closer than this (physical pixels) to the previous kept point are dropped.
pub const DECIMATE_PX: f64 = 0.5;

/// One segment instance (see the module docs).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LineSegment {
    pub p0: [f32; 2],
    pub p1: [f32; 2],
    pub c0: [f32; 4],
    pub c1: [f32; 4],
    /// Half width in px, arc length at `p0` in px.
    pub width_dist: [f32; 2],
    /// On/off/on/off in px; zeros for solid.
    pub dash: [f32; 4],
}

/// A polyline vertex in physical pixels relative to the viewport, with its colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineVertex {
    pub pos: [f64; 2],
    /// Linear, premultiplied.
    pub color: [f32; 4],
}

/// Style of one polyline, in physical pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineStyle {
    pub width_px: f32,
    pub dash_px: [f32; 4],
    /// Spacing of arrowheads in px; `None` for no arrows.
    pub arrow_spacing_px: Option<f32>,
}

/// Segments of one frame for one viewport.
#[derive(Clone, Debug, Default)]
pub struct LineDrawData {
    pub segments: Vec<LineSegment>,
}

impl LineDrawData {
    /// Adds a polyline. `None` items break it. `clip` is `[x0, y0, x1, y1]` in px;
    /// arrowheads (if the style asks) are appended to `arrows`.
    pub fn add_polyline(
        &mut self,
        verts: impl IntoIterator<Item = Option<LineVertex>>,
        style: LineStyle,
        clip: [f64; 4],
        arrows: &mut Vec<MarkerInstance>,
    ) {
        let hw = (style.width_px * 0.5).max(0.25);
        // Expand the clip rect by the line half width so caps at the edge survive.
        let m = f64::from(hw) + 2.0;
        let clip = [clip[0] - m, clip[1] - m, clip[2] + m, clip[3] + m];
        let first_segment = self.segments.len();
        let mut prev: Option<LineVertex> = None;
        let mut last_kept: Option<LineVertex> = None;
        let mut arc = 0.0f64;
        for v in verts {
            let Some(v) = v.filter(|v| v.pos[0].is_finite() && v.pos[1].is_finite()) else {
                prev = None;
                last_kept = None;
                continue;
            };
            let Some(a) = prev.replace(v) else {
                continue;
            };
            // Fast path for dense curves: both ends inside, so no clipping, and
            // the new point is within DECIMATE_PX of the last kept one.
            if let Some(k) = last_kept {
                let inside = |p: [f64; 2]| {
                    p[0] >= clip[0] && p[0] <= clip[2] && p[1] >= clip[1] && p[1] <= clip[3]
                };
                if inside(a.pos) && inside(v.pos) && dist2(k.pos, v.pos) < DECIMATE_PX * DECIMATE_PX
                {
                    continue;
                }
            }
            let Some((ca, cb)) = clip_segment(a, v, clip) else {
                last_kept = None;
                continue;
            };
            let start = match last_kept {
                Some(k) if dist(k.pos, ca.pos) < 1e-9 || ca == a => k,
                _ => ca,
            };
            let len = dist(start.pos, cb.pos);
            if len < DECIMATE_PX && last_kept.is_some() {
                // Keep the old start; the next point extends from it.
                continue;
            }
            self.segments.push(LineSegment {
                p0: [start.pos[0] as f32, start.pos[1] as f32],
                p1: [cb.pos[0] as f32, cb.pos[1] as f32],
                c0: start.color,
                c1: cb.color,
                width_dist: [hw, arc as f32],
                dash: style.dash_px,
            });
            arc += len;
            last_kept = Some(cb);
        }
        if let Some(spacing) = style.arrow_spacing_px {
            place_arrows(
                &self.segments[first_segment..],
                arc,
                f64::from(spacing),
                style.width_px,
                arrows,
            );
        }
    }
}

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    dist2(a, b).sqrt()
}

fn lerp_vertex(a: LineVertex, b: LineVertex, t: f64) -> LineVertex {
    let tf = t as f32;
    let mut color = [0.0; 4];
    for (k, c) in color.iter_mut().enumerate() {
        *c = a.color[k] + (b.color[k] - a.color[k]) * tf;
    }
    LineVertex {
        pos: [
            a.pos[0] + (b.pos[0] - a.pos[0]) * t,
            a.pos[1] + (b.pos[1] - a.pos[1]) * t,
        ],
        color,
    }
}

/// Liang–Barsky clipping of `a–b` to `rect`.
pub fn clip_segment(
    a: LineVertex,
    b: LineVertex,
    rect: [f64; 4],
) -> Option<(LineVertex, LineVertex)> {
    let d = [b.pos[0] - a.pos[0], b.pos[1] - a.pos[1]];
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let checks = [
        (-d[0], a.pos[0] - rect[0]),
        (d[0], rect[2] - a.pos[0]),
        (-d[1], a.pos[1] - rect[1]),
        (d[1], rect[3] - a.pos[1]),
    ];
    for (p, q) in checks {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 || !t0.is_finite() || !t1.is_finite() {
        return None;
    }
    let ca = if t0 > 0.0 { lerp_vertex(a, b, t0) } else { a };
    let cb = if t1 < 1.0 { lerp_vertex(a, b, t1) } else { b };
    Some((ca, cb))
}

/// Arrowheads every `spacing` px of arc length (at least 2 on a long curve,
/// none on one shorter than 3 arrow sizes), pointing along the segment.
fn place_arrows(
    segments: &[LineSegment],
    total: f64,
    spacing: f64,
    width_px: f32,
    out: &mut Vec<MarkerInstance>,
) {
    let size = 3.0 + 2.2 * width_px;
    if total < f64::from(size) * 3.0 || segments.is_empty() {
        return;
    }
    let count = (total / spacing).round().max(2.0);
    let step = total / count;
    let mut next = 0.5 * step;
    for s in segments {
        let len = f64::from(((s.p1[0] - s.p0[0]).powi(2) + (s.p1[1] - s.p0[1]).powi(2)).sqrt());
        let start = f64::from(s.width_dist[1]);
        while next <= start + len && len > 0.0 {
            let t = ((next - start) / len).clamp(0.0, 1.0) as f32;
            let pos = [
                s.p0[0] + (s.p1[0] - s.p0[0]) * t,
                s.p0[1] + (s.p1[1] - s.p0[1]) * t,
            ];
            let mut color = [0.0; 4];
            for (k, c) in color.iter_mut().enumerate() {
                *c = s.c0[k] + (s.c1[k] - s.c0[k]) * t;
            }
            let rot = (s.p1[1] - s.p0[1]).atan2(s.p1[0] - s.p0[0]);
            out.push(MarkerInstance::new(pos, size, rot, 4, 0.0, color));
            next += step;
        }
    }
}

/// Owns the line pipeline; lives as long as the device.
pub struct LineRenderer {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
}

/// GPU buffers of one [`LineDrawData`], ready to draw.
pub type PreparedLines = PreparedQuads;

impl LineRenderer {
    pub fn new(device: &wgpu::Device, target: &TargetFormat) -> Self {
        let shader = shader_module(device, "lines", include_str!("../../shaders/lines.wgsl"));
        let layout = viewport_layout(device, "lines globals");
        let attrs = wgpu::vertex_attr_array![
            0 => Float32x2, 1 => Float32x2, 2 => Float32x4, 3 => Float32x4,
            4 => Float32x2, 5 => Float32x4
        ];
        let pipeline = render_pipeline(
            device,
            target,
            PipelineSpec {
                label: "lines",
                shader: &shader,
                bind_group: &layout,
                vertices: Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<LineSegment>() as u64,
                    step_mode: wgpu::VertexStepMode::Instance,
                    attributes: &attrs,
                }),
                topology: wgpu::PrimitiveTopology::TriangleStrip,
                depth_test: false,
            },
        );
        Self { pipeline, layout }
    }

    /// Uploads `data` for a viewport of `viewport_px` physical pixels.
    pub fn prepare(
        &self,
        device: &wgpu::Device,
        data: &LineDrawData,
        viewport_px: [f32; 2],
    ) -> PreparedLines {
        PreparedQuads::new(
            device,
            "line segments",
            &data.segments,
            &self.layout,
            viewport_px,
        )
    }

    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, prepared: &PreparedLines) {
        prepared.draw(pass, &self.pipeline);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Option<LineVertex> {
        Some(LineVertex {
            pos: [x, y],
            color: [1.0; 4],
        })
    }
    const STYLE: LineStyle = LineStyle {
        width_px: 2.0,
        dash_px: [0.0; 4],
        arrow_spacing_px: None,
    };

    #[test]
    fn nan_breaks_and_huge_values_are_clipped() {
        let mut d = LineDrawData::default();
        let mut arrows = Vec::new();
        let pts = vec![
            v(0.0, 0.0),
            v(10.0, 10.0),
            None,
            v(20.0, 20.0),
            v(30.0, 1e30),
        ];
        d.add_polyline(pts, STYLE, [0.0, 0.0, 100.0, 100.0], &mut arrows);
        assert_eq!(d.segments.len(), 2);
        assert!(d.segments[1].p1[1] < 110.0, "{:?}", d.segments[1]);
    }

    #[test]
    fn dense_curve_is_decimated() {
        let mut d = LineDrawData::default();
        let mut arrows = Vec::new();
        let pts = (0..200_000).map(|i| v(i as f64 * 1e-3, 50.0));
        d.add_polyline(pts, STYLE, [0.0, 0.0, 300.0, 100.0], &mut arrows);
        // 200 px of curve at ≥ 0.5 px per segment.
        assert!(d.segments.len() <= 401, "{}", d.segments.len());
        assert!((d.segments.last().map_or(0.0, |s| s.p1[0]) - 200.0).abs() < 0.6);
    }
}
