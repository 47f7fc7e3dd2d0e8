//! The variable impulse response of paper Fig. 11 (Eq. 4.27): ỹ(t, t_i) over the
//! plane of impulse time and observation time, as a colour map.

use super::locus::output_name;
use super::{FLAT_BELOW, LOG_DECADES, Style, ViewOptions};
use crate::analysis::Solution;
use crate::render::{
    Axis, Color, ColorBar, Colormap, Heatmap, Plot2D, RefLine, RefLineKind, Scale, TextLabel,
};

/// Below this many samples the map's cells are seconds wide and it shows little but
/// the diagonal: it says so.
const MIN_SAMPLES: usize = 8;

/// Where more than this share of the map is white on a linear colour scale (|ỹ|
/// below 1 % of the 98th percentile), it is coloured on a signed log scale. The
/// percentile keeps one corner of growth at hover from bleaching the map, but a
/// response that grows over the whole window (an unseen 2-DOF θ case whose pitch
/// diverges: ỹ to 1.6e7 at late t from early t_i) makes the late rows that
/// percentile, and ¾ of the map was white. The paper's cases are white on at most
/// a third of theirs.
pub const FLAT_SHARE: f64 = 0.5;

/// The map's colour scale from its sorted magnitudes and the linear scale's
/// range `vmax`: linear, or a signed log where most of the map would be white
/// ([`FLAT_SHARE`]).
fn colour_scale(sorted_mags: &[f64], vmax: f64) -> Scale {
    let white = sorted_mags.partition_point(|&m| m < FLAT_BELOW * vmax);
    let peak = sorted_mags.last().copied().unwrap_or(0.0);
    if (white as f64) > FLAT_SHARE * sorted_mags.len() as f64 {
        Scale::symlog_below(peak, LOG_DECADES)
    } else {
        Scale::Linear
    }
}

pub fn impulse_plot(sol: &Solution, opts: &ViewOptions) -> Plot2D {
    let len = sol.t.len();
    let g = opts.impulse_grid.clamp(8, 600).min(len.max(2));
    let idx = |a: usize| ((a as f64 / (g - 1) as f64) * (len - 1) as f64).round() as usize;
    // ỹ in f64 first: growth over a long window can exceed f32's 3.4e38 (the
    // property test's random 3-DOF u case from hover, 38 s on a 2-sample grid), and
    // such a cell had been cast to an infinity, drawn as a hole; the colour scale is
    // chosen on these, and the drawn values saturate
    let mut exact = vec![f64::NAN; g * g];
    for a in 0..g {
        let i = idx(a);
        let Some(c) = sol.impulse_coefficients(i) else {
            continue;
        };
        for b in a..g {
            if let Some(y) = sol.impulse_eval(&c, i, idx(b)).filter(|y| y.is_finite()) {
                exact[b * g + a] = y;
            }
        }
    }
    // symmetric colour range from the 98th percentile of |ỹ|: growth at hover would
    // otherwise leave everything else white
    let mut mags: Vec<f64> = exact
        .iter()
        .filter(|v| v.is_finite())
        .map(|v| v.abs())
        .collect();
    mags.sort_by(f64::total_cmp);
    let mut vmax = mags
        .get(((mags.len() as f64) * 0.98) as usize)
        .or(mags.last())
        .copied()
        .unwrap_or(1.0)
        .max(1e-12);
    let scale = colour_scale(&mags, vmax);
    if let Scale::SymLog { .. } = scale {
        vmax = scale.forward(mags.last().copied().unwrap_or(1.0));
    }
    let values: Vec<f32> = exact.iter().map(|&v| scale.drawn_f32(v)).collect();
    let t0 = sol.t.first().copied().unwrap_or(0.0);
    let t1 = sol.t.last().copied().unwrap_or(1.0).max(t0 + 1e-9);
    let name = output_name(sol);
    let mut plot = Plot2D {
        title: format!("Variable impulse response y(t, t_i) of {name} (Eq. 4.27)"),
        x_axis: Axis::new("impulse time t_i", "s").with_range(t0, t1),
        y_axis: Axis::new("observation time t", "s").with_range(t0, t1),
        heatmap: Some(Heatmap {
            nx: g,
            ny: g,
            values,
            x_range: (t0, t1),
            y_range: (t0, t1),
            colormap: Colormap::Diverging,
            value_range: Some((-vmax, vmax)),
        }),
        colorbar: Some(ColorBar {
            colormap: Colormap::Diverging,
            range: (-vmax, vmax),
            label: scale.labelled(&format!(
                "y(t, t_i), unit impulse in d^(n-1){name}/dt^(n-1)"
            )),
            unit: String::new(),
            scale,
        }),
        ..Default::default()
    };
    // nothing finite to colour (e.g. time.start is a singular point, so no clocks or
    // amplitudes), or a grid too short to show a map (2 samples had drawn the
    // diagonal alone): say so in the plot rather than leave it blank
    let note = if mags.is_empty() {
        Some("empty: the composite has no clocks or amplitudes (see the warnings)".into())
    } else {
        (len < MIN_SAMPLES)
            .then(|| format!("{len} samples: too few for a map (at least {MIN_SAMPLES})"))
    };
    if let Some(text) = note {
        plot.annotations.push(TextLabel {
            pos: [t0 + 0.04 * (t1 - t0), t0 + 0.75 * (t1 - t0)],
            text,
            color: Color::rgb(90, 90, 90),
        });
    }
    plot.ref_lines.push(RefLine {
        label: Some("t = t_i".into()),
        ..RefLine::new(
            RefLineKind::Through {
                from: [t0, t0],
                to: [t1, t1],
            },
            Color::rgb(90, 90, 90),
        )
    });
    for tp in &sol.transition_points {
        plot.ref_lines.push(RefLine {
            dash: Some(vec![4.0, 4.0]),
            label: Some("transition point".into()),
            ..RefLine::new(RefLineKind::Vertical(tp.t), Style::TRANSITION)
        });
    }
    // an impulse in y^(n−1) next to a singular point is a large state (O⁻¹ is
    // unbounded there), so its column of the map stands out as a streak: the line
    // says why (on the caption's 3-DOF u case, t_s = 22.86 s, it read as an artefact)
    for sp in &sol.singular_points {
        plot.ref_lines.push(RefLine {
            dash: Some(vec![2.0, 3.0]),
            label: Some("singular point (det O = 0)".into()),
            ..RefLine::new(RefLineKind::Vertical(sp.t), Style::SINGULAR)
        });
    }
    plot
}
