//! Geometry: what is drawn at data coordinates lands where the view transform
//! says; legends list every labelled item; blank images are caught; bad input
//! gives errors, not panics.

use vtol_transition::render::figure::panel_layout;
use vtol_transition::render::layout::layout_plot;
use vtol_transition::render::snapshot::{check_not_blank, test_renderer};
use vtol_transition::render::*;
use vtol_transition::render::{figure, surface};

const W: u32 = 480;
const H: u32 = 360;

fn one_panel(plot: Plot2D) -> Figure {
    Figure {
        title: None,
        panels: vec![Panel {
            rect: [0.0, 0.0, 1.0, 1.0],
            content: PanelContent::Plot2D(Box::new(plot)),
        }],
    }
}

fn probe_plot() -> Plot2D {
    let red = Color::rgb(220, 0, 0);
    let blue = Color::rgb(0, 0, 220);
    let mut m = Marker::new([7.5, 2.5], MarkerShape::Square, blue);
    m.filled = true;
    m.size_px = 16.0;
    Plot2D {
        x_axis: Axis::new("x", "m").with_range(0.0, 10.0),
        y_axis: Axis::new("y", "m").with_range(0.0, 10.0),
        lines: vec![
            LineSeries::new(vec![[1.0, 5.0], [9.0, 5.0]], red).width(6.0),
            // Blows up: must be clipped, not crush the fixed range.
            LineSeries::new(
                vec![
                    [1.0, 8.0],
                    [2.0, 1e30],
                    [3.0, f64::NAN],
                    [4.0, 8.0],
                    [5.0, 8.0],
                ],
                Color::BLACK,
            ),
        ],
        markers: vec![m],
        ..Default::default()
    }
}

fn px(img: &RgbaImage, p: [f64; 2]) -> [u8; 4] {
    // Pixel (i, j) covers [i, i+1) × [j, j+1): the pixel containing the point.
    img.get(p[0].floor() as u32, p[1].floor() as u32)
        .unwrap_or([0; 4])
}

