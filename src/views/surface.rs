//! The extended space of paper Fig. 1: one mode's contribution drawn over the plane
//! of the slow clock τ₀ = t and the fast clock, with the trajectory on it.
//!
//! For an oscillatory mode the fast coordinate is the phase φ = Im τ₁ᵢ and the
//! surface is w Re[cᵢ Aᵢ(τ₀) e^{Re τ₁ᵢ(τ₀) + iφ}] (w = 2 when the conjugate branch is
//! folded in); for a real mode it is Re τ₁ᵢ itself with Re[cᵢ Aᵢ(τ₀) e^{i Im τ₁ᵢ}] e^{τ₁},
//! as Fig. 1 (the phase is 0 on a real branch, −πρ past a pole). Along the trajectory φ = Im τ₁ᵢ(τ₀) (or τ₁ = Re τ₁ᵢ(τ₀)) the height is
//! the mode's contribution to the composite response. Where a pair stops being
//! conjugate (a transition point splits it into two real roots) w is 1 and the
//! partner's own term is added at every φ, so that the trajectory still carries the
//! pair's contribution.

use super::{FLAT_BELOW, LOG_DECADES, ViewOptions};
use crate::analysis::Solution;
use crate::render::{Axis, Color, Colormap, Line3D, OrbitCamera, Scale, Surface3D};
use num_complex::Complex64 as C64;

const NX: usize = 160;
const NY: usize = 120;

/// One mode of the composite response, as the surface can show it: a real branch,
/// or a conjugate pair at time.start, counted once by its upper member.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// The branch drawn.
    pub branch: usize,
    /// Its root at time.start.
    pub k0: C64,
    /// A conjugate pair at time.start (the fast coordinate is then the phase).
    pub oscillatory: bool,
    /// How much of the response it carries: the mean over the window of its
    /// contribution's envelope (|w cᵢ Aᵢ e^{τᵢ}|, w = 2 while a pair is
    /// conjugate; where it has split, the two branches' terms added), each sample
    /// capped at [`SHARE_CAP`] × max |exact| (next to a singular point Aᵢ grows
    /// without bound, which would otherwise make a pole branch the largest).
    pub share: f64,
}

/// The cap of a sample's envelope in [`Mode::share`], in units of the exact
/// response's largest |value|: modes can cancel, so one mode may well exceed the
/// response, but not by orders of magnitude except next to a pole.
pub const SHARE_CAP: f64 = 10.0;

/// The modes of `sol`, in branch order.
pub fn modes(sol: &Solution) -> Vec<Mode> {
    let Some(r) = sol.roots.iter().flatten().next() else {
        return Vec::new();
    };
    let peak = crate::analysis::max_abs(&sol.responses.exact);
    let cap = if peak > 0.0 {
        SHARE_CAP * peak
    } else {
        f64::INFINITY
    };
    (0..r.len())
        .filter(|&i| !(r[i].im < 0.0 && r.iter().any(|k| *k == r[i].conj())))
        .map(|i| {
            let oscillatory = r[i].im != 0.0;
            let partner = partner(sol, i);
            let (sum, count) = (0..sol.t.len())
                .filter_map(|j| {
                    let e = Part::at(sol, j, i, partner, oscillatory)?.envelope(oscillatory);
                    e.is_finite().then(|| e.min(cap))
                })
                .fold((0.0, 0usize), |(s, n), e| (s + e, n + 1));
            Mode {
                branch: i,
                k0: r[i],
                oscillatory,
                share: if count > 0 { sum / count as f64 } else { 0.0 },
            }
        })
        .collect()
}

/// The mode that carries most of the response ([`Mode::share`]; the first of equal
/// ones): the surface's default. The first oscillatory mode, the default before,
/// can be one damped out within seconds while a slower mode or a pair that turns
/// complex later makes the response (an unseen 3-DOF θ case: a flat surface).
pub fn dominant_mode(sol: &Solution) -> Option<usize> {
    dominant(&modes(sol))
}

