//! A synthetic demo figure (smooth made-up curves, not the paper's equations)
//! that exercises every primitive: used by the snapshot tests, the bench and
//! `examples/render_demo.rs`.

use crate::render::Colormap;
use crate::render::Scale;
use crate::render::data::*;

const T_END: f64 = 30.0;

/// Root-locus-like panel: two complex branches and one real branch coloured by time.
pub fn demo_locus() -> Plot2D {
    let n = 400;
    let ts: Vec<f64> = (0..=n).map(|i| T_END * i as f64 / n as f64).collect();
    let branch = |sign: f64| -> Vec<[f64; 2]> {
        ts.iter()
            .map(|t| {
                let s = t / T_END;
                [
                    0.15 - 1.6 * s + 0.3 * (3.0 * s).sin(),
                    sign * (1.4 - 1.1 * s * s),
                ]
            })
            .collect()
    };
    let real: Vec<[f64; 2]> = ts
        .iter()
        .map(|t| [-0.1 - 2.2 * (t / T_END).powf(0.7), 0.0])
        .collect();
    let mapped = |pts: Vec<[f64; 2]>, label: Option<&str>| LineSeries {
        points: pts,
        color: LineColor::Mapped {
            values: ts.clone(),
            colormap: Colormap::Viridis,
            range: (0.0, T_END),
        },
        width_px: 2.5,
        dash: None,
        label: label.map(str::to_string),
        arrows: true,
    };
    let mut markers = Vec::new();
    for p in [branch(1.0)[0], branch(-1.0)[0], real[0]] {
        let mut m = Marker::new(p, MarkerShape::Cross, Color::BLACK);
        m.legend = Some("frozen root, hover".into());
        markers.push(m);
    }
    for p in [branch(1.0)[n], branch(-1.0)[n], real[n]] {
        let mut m = Marker::new(p, MarkerShape::Circle, Color::BLACK);
        m.legend = Some("frozen root, cruise".into());
        markers.push(m);
    }
    let tp = branch(1.0)[160];
    let mut d = Marker::new(tp, MarkerShape::Diamond, Color::palette(1));
    d.filled = true;
    d.label = Some("t = 12.0 s".into());
    d.legend = Some("transition point".into());
    markers.push(d);
    let zeta = 0.5f64;
    let ray = |s: f64| RefLine {
        kind: RefLineKind::Ray {
            origin: [0.0, 0.0],
            toward: [-zeta, s * (1.0 - zeta * zeta).sqrt()],
        },
        color: Color::GRAY,
        width_px: 1.0,
        dash: Some(vec![4.0, 4.0]),
        label: None,
    };
    Plot2D {
        title: "Root locus".into(),
        x_axis: Axis::new("Re λ", "1/s"),
        y_axis: Axis::new("Im λ", "1/s"),
        lines: vec![
            mapped(branch(1.0), Some("root branch")),
            mapped(branch(-1.0), None),
            mapped(real, None),
        ],
        markers,
        ref_lines: vec![
            RefLine {
                width_px: 1.5,
                ..RefLine::new(RefLineKind::Vertical(0.0), Color::rgb(60, 60, 60))
            },
            ray(1.0),
            ray(-1.0),
            RefLine {
                dash: Some(vec![1.5, 3.0]),
                ..RefLine::new(
                    RefLineKind::Circle {
                        center: [0.0, 0.0],
                        radius: 1.0,
                    },
                    Color::GRAY,
                )
            },
        ],
        colorbar: Some(ColorBar {
            colormap: Colormap::Viridis,
            range: (0.0, T_END),
            label: "time".into(),
            unit: "s".into(),
            scale: Scale::Linear,
        }),
        extra_legend: vec![
            LegendEntry {
                label: "ζ = 0.5".into(),
                color: Color::GRAY,
                dash: Some(vec![4.0, 4.0]),
                kind: LegendKind::Line,
            },
            LegendEntry {
                label: "ωn = 1 rad/s".into(),
                color: Color::GRAY,
                dash: Some(vec![1.5, 3.0]),
                kind: LegendKind::Line,
            },
        ],
        equal_aspect: true,
        ..Default::default()
    }
}

