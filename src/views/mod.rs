//! Views: a solved scenario mapped onto the renderer's draw data.
//!
//! This is the one place that knows both sides — which curve is the composite
//! approximation, which colour and dash it gets, where the transition points are —
//! so that `render` stays free of the equations and `analysis` free of pixels. The
//! headless `vtol render` and the explorer build their figures here, so a snapshot
//! test sees what a user sees.

mod impulse;
mod locus;
mod response;
mod surface;

pub use impulse::impulse_plot;
pub use locus::{fmt as label_number, locus_plot};
pub use response::response_panels;
pub use surface::{Mode, dominant, dominant_mode, fig1_example, mode_surface, modes};

use crate::analysis::Solution;
use crate::render::{Color, Figure, Panel, PanelContent};

/// Below this fraction of its largest magnitude a value is flat on a linear scale:
/// the measure of each view that turns to a signed log scale where too much of it is
/// flat (the extended-space surface's heights, the impulse map's cells against its
/// 98th percentile, how long a response strip stays flat from its start).
pub const FLAT_BELOW: f64 = 1e-2;

/// The decades those views' signed log scale shows below their largest |value|,
/// before its near-linear band around zero ([`crate::render::Scale::symlog_below`]).
pub const LOG_DECADES: i32 = 6;

/// What `vtol render --view` draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    Locus,
    Response,
    Surface,
    Impulse,
    All,
}

impl View {
    pub const ALL: [View; 5] = [
        View::Locus,
        View::Response,
        View::Surface,
        View::Impulse,
        View::All,
    ];

    pub fn name(self) -> &'static str {
        match self {
            View::Locus => "locus",
            View::Response => "response",
            View::Surface => "surface",
            View::Impulse => "impulse",
            View::All => "all",
        }
    }

    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == s)
    }

    /// The image size that suits the view when none is asked for.
    pub fn default_size(self) -> (u32, u32) {
        match self {
            View::Locus => (1200, 900),
            View::Response => (1200, 1400),
            View::Surface => (1600, 800),
            View::Impulse => (1100, 900),
            View::All => (1600, 1000),
        }
    }
}

/// Choices a user makes about the views (the explorer's controls; headless uses
/// the defaults).
#[derive(Clone, Debug, PartialEq)]
pub struct ViewOptions {
    /// The time cursor: roots marked on the locus, a line on the responses.
    pub cursor_t: Option<f64>,
    /// Lines of constant damping ratio and natural frequency on the locus.
    pub damping_grid: bool,
    /// The mode (branch index) of the extended-space surface; `None` picks the
    /// one that carries most of the response ([`dominant_mode`]).
    pub surface_mode: Option<usize>,
    /// Grid size of the impulse-response map (impulse times × observation times).
    pub impulse_grid: usize,
}

impl Default for ViewOptions {
    fn default() -> Self {
        Self {
            cursor_t: None,
            damping_grid: true,
            surface_mode: None,
            impulse_grid: 160,
        }
    }
}

/// Line styles of the responses, one home for them (legend, locus and explorer
/// agree).
pub struct Style;

impl Style {
    pub const EXACT: Color = Color::rgb(0, 0, 0);
    pub const FROZEN: Color = Color::PALETTE[0];
    pub const FAST: Color = Color::PALETTE[1];
    pub const COMPOSITE: Color = Color::PALETTE[2];
    pub const GAMMA1: Color = Color::PALETTE[4];
    pub const TRANSITION: Color = Color::rgb(213, 94, 0);
    pub const SINGULAR: Color = Color::rgb(120, 120, 120);
    pub const CURSOR: Color = Color::rgb(40, 40, 40);
    pub const FROZEN_DASH: [f32; 2] = [8.0, 5.0];
    pub const FAST_DASH: [f32; 2] = [2.0, 3.0];
    pub const COMPOSITE_DASH: [f32; 2] = [10.0, 3.0];
    pub const GAMMA1_DASH: [f32; 4] = [8.0, 3.0, 2.0, 3.0];
}

