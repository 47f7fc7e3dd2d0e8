// Thick anti-aliased polylines, one instanced quad per segment (see src/render/lines.rs).
// Positions are physical pixels relative to the viewport's top-left corner.
// Colours are linear, premultiplied alpha.

struct Globals {
    viewport_px: vec2<f32>,
    _pad: vec2<f32>,
};
@group(0) @binding(0) var<uniform> globals: Globals;

struct Segment {
    @location(0) p0: vec2<f32>,
    @location(1) p1: vec2<f32>,
    @location(2) c0: vec4<f32>,
    @location(3) c1: vec4<f32>,
    // x: half width in px, y: arc length at p0 in px (for dashes)
    @location(4) width_dist: vec2<f32>,
    // dash pattern on, off, on, off in px; all zero = solid
    @location(5) dash: vec4<f32>,
};

struct VOut {
    @builtin(position) position: vec4<f32>,
    // x: distance along the segment from p0, y: signed distance across (px)
    @location(0) local: vec2<f32>,
    @location(1) @interpolate(flat) len_hw_dist: vec3<f32>,
    @location(2) @interpolate(flat) c0: vec4<f32>,
    @location(3) @interpolate(flat) c1: vec4<f32>,
    @location(4) @interpolate(flat) dash: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, seg: Segment) -> VOut {
    // Triangle strip corners: (0,-1) (1,-1) (0,1) (1,1).
    let cx = f32(vi & 1u);
    let cy = f32((vi >> 1u) & 1u) * 2.0 - 1.0;
    let d = seg.p1 - seg.p0;
    let len = length(d);
    var dir = vec2<f32>(1.0, 0.0);
    if (len > 1e-6) {
        dir = d / len;
    }
    let nrm = vec2<f32>(-dir.y, dir.x);
    let hw = max(seg.width_dist.x, 0.5);
    // One extra pixel on every side for the anti-aliased fringe.
    let ext = hw + 1.0;
    let along = mix(-ext, len + ext, cx);
    let across = cy * ext;
    let p = seg.p0 + dir * along + nrm * across;
    let ndc = vec2<f32>(p.x / globals.viewport_px.x * 2.0 - 1.0, 1.0 - p.y / globals.viewport_px.y * 2.0);
    var out: VOut;
    out.position = vec4<f32>(ndc, 0.0, 1.0);
    out.local = vec2<f32>(along, across);
    out.len_hw_dist = vec3<f32>(len, hw, seg.width_dist.y);
    out.c0 = seg.c0;
    out.c1 = seg.c1;
    out.dash = seg.dash;
    return out;
}

@fragment
fn fs_main(in: VOut) -> @location(0) vec4<f32> {
    let len = in.len_hw_dist.x;
    let hw = in.len_hw_dist.y;
    let along = in.local.x;
    let across = in.local.y;
    let period = in.dash.x + in.dash.y + in.dash.z + in.dash.w;
    var coverage: f32;
    if (period > 0.0) {
        // Dashed: butt ends; neighbouring segments continue the same arc length.
        let a = clamp(along, -0.5, len + 0.5);
        let side = clamp(hw + 0.5 - abs(across), 0.0, 1.0);
        let s = in.len_hw_dist.z + a;
        let phase = s - floor(s / period) * period;
        let on1 = min(phase, in.dash.x - phase);
        let start2 = in.dash.x + in.dash.y;
        let on2 = min(phase - start2, start2 + in.dash.z - phase);
        let along_cov = clamp(max(on1, on2) + 0.5, 0.0, 1.0);
        let inside = clamp(min(along + 0.5, len + 0.5 - along), 0.0, 1.0);
        coverage = side * along_cov * inside;
    } else {
        // Solid: capsule distance, so consecutive segments join with round joins.
        let t = clamp(along, 0.0, len);
        let dist = length(vec2<f32>(along - t, across));
        coverage = clamp(hw + 0.5 - dist, 0.0, 1.0);
    }
    var f = 0.0;
    if (len > 1e-6) {
        f = clamp(along / len, 0.0, 1.0);
    }
    let color = mix(in.c0, in.c1, f);
    return encode_output(color * coverage);
}
