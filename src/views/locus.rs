//! The complex-plane root locus (paper Figs. 4, 7, 9).

use super::{Style, ViewOptions, robust_range, sample_at};
use crate::analysis::Solution;
use crate::render::{
    Axis, Color, ColorBar, Colormap, LineColor, LineSeries, Marker, MarkerShape, Plot2D, RefLine,
    RefLineKind, Scale,
};

/// Marker colour of the complex turning points' near-coalescences.
pub(super) const COMPLEX_TP: Color = Color::rgb(204, 121, 167);

/// How far out (in widths of the central 99 % of the roots) a named point still
/// widens the view: a start root next to a pole is left out, as the cut branch is.
const NAMED_REACH: f64 = 2.0;

/// Damping ratios and natural frequencies of the optional grid.
const ZETAS: [f64; 3] = [0.2, 0.5, 0.8];

pub fn locus_plot(sol: &Solution, opts: &ViewOptions) -> Plot2D {
    let t0 = sol.t.first().copied().unwrap_or(0.0);
    let t1 = sol.t.last().copied().unwrap_or(1.0);
    let trange = (t0, t1.max(t0 + 1e-9));
    let mut plot = Plot2D {
        // (with no roots anywhere the title says so: an empty plane says nothing)
        title: if sol.roots.iter().all(Option::is_none) {
            format!(
                "Characteristic roots of the {} equation: none, no equation (see the warnings)",
                output_name(sol)
            )
        } else {
            format!(
                "Characteristic roots k_i(t) of the {} equation",
                output_name(sol)
            )
        },
        x_axis: Axis::new("Re k", "1/s"),
        y_axis: Axis::new("Im k", "1/s"),
        equal_aspect: true,
        colorbar: Some(ColorBar {
            colormap: Colormap::Viridis,
            range: trange,
            label: "time".into(),
            unit: "s".into(),
            scale: Scale::Linear,
        }),
        ..Default::default()
    };
    // the stability boundary and the real axis
    plot.ref_lines.push(RefLine {
        width_px: 1.5,
        label: Some("stability boundary (Re k = 0)".into()),
        ..RefLine::new(RefLineKind::Vertical(0.0), Color::rgb(60, 60, 60))
    });
    plot.ref_lines.push(RefLine::new(
        RefLineKind::Horizontal(0.0),
        Color::rgb(170, 170, 170),
    ));

    for (i, b) in sol.locus.iter().enumerate() {
        let mut pts = Vec::with_capacity(b.points.len());
        let mut vals = Vec::with_capacity(b.points.len());
        for p in &b.points {
            match p {
                Some((t, k)) => {
                    pts.push([k.re, k.im]);
                    vals.push(*t);
                }
                None => {
                    pts.push([f64::NAN, f64::NAN]);
                    vals.push(f64::NAN);
                }
            }
        }
        let mut line = LineSeries::new(pts, Color::BLACK).width(2.5).arrows();
        line.color = LineColor::Mapped {
            values: vals,
            colormap: Colormap::Viridis,
            range: trange,
        };
        if i == 0 {
            line.label = Some("root branch (colour: time)".into());
        }
        plot.lines.push(line);
    }

    // frozen roots at hover (start) and cruise (end)
    let first = sol.roots.iter().flatten().next();
    let last = sol.roots.iter().rev().flatten().next();
    if let Some(r) = first {
        for k in r {
            plot.markers.push(Marker {
                size_px: 12.0,
                legend: Some(format!("start, t = {} s (×)", fmt(t0))),
                ..Marker::new([k.re, k.im], MarkerShape::Cross, Color::BLACK)
            });
        }
    }
    if let Some(r) = last {
        for k in r {
            plot.markers.push(Marker {
                size_px: 12.0,
                legend: Some(format!("end, t = {} s (o)", fmt(t1))),
                ..Marker::new([k.re, k.im], MarkerShape::Circle, Color::BLACK)
            });
        }
    }
    for tp in &sol.transition_points {
        plot.markers.push(Marker {
            size_px: 12.0,
            filled: true,
            label: Some(format!("t = {:.2} s", tp.t)),
            legend: Some("transition point (double root)".into()),
            ..Marker::new(
                [tp.root.re, tp.root.im],
                MarkerShape::Diamond,
                Style::TRANSITION,
            )
        });
    }
    // complex turning points: the two branches' closest approach at Re t*, with η
    // printed for those the bridge integrates across (η ≤ ETA_BRIDGE): the weak ones
    // are many where A(t) has a complex pole (17 on one unseen case), and their
    // labels had covered the strong ones' and each other
    for ct in &sol.complex_turning_points {
        let labelled = ct.eta <= crate::analysis::bridge::ETA_BRIDGE;
        let Some(j) = sample_at(sol, ct.t.re) else {
            continue;
        };
        let Some(r) = &sol.roots[j] else { continue };
        let (a, b) = ct.branches;
        let (Some(ka), Some(kb)) = (r.get(a), r.get(b)) else {
            continue;
        };
        for (m, k) in [ka, kb].into_iter().enumerate() {
            plot.markers.push(Marker {
                size_px: 11.0,
                filled: false,
                label: (m == 0 && labelled).then(|| format!("η = {}", fmt(ct.eta))),
                legend: Some("complex turning point (closest approach at Re t*)".into()),
                ..Marker::new([k.re, k.im], MarkerShape::Triangle, COMPLEX_TP)
            });
        }
    }
    // the points the legend names (start, end, transition and complex turning
    // points), which the view must show; the cursor's roots move with the cursor and
    // do not rescale the plane
    let named: Vec<[f64; 2]> = plot.markers.iter().map(|m| m.pos).collect();
    if let Some(tc) = opts.cursor_t
        && let Some(j) = sample_at(sol, tc)
        && let Some(r) = &sol.roots[j]
    {
        for k in r {
            plot.markers.push(Marker {
                size_px: 11.0,
                filled: true,
                legend: Some(format!("roots at t = {:.2} s", sol.t[j])),
                ..Marker::new([k.re, k.im], MarkerShape::Circle, Style::CURSOR)
            });
        }
    }

    // Ranges: the central 99 % of the sampled roots (a branch through ∞ at a
    // singular point would otherwise crush the plane), always including Re k = 0 and
    // the named points within reach (an unseen 3-DOF w case from V = 5 ft/s on a
    // tanh law: its complex pair's start at Im k = ±1.18 lay in the 0.5 % cut off,
    // and the start crosses the legend names were outside the view).
    let re = sol
        .roots
        .iter()
        .flatten()
        .flat_map(|r| r.iter().map(|k| k.re));
    let im = sol
        .roots
        .iter()
        .flatten()
        .flat_map(|r| r.iter().map(|k| k.im));
    let mut xr = robust_range(re.chain([0.0]), 0.99, 0.08).unwrap_or((-1.0, 1.0));
    xr.0 = xr.0.min(-0.05);
    xr.1 = xr.1.max(0.05);
    let yr = robust_range(im.chain([0.0]), 0.99, 0.08).unwrap_or((-1.0, 1.0));
    let mut ym = yr.0.abs().max(yr.1.abs()).max(0.05);
    let width = (xr.1 - xr.0).max(2.0 * ym);
    let (reach, pad) = (NAMED_REACH * width, 0.04 * width);
    for [x, y] in named {
        // (a point next to a pole, far out, would crush the plane as the cut
        // branch would: left out)
        if x.is_finite() && y.is_finite() && x.abs().max(y.abs()) <= reach {
            xr = (xr.0.min(x - pad), xr.1.max(x + pad));
            ym = ym.max(y.abs() + pad);
        }
    }
    plot.x_axis.range = Some(xr);
    plot.y_axis.range = Some((-ym, ym));

    if opts.damping_grid {
        let reach = xr.0.abs().max(ym) * 2.0;
        for (n, z) in ZETAS.iter().enumerate() {
            let s = (1.0 - z * z).sqrt();
            for sign in [1.0, -1.0] {
                plot.ref_lines.push(RefLine {
                    dash: Some(vec![4.0, 4.0]),
                    label: (sign > 0.0 && n == 1).then(|| "ζ = 0.2, 0.5, 0.8".to_string()),
                    ..RefLine::new(
                        RefLineKind::Ray {
                            origin: [0.0, 0.0],
                            toward: [-z * reach, sign * s * reach],
                        },
                        Color::rgb(175, 175, 175),
                    )
                });
            }
        }
        let step = nice_step(xr.0.abs().max(ym) / 3.0);
        for m in 1..=3 {
            plot.ref_lines.push(RefLine {
                dash: Some(vec![1.5, 3.0]),
                label: (m == 1).then(|| {
                    format!(
                        "ωn = {}, {}, {} rad/s",
                        fmt(step),
                        fmt(2.0 * step),
                        fmt(3.0 * step)
                    )
                }),
                ..RefLine::new(
                    RefLineKind::Circle {
                        center: [0.0, 0.0],
                        radius: step * m as f64,
                    },
                    Color::rgb(190, 190, 190),
                )
            });
        }
    }
    plot
}

/// A number for a label: at most 4 significant digits, no float noise.
pub fn fmt(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{x:.2e}");
    }
    let digits = (3 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn nice_step(x: f64) -> f64 {
    let p = 10f64.powf(x.log10().floor());
    let m = x / p;
    let m = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    m * p
}

pub(super) fn output_name(sol: &Solution) -> &'static str {
    match sol.output {
        Some(crate::model::Output::U) => "u",
        Some(crate::model::Output::W) => "w",
        Some(crate::model::Output::Theta) => "θ",
        None => "output",
    }
}