/// Response panel: five approximations with their own colour and dash, one of
/// which blows up (clipped by the fixed y range, then NaN).
pub fn demo_responses() -> Plot2D {
    let n = 1200;
    let t: Vec<f64> = (0..=n).map(|i| T_END * i as f64 / n as f64).collect();
    let exact = |t: f64| (-0.08 * t).exp() * (1.3 * t - 0.01 * t * t).cos();
    let series =
        |f: &dyn Fn(f64) -> f64| -> Vec<[f64; 2]> { t.iter().map(|&t| [t, f(t)]).collect() };
    let blowup: Vec<[f64; 2]> = t
        .iter()
        .map(|&t| {
            if (t - 20.0).abs() < 0.3 {
                [t, f64::NAN]
            } else {
                [t, exact(t) + 0.02 * t / (20.0 - t)]
            }
        })
        .collect();
    Plot2D {
        title: "Response".into(),
        x_axis: Axis::new("t", "s"),
        y_axis: Axis::new("w", "m/s").with_range(-1.2, 1.2),
        lines: vec![
            LineSeries::new(series(&exact), Color::BLACK)
                .label("exact")
                .width(2.0),
            LineSeries::new(
                series(&|t| (-0.07 * t).exp() * (1.3 * t).cos()),
                Color::palette(0),
            )
            .label("frozen")
            .dash(&[8.0, 4.0]),
            LineSeries::new(
                series(&|t| (-0.09 * t).exp() * (1.28 * t - 0.012 * t * t).cos()),
                Color::palette(1),
            )
            .label("fast")
            .dash(&[2.0, 3.0]),
            LineSeries::new(
                series(&|t| exact(t) * (1.0 + 0.03 * (0.5 * t).sin())),
                Color::palette(2),
            )
            .label("composite")
            .dash(&[10.0, 3.0, 2.0, 3.0]),
            LineSeries::new(blowup, Color::palette(4))
                .label("composite γ=1")
                .width(1.5),
        ],
        bands: vec![
            VBand {
                x0: 11.5,
                x1: 12.5,
                color: Color::palette(3).with_alpha(60),
                label: Some("transition point".into()),
            },
            VBand {
                x0: 19.7,
                x1: 20.3,
                color: Color::palette(6).with_alpha(40),
                label: Some("singular point".into()),
            },
        ],
        ref_lines: vec![RefLine::new(RefLineKind::Horizontal(0.0), Color::GRAY)],
        cursor_x: Some(8.0),
        ..Default::default()
    }
}

/// Extended-space surface with a trajectory on it.
pub fn demo_surface() -> Surface3D {
    let (nx, ny) = (60, 40);
    let f = |x: f64, y: f64| ((-0.15 * x).exp() * (y).cos()) as f32;
    let mut heights = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let x = 10.0 * i as f64 / (nx - 1) as f64;
            let y = std::f64::consts::TAU * j as f64 / (ny - 1) as f64;
            heights.push(f(x, y));
        }
    }
    let traj: Vec<[f64; 3]> = (0..=400)
        .map(|k| {
            let x = 10.0 * k as f64 / 400.0;
            let y = (1.9 * x) % std::f64::consts::TAU;
            [x, y, f64::from(f(x, y))]
        })
        .collect();
    // Break the trajectory where the phase wraps, so no line crosses the surface.
    let mut pts = Vec::new();
    for w in traj.windows(2) {
        pts.push(w[0]);
        if w[1][1] < w[0][1] {
            pts.push([f64::NAN; 3]);
        }
    }
    Surface3D {
        title: "Extended space".into(),
        nx,
        ny,
        heights,
        x_range: (0.0, 10.0),
        y_range: (0.0, std::f64::consts::TAU),
        z_range: None,
        colormap: Colormap::Viridis,
        x_axis: Axis::new("τ₀", ""),
        y_axis: Axis::new("fast phase", "rad"),
        z_axis: Axis::new("y", ""),
        lines_3d: vec![Line3D {
            points: pts,
            color: Color::palette(1),
            width_px: 2.5,
            label: Some("trajectory".into()),
        }],
        camera: OrbitCamera::default(),
        colorbar: true,
    }
}

/// Variable impulse response as a heatmap.
pub fn demo_heatmap() -> Plot2D {
    let (nx, ny) = (120, 120);
    let mut values = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let tau = T_END * i as f64 / (nx - 1) as f64;
            let t = T_END * j as f64 / (ny - 1) as f64;
            let v = if t >= tau {
                (-(t - tau) * 0.12).exp() * (1.2 * (t - tau)).cos()
            } else {
                f64::NAN
            };
            values.push(v as f32);
        }
    }
    Plot2D {
        title: "Variable impulse response".into(),
        x_axis: Axis::new("impulse time τ", "s"),
        y_axis: Axis::new("observation time t", "s"),
        heatmap: Some(Heatmap {
            nx,
            ny,
            values,
            x_range: (0.0, T_END),
            y_range: (0.0, T_END),
            colormap: Colormap::Diverging,
            value_range: Some((-1.0, 1.0)),
        }),
        colorbar: Some(ColorBar {
            colormap: Colormap::Diverging,
            range: (-1.0, 1.0),
            label: "g(t, τ)".into(),
            unit: "".into(),
            scale: Scale::Linear,
        }),
        ..Default::default()
    }
}

/// All four panels in a 2×2 report figure.
pub fn demo_figure() -> Figure {
    let p = |rect, content| Panel { rect, content };
    Figure {
        title: None,
        panels: vec![
            p(
                [0.0, 0.0, 0.5, 0.5],
                PanelContent::Plot2D(Box::new(demo_locus())),
            ),
            p(
                [0.5, 0.0, 1.0, 0.5],
                PanelContent::Plot2D(Box::new(demo_responses())),
            ),
            p(
                [0.0, 0.5, 0.5, 1.0],
                PanelContent::Surface3D(Box::new(demo_surface())),
            ),
            p(
                [0.5, 0.5, 1.0, 1.0],
                PanelContent::Plot2D(Box::new(demo_heatmap())),
            ),
        ],
    }
}
