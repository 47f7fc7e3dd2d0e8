// Colour-mapped scalar grid (see src/render/heatmap.rs): one quad, the fragment
// shader interpolates the R32Float grid bilinearly and looks the value up in an
// sRGB colormap texture (so the blend happens in linear light).

struct Globals {
    viewport_px: vec2<f32>,
    // value range: lo, 1/(hi - lo)
    value_map: vec2<f32>,
    // quad in px relative to the viewport: x0, y0 (top), x1, y1 (bottom)
    rect_px: vec4<f32>,
};
@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var values: texture_2d<f32>;
@group(0) @binding(2) var lut: texture_2d<f32>;
@group(0) @binding(3) var lut_sampler: sampler;

struct VOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> VOut {
    let c = vec2<f32>(f32(vi & 1u), f32((vi >> 1u) & 1u));
    let r = globals.rect_px;
    let p = vec2<f32>(mix(r.x, r.z, c.x), mix(r.w, r.y, c.y));
    let ndc = vec2<f32>(p.x / globals.viewport_px.x * 2.0 - 1.0, 1.0 - p.y / globals.viewport_px.y * 2.0);
    var out: VOut;
    out.position = vec4<f32>(ndc, 0.0, 1.0);
    // uv.y = 0 at the bottom of the data (row 0), 1 at the top.
    out.uv = c;
    return out;
}

fn value_at(i: i32, j: i32, dims: vec2<i32>) -> f32 {
    let ii = clamp(i, 0, dims.x - 1);
    let jj = clamp(j, 0, dims.y - 1);
    return textureLoad(values, vec2<i32>(ii, jj), 0).r;
}

@fragment
fn fs_main(in: VOut) -> @location(0) vec4<f32> {
    let dims = vec2<i32>(textureDimensions(values));
    let g = in.uv * vec2<f32>(dims) - vec2<f32>(0.5);
    let i0 = i32(floor(g.x));
    let j0 = i32(floor(g.y));
    let f = g - floor(g);
    let v00 = value_at(i0, j0, dims);
    let v10 = value_at(i0 + 1, j0, dims);
    let v01 = value_at(i0, j0 + 1, dims);
    let v11 = value_at(i0 + 1, j0 + 1, dims);
    let v = mix(mix(v00, v10, f.x), mix(v01, v11, f.x), f.y);
    let t = clamp((v - globals.value_map.x) * globals.value_map.y, 0.0, 1.0);
    let color = textureSampleLevel(lut, lut_sampler, vec2<f32>(t, 0.5), 0.0);
    // NaN (no value) compares false with everything: transparent.
    let valid = v == v;
    return encode_output(select(vec4<f32>(0.0), vec4<f32>(color.rgb, 1.0), valid));
}