/// [`dominant_mode`] of modes already listed (the explorer's menu lists them).
pub fn dominant(modes: &[Mode]) -> Option<usize> {
    modes
        .iter()
        .fold(None::<&Mode>, |best, m| match best {
            Some(b) if b.share >= m.share => Some(b),
            _ => Some(m),
        })
        .map(|m| m.branch)
}

/// The conjugate partner at time.start of an oscillatory branch.
fn partner(sol: &Solution, i: usize) -> Option<usize> {
    let r = sol.roots.iter().flatten().next()?;
    (r[i].im != 0.0)
        .then(|| (0..r.len()).find(|&m| m != i && r[m] == r[i].conj()))
        .flatten()
}

/// A mode's contribution at one sample, split as the surface draws it: the height
/// over the fast coordinate y is Re(E e^{iy}) for a pair, Re(E) e^y for a real mode,
/// plus `offset`, which does not move with y.
#[derive(Clone, Copy)]
struct Part {
    /// E: c A e^{Re τ} for a pair (2 c A e^{Re τ} while it is conjugate), c A
    /// e^{i Im τ} for a real mode (the phase is constant while the branch is real,
    /// −πρ past a pole; past a transition point into a complex pair it turns, and
    /// the height along the trajectory stays the contribution).
    env: C64,
    /// The fast coordinate on the trajectory: Im τ for a pair, Re τ for a real mode.
    fast: f64,
    /// 0, or where a pair has stopped being conjugate (a transition point split it
    /// into two real roots) the partner's own term Re(c_m A_m e^{τ_m}): 2 Re of one
    /// branch had been drawn for the sum of two.
    offset: f64,
}

impl Part {
    /// Branch `i`'s part at sample j (`partner`: its conjugate at time.start), or
    /// `None` where a clock, amplitude or c_i is missing.
    fn at(sol: &Solution, j: usize, i: usize, partner: Option<usize>, osc: bool) -> Option<Part> {
        let term = |i: usize| -> Option<(C64, C64, C64)> {
            let c = sol.c_composite.get(i).copied()?;
            Some((c, sol.amplitudes.get(j)?[i]?, sol.clocks.get(j)?[i]?))
        };
        let (c, a, tau) = term(i)?;
        if !osc {
            let env = c * a * C64::from_polar(1.0, tau.im);
            return Some(Part {
                env,
                fast: tau.re,
                offset: 0.0,
            });
        }
        let e = c * a * tau.re.exp();
        let Some(m) = partner else {
            return Some(Part {
                env: e,
                fast: tau.im,
                offset: 0.0,
            });
        };
        let (cm, am, tm) = term(m)?;
        // (the composite's rule, `approx::fill`: its c_i are conjugate to rounding
        // only, from the LU fit, and are not compared)
        Some(if am == a.conj() && tm == tau.conj() {
            Part {
                env: 2.0 * e,
                fast: tau.im,
                offset: 0.0,
            }
        } else {
            Part {
                env: e,
                fast: tau.im,
                offset: (cm * am * tm.exp()).re,
            }
        })
    }

    /// The height on the trajectory, y = `fast`: the mode's contribution.
    fn height(&self, osc: bool) -> f64 {
        height(self.env, self.fast, osc) + self.offset
    }

    /// The mode's envelope at this sample: |c A e^τ| (with its weight), whatever
    /// the phase, plus the partner's |Re term| where a pair has split.
    fn envelope(&self, osc: bool) -> f64 {
        let e = if osc {
            self.env.norm()
        } else {
            self.env.norm() * self.fast.exp()
        };
        e + self.offset.abs()
    }
}

/// The surface's height over fast coordinate `y` for envelope `e`, without the
/// part that does not move with it.
fn height(e: C64, y: f64, oscillatory: bool) -> f64 {
    if oscillatory {
        (e * C64::from_polar(1.0, y)).re
    } else {
        e.re * y.exp()
    }
}

