//! Renders the synthetic demo figure headless and writes it as PNG.
//!
//! `cargo run --example render_demo -- [out.png] [width] [height] [pixels_per_point] [msaa]`

use vtol_transition::render::{AdapterPreference, HeadlessRenderer, ImageOptions, demo};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = args.get(1).map_or("render_demo.png", String::as_str);
    let num = |i: usize, d: f32| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let opts = ImageOptions {
        width: num(2, 1600.0) as u32,
        height: num(3, 1000.0) as u32,
        pixels_per_point: num(4, 1.0),
        sample_count: num(5, 1.0) as u32,
    };
    let mut r = HeadlessRenderer::new(AdapterPreference::Software)?;
    let info = r.adapter_info();
    eprintln!(
        "adapter: {} ({:?}, {:?})",
        info.name, info.backend, info.device_type
    );
    let t = std::time::Instant::now();
    let img = r.render(&demo::demo_figure(), &opts)?;
    eprintln!(
        "rendered {}×{} in {:.1} ms",
        img.width,
        img.height,
        t.elapsed().as_secs_f64() * 1e3
    );
    img.save_png(std::path::Path::new(out))?;
    Ok(())
}
