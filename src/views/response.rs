//! The responses (paper Figs. 5, 6, 8, 10): the output with its approximations, their
//! errors, and the exact state u, w, θ and V(t) on a shared time axis.

use super::locus::output_name;
use super::{FLAT_BELOW, LOG_DECADES, Style, ViewOptions};
use crate::analysis::{Solution, relative_rms_error};
use crate::render::layout::legend_entry_width;
use crate::render::{
    Axis, Color, LineSeries, Panel, PanelContent, Plot2D, RefLine, RefLineKind, Scale, VBand,
};

/// The bridged approximation's line and its windows' shading: the palette's sky blue
/// (it had the γ = 1 sum's reddish purple, told apart by the dash alone, and in the
/// error strip the two were hard to tell from each other and from the fast clock's
/// vermillion).
const BRIDGED: Color = Color::PALETTE[5];
const BRIDGED_DASH: [f32; 4] = [3.0, 2.0, 3.0, 6.0];
const BRIDGE_BAND: Color = BRIDGED.with_alpha(28);

/// Points (t, y) of a line, NaN (a gap) where y does not exist.
pub(super) fn series(t: &[f64], y: impl Iterator<Item = Option<f64>>) -> Vec<[f64; 2]> {
    t.iter()
        .zip(y)
        .map(|(&t, v)| [t, v.unwrap_or(f64::NAN)])
        .collect()
}

/// [`series`] with its values drawn on `scale` ([`Scale::drawn`]).
pub(super) fn scaled(
    t: &[f64],
    y: impl Iterator<Item = Option<f64>>,
    scale: Scale,
) -> Vec<[f64; 2]> {
    series(t, y.map(|v| v.map(|x| scale.drawn(x))))
}

/// A strip whose values stay below [`FLAT_BELOW`] of their peak over more than this
/// share of the window from its start is drawn on the signed log scale: a response
/// that diverges through decades (an unseen 2-DOF θ case, k = 0.415 at start, θ to
/// −8e4 rad) was a flat line for its first 22 of 34 s and then a wall, so the part
/// where the approximations do or do not follow it could not be seen. A decaying
/// response, largest early, is never past it (every paper case keeps its linear
/// strips), and a growth that shows within the first half stays linear too.
pub const FLAT_SHARE: f64 = 0.5;

/// [`FLAT_SHARE`] for a line that oscillates ([`OSCILLATING`] sign changes or
/// more): on a log scale each swing through zero is drawn as a near-vertical
/// edge, a growing oscillation as a square wave (an unseen case from 10 to 3000 rad
/// over 40 s, flat for 53 % of it), which reads less at a glance than its linear
/// picture; only an oscillation that stays flat for most of the window switches
/// (as the extended-space surface's
/// [`super::surface::FLAT_SHARE_OSCILLATORY`]).
pub const FLAT_SHARE_OSCILLATING: f64 = 0.8;

/// Sign changes (of values beyond the log scale's near-linear band) that make a
/// line oscillating for [`FLAT_SHARE_OSCILLATING`]: more than a response that
/// turns over once or twice (a pitch that swings up and then diverges down).
pub const OSCILLATING: usize = 3;

/// The scale of a strip drawing `lines`: [`Scale::Linear`], or the signed log scale
/// of [`LOG_DECADES`] below their peak where every line stays below [`FLAT_BELOW`]
/// of that peak for more than [`FLAT_SHARE`] of the window
/// ([`FLAT_SHARE_OSCILLATING`] if one of them oscillates). (Run whenever the
/// strips are built, every frame the explorer's cursor moves: a pass or two over
/// the samples, nothing collected.)
pub fn growth_scale(lines: &[&[Option<f64>]]) -> Scale {
    fn finite(a: &[Option<f64>]) -> impl Iterator<Item = f64> + '_ {
        a.iter().filter_map(|y| y.filter(|v| v.is_finite()))
    }
    let peak = lines
        .iter()
        .flat_map(|a| finite(a))
        .fold(0.0f64, |m, y| m.max(y.abs()));
    let scale = Scale::symlog_below(peak, LOG_DECADES);
    let Scale::SymLog { linear } = scale else {
        return Scale::Linear;
    };
    let len = lines.iter().map(|a| a.len()).max().unwrap_or(0);
    let first_visible = lines
        .iter()
        .filter_map(|a| {
            a.iter()
                .position(|y| y.is_some_and(|v| v.abs() >= FLAT_BELOW * peak))
        })
        .min()
        .unwrap_or(0);
    // the signs of the values beyond the near-linear band, counted where they flip
    let sign_changes = |a: &[Option<f64>]| {
        finite(a)
            .filter(|v| v.abs() > linear)
            .map(|v| v > 0.0)
            .fold((0usize, None), |(n, last), s| {
                (n + usize::from(last.is_some_and(|l| l != s)), Some(s))
            })
            .0
    };
    let share = if lines.iter().any(|a| sign_changes(a) >= OSCILLATING) {
        FLAT_SHARE_OSCILLATING
    } else {
        FLAT_SHARE
    };
    if first_visible as f64 > share * len as f64 {
        scale
    } else {
        Scale::Linear
    }
}

