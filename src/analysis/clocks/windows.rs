//! The fixed rules of the event windows ([`Rule`]: Gauss–Legendre next to the event,
//! Gauss–Lobatto beyond), Gauss quadrature in t with a singular point's pole parts
//! taken out, and the test for two roots nearly meeting inside an interval.

use super::*;
use crate::analysis::decouple::{Decoupler, MAX_ORDER};
use crate::analysis::events::{Events, SingularEvent};
use crate::analysis::quadrature::{GAUSS_LEGENDRE_5, GAUSS_LOBATTO_4, Nodes};
use crate::analysis::roots::{self, Roots};
use crate::analysis::samples::{Samples, point_at};
use num_complex::Complex64 as C64;

/// A quadrature rule on [0, 1]. With `ends`, the first and last nodes are 0 and 1
/// and their values are read from the grid samples instead of solved for.
pub(crate) struct Rule {
    pub(super) x: &'static [f64],
    pub(super) w: &'static [f64],
    pub(super) ends: bool,
}

impl Rule {
    /// The grid sample that node `node` of interval [t_j, t_{j+1}] falls on (its ends,
    /// for a rule with `ends`), or `None` where the roots must be solved.
    pub(super) fn sample(&self, node: usize, j: usize) -> Option<usize> {
        match node {
            0 if self.ends => Some(j),
            _ if self.ends && node == self.x.len() - 1 => Some(j + 1),
            _ => None,
        }
    }
}

pub(super) const GAUSS5_UNIT: Nodes<5> = GAUSS_LEGENDRE_5.on_unit();
pub(super) const LOBATTO4_UNIT: Nodes<4> = GAUSS_LOBATTO_4.on_unit();

/// 5-point Gauss–Legendre (degree 9): the rule next to an event, and where a
/// sample is missing.
pub(super) const GAUSS5: Rule = Rule {
    x: &GAUSS5_UNIT.x,
    w: &GAUSS5_UNIT.w,
    ends: false,
};

/// 4-point Gauss–Lobatto (nodes 0, ½ ∓ √5/10, 1; weights 1/12, 5/12; degree 5):
/// the endpoints are grid samples, so an interval costs two root solves instead of
/// five. Used from [`LOBATTO_STEPS`] grid steps from the event on.
pub(super) const LOBATTO4: Rule = Rule {
    x: &LOBATTO4_UNIT.x,
    w: &LOBATTO4_UNIT.w,
    ends: true,
};

/// Distance from the event (in grid steps, from the interval's nearer end) from which
/// an event window's interval takes [`LOBATTO4`] instead of [`GAUSS5`]. Measured on
/// the four shipped cases with events (per interval, against 7-point Gauss–Legendre,
/// the test `lobatto_against_gauss7`): at ≥ 2 steps Lobatto-4 is within 6e-12 of it
/// at transitions (1e-12 from 6 steps on) and 2e-13 at singular points, as close as
/// 5-point Gauss gets nearer in (~1e-12, the √ and 1/t behaviour) and far below the
/// grid rules' ~1e-9 a step at the window's edge. (5-point Lobatto met 1e-15 for a
/// third more root solves; 3-point, Simpson, only 2e-8.)
pub(super) const LOBATTO_STEPS: f64 = 2.0;

/// The rule for interval [ta, tb] of a window around an event at `te`.
pub(super) fn rule_for(ta: f64, tb: f64, te: f64, h: f64) -> &'static Rule {
    let d = if ta <= te && te <= tb {
        0.0
    } else {
        (ta - te).abs().min((tb - te).abs()) / h.abs()
    };
    if d >= LOBATTO_STEPS {
        &LOBATTO4
    } else {
        &GAUSS5
    }
}

/// The shortest piece (a fraction of the step) [`gl_interval`] cuts an interval
/// into at a singular point inside it. A t_s 1e-9 s after a sample (an unseen 3-DOF
/// u case starting 1e-9 s before it) put the first piece's nodes within 1e-9 s of
/// t_s, where the decoupling is refused: the interval had no clocks, and every
/// approximation was null from there to the end of the window. Nearer an end than
/// this, the interval is integrated whole; its nearest node is then 0.046 steps from
/// t_s.
pub(super) const SPLIT_MIN: f64 = 1e-3;

