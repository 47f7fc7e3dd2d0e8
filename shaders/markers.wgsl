// Signed-distance-field markers and arrowheads, one instanced quad each
// (see src/render/markers.rs). Physical pixels relative to the viewport.

struct Globals {
    viewport_px: vec2<f32>,
    _pad: vec2<f32>,
};
@group(0) @binding(0) var<uniform> globals: Globals;

struct Marker {
    @location(0) center: vec2<f32>,
    // x: radius px, y: rotation (rad, direction of the tip for triangles),
    // z: shape id, w: stroke width px (0 = filled)
    @location(1) params: vec4<f32>,
    @location(2) color: vec4<f32>,
};

struct VOut {
    @builtin(position) position: vec4<f32>,
    @location(0) local: vec2<f32>,
    @location(1) @interpolate(flat) params: vec4<f32>,
    @location(2) @interpolate(flat) color: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, m: Marker) -> VOut {
    let corner = vec2<f32>(f32(vi & 1u), f32((vi >> 1u) & 1u)) * 2.0 - 1.0;
    let ext = m.params.x + m.params.w + 1.5;
    let p = m.center + corner * ext;
    let ndc = vec2<f32>(p.x / globals.viewport_px.x * 2.0 - 1.0, 1.0 - p.y / globals.viewport_px.y * 2.0);
    var out: VOut;
    out.position = vec4<f32>(ndc, 0.0, 1.0);
    out.local = corner * ext;
    out.params = m.params;
    out.color = m.color;
    return out;
}

fn sd_box(p: vec2<f32>, b: vec2<f32>) -> f32 {
    let d = abs(p) - b;
    return length(max(d, vec2<f32>(0.0))) + min(max(d.x, d.y), 0.0);
}

// Equilateral triangle with circumradius-ish size r, tip toward +y (Inigo Quilez).
fn sd_triangle(p_in: vec2<f32>, r: f32) -> f32 {
    let k = sqrt(3.0);
    var p = vec2<f32>(abs(p_in.x) - r, p_in.y + r / k);
    if (p.x + k * p.y > 0.0) {
        p = vec2<f32>(p.x - k * p.y, -k * p.x - p.y) / 2.0;
    }
    p.x = p.x - clamp(p.x, -2.0 * r, 0.0);
    return -length(p) * sign(p.y);
}

@fragment
fn fs_main(in: VOut) -> @location(0) vec4<f32> {
    let r = in.params.x;
    let rot = in.params.y;
    let shape = u32(in.params.z + 0.5);
    let stroke = in.params.w;
    let dir = vec2<f32>(cos(rot), sin(rot));
    let perp = vec2<f32>(-dir.y, dir.x);
    // q.y points along `dir`.
    let q = vec2<f32>(dot(in.local, perp), dot(in.local, dir));
    var d: f32;
    var filled = stroke <= 0.0;
    switch shape {
        case 0u: {
            // Cross (×): two bars at ±45°.
            let s = 0.70710678;
            let u = vec2<f32>(s * (q.x - q.y), s * (q.x + q.y));
            let w = max(stroke, 1.0) * 0.5;
            d = min(sd_box(u, vec2<f32>(r, w)), sd_box(u, vec2<f32>(w, r)));
            filled = true;
        }
        case 1u: { d = length(q) - r; }
        case 2u: { d = sd_box(q, vec2<f32>(r * 0.82)); }
        case 3u: { d = (abs(q.x) + abs(q.y) - r) * 0.70710678; }
        default: { d = sd_triangle(vec2<f32>(q.x, q.y), r * 0.9); }
    }
    var coverage: f32;
    if (filled) {
        coverage = clamp(0.5 - d, 0.0, 1.0);
    } else {
        coverage = clamp(stroke * 0.5 + 0.5 - abs(d), 0.0, 1.0);
    }
    return encode_output(in.color * coverage);
}