/// The drawn range of the response strip on `scale` around the data range (`lo`,
/// `hi`, zero among them): 0.3 of the larger |bound| beyond each (linear), or a
/// tenth of the larger drawn |bound| (signed log: 0.6 of a decade, room for an
/// approximation up to [`OFF_SCALE`] × the peak, 0.41 decade above it, and no
/// half-plot below zero for a response of one sign).
fn padded_range(scale: Scale, lo: f64, hi: f64) -> (f64, f64) {
    let (dlo, dhi) = (scale.forward(lo), scale.forward(hi));
    let m = (-dlo).max(dhi).max(1e-12);
    let pad = match scale {
        Scale::Linear => 0.3,
        Scale::SymLog { .. } => 0.1,
    };
    (dlo - pad * m, dhi + pad * m)
}

fn time_axis(sol: &Solution) -> Axis {
    let t0 = sol.t.first().copied().unwrap_or(0.0);
    let t1 = sol.t.last().copied().unwrap_or(1.0);
    Axis::new("t", "s").with_range(t0, t1.max(t0 + 1e-9))
}

/// Transition and singular points as bands (1 % of the window wide, so that they
/// show at any zoom) over the bridge windows' wide ones, the cursor, and the zero
/// line.
fn decorate(plot: &mut Plot2D, sol: &Solution, opts: &ViewOptions) {
    let t0 = sol.t.first().copied().unwrap_or(0.0);
    let t1 = sol.t.last().copied().unwrap_or(1.0);
    let w = 0.005 * (t1 - t0);
    // the bridge windows first: drawn over the events' narrow bands, their grey had
    // washed the transition points' orange out to the singular points' grey
    for &(a, b) in &sol.bridge_windows {
        plot.bands.push(VBand {
            x0: a,
            x1: b,
            color: BRIDGE_BAND,
            label: Some("bridge window (state equations integrated)".into()),
        });
    }
    for tp in &sol.transition_points {
        plot.bands.push(VBand {
            x0: tp.t - w,
            x1: tp.t + w,
            color: Style::TRANSITION.with_alpha(70),
            label: Some("transition point".into()),
        });
    }
    for sp in &sol.singular_points {
        plot.bands.push(VBand {
            x0: sp.t - w,
            x1: sp.t + w,
            color: Style::SINGULAR.with_alpha(90),
            label: Some("singular point".into()),
        });
    }
    plot.ref_lines.push(RefLine::new(
        RefLineKind::Horizontal(0.0),
        Color::rgb(170, 170, 170),
    ));
    plot.cursor_x = opts.cursor_t;
}

/// The least and greatest finite values, with zero: a range that shows the zero line.
fn range_with_zero(v: impl Iterator<Item = f64>) -> (f64, f64) {
    v.filter(|y| y.is_finite())
        .fold((0.0f64, 0.0f64), |(lo, hi), y| (lo.min(y), hi.max(y)))
}

/// Below this fraction of the exact response's peak the γ = 1 sum counts as zero.
const GAMMA1_ZERO: f64 = 1e-3;

/// The γ = 1 sum is ≈ 0 (below [`GAMMA1_ZERO`] of the exact response's peak) on at
/// least nine in ten of its samples from the first singular point to the next one
/// (or the window's end): export.md continues every branch's (∂F/∂k)^{−1/2} along
/// t + i0 there, which turns all of them by a quarter turn the same way, so a sum
/// that was real before t_s has a real part of zero after it, up to the next
/// transition point (and small past it on the paper's cases). The legend says so,
/// so that the flat line reads as the convention, not as a failure of the program.
pub fn gamma1_vanishes_past_singular(sol: &Solution) -> bool {
    let Some(ts) = sol.singular_points.first().map(|p| p.t) else {
        return false;
    };
    let next = sol
        .singular_points
        .iter()
        .map(|p| p.t)
        .filter(|&x| x > ts)
        .fold(f64::INFINITY, f64::min);
    let peak = crate::analysis::max_abs(&sol.responses.exact);
    let values: Vec<f64> = sol
        .t
        .iter()
        .zip(&sol.responses.composite_gamma1)
        .filter(|(t, _)| **t > ts && **t < next)
        .filter_map(|(_, y)| *y)
        .collect();
    let zero = values
        .iter()
        .filter(|y| y.abs() <= GAMMA1_ZERO * peak)
        .count();
    values.len() >= 10 && 10 * zero >= 9 * values.len()
}