/// A real mode's surface Re(E(τ₀)) e^{τ₁} spans the whole τ₁ range of its
/// trajectory at every τ₀, so where the mode grows (or its amplitude decays) it is
/// e^{Δτ₁} larger at one corner than at the opposite one. Where the share of the
/// surface below 1 % of its largest |height| exceeds this, it is drawn on a signed
/// log scale: on a linear one it was a flat sheet with one deep corner, and a
/// trajectory that climbs through six decades lay flat on it until its last seconds
/// (an unseen 2-DOF θ case, k = 0.415 at start, the response growing to −8e4). A
/// decaying oscillation of Fig. 1's kind (e^{−0.1 t} over 60 s) is below 1 % on a
/// quarter of its surface; the paper's cases keep their linear heights.
pub const FLAT_SHARE: f64 = 0.5;

/// [`FLAT_SHARE`] for an oscillatory mode. Its surface changes sign along every
/// period of φ, which a log scale draws as ridges through zero, and a decaying
/// oscillation is flat on much of its surface without anything hidden (Table 1's
/// 3-DOF u (ii) case: 0.68). Only a growth over many decades is past this: a pair
/// that splits at a transition point into a real root growing to 2e5 (an unseen
/// 2-DOF u case, 0.82; three more of the 181 unseen cases at hand, 0.90–0.92,
/// growing to 6e7 … 2e18), whose linear surface was flat with a wall at its end.
pub const FLAT_SHARE_OSCILLATORY: f64 = 0.8;

/// The scale of a mode's heights: linear, or a signed log where most of the
/// surface is flat on a linear one ([`FLAT_SHARE`], [`FLAT_SHARE_OSCILLATORY`]).
fn height_scale(heights: &[f64], oscillatory: bool) -> Scale {
    let finite = || heights.iter().filter(|x| x.is_finite());
    let peak = finite().fold(0.0f64, |m, x| m.max(x.abs()));
    let count = finite().count();
    let flat = finite().filter(|x| x.abs() < FLAT_BELOW * peak).count();
    let share = if oscillatory {
        FLAT_SHARE_OSCILLATORY
    } else {
        FLAT_SHARE
    };
    if (flat as f64) <= share * count as f64 {
        return Scale::Linear;
    }
    Scale::symlog_below(peak, LOG_DECADES)
}