/// Gauss quadrature ([`Rule`]) over [t_j, t_{j+1}] in t, with the pole parts at a
/// singular point taken out and integrated exactly. Returns (Δτ, Δ ln A, —) per
/// branch.
pub(super) fn gl_interval(
    dec: &Decoupler,
    s: &Samples,
    t: &[f64],
    j: usize,
    sing: Option<&SingularEvent>,
    rule: &Rule,
) -> Option<Deltas> {
    let n = s.n;
    let (ta, tb) = (t[j], t[j + 1]);
    let h = tb - ta;
    let ra = s.roots[j];
    let rb = s.roots[j + 1];
    let base: Roots = ra.or(rb)?;
    let mut acc_k = [C64::new(0.0, 0.0); MAX_ORDER];
    let mut acc_a = [C64::new(0.0, 0.0); MAX_ORDER];
    // the interval that holds t_s in two pieces, so that no node falls on it (the
    // middle node of a step centred on a double zero of det O did, and the clocks
    // stopped there)
    // — unless t_s lies so near an end that the piece on that side would put its
    // nodes where O is numerically singular ([`SPLIT_MIN`]): the regular part is
    // smooth through t_s, and the whole interval's nodes keep away from it
    let inside = sing.map(|sp| sp.point.t).filter(|&ts| ta < ts && ts < tb);
    let split = inside.filter(|&ts| (ts - ta).min(tb - ts) > SPLIT_MIN * h.abs());
    let rule = if inside.is_some() { &GAUSS5 } else { rule };
    let pieces = match split {
        Some(ts) => [(ta, ts), (ts, tb)],
        None => [(ta, tb); 2],
    };
    let nodes = pieces[..if split.is_some() { 2 } else { 1 }]
        .iter()
        .flat_map(|&(p, q)| {
            rule.x
                .iter()
                .zip(rule.w)
                .enumerate()
                .map(move |(node, (x, w))| (node, p + x * (q - p), w * (q - p)))
        });
    for (node, tn, wh) in nodes {
        let (tn, roots, partials) = match rule.sample(node, j) {
            Some(js) => (t[js], s.roots[js]?, s.partials[js]?),
            None => {
                let x = (tn - ta) / h;
                let mut pred = base;
                for i in 0..n {
                    pred[i] = match (ra, rb) {
                        (Some(a), Some(b)) => a[i] + (b[i] - a[i]) * x,
                        _ => base[i],
                    };
                }
                if let Some(sp) = sing {
                    // the pole branch scales like 1/(t − t_s) from the endpoint on its side
                    let i = sp.point.branch;
                    let (te, re) = if tn < sp.point.t { (ta, ra) } else { (tb, rb) };
                    if let Some(re) = re {
                        pred[i] = re[i] * ((te - sp.point.t) / (tn - sp.point.t));
                    }
                }
                let p = point_at(dec, tn, &pred)?;
                (tn, p.roots, p.partials)
            }
        };
        for i in 0..n {
            let mut k = roots[i];
            let mut ga = g_amp_of(&partials[i]);
            if let Some(sp) = sing {
                let d = tn - sp.point.t;
                k -= sp.res_k[i] / d;
                ga -= sp.res_lna[i] / d;
            }
            acc_k[i] += wh * k;
            acc_a[i] += wh * ga;
        }
    }
    Some(deltas(n, |i| {
        let [pk, pa, _] = sing.map_or([C64::new(0.0, 0.0); 3], |sp| pole_integrals(sp, ta, tb, i));
        (acc_k[i] + pk, acc_a[i] + pa, None)
    }))
}

/// How close (in steps) to a window's interval a zero of a pair's (k_a − k_b)²
/// must come for [`near_coalescence`].
pub(super) const NEAR_STEPS: f64 = 1.0;