/// An approximation is drawn up to the first sample where |y| exceeds this many
/// times the exact response's peak (twice the response strip's half-height of
/// 1.3 peaks) and not beyond; its legend entry says from when. The frozen
/// solution grows without bound (the hover is oscillatory-unstable), and drawn on,
/// its swings through the strip stood as a comb of steep dashed strokes every
/// half-period, which read as event markers (Table 1's 3-DOF u M_w (ii) case from
/// 13 s on, in both strips).
pub const OFF_SCALE: f64 = 2.6;

/// The first sample of `a` beyond [`OFF_SCALE`] × `peak`.
pub fn off_scale_from(a: &[Option<f64>], peak: f64) -> Option<usize> {
    a.iter()
        .position(|y| y.is_some_and(|y| !(y.abs() <= OFF_SCALE * peak)))
}

/// An approximation's samples and the one it goes off scale at ([`off_scale_from`]).
type Cut<'a> = (&'a [Option<f64>], Option<usize>);

/// `a` up to sample `cut` (included), null after it.
fn up_to(a: &[Option<f64>], cut: Option<usize>) -> impl Iterator<Item = Option<f64>> + '_ {
    let end = cut.unwrap_or(usize::MAX);
    a.iter()
        .enumerate()
        .map(move |(j, y)| if j <= end { *y } else { None })
}

/// An approximation null on this fraction of the samples or more says so in its
/// legend entry (the nulls next to a singular or transition point, a few samples,
/// stay below it).
const NULL_NOTE: f64 = 0.05;