pub fn mode_surface(sol: &Solution, opts: &ViewOptions) -> Surface3D {
    let n = sol.order;
    let mode = opts
        .surface_mode
        .filter(|&m| m < n)
        .or_else(|| dominant_mode(sol))
        .unwrap_or(0);
    let len = sol.t.len();
    let oscillatory = sol
        .roots
        .iter()
        .flatten()
        .next()
        .map(|r| r[mode].im != 0.0)
        .unwrap_or(false);
    let partner = partner(sol, mode);
    let parts: Vec<Option<Part>> = (0..len)
        .map(|j| Part::at(sol, j, mode, partner, oscillatory))
        .collect();
    let fast: Vec<f64> = parts
        .iter()
        .map(|p| p.map_or(f64::NAN, |p| p.fast))
        .collect();
    let t0 = sol.t.first().copied().unwrap_or(0.0);
    let t1 = sol.t.last().copied().unwrap_or(1.0).max(t0 + 1e-9);
    let (mut y0, mut y1) = fast
        .iter()
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if !(y0.is_finite() && y1 > y0) {
        y0 = 0.0;
        y1 = 1.0;
    }
    let mut heights = vec![f64::NAN; NX * NY];
    for ix in 0..NX {
        let j = ((ix as f64 / (NX - 1) as f64) * (len.max(1) - 1) as f64).round() as usize;
        let Some(p) = parts.get(j).copied().flatten() else {
            continue;
        };
        for iy in 0..NY {
            let y = y0 + (y1 - y0) * iy as f64 / (NY - 1) as f64;
            heights[iy * NX + ix] = height(p.env, y, oscillatory) + p.offset;
        }
    }
    let mut traj: Vec<[f64; 3]> = (0..len)
        .map(|j| {
            let z = parts[j].map_or(f64::NAN, |p| p.height(oscillatory));
            [sol.t[j], fast[j], z]
        })
        .collect();
    let scale = height_scale(&heights, oscillatory);
    // (a height past f64's range, e^τ overflowed, is a gap: NaN)
    for p in &mut traj {
        p[2] = scale.drawn(p[2]);
    }
    let heights = heights.into_iter().map(|h| scale.drawn_f32(h)).collect();
    let k0 = sol.roots.iter().flatten().next().map(|r| r[mode]);
    let mode_name = match k0 {
        Some(k) if oscillatory => format!(
            "oscillatory mode {mode} (k = {:.3} ± {:.3}i at start)",
            k.re,
            k.im.abs()
        ),
        Some(k) => format!("real mode {mode} (k = {:.3} at start)", k.re),
        None => format!("mode {mode}"),
    };
    // an empty box would say nothing: the title says why it is empty (and it has no
    // colour bar, whose 0 … 1 would be a scale of nothing)
    let empty = !parts.iter().any(Option::is_some);
    let title = if !empty {
        format!("Extended space (Fig. 1): {mode_name}")
    } else {
        "Extended space (Fig. 1): empty, the composite has no clocks or amplitudes \
         (see the warnings)"
            .to_string()
    };
    Surface3D {
        title,
        nx: NX,
        ny: NY,
        heights,
        x_range: (t0, t1),
        y_range: (y0, y1),
        z_range: None,
        colormap: Colormap::Viridis,
        x_axis: Axis::new("slow clock τ₀ = t", "s"),
        y_axis: if oscillatory {
            Axis::new("fast clock phase φ = Im τ₁", "rad")
        } else {
            Axis::new("fast clock τ₁ = ∫k dt", "")
        },
        z_axis: Axis::new(
            scale.labelled("mode contribution"),
            sol.output.map(|o| o.unit()).unwrap_or(""),
        )
        .with_scale(scale),
        lines_3d: vec![Line3D {
            points: traj,
            color: Color::rgb(213, 94, 0),
            width_px: 3.0,
            label: Some("trajectory τ₁(τ₀)".into()),
        }],
        // from higher up than Fig. 1's default, so the ridges in front do not hide
        // the trajectory on the surface, and from nearer the τ₀ axis: φ grows about
        // linearly with τ₀, so the trajectory's ground track is near the box's
        // diagonal, which the default azimuth looks along (the climbs over the ridges
        // then stacked into one vertical stroke); from here the track is 33° off the
        // screen's vertical
        camera: OrbitCamera {
            yaw: -1.9,
            pitch: 0.8,
            distance: 5.2,
            ..OrbitCamera::default()
        },
        colorbar: !empty,
    }
}

/// The literal Fig. 1: f = exp(−τ₁) over (τ₀, τ₁), constant along τ₀, with the
/// trajectory τ₁ = ε τ₀.
pub fn fig1_example(eps: f64) -> Surface3D {
    let (tx, ty) = (10.0, 10.0 * eps);
    let mut heights = vec![0.0f32; NX * NY];
    for iy in 0..NY {
        let tau1 = ty * iy as f64 / (NY - 1) as f64;
        for ix in 0..NX {
            heights[iy * NX + ix] = (-tau1).exp() as f32;
        }
    }
    let traj = (0..=200)
        .map(|k| {
            let t = tx * k as f64 / 200.0;
            [t, eps * t, (-eps * t).exp()]
        })
        .collect();
    Surface3D {
        title: format!("Fig. 1: f = exp(−τ₁), τ₁ = εt, ε = {eps}"),
        nx: NX,
        ny: NY,
        heights,
        x_range: (0.0, tx),
        y_range: (0.0, ty),
        z_range: Some((0.0, 1.0)),
        colormap: Colormap::Viridis,
        x_axis: Axis::new("τ₀ = t", ""),
        y_axis: Axis::new("τ₁ = εt", ""),
        z_axis: Axis::new("f", ""),
        lines_3d: vec![Line3D {
            points: traj,
            color: Color::rgb(213, 94, 0),
            width_px: 3.0,
            label: Some("trajectory τ₁ = ετ₀".into()),
        }],
        // a narrower panel: step back so the whole box stays in view
        camera: OrbitCamera {
            distance: 6.4,
            ..OrbitCamera::default()
        },
        colorbar: false,
    }
}
