// Lit height-field surface with grid and contour lines (see src/render/surface.rs).
// Depth-tested; colours come from an sRGB colormap texture indexed by height.

struct Globals {
    view_proj: mat4x4<f32>,
    // xyz: direction toward the light (world), w: unused
    light_dir: vec4<f32>,
    // xyz: camera position (world)
    eye: vec4<f32>,
    // x, y: grid lines per unit uv, z: contour count over the height range, w: unused
    params: vec4<f32>,
};
@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var lut: texture_2d<f32>;
@group(0) @binding(2) var lut_sampler: sampler;

struct Vertex {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // x, y: grid parameter 0..1, z: normalized height 0..1
    @location(2) uvh: vec3<f32>,
};

struct VOut {
    @builtin(position) position: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uvh: vec3<f32>,
};

@vertex
fn vs_main(v: Vertex) -> VOut {
    var out: VOut;
    out.position = globals.view_proj * vec4<f32>(v.position, 1.0);
    out.world = v.position;
    out.normal = v.normal;
    out.uvh = v.uvh;
    return out;
}

// 1 on a line of the family `x = k`, 0 away from it, about 1 px wide.
fn line_factor(x: f32) -> f32 {
    let w = max(fwidth(x), 1e-5);
    let d = abs(fract(x - 0.5) - 0.5) / w;
    return 1.0 - clamp(d - 0.25, 0.0, 1.0);
}

@fragment
fn fs_main(in: VOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let base = textureSampleLevel(lut, lut_sampler, vec2<f32>(clamp(in.uvh.z, 0.0, 1.0), 0.5), 0.0).rgb;
    var n = normalize(in.normal);
    let view = normalize(globals.eye.xyz - in.world);
    if (dot(n, view) < 0.0) {
        n = -n;
    }
    let l = normalize(globals.light_dir.xyz);
    let diffuse = max(dot(n, l), 0.0);
    let h = normalize(l + view);
    let spec = pow(max(dot(n, h), 0.0), 40.0) * 0.15;
    var color = base * (0.38 + 0.62 * diffuse) + vec3<f32>(spec);
    let grid = max(line_factor(in.uvh.x * globals.params.x), line_factor(in.uvh.y * globals.params.y));
    // contours strictly inside the height range: the range's ends are the lowest and
    // highest data, where a surface that flattens out (a decayed real mode) would
    // lie on the level line throughout and turn into one grey sheet
    let zc = in.uvh.z * globals.params.z;
    let inner = zc > 0.5 && zc < globals.params.z - 0.5;
    let contour = select(0.0, line_factor(zc), inner);
    color = mix(color, color * 0.35, grid * 0.55);
    color = mix(color, vec3<f32>(1.0), contour * 0.45);
    return encode_output(vec4<f32>(color, 1.0));
}