#[test]
fn line_and_marker_land_at_their_data_coordinates() {
    let Some(mut r) = test_renderer() else { return };
    let fig = one_panel(probe_plot());
    let img = r
        .render(
            &fig,
            &ImageOptions {
                width: W,
                height: H,
                pixels_per_point: 1.0,
                sample_count: 1,
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
    let rect = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(W as f32, H as f32));
    let lay = panel_layout(rect, &fig, 0, &FigureView::default()).expect("2D panel");
    let t = lay.transform;
    // On the red line (6 px wide) at x = 2.5 and x = 6.
    for x in [2.5, 6.0] {
        let c = px(&img, t.to_screen([x, 5.0]));
        assert!(
            c[0] > 200 && c[1] < 40 && c[2] < 40,
            "expected red at x={x}, got {c:?}"
        );
    }
    // 6 px above the line: background.
    let s = t.to_screen([6.0, 5.0]);
    let c = px(&img, [s[0], s[1] - 6.0]);
    assert!(
        c.iter().take(3).all(|v| *v > 200),
        "expected background above the line, got {c:?}"
    );
    // Marker centre: blue.
    let c = px(&img, t.to_screen([7.5, 2.5]));
    assert!(c[2] > 200 && c[0] < 40, "expected blue marker, got {c:?}");
    // Black line at y = 8 between x = 4 and 5 survives the blow-up before it.
    let c = px(&img, t.to_screen([4.5, 8.0]));
    assert!(c[0] < 80, "expected black line, got {c:?}");
    // The fixed range holds: y = 10 maps to the top of the plot rect.
    assert!((t.to_screen([0.0, 10.0])[1] - f64::from(t.rect[1])).abs() < 1e-9);
}

#[test]
fn hidpi_uses_the_same_transform() {
    let Some(mut r) = test_renderer() else { return };
    let fig = one_panel(probe_plot());
    let ppp = 2.0;
    let img = r
        .render(
            &fig,
            &ImageOptions {
                width: W * 2,
                height: H * 2,
                pixels_per_point: ppp,
                sample_count: 1,
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
    let rect = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(W as f32, H as f32));
    let t = panel_layout(rect, &fig, 0, &FigureView::default())
        .expect("2D panel")
        .transform;
    let s = t.to_screen([6.0, 5.0]);
    let c = px(&img, [s[0] * 2.0, s[1] * 2.0]);
    assert!(c[0] > 200 && c[1] < 40, "expected red at 2x, got {c:?}");
}

#[test]
fn legend_has_one_entry_per_labelled_item_outside_the_data() {
    let plot = demo::demo_responses();
    let lay = layout_plot(&plot, [0.0, 0.0, 800.0, 500.0], None);
    let labelled_lines = plot.lines.iter().filter(|l| l.label.is_some()).count();
    let labelled_bands = plot.bands.iter().filter(|b| b.label.is_some()).count();
    assert_eq!(lay.legend.len(), labelled_lines + labelled_bands);
    for l in plot.lines.iter().filter_map(|l| l.label.as_ref()) {
        assert!(
            lay.legend.iter().any(|(e, _)| &e.label == l),
            "no legend entry for {l}"
        );
    }
    let lr = lay.legend_rect.expect("legend");
    let pr = lay.transform.rect;
    assert!(lr[0] >= pr[2], "legend {lr:?} overlaps plot area {pr:?}");
    for (_, p) in &lay.legend {
        assert!(p[1] > lr[1] && p[1] < lr[3]);
    }
    // An unlabelled plot has no legend.
    let mut bare = plot.clone();
    bare.lines.iter_mut().for_each(|l| l.label = None);
    bare.bands.clear();
    assert!(
        layout_plot(&bare, [0.0, 0.0, 800.0, 500.0], None)
            .legend_rect
            .is_none()
    );
}

#[test]
fn narrow_panel_puts_the_legend_in_the_emptiest_corner() {
    let mut plot = Plot2D {
        x_axis: Axis::new("t", "s").with_range(0.0, 10.0),
        y_axis: Axis::new("y", "").with_range(0.0, 10.0),
        ..Default::default()
    };
    // Data fills the top half and the bottom right; bottom left is empty.
    let mut pts = Vec::new();
    for i in 0..=100 {
        let x = i as f64 / 10.0;
        pts.push([x, 8.0 + (x * 2.0).sin()]);
    }
    plot.lines
        .push(LineSeries::new(pts, Color::BLACK).label("a rather long legend label"));
    plot.lines
        .push(LineSeries::new(vec![[9.5, 1.0], [10.0, 2.0]], Color::palette(0)).label("second"));
    let lay = layout_plot(&plot, [0.0, 0.0, 300.0, 300.0], None);
    let lr = lay.legend_rect.expect("legend");
    let pr = lay.transform.rect;
    assert!(
        lr[0] >= pr[0] && lr[2] <= pr[2] && lr[1] >= pr[1] && lr[3] <= pr[3],
        "legend {lr:?} not inside {pr:?}"
    );
    assert!(
        lr[0] < 0.5 * (pr[0] + pr[2]) && lr[1] > 0.5 * (pr[1] + pr[3]),
        "legend {lr:?} not bottom left of {pr:?}"
    );

    // With data in every corner the legend goes above the plot, which gives up
    // the height, instead of covering data.
    plot.lines
        .push(LineSeries::new(vec![[0.0, 0.5], [3.0, 1.5]], Color::palette(1)).label("third"));
    let lay = layout_plot(&plot, [0.0, 0.0, 300.0, 300.0], None);
    let lr = lay.legend_rect.expect("legend");
    let pr = lay.transform.rect;
    assert!(lr[3] <= pr[1], "legend {lr:?} not above the plot {pr:?}");
    assert!(
        lr[0] >= 0.0 && lr[2] <= 300.0,
        "legend {lr:?} outside the panel"
    );
    assert_eq!(lay.legend.len(), 3);
    for (_, p) in &lay.legend {
        assert!(p[0] >= lr[0] && p[0] < lr[2] && p[1] > lr[1] && p[1] < lr[3]);
    }
}

#[test]
fn a_short_strip_keeps_its_legend_in_columns_inside_it() {
    // Eight entries in a strip 140 points high: one column would overflow the strip
    // and rows above would take most of its height.
    let mut plot = Plot2D {
        x_axis: Axis::new("t", "s").with_range(0.0, 10.0),
        y_axis: Axis::new("y", "").with_range(-1.0, 1.0),
        ..Default::default()
    };
    for i in 0..8 {
        let y = -0.9 + 0.2 * f64::from(i);
        plot.lines.push(
            LineSeries::new(vec![[0.0, y], [10.0, y]], Color::palette(i as usize))
                .label(format!("series number {i}")),
        );
    }
    let lay = layout_plot(&plot, [0.0, 0.0, 380.0, 140.0], None);
    let lr = lay.legend_rect.expect("legend");
    let pr = lay.transform.rect;
    assert!(
        lr[1] >= pr[1] && lr[3] <= pr[3] && lr[0] >= pr[0] && lr[2] <= pr[2],
        "legend {lr:?} not inside the strip {pr:?}"
    );
    let columns: std::collections::BTreeSet<i64> = lay
        .legend
        .iter()
        .map(|(_, p)| p[0].round() as i64)
        .collect();
    assert!(columns.len() >= 2, "one column: {columns:?}");
}

#[test]
fn blank_images_are_detected() {
    let blank = RgbaImage {
        width: 64,
        height: 64,
        data: vec![255; 64 * 64 * 4],
    };
    assert!(check_not_blank(&blank, 0.01).is_err());
    let mut dotted = blank.clone();
    dotted.data[0..4].copy_from_slice(&[0, 0, 0, 255]);
    assert!(
        check_not_blank(&dotted, 0.01).is_err(),
        "one pixel is still nearly uniform"
    );
    let Some(mut r) = test_renderer() else { return };
    let img = r
        .render(
            &one_panel(probe_plot()),
            &ImageOptions {
                width: W,
                height: H,
                pixels_per_point: 1.0,
                sample_count: 1,
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
    check_not_blank(&img, 0.01).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn bad_input_gives_errors_not_panics() {
    let Some(mut r) = test_renderer() else { return };
    let fig = one_panel(probe_plot());
    let zero = r.render(
        &fig,
        &ImageOptions {
            width: 0,
            height: 10,
            pixels_per_point: 1.0,
            sample_count: 1,
        },
    );
    assert!(
        matches!(zero, Err(RenderError::InvalidSize { .. })),
        "{zero:?}"
    );
    let nan = r.render(
        &fig,
        &ImageOptions {
            width: 10,
            height: 10,
            pixels_per_point: f32::NAN,
            sample_count: 1,
        },
    );
    assert!(matches!(nan, Err(RenderError::InvalidScale(_))));
    let three = r.render(
        &fig,
        &ImageOptions {
            width: 10,
            height: 10,
            pixels_per_point: 1.0,
            sample_count: 3,
        },
    );
    assert!(matches!(
        three,
        Err(RenderError::UnsupportedSampleCount { .. })
    ));
    // Degenerate draw data renders.
    let mut plot = probe_plot();
    plot.lines
        .push(LineSeries::new(vec![[f64::NAN, f64::NAN]; 3], Color::BLACK).label("all NaN"));
    plot.heatmap = Some(Heatmap {
        nx: 3,
        ny: 3,
        values: vec![1.0; 4],
        x_range: (0.0, 1.0),
        y_range: (0.0, 1.0),
        colormap: Colormap::Viridis,
        value_range: None,
    });
    plot.x_axis.range = Some((5.0, 5.0));
    let surface = Surface3D {
        nx: 0,
        heights: vec![],
        ..demo::demo_surface()
    };
    let fig = Figure {
        title: Some("degenerate".into()),
        panels: vec![
            Panel {
                rect: [0.0, 0.0, 0.5, 1.0],
                content: PanelContent::Plot2D(Box::new(plot)),
            },
            Panel {
                rect: [0.5, 0.0, 1.0, 1.0],
                content: PanelContent::Surface3D(Box::new(surface)),
            },
            Panel {
                rect: [0.9, 0.9, 0.9, 0.9],
                content: PanelContent::Plot2D(Box::default()),
            },
        ],
    };
    r.render(
        &fig,
        &ImageOptions {
            width: W,
            height: H,
            pixels_per_point: 1.0,
            sample_count: 1,
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn missing_backend_reports_what_to_install() {
    // No Metal on Linux (and no DX12 off Windows): must be an error, not a panic.
    #[cfg(target_os = "linux")]
    {
        let e = HeadlessRenderer::with_backends(
            Some(wgpu::Backends::METAL),
            AdapterPreference::Software,
        )
        .err()
        .expect("no Metal adapter on Linux");
        let msg = e.to_string();
        assert!(matches!(e, RenderError::NoAdapter { .. }));
        assert!(
            msg.contains("mesa-vulkan-drivers") && msg.contains("WGPU_BACKEND"),
            "{msg}"
        );
    }
}

/// `s` alone in a W×H image, and the pixel where a point of its data space lands.
fn render_surface(
    r: &mut HeadlessRenderer,
    s: &Surface3D,
) -> (RgbaImage, impl Fn([f64; 3]) -> [f64; 2]) {
    let fig = Figure {
        title: None,
        panels: vec![Panel {
            rect: [0.0, 0.0, 1.0, 1.0],
            content: PanelContent::Surface3D(Box::new(s.clone())),
        }],
    };
    let img = r
        .render(
            &fig,
            &ImageOptions {
                width: W,
                height: H,
                pixels_per_point: 1.0,
                sample_count: 1,
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
    let area = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(W as f32, H as f32));
    let vr = figure::surface_viewport(s, area);
    let vp = s.camera.view_proj(vr.width() / vr.height());
    let zr = surface::height_range(s);
    let s = s.clone();
    let at = move |p: [f64; 3]| {
        let c = vp * surface::to_box(&s, zr, p).extend(1.0);
        let n = c.truncate() / c.w;
        [
            f64::from(vr.min.x + (n.x + 1.0) * 0.5 * vr.width()),
            f64::from(vr.min.y + (1.0 - n.y) * 0.5 * vr.height()),
        ]
    };
    (img, at)
}

#[test]
fn surface_is_drawn_where_the_camera_projects_it() {
    let Some(mut r) = test_renderer() else { return };
    let s = demo::demo_surface();
    let (img, at) = render_surface(&mut r, &s);
    // The middle of the surface (box centre column at the surface height).
    let p = at([
        5.0,
        std::f64::consts::PI,
        f64::from(s.heights[20 * s.nx + 30]),
    ]);
    let px_mid = px(&img, p);
    assert!(
        px_mid[..3].iter().any(|v| *v < 200),
        "expected shaded surface at {p:?}, got {px_mid:?}"
    );
    // Far above the surface: background.
    let area = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(W as f32, H as f32));
    let vr = figure::surface_viewport(&s, area);
    let top = px(&img, [f64::from(vr.center().x), f64::from(vr.min.y) + 3.0]);
    assert!(
        top[..3].iter().all(|v| *v > 240),
        "expected background, got {top:?}"
    );
}

/// A surface that flattens out at the bottom of its height range (a decayed real
/// mode) is drawn in the colormap's low end there, not whitened by a contour line
/// lying along the whole flat part.
#[test]
fn a_flat_stretch_at_the_range_end_is_not_one_contour_line() {
    let Some(mut r) = test_renderer() else { return };
    let mut s = demo::demo_surface();
    s.lines_3d.clear();
    s.colorbar = false;
    // a ramp over the first third in x, exactly 0 beyond
    for j in 0..s.ny {
        for i in 0..s.nx {
            let x = 10.0 * i as f64 / (s.nx - 1) as f64;
            s.heights[j * s.nx + i] = (1.0 - x / 3.0).max(0.0) as f32;
        }
    }
    let (img, at) = render_surface(&mut r, &s);
    // inside the flat part, away from the grid lines (grid cells are 1/10 of the box)
    for (x, y) in [(6.5, 1.2), (7.5, 3.5), (8.5, 5.0)] {
        let p = at([x, y, 0.0]);
        let v = px(&img, p);
        // viridis' low end is dark purple (68, 1, 84); a contour mixes 45 % white in
        assert!(
            v[1] < 60 && v[0] < 140,
            "flat part at ({x}, {y}) -> {p:?} is {v:?}, not the colormap's low end"
        );
    }
}

/// Drives the widget with synthetic pointer input (no GPU needed): a drag pans
/// the 2D panel, a double click resets it. This is the contract the explorer
/// relies on.
#[test]
fn drag_pans_and_double_click_resets() {
    use egui::{Event, PointerButton, Pos2, RawInput, Rect};
    let fig = one_panel(probe_plot());
    let mut view = FigureView::default();
    let ctx = egui::Context::default();
    let screen = Rect::from_min_size(Pos2::ZERO, egui::vec2(W as f32, H as f32));
    let frame = |events: Vec<Event>, view: &mut FigureView, time: f64| {
        let input = RawInput {
            screen_rect: Some(screen),
            events,
            time: Some(time),
            ..Default::default()
        };
        let out = ctx.run_ui(input, |ui| {
            paint_figure(ui, screen, &fig, view);
        });
        let mut out = out;
        out.textures_delta.clear();
        drop(ctx.tessellate(out.shapes, out.pixels_per_point));
    };
    let p0 = Pos2::new(200.0, 150.0);
    let button = |pos, pressed| Event::PointerButton {
        pos,
        button: PointerButton::Primary,
        pressed,
        modifiers: Default::default(),
    };
    frame(vec![Event::PointerMoved(p0)], &mut view, 0.0);
    frame(vec![button(p0, true)], &mut view, 0.1);
    frame(
        vec![Event::PointerMoved(p0 + egui::vec2(40.0, 0.0))],
        &mut view,
        0.2,
    );
    frame(
        vec![Event::PointerMoved(p0 + egui::vec2(80.0, 0.0))],
        &mut view,
        0.3,
    );
    frame(
        vec![button(p0 + egui::vec2(80.0, 0.0), false)],
        &mut view,
        0.4,
    );
    let (xr, yr) = view.panels[0].range.expect("drag sets a view range");
    assert!(
        xr.0 < 0.0 && xr.1 < 10.0,
        "dragging right moves the x range left: {xr:?}"
    );
    assert!(
        (yr.0 - 0.0).abs() < 1e-9 && (yr.1 - 10.0).abs() < 1e-9,
        "no vertical drag: {yr:?}"
    );
    // Double click resets.
    let p = p0 + egui::vec2(80.0, 0.0);
    frame(vec![button(p, true), button(p, false)], &mut view, 1.0);
    frame(vec![button(p, true), button(p, false)], &mut view, 1.1);
    assert_eq!(view.panels[0].range, None);
}
