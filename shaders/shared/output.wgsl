// Appended to every pipeline's shader by src/render/gpu.rs (WGSL has no include):
// how a fragment shader writes its linear, premultiplied colour to the target.

// 1.0 when the target is not an *Srgb format (the explorer's window surface, which
// egui-wgpu picks as Bgra8Unorm): then this shader encodes its linear output itself.
override SRGB_ENCODE: f32 = 0.0;

fn encode_output(c: vec4<f32>) -> vec4<f32> {
    if (SRGB_ENCODE < 0.5 || c.a <= 0.0) {
        return c;
    }
    let rgb = clamp(c.rgb / c.a, vec3<f32>(0.0), vec3<f32>(1.0));
    let lo = rgb * 12.92;
    let hi = 1.055 * pow(rgb, vec3<f32>(1.0 / 2.4)) - 0.055;
    return vec4<f32>(select(hi, lo, rgb <= vec3<f32>(0.0031308)) * c.a, c.a);
}