/// One view as a figure.
pub fn figure(sol: &Solution, view: View, opts: &ViewOptions) -> Figure {
    let title = Some(sol.name.clone());
    let plot = |p: crate::render::Plot2D| PanelContent::Plot2D(Box::new(p));
    let surf = |s: crate::render::Surface3D| PanelContent::Surface3D(Box::new(s));
    let panels = match view {
        View::Locus => vec![Panel {
            rect: [0.0, 0.0, 1.0, 1.0],
            content: plot(locus_plot(sol, opts)),
        }],
        View::Response => response_panels(sol, opts, [0.0, 0.0, 1.0, 1.0], true),
        View::Surface => vec![
            Panel {
                rect: [0.0, 0.0, 0.58, 1.0],
                content: surf(mode_surface(sol, opts)),
            },
            Panel {
                rect: [0.58, 0.0, 1.0, 1.0],
                content: surf(fig1_example(0.1)),
            },
        ],
        View::Impulse => vec![Panel {
            rect: [0.0, 0.0, 1.0, 1.0],
            content: plot(impulse_plot(sol, opts)),
        }],
        View::All => {
            let mut p = vec![Panel {
                rect: [0.0, 0.0, 0.5, 0.5],
                content: plot(locus_plot(sol, opts)),
            }];
            p.extend(response_panels(sol, opts, [0.5, 0.0, 1.0, 0.5], false));
            p.push(Panel {
                rect: [0.0, 0.5, 0.5, 1.0],
                content: surf(mode_surface(sol, opts)),
            });
            p.push(Panel {
                rect: [0.5, 0.5, 1.0, 1.0],
                content: plot(impulse_plot(sol, opts)),
            });
            p
        }
    };
    Figure { panels, title }
}

/// Overlays a pinned result, dimmed, on a view of the live one: its root branches
/// on the locus, its exact response on the response strip.
pub fn overlay_pinned(fig: &mut Figure, pinned: &Solution, view: View) {
    use crate::render::{LineSeries, PanelContent};
    let grey = Color::rgb(150, 150, 150).with_alpha(170);
    let Some(first) = fig.panels.first_mut() else {
        return;
    };
    let PanelContent::Plot2D(plot) = &mut first.content else {
        return;
    };
    match view {
        View::Locus | View::All => {
            for (i, b) in pinned.locus.iter().enumerate() {
                let pts = b
                    .points
                    .iter()
                    .map(|p| p.map_or([f64::NAN, f64::NAN], |(_, k)| [k.re, k.im]))
                    .collect();
                let mut l = LineSeries::new(pts, grey).width(1.5);
                if i == 0 {
                    l.label = Some("pinned result".into());
                }
                plot.lines.insert(0, l);
            }
        }
        View::Response => {
            // on the live strip's scale (a signed log one where the live response
            // diverges through decades)
            let pts = response::scaled(
                &pinned.t,
                pinned.responses.exact.iter().copied(),
                plot.y_axis.scale,
            );
            plot.lines.insert(
                0,
                LineSeries::new(pts, grey)
                    .width(2.0)
                    .dash(&[6.0, 4.0])
                    .label("pinned result (exact)"),
            );
        }
        _ => {}
    }
}

/// The sample index nearest to t.
pub fn sample_at(sol: &Solution, t: f64) -> Option<usize> {
    if sol.t.is_empty() {
        return None;
    }
    let t0 = sol.t[0];
    let t1 = sol.t[sol.t.len() - 1];
    if sol.t.len() == 1 || t1 == t0 {
        return Some(0);
    }
    let x = ((t - t0) / (t1 - t0) * (sol.t.len() - 1) as f64).round();
    Some(x.clamp(0.0, (sol.t.len() - 1) as f64) as usize)
}

/// A robust range of values: the central `keep` fraction, padded by `pad`, so that
/// a few points near a pole or a blow-up do not crush the scale.
pub fn robust_range(values: impl Iterator<Item = f64>, keep: f64, pad: f64) -> Option<(f64, f64)> {
    let mut v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let cut = ((1.0 - keep) * 0.5 * v.len() as f64) as usize;
    let lo = v[cut.min(v.len() - 1)];
    let hi = v[(v.len() - 1 - cut).max(cut)];
    let span = (hi - lo).max(1e-9 * hi.abs().max(lo.abs()).max(1e-12));
    Some((lo - pad * span, hi + pad * span))
}

#[cfg(test)]
mod tests;
