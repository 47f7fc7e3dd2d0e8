//! Snapshots of the synthetic demo figure (every primitive), single-sampled with
//! the strict tolerance, and once through the MSAA path with the looser one.
//! Tolerances: `render::snapshot::Tolerance`. Regenerate with `UPDATE_SNAPSHOTS=1`.

use vtol_transition::render::snapshot::{
    Tolerance, check_not_blank, check_snapshot, test_renderer,
};
use vtol_transition::render::{Figure, ImageOptions, Panel, PanelContent, RgbaImage, demo};

fn render(fig: &Figure, width: u32, height: u32, ppp: f32, samples: u32) -> Option<RgbaImage> {
    let mut r = test_renderer()?;
    let opts = ImageOptions {
        width,
        height,
        pixels_per_point: ppp,
        sample_count: samples,
    };
    let img = r.render(fig, &opts).unwrap_or_else(|e| panic!("{e}"));
    check_not_blank(&img, 0.05).unwrap_or_else(|e| panic!("{e}"));
    Some(img)
}

#[test]
fn demo_figure_msaa1() {
    let Some(img) = render(&demo::demo_figure(), 1600, 1000, 1.0, 1) else {
        return;
    };
    check_snapshot("demo_figure", &img, Tolerance::STRICT).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn demo_figure_msaa4() {
    let Some(img) = render(&demo::demo_figure(), 1600, 1000, 1.0, 4) else {
        return;
    };
    check_snapshot("demo_figure_msaa4", &img, Tolerance::MSAA).unwrap_or_else(|e| panic!("{e}"));
}

/// One response panel at 2 pixels per point (400×350 points): the legend has to
/// move inside the plot, into its emptiest corner.
#[test]
fn responses_hidpi() {
    let fig = Figure {
        title: Some("Responses at 2× scale".into()),
        panels: vec![Panel {
            rect: [0.0, 0.0, 1.0, 1.0],
            content: PanelContent::Plot2D(Box::new(demo::demo_responses())),
        }],
    };
    let Some(img) = render(&fig, 800, 700, 2.0, 1) else {
        return;
    };
    check_snapshot("responses_2x", &img, Tolerance::STRICT).unwrap_or_else(|e| panic!("{e}"));
}
