//! Headless render of the 1600×1000 four-panel demo figure (egui layout,
//! tessellation, GPU upload, draw and readback), on whatever adapter
//! `AdapterPreference::Software` picks (llvmpipe/lavapipe without a GPU).

use criterion::{Criterion, criterion_group, criterion_main};
use vtol_transition::render::{AdapterPreference, HeadlessRenderer, ImageOptions, demo};

fn bench_render(c: &mut Criterion) {
    let mut r = match HeadlessRenderer::new(AdapterPreference::Software) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("render bench skipped: {e}");
            return;
        }
    };
    eprintln!("adapter: {:?}", r.adapter_info().name);
    let fig = demo::demo_figure();
    let opts = ImageOptions {
        width: 1600,
        height: 1000,
        pixels_per_point: 1.0,
        sample_count: 1,
    };
    let mut group = c.benchmark_group("render");
    group.sample_size(10);
    group.bench_function("four_panel_1600x1000", |b| {
        b.iter(|| r.render(&fig, &opts).map(|img| img.data.len()).unwrap_or(0))
    });
    group.finish();
}

criterion_group!(benches, bench_render);
criterion_main!(benches);
