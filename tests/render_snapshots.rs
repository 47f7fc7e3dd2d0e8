//! Snapshots of the synthetic demo figure (every primitive), single-sampled with
//! the strict tolerance, and once through the MSAA path with the looser one.

use vtol_transition::render::snapshot::{
    Tolerance, check_not_blank, check_snapshot, test_renderer,
};
use vtol_transition::render::{ImageOptions, demo};

#[test]
fn demo_figure_msaa1() {
    let Some(mut r) = test_renderer() else { return };
    let img = r
        .render(
            &demo::demo_figure(),
            &ImageOptions {
                width: 1600,
                height: 1000,
                pixels_per_point: 1.0,
                sample_count: 1,
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
    check_not_blank(&img, 0.05).unwrap_or_else(|e| panic!("{e}"));
    check_snapshot("demo_figure", &img, Tolerance::STRICT).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn demo_figure_msaa4() {
    let Some(mut r) = test_renderer() else { return };
    let img = r
        .render(
            &demo::demo_figure(),
            &ImageOptions {
                width: 1600,
                height: 1000,
                pixels_per_point: 1.0,
                sample_count: 4,
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
    check_not_blank(&img, 0.05).unwrap_or_else(|e| panic!("{e}"));
    check_snapshot("demo_figure_msaa4", &img, Tolerance::MSAA).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn demo_figure_hidpi_is_not_blank() {
    let Some(mut r) = test_renderer() else { return };
    let img = r
        .render(
            &demo::demo_figure(),
            &ImageOptions {
                width: 1200,
                height: 800,
                pixels_per_point: 2.0,
                sample_count: 1,
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
    check_not_blank(&img, 0.05).unwrap_or_else(|e| panic!("{e}"));
    check_snapshot("demo_figure_2x", &img, Tolerance::STRICT).unwrap_or_else(|e| panic!("{e}"));
}