/// Whether two branches may coalesce within [`NEAR_STEPS`] of the window's interval
/// [t_j, t_{j+1}] in complex t: a complex turning point so close to the real axis
/// that the window's fixed rules, whose nodes are a fraction of a step apart, do not
/// resolve k there. (On a 0.059 s grid a real root passing a complex pair 0.0033 s
/// off the axis, inside a transition's window, left every later clock 7e-6 off a
/// finer grid's; the transition's own pair can have one too, 0.014 s off the axis
/// and 0.8 s before its transition point on a quick tanh schedule.) The test is on
/// the cubic Hermite interpolant p(u), u ∈ [0, 1], of each pair's (k_a − k_b)²,
/// which is analytic there and about linear near its zero (the rates are the exact
/// k'): a zero within δ of u shows as |p(u)| ≤ δ |p'(u)|, checked at u = 0, ¼, …, 1
/// (the nearest check point is within ⅛ of the zero's real part). Not tested: a
/// pair within [`NEAR_STEPS`] + 1 steps of one of its own transition points (that
/// point is the zero, and σ smooths it), and the pairs of a `pole` branch (its
/// branch and t_s) as near t_s (their cubic does not follow k ~ ρ/(t − t_s); on
/// Table 1's 3-DOF u case they flagged the five intervals around t_s). Most pairs are
/// settled by bounds from the Hermite basis: |p| ≥ dist(0, [p(0), p(1)]) − 4/27
/// (|p'(0)| + |p'(1)|) and |p'| ≤ 1.5 |p(1) − p(0)| + |p'(0)| + |p'(1)| on [0, 1].
pub(super) fn near_coalescence(
    s: &Samples,
    ring: &Ring,
    ev: &Events,
    t: &[f64],
    j: usize,
    pole: Option<(usize, f64)>,
) -> bool {
    let h = t[j + 1] - t[j];
    let reach = (NEAR_STEPS + 1.0) * h;
    let own_point_near = |a: usize, b: usize| {
        ev.transitions.iter().any(|tr| {
            let (x, y) = tr.point.branches;
            let tc = tr.point.t;
            ((x, y) == (a, b) || (y, x) == (a, b)) && t[j] - reach <= tc && tc <= t[j + 1] + reach
        })
    };
    let n = s.n;
    let (Some(ra), Some(rb)) = (s.roots[j], s.roots[j + 1]) else {
        return false;
    };
    // k' = −F_t/F_k, from the grid rows
    let (qa, qb) = (&ring.at(j).q, &ring.at(j + 1).q);
    for a in 0..n {
        for b in a + 1..n {
            let pole_near = pole.is_some_and(|(p, ts)| {
                (p == a || p == b) && t[j] - reach <= ts && ts <= t[j + 1] + reach
            });
            if pole_near || own_point_near(a, b) {
                continue;
            }
            let (e0, e1) = (ra[a] - ra[b], rb[a] - rb[b]);
            let (f0, f1) = (e0 * e0, e1 * e1);
            let (g0, g1) = (
                -2.0 * h * e0 * (qa[a] - qa[b]),
                -2.0 * h * e1 * (qb[a] - qb[b]),
            );
            if !(finite(g0) && finite(g1)) {
                continue;
            }
            let (ag0, ag1) = (roots::abs(g0), roots::abs(g1));
            let basis = (4.0 / 27.0) * (ag0 + ag1);
            let slope = 1.5 * roots::abs(f1 - f0) + ag0 + ag1;
            if segment_distance(f0, f1) - basis > NEAR_STEPS * slope {
                continue;
            }
            let (c2, c3) = (3.0 * (f1 - f0) - 2.0 * g0 - g1, 2.0 * (f0 - f1) + g0 + g1);
            for u in [0.0, 0.25, 0.5, 0.75, 1.0] {
                let p = f0 + u * (g0 + u * (c2 + u * c3));
                let dp = g0 + u * (2.0 * c2 + 3.0 * u * c3);
                if p.norm_sqr() <= NEAR_STEPS * NEAR_STEPS * dp.norm_sqr() {
                    return true;
                }
            }
        }
    }
    false
}

/// The distance from 0 to the segment [p, q] of the complex plane.
pub(super) fn segment_distance(p: C64, q: C64) -> f64 {
    let d = q - p;
    let l2 = d.norm_sqr();
    if !(l2 > 0.0) {
        return roots::abs(p);
    }
    let u = (-(p.re * d.re + p.im * d.im) / l2).clamp(0.0, 1.0);
    roots::abs(p + d * u)
}