/// The response strips inside `area` (normalized figure rect). `full` adds the
/// state and V(t) strips beneath.
pub fn response_panels(
    sol: &Solution,
    opts: &ViewOptions,
    area: [f32; 4],
    full: bool,
) -> Vec<Panel> {
    let t = &sol.t;
    let r = &sol.responses;
    let name = output_name(sol);
    let unit = sol.output.map(|o| o.unit()).unwrap_or("");
    // The response's range: the exact response's, with zero, and 0.3 of its peak
    // either side for the approximations. (±1.3 × the peak had left half the plot
    // empty for a response of one sign: an unseen 2-DOF u case growing to 3e5.)
    let (lo, hi) = range_with_zero(r.exact.iter().flatten().copied());
    let ymax = (-lo).max(hi).max(1e-12);
    // one scale for the response and its errors, from the exact response
    let scale = growth_scale(&[&r.exact]);
    // (an approximation null at every sample is said to be, not left to an entry
    // with nothing drawn: a start on a singular point, an output with no equation)
    // (and one null on a part of the window says on how much: its RMS error is over
    // the rest — a bridged response null past a window that starts on t_s had read
    // "RMS error 1.15e-13")
    // each approximation with the sample it goes off scale at, found once for the
    // legend and both strips
    let with_cut = |a| (a, off_scale_from(a, ymax));
    let (frozen, fast, gamma1, composite, bridged): (Cut, Cut, Cut, Cut, Cut) = (
        with_cut(&r.frozen),
        with_cut(&r.fast),
        with_cut(&r.composite_gamma1),
        with_cut(&r.composite),
        with_cut(&r.bridged),
    );
    let off_note = |cut: Option<usize>| {
        cut.map(|j| format!(", off scale from t = {:.1} s", t[j]))
            .unwrap_or_default()
    };
    let err_label = |n: &str, (a, cut): Cut| match relative_rms_error(a, &r.exact) {
        Some(e) => {
            let err = super::locus::fmt(e);
            let null = a.iter().filter(|y| y.is_none()).count() as f64 / a.len().max(1) as f64;
            let off = off_note(cut);
            if null >= NULL_NOTE {
                format!(
                    "{n} (rel. RMS error {err} where not null, null on {:.0} %{off})",
                    100.0 * null
                )
            } else {
                format!("{n} (rel. RMS error {err}{off})")
            }
        }
        None if a.iter().all(Option::is_none) => format!("{n} (null throughout)"),
        None => n.to_string(),
    };
    let drawn = |(a, cut): Cut| scaled(t, up_to(a, cut), scale);

    let (y_lo, y_hi) = padded_range(scale, lo, hi);
    let mut out = Plot2D {
        title: format!("Response {name}(t): exact and approximations"),
        x_axis: time_axis(sol),
        y_axis: Axis::new(scale.labelled(name), unit)
            .with_range(y_lo, y_hi)
            .with_scale(scale),
        ..Default::default()
    };
    decorate(&mut out, sol, opts);
    out.lines.push(
        LineSeries::new(drawn(frozen), Style::FROZEN)
            .dash(&Style::FROZEN_DASH)
            .width(1.6)
            .label(err_label("frozen", frozen)),
    );
    out.lines.push(
        LineSeries::new(drawn(fast), Style::FAST)
            .dash(&Style::FAST_DASH)
            .width(1.8)
            .label(err_label("fast clock only", fast)),
    );
    // the note inside the parentheses, so that a small panel's compact label drops
    // it; kept short ("rel. RMS", not "rel. RMS error") as the frozen entry already
    // sets the legend's width
    let gamma1_label = if gamma1_vanishes_past_singular(sol) {
        match relative_rms_error(&r.composite_gamma1, &r.exact) {
            Some(e) => format!(
                "composite, γ = 1 (rel. RMS {}, ≈ 0 past t_s{})",
                super::locus::fmt(e),
                off_note(gamma1.1)
            ),
            None => "composite, γ = 1 (≈ 0 past t_s)".into(),
        }
    } else {
        err_label("composite, γ = 1", gamma1)
    };
    out.lines.push(
        LineSeries::new(drawn(gamma1), Style::GAMMA1)
            .dash(&Style::GAMMA1_DASH)
            .width(1.6)
            .label(gamma1_label),
    );
    out.lines.push(
        LineSeries::new(scaled(t, r.exact.iter().copied(), scale), Style::EXACT)
            .width(2.2)
            .label("exact (numerical integral)"),
    );
    out.lines.push(
        LineSeries::new(drawn(composite), Style::COMPOSITE)
            .dash(&Style::COMPOSITE_DASH)
            .width(2.2)
            .label(err_label("composite, Eq. 2.12", composite)),
    );
    if !sol.responses.bridged.is_empty() {
        out.lines.push(
            LineSeries::new(drawn(bridged), BRIDGED)
                .dash(&BRIDGED_DASH)
                .width(2.0)
                .label(err_label("bridged", bridged)),
        );
    }

    // the errors of either sign, up to about the response's own size
    let err_half = match scale {
        Scale::Linear => 0.6 * ymax,
        Scale::SymLog { .. } => 1.1 * scale.forward(ymax),
    };
    let mut err = Plot2D {
        title: "Error of each approximation (approximation − exact)".into(),
        x_axis: time_axis(sol),
        y_axis: Axis::new(scale.labelled(&format!("Δ{name}")), unit)
            .with_range(-err_half, err_half)
            .with_scale(scale),
        ..Default::default()
    };
    decorate(&mut err, sol, opts);
    // (cut where the approximation's own line is)
    let diff = |(a, cut): Cut| {
        scaled(
            t,
            up_to(a, cut)
                .zip(&r.exact)
                .map(|(a, e)| Some(a? - e.as_ref()?)),
            scale,
        )
    };
    err.lines.push(
        LineSeries::new(diff(frozen), Style::FROZEN)
            .dash(&Style::FROZEN_DASH)
            .width(1.4)
            .label("frozen"),
    );
    err.lines.push(
        LineSeries::new(diff(fast), Style::FAST)
            .dash(&Style::FAST_DASH)
            .width(1.6)
            .label("fast"),
    );
    err.lines.push(
        LineSeries::new(diff(gamma1), Style::GAMMA1)
            .dash(&Style::GAMMA1_DASH)
            .width(1.4)
            .label("composite, γ = 1"),
    );
    err.lines.push(
        LineSeries::new(diff(composite), Style::COMPOSITE)
            .width(2.0)
            .label("composite"),
    );
    if !r.bridged.is_empty() {
        err.lines.push(
            LineSeries::new(diff(bridged), BRIDGED)
                .dash(&BRIDGED_DASH)
                .width(1.8)
                .label("bridged"),
        );
    }

    let [x0, y0, x1, y1] = area;
    let h = y1 - y0;
    let mut panels = Vec::new();
    let plot = |p: Plot2D| PanelContent::Plot2D(Box::new(p));
    if !full {
        // The short error strip sits right under the response, whose legend names
        // the same styles (and stands beside both where it goes beside): a legend
        // of its own would cover most of the strip.
        err.lines.iter_mut().for_each(|l| l.label = None);
        err.bands.iter_mut().for_each(|b| b.label = None);
        // and on a log scale its axis says so in short ("Δθ, signed log scale [rad]"
        // did not fit the strip's height and was cut to "Δθ, signed …"); the
        // response's axis right above says it in full
        if let Scale::SymLog { .. } = scale {
            err.y_axis.label = format!("Δ{name}, log");
        }
        // the same time axis as the response, wherever its legend went: its labels
        // under the strip only, and the response's margin for them given to the
        // strip (which in the explorer's short panels had no room for them)
        err.align_with_previous = true;
        out.x_labels_on_next = true;
        panels.push(Panel {
            rect: [x0, y0, x1, y0 + 0.62 * h],
            content: plot(out),
        });
        panels.push(Panel {
            rect: [x0, y0 + 0.62 * h, x1, y1],
            content: plot(err),
        });
        return panels;
    }
    let uw_scale = growth_scale(&[&sol.state[0], &sol.state[1]]);
    let mut uw = Plot2D {
        title: "Exact state: surge u and plunge w".into(),
        x_axis: time_axis(sol),
        y_axis: Axis::new(uw_scale.labelled("u, w"), "ft/s").with_scale(uw_scale),
        ..Default::default()
    };
    decorate(&mut uw, sol, opts);
    uw.lines.push(
        LineSeries::new(
            scaled(t, sol.state[0].iter().copied(), uw_scale),
            Color::PALETTE[0],
        )
        .width(1.8)
        .label("u"),
    );
    uw.lines.push(
        LineSeries::new(
            scaled(t, sol.state[1].iter().copied(), uw_scale),
            Color::PALETTE[1],
        )
        .width(1.8)
        .dash(&[6.0, 3.0])
        .label("w"),
    );
    let th_scale = growth_scale(&[&sol.state[2]]);
    let mut th = Plot2D {
        title: "Exact state: pitch θ".into(),
        x_axis: time_axis(sol),
        y_axis: Axis::new(th_scale.labelled("θ"), "rad").with_scale(th_scale),
        ..Default::default()
    };
    decorate(&mut th, sol, opts);
    th.lines.push(
        LineSeries::new(
            scaled(t, sol.state[2].iter().copied(), th_scale),
            Color::PALETTE[2],
        )
        .width(1.8)
        .label("θ"),
    );
    // V from zero (hover) up: the schedule read against hover, and on a strip this
    // short 0, 50, 100 rather than the six crowded ticks 20 … 120 that a range from
    // V(time.start) = 13.6 ft/s gave the 3-DOF u case
    let (v_lo, v_hi) = range_with_zero(sol.velocity.iter().copied());
    let v_pad = 0.04 * (v_hi - v_lo).max(1.0);
    let mut v = Plot2D {
        title: "Trim velocity schedule V(t)".into(),
        x_axis: time_axis(sol),
        y_axis: Axis::new("V", "ft/s").with_range(v_lo - v_pad, v_hi + v_pad),
        ..Default::default()
    };
    decorate(&mut v, sol, opts);
    v.lines.push(
        LineSeries::new(
            series(t, sol.velocity.iter().map(|&x| Some(x))),
            Color::PALETTE[5],
        )
        .width(2.0)
        .label("V"),
    );
    let fr = [0.0, 0.33, 0.52, 0.70, 0.85, 1.0];
    let strips = [out, err, uw, th, v];
    // one legend column width for the stacked strips, so that their time axes
    // align: 300 points, or the widest entry of any of them if wider (the γ = 1
    // entry's note "≈ 0 past t_s")
    let legend_width = strips
        .iter()
        .flat_map(|p| p.legend_entries())
        .map(|e| legend_entry_width(&e.label))
        .fold(300.0f32, f32::max);
    for (k, mut p) in strips.into_iter().enumerate() {
        p.legend_width = Some(legend_width);
        p.share_left_margin = true;
        panels.push(Panel {
            rect: [x0, y0 + fr[k] * h, x1, y0 + fr[k + 1] * h],
            content: plot(p),
        });
    }
    panels
}
