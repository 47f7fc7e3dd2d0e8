//! Headless render of the 1600×1000 four-panel demo figure (egui layout,
//! tessellation, GPU upload, draw and readback), on whatever adapter
//! `AdapterPreference::Software` picks (llvmpipe/lavapipe without a GPU).

use criterion::{Criterion, criterion_group, criterion_main};
use vtol_transition::render::figure::plot_draw_data;
use vtol_transition::render::layout::layout_plot;
use vtol_transition::render::{
    AdapterPreference, Color, HeadlessRenderer, ImageOptions, LineSeries, Plot2D, demo,
};

/// CPU side of one interactive frame: five 200 000-sample curves mapped,
/// clipped and decimated into segment instances (what `prepare` uploads).
fn bench_draw_data(c: &mut Criterion) {
    let n = 200_000;
    let lines = (0..5)
        .map(|k| {
            let pts = (0..n)
                .map(|i| {
                    let t = 30.0 * i as f64 / n as f64;
                    [t, (-0.05 * t).exp() * (1.3 * t + k as f64).cos()]
                })
                .collect();
            LineSeries::new(pts, Color::palette(k)).dash(&[6.0, 3.0])
        })
        .collect();
    let plot = Plot2D {
        lines,
        ..Default::default()
    };
    let lay = layout_plot(&plot, [0.0, 0.0, 800.0, 500.0], None);
    c.bench_function("draw_data_5x200k_samples", |b| {
        b.iter(|| plot_draw_data(&plot, &lay, 1.0).lines.segments.len())
    });
}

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

criterion_group!(benches, bench_draw_data, bench_render);
criterion_main!(benches);
