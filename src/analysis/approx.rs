//! The four approximations of export.md, with the c_i fixed by the initial
//! conditions at time.start (Σ c_i A_i(t₀) k_i(t₀)^m = y^(m)(t₀), m < n).
//!
//! - frozen: the constant-coefficient solution with F frozen at t₀, computed as
//!   e₁ᵀ exp(C (t − t₀)) Y₀ with the companion matrix C (also right for repeated roots);
//! - fast: Σ c_i e^{τ_i};
//! - composite: Σ c_i A_i e^{τ_i}, A_i = (∂F/∂k)^{−1/2} γ_i (Eq. 2.12, γ of Eq. 2.13);
//! - composite_gamma1: Σ c_i (∂F/∂k)^{−1/2} e^{τ_i}.
//!
//! Cost: per sample and branch one e^{τ_i}, shared by the three sums (and returned,
//! [`ClockExponentials`], for the bridged response's composite stretches), and one
//! amplitude e^{ln A_i} (stored). The γ = 1 factor e^{−½ Ln F_k} needs no
//! exponential: it is (−1)^m / √F_k with m the winding count of the continued
//! logarithm ([`inv_sqrt_fk`]). All three are taken for every sample first, a
//! vector of lanes at a time ([`super::elementary`], [`inv_sqrt_fk_all`]): one at a
//! time they had been a third of the stage (the 3-DOF u case: 0.197 → 0.167 ms).

use super::clocks::Integrals;
use super::decouple::{Decoupler, MAX_ORDER};
pub(super) use super::elementary::exp_c;
use super::elementary::{exp_c_all, map_lanes};
use super::events::Events;
use super::roots::Roots;
use super::samples::Samples;
use super::solution::{Row, Solution};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64 as C64;

/// Samples closer than this many steps to a singular point are reported as null:
/// the pole branch's terms are there dominated by rounding.
pub const SINGULAR_NULL_STEPS: f64 = 1.0;

/// The step in [`SINGULAR_NULL_STEPS`] is taken as at most this (s): on a grid of a
/// few samples (h = 59 s) a step to either side of t_s had left every sample null,
/// the one at time.start too, though they lie seconds from it.
pub const SINGULAR_NULL_MAX_STEP: f64 = 0.1;

/// How close to a double root a sample is on it (s), on a grid of step `h` (the
/// step taken as at most [`SINGULAR_NULL_MAX_STEP`]: on a 59 s step the linear
/// distance estimate is no guide, and time.start had been taken for a transition
/// point 15 s away).
pub fn transition_null_reach(h: f64) -> f64 {
    TRANSITION_NULL_STEPS * h.min(SINGULAR_NULL_MAX_STEP)
}

/// How close to a singular point a sample is null (s), on a grid of step `h`.
pub fn singular_null_reach(h: f64) -> f64 {
    SINGULAR_NULL_STEPS * h.min(SINGULAR_NULL_MAX_STEP)
}

/// A sample within this fraction of a step of a double root (two roots coalescing:
/// a transition point, or one at time.end that the window does not hold) has its
/// composite and γ = 1 sums null. (∂F/∂k)^{−1/2} grows like |t − t_c|^{−1/4}: a
/// sample within a hundredth of a step shows more than 2.8× what any sample half a
/// step off does (a transition point 2e-13 s from a sample gave 1.4e3× max |exact|
/// there), a spike of the rounding distance, not of the approximation.
pub const TRANSITION_NULL_STEPS: f64 = 0.01;

/// The largest norm of the frozen companion matrix over one step (‖C h‖, a bound
/// from its largest entry) whose exponential is taken: scaling and squaring then
/// needs at most ~20 squarings. (nalgebra's `exp` did not return for entries of
/// 1e110 and more: M_u = 1e150 hung the program.)
const MAX_EXP_NORM: f64 = 1e6;

fn vandermonde(k: &[C64], amp: &[C64], y0: &[f64], n: usize) -> Option<Vec<C64>> {
    let mut m = DMatrix::<C64>::zeros(n, n);
    for j in 0..n {
        let mut p = amp[j];
        for r in 0..n {
            m[(r, j)] = p;
            p *= k[j];
        }
    }
    fit_coefficients(m, &y0[..n])
}

/// The c_i of M c = y (M's column i: branch i's term and its derivatives at the
/// fitting sample), or `None` where the fit is ill-conditioned — repeated roots, at
/// time.start or at a bridge window's far edge — and its residual shows it.
pub(super) fn fit_coefficients(m: DMatrix<C64>, y: &[f64]) -> Option<Vec<C64>> {
    let rhs = DVector::from_iterator(y.len(), y.iter().map(|&v| C64::new(v, 0.0)));
    let c = m.clone().lu().solve(&rhs)?;
    let resid = (&m * &c - &rhs).norm();
    let ok = c.iter().all(|z| z.re.is_finite() && z.im.is_finite())
        && resid <= 1e-8 * (1.0 + rhs.norm());
    ok.then(|| c.iter().copied().collect())
}

pub fn fill(
    sol: &mut Solution,
    s: &Samples,
    ig: &Integrals,
    ev: &Events,
    y0: &[f64; MAX_ORDER],
    _dec: &Decoupler,
) -> ClockExponentials {
    let n = s.n;
    let len = sol.t.len();
    sol.responses.frozen = frozen(s, y0, &sol.t).unwrap_or_else(|norm| {
        sol.warnings.push(format!(
            "the frozen approximation is null: its companion matrix over one step has \
             norm {norm:.1e} (above {MAX_EXP_NORM:.0e}; the coefficients at time.start are \
             too large for its matrix exponential)"
        ));
        vec![None; len]
    });
    let k0 = s.roots.first().copied().flatten();
    // Branches that are an exact conjugate pair from the start (and never meet another
    // branch) carry conjugate clocks, amplitudes and c_i: their sum is 2 Re of one.
    let in_transition = |i: usize| {
        ev.transitions
            .iter()
            .any(|tr| tr.point.branches.0 == i || tr.point.branches.1 == i)
    };
    let mut weight = [1.0f64; MAX_ORDER];
    // partner[i]: the conjugate branch whose amplitude is conj(A_i) where the
    // logarithms are exactly conjugate
    let mut partner = [usize::MAX; MAX_ORDER];
    if let Some(k0) = &k0 {
        let k_start = &k0[..n];
        for i in 0..n {
            if k_start[i].im > 0.0
                && !in_transition(i)
                && let Some(j) = (0..n).find(|&j| {
                    j != i
                        && k_start[j] == k_start[i].conj()
                        && weight[j] == 1.0
                        && !in_transition(j)
                })
            {
                weight[i] = 2.0;
                weight[j] = 0.0;
                partner[j] = i;
            }
        }
    }

    // mate[i]: the weight-0 partner of a weight-2 branch i
    let mut mate = [usize::MAX; MAX_ORDER];
    for (j, &i) in partner.iter().enumerate() {
        if i != usize::MAX {
            mate[i] = j;
        }
    }
    // every exponential and γ = 1 factor first, a vector of lanes at a time
    // ([`super::elementary`]); entry j·n + i is sample j's branch i, NaN where an
    // input is missing (and never read there)
    let amp_all = exp_c_all(&gather(len, n, NAN, |j, i| ig.ln_a[j][i].unwrap_or(NAN)));
    let e_all = exp_c_all(&gather(len, n, NAN, |j, i| ig.tau[j][i].unwrap_or(NAN)));
    let isq_all = inv_sqrt_fk_all(&gather(len, n, (NAN, NAN), |j, i| {
        let fk = s.partials[j].as_ref().map_or(NAN, |p| p[i].fk);
        (fk, ig.ln_fk[j][i].unwrap_or(NAN))
    }));
    sol.clocks = ig.tau.iter().map(|r| Row::new(*r, n)).collect();
    // (a conjugate pair's amplitudes come out exactly conjugate: the exponential is
    // symmetric, [`exp_c`])
    sol.amplitudes = ig
        .ln_a
        .iter()
        .zip(amp_all.chunks_exact(n.max(1)))
        .map(|(la, amp)| {
            let row = std::array::from_fn(|i| if i < n { la[i].map(|_| amp[i]) } else { None });
            Row::new(row, n)
        })
        .collect();

    let (Some(k0), Some(a0)) = (k0, sol.amplitudes.first()) else {
        let t0 = sol.t.first().copied().unwrap_or(0.0);
        // the decoupling refused the first sample: det O is zero there, exactly (V = 0
        // with M_w = 0) or to rounding (M_u = 0.015 − 0.0001 V at V = 150)
        let singular_start = s.eq.first().is_some_and(|e| e.is_none());
        // (no equation anywhere: the solve's warning says why)
        let nowhere = s.eq.iter().all(Option::is_none);
        let warning = if singular_start {
            format!(
                "time.start = {t0} s is a singular point of the decoupled equation: it \
                 has no coefficients or roots there, so the frozen, fast and composite \
                 approximations, all fixed at time.start, are null, and so are the clocks \
                 ∫_start k dt (`bridged`, which starts from the state, is computed); \
                 start the window after it"
            )
        } else {
            "no roots at time.start: approximations unavailable".into()
        };
        if !nowhere {
            sol.warnings.push(warning);
        }
        sol.responses.fast = vec![None; len];
        sol.responses.composite = vec![None; len];
        sol.responses.composite_gamma1 = vec![None; len];
        return ClockExponentials::default();
    };
    let ones = [C64::new(1.0, 0.0); MAX_ORDER];
    let a0: Option<Vec<C64>> = a0.iter().copied().collect();
    let c_fast = vandermonde(&k0[..n], &ones, y0, n);
    let c_comp = a0.and_then(|a| vandermonde(&k0[..n], &a, y0, n));
    if c_fast.is_none() || c_comp.is_none() {
        sol.warnings.push(
            "repeated characteristic roots at time.start: the c_i of the multiple-scales \
             approximations cannot be fixed"
                .into(),
        );
    } else if let Some(gap) = closest_start_gap(&k0, n).filter(|&g| g < NEAR_DOUBLE) {
        sol.warnings.push(format!(
            "two characteristic roots nearly coincide at time.start (|k_a − k_b| = \
             {gap:.1e} of their size): the window starts at or next to a transition \
             point, or the roots are repeated there; the c_i of the multiple-scales \
             approximations are ill-conditioned and the sums unreliable (start the \
             window away from a transition point)"
        ));
    }
    let h = if len > 1 { sol.t[1] - sol.t[0] } else { 1.0 };
    let singular: Vec<f64> = ev.singular_points().map(|e| e.point.t).collect();
    let zero = C64::new(0.0, 0.0);
    let cf: [C64; MAX_ORDER] =
        std::array::from_fn(|i| c_fast.as_ref().and_then(|c| c.get(i)).map_or(zero, |z| *z));
    let cc: [C64; MAX_ORDER] =
        std::array::from_fn(|i| c_comp.as_ref().and_then(|c| c.get(i)).map_or(zero, |z| *z));
    let (has_f, has_c) = (c_fast.is_some(), c_comp.is_some());
    let mut fast = Vec::with_capacity(len);
    let mut comp = Vec::with_capacity(len);
    let mut g1 = Vec::with_capacity(len);
    // why each sum (fast, composite, γ = 1) is null where it is, for the warnings
    let mut logs = [NullLog::default(); 3];
    let available = [has_f, has_c, has_c];
    // the samples on a double root: each transition point's nearest, and the last
    // sample (a transition point at time.end is not in the window's events)
    let mut on_double_root = Vec::new();
    let near = |tc: f64| ((tc - sol.t[0]) / h).round();
    let reach = transition_null_reach(h);
    let candidates = ev
        .transitions
        .iter()
        .map(|tr| near(tr.point.t))
        .filter(|&x| x >= 0.0 && x < len as f64)
        .map(|x| x as usize);
    for j in candidates {
        if s.double_root(j).is_some_and(|(d, _)| d < reach) {
            on_double_root.push(j);
        }
    }
    if s.double_root_at_end(reach).is_some() {
        on_double_root.push(len - 1);
    }
    if on_double_root.contains(&(len - 1))
        && !ev
            .transitions
            .iter()
            .any(|tr| near(tr.point.t) == (len - 1) as f64)
    {
        sol.warnings.push(format!(
            "two characteristic roots coalesce at time.end = {} s (a transition point at \
             the window's end, not reported among the transition points): the composite \
             and γ = 1 sums are null there; end the window before or after it",
            sol.t[len - 1]
        ));
    }
    let near_singular = |tj: f64| {
        singular
            .iter()
            .any(|&ts| (tj - ts).abs() < singular_null_reach(h))
    };
    for j in 0..len {
        let tj = sol.t[j];
        if near_singular(tj) {
            fast.push(None);
            comp.push(None);
            g1.push(None);
            continue;
        }
        let mut y = [0.0; 3];
        // per sum, the first branch whose clock, amplitude or Ln F_k is missing
        let mut lack: [Option<(usize, &'static str)>; 3] = [None; 3];
        let tau_row = &ig.tau[j];
        let lf_row = &ig.ln_fk[j];
        let amp_row = &sol.amplitudes[j];
        let fk_row = s.partials[j].as_ref();
        // branch k's term of each sum, from its e^τ (shared by the three): fast c e^τ,
        // composite c A e^τ, γ = 1 c e^τ e^{−½ Ln F_k}; `None` where a value is missing
        let term = |k: usize, e_tau: C64, sum: usize| -> Option<C64> {
            match sum {
                0 => Some(cf[k] * e_tau),
                1 => amp_row[k].map(|a| cc[k] * a * e_tau),
                _ => lf_row[k]
                    .zip(fk_row)
                    .map(|_| cc[k] * e_tau * isq_all[j * n + k]),
            }
        };
        for i in 0..n {
            let w = weight[i];
            if w == 0.0 {
                continue;
            }
            if tau_row[i].is_none() {
                for l in lack.iter_mut() {
                    l.get_or_insert((i, MISSING[0]));
                }
                continue;
            }
            let e_tau = e_all[j * n + i];
            // A pair's partner counts as the conjugate term only in a sum whose inputs
            // for it are the exact conjugates of this branch's; else it is summed on
            // its own. Past a singular point both Ln F_k have turned the same way
            // (along t + i0, export.md), so the pair's γ = 1 terms are no longer
            // conjugate: 2 Re of one had given a real sum where the convention's is
            // imaginary (an unseen 3-DOF u back-transition: RMS error 1.84 where the
            // reference's is 1.0).
            let m = mate[i];
            let conj = |row: &[Option<C64>]| row[m] == row[i].map(|z| z.conj());
            let paired = w == 2.0 && conj(&tau_row[..]);
            let paired_in = [paired, paired && conj(amp_row), paired && conj(&lf_row[..])];
            if w == 1.0 || paired_in == [true; 3] {
                // (the common case, straight through: each term once, with its weight)
                y[0] += w * (cf[i] * e_tau).re;
                match amp_row[i] {
                    Some(a) => y[1] += w * (cc[i] * a * e_tau).re,
                    None => _ = lack[1].get_or_insert((i, MISSING[1])),
                }
                match (lf_row[i], fk_row) {
                    (Some(_), Some(_)) => y[2] += w * (cc[i] * e_tau * isq_all[j * n + i]).re,
                    _ => _ = lack[2].get_or_insert((i, MISSING[2])),
                }
                continue;
            }
            for sum in 0..3 {
                let Some(z) = term(i, e_tau, sum) else {
                    lack[sum].get_or_insert((i, MISSING[sum]));
                    continue;
                };
                if paired_in[sum] {
                    y[sum] += w * z.re;
                    continue;
                }
                if tau_row[m].is_none() {
                    lack[sum].get_or_insert((m, MISSING[0]));
                    continue;
                }
                match term(m, e_all[j * n + m], sum) {
                    Some(zm) => y[sum] += z.re + zm.re,
                    None => _ = lack[sum].get_or_insert((m, MISSING[sum])),
                }
            }
        }
        let mut v: [Option<f64>; 3] =
            std::array::from_fn(|k| logs[k].value(tj, available[k], lack[k], y[k]));
        if on_double_root.contains(&j) {
            (v[1], v[2]) = (None, None);
        }
        fast.push(v[0]);
        comp.push(v[1]);
        g1.push(v[2]);
    }
    let frozen = &sol.responses.frozen;
    let frozen_overflow = frozen
        .first()
        .is_some_and(|y| y.is_some())
        .then(|| frozen.iter().position(|y| y.is_none()).map(|j| sol.t[j]))
        .flatten();
    const SUMS: [&str; 3] = ["fast", "composite", "composite_gamma1"];
    for (name, log) in SUMS.iter().zip(&logs) {
        if let Some((t, i, what)) = log.first_missing {
            sol.warnings.push(format!(
                "the {name} approximation is null at {} samples from t = {t:.6} s: the \
                 {what} of branch {i} could not be carried there (through the singular and \
                 transition points before it)",
                log.missing
            ));
        }
    }
    let overflows = std::iter::once(("frozen", frozen_overflow))
        .chain(SUMS.iter().copied().zip(logs.iter().map(|l| l.overflow)));
    for (name, t) in overflows {
        if let Some(t) = t {
            sol.warnings.push(format!(
                "the {name} approximation overflows at t = {t:.6} s (null where it does)"
            ));
        }
    }
    for tr in ev.transitions.iter().filter(|tr| tr.point.real_to_complex) {
        let dep = choice_dependence(sol, s, &e_all, (&cf, &cc), tr.point.t, tr.point.branches);
        let Some((lead, plus, by)) = dep else {
            continue;
        };
        let peak = super::max_abs(&sol.responses.exact);
        if peak > 0.0 && by > CHOICE_NOTED * peak {
            sol.warnings.push(format!(
                "past the transition point at t = {:.6} s the fast and composite sums \
                 depend on which of branches {} and {} takes +iω, a choice export.md \
                 leaves free: branch {lead}'s term is not real before it (a phase from an \
                 earlier pair or a singular point), and the other choice would move them \
                 by up to {:.1e} of max |exact|; branch {plus}, the larger real root, \
                 takes it here",
                tr.point.t,
                tr.point.branches.0,
                tr.point.branches.1,
                by / peak
            ));
        }
    }
    sol.c_fast = c_fast.unwrap_or_default();
    sol.c_composite = c_comp.unwrap_or_default();
    sol.responses.fast = fast;
    sol.responses.composite = comp;
    sol.responses.composite_gamma1 = g1;
    // the sums' e^τ, but none next to a singular point (the sums took none there)
    ClockExponentials(
        e_all
            .chunks_exact(n.max(1))
            .zip(&sol.t)
            .map(|(e, &tj)| {
                let skip = near_singular(tj);
                std::array::from_fn(|i| if i < n && !skip { e[i] } else { NAN })
            })
            .collect(),
    )
}

/// How far the other choice of +iω at a transition point may move the sums (relative
/// to max |exact|) before [`fill`] says so: below the smallest error an approximation
/// is compared at (compare.py's absolute 1e-3).
const CHOICE_NOTED: f64 = 1e-3;

/// How much the sums past a transition point where branches `pair` become a complex
/// pair depend on which of them takes +iω — export.md's free choice. The choice
/// conjugates each branch's increments past t_c: its term w(t) = w₀ z(t) (w₀ = c A
/// e^τ just before t_c for the composite, c e^τ for the fast sum) becomes w₀ z̄(t),
/// whose real part is that of w̄₀ z(t). The two differ by |Re((w₀ − w̄₀) z)| ≤
/// 2 |sin φ| |w(t)|, φ the phase of w₀: nothing where w₀ is real, and where it is not
/// (a phase its partner's clock does not carry, from an earlier pair that split into
/// real roots or a singular point only one of them passed), up to that bound. `Some((branch whose term is not real, branch that takes +iω, that bound at
/// its largest past t_c))`; `None` where both terms are real or missing next to t_c.
/// (The bound is the measured change on the cases of the test that flips the choice.)
fn choice_dependence(
    sol: &Solution,
    s: &Samples,
    e_all: &[C64],
    (cf, cc): (&[C64; MAX_ORDER], &[C64; MAX_ORDER]),
    tc: f64,
    (a, b): (usize, usize),
) -> Option<(usize, usize, f64)> {
    let n = s.n;
    let t = &sol.t;
    let amp = |j: usize, i: usize| sol.amplitudes[j].get(i).copied().flatten();
    // the composite's and the fast sum's term of branch i at sample j
    let terms = |j: usize, i: usize| -> Option<[C64; 2]> {
        let e = e_all[j * n + i];
        Some([cc[i] * amp(j, i)? * e, cf[i] * e]).filter(|_| e.re.is_finite())
    };
    // the last sample before t_c with both terms (a few steps back at most: the one
    // next to t_c may be null)
    let below = t.partition_point(|&x| x < tc);
    let j = (below.saturating_sub(4)..below)
        .rev()
        .find(|&j| terms(j, a).is_some() && terms(j, b).is_some())?;
    let sin_phase = |z: C64| {
        if z.norm() > 0.0 {
            z.im.abs() / z.norm()
        } else {
            0.0
        }
    };
    let mut by = 0.0f64;
    let mut lead = None;
    for i in [a, b] {
        let before = terms(j, i)?;
        let sines = before.map(sin_phase);
        if sines.iter().all(|&x| x <= 1e-9) {
            continue;
        }
        lead.get_or_insert(i);
        for k in below..t.len() {
            if let Some(w) = terms(k, i) {
                for m in 0..2 {
                    by = by.max(2.0 * sines[m] * w[m].norm());
                }
            }
        }
    }
    let lead = lead?;
    // the branch with Im k > 0 on the first sample past t_c
    let after = (below..t.len().min(below + 4)).find_map(|j| s.roots.get(j).copied().flatten())?;
    let plus = if after[a].im > 0.0 { a } else { b };
    Some((lead, plus, by))
}

/// `f(j, i)` for samples j < len and branches i < n, at j·n + i. (By index: collected
/// through `flat_map`, these gathers had cost as much as the exponentials, perf.)
fn gather<T: Copy>(len: usize, n: usize, fill: T, f: impl Fn(usize, usize) -> T) -> Vec<T> {
    let mut out = vec![fill; len * n];
    for (j, o) in out.chunks_exact_mut(n.max(1)).enumerate() {
        for (i, x) in o.iter_mut().enumerate() {
            *x = f(j, i);
        }
    }
    out
}

/// e^{τ_i} of every branch at every sample, as the sums took them (NaN where they
/// took none: next to a singular point, or a clock missing), for the bridged
/// response's composite stretches ([`super::bridge`]), which would otherwise take
/// every exponential again.
#[derive(Clone, Debug, Default)]
pub struct ClockExponentials(pub Vec<[C64; MAX_ORDER]>);

/// No value (an exponential not taken).
const NAN: C64 = C64::new(f64::NAN, f64::NAN);

/// What a sum lacks where a branch's term is missing: fast, composite, γ = 1.
const MISSING: [&str; 3] = ["clock τ", "amplitude", "Ln ∂F/∂k"];

/// Below this relative gap between two roots at time.start the Vandermonde system of
/// the c_i is ill-conditioned (its condition grows like 1/gap): on Table 1's 3-DOF u
/// case started within 1e-7 s of its transition point (gap 4e-5) the composite
/// differed between two grids by 92× max |exact|.
const NEAR_DOUBLE: f64 = 1e-3;

/// The smallest distance from a root at time.start to its nearest other root,
/// relative to max(1, |k_i|).
fn closest_start_gap(k: &Roots, n: usize) -> Option<f64> {
    let d2 = super::roots::nearest2(k, n);
    (0..n)
        .map(|i| d2[i].sqrt() / k[i].norm().max(1.0))
        .min_by(f64::total_cmp)
}

/// Why one sum (fast, composite, γ = 1) is null where it is, for the warnings that
/// say so (nulls next to a singular point are expected and not logged).
#[derive(Clone, Copy, Default)]
struct NullLog {
    /// The first sample where the sum had every term but overflowed.
    overflow: Option<f64>,
    /// Samples where a term was missing — a clock or amplitude that could not be
    /// carried through the events before it —
    missing: usize,
    /// and the first of them: (t, branch, what is missing).
    first_missing: Option<(f64, usize, &'static str)>,
}

impl NullLog {
    /// The sum `y` at t, or `None`, logged: `available` when its c_i are fixed, `lack`
    /// the first missing term.
    fn value(
        &mut self,
        t: f64,
        available: bool,
        lack: Option<(usize, &'static str)>,
        y: f64,
    ) -> Option<f64> {
        if !available {
            return None;
        }
        if let Some((i, what)) = lack {
            self.missing += 1;
            self.first_missing.get_or_insert((t, i, what));
            return None;
        }
        if !y.is_finite() {
            self.overflow.get_or_insert(t);
            return None;
        }
        Some(y)
    }
}

/// e^{−½ Ln F_k} for the continued logarithm `ln_fk` of `fk`, without exp or trig:
/// Ln F_k = ln|F_k| + i(arg F_k + 2πm), so e^{−½ Ln F_k} = (−1)^m / √F_k with the
/// principal square root. m is read off Im Ln F_k: arg F_k lies in [0, π] when
/// Im F_k is +0 or positive and in [−π, 0] otherwise (atan2's convention), so
/// (Im Ln F_k ∓ π/2)/2π is within ¼ of m. Outside the range where |F_k|² neither
/// overflows nor underflows the exponential is taken.
#[inline]
fn inv_sqrt_fk(fk: C64, ln_fk: C64) -> C64 {
    if !in_sqrt_range(fk) {
        return exp_c(-0.5 * ln_fk);
    }
    inv_sqrt_kernel(fk, ln_fk)
}

/// Where [`inv_sqrt_kernel`] holds: |F_k|² neither overflows nor underflows (false
/// for NaN).
#[inline(always)]
fn in_sqrt_range(fk: C64) -> bool {
    (1e-150..1e150).contains(&fk.re.abs().max(fk.im.abs()))
}

/// [`inv_sqrt_fk`] where [`in_sqrt_range`] holds, branch-free (the lanes of
/// [`inv_sqrt_fk_all`] vectorise).
#[inline(always)]
fn inv_sqrt_kernel(fk: C64, ln_fk: C64) -> C64 {
    use std::f64::consts::{FRAC_PI_2, TAU};
    let (a, b) = (fk.re, fk.im);
    let r = (a * a + b * b).sqrt();
    // principal √F_k = u + iv without cancellation: s = √(½(r + |a|)) is u for
    // a ≥ 0 (then v = b/2u) and |v| for a < 0 (then u = |b|/2|v|)
    let sq = (0.5 * (r + a.abs())).sqrt();
    let d = b / (2.0 * sq);
    let (u, v) = if a >= 0.0 {
        (sq, d)
    } else {
        (d.abs(), sq.copysign(b))
    };
    let off = if b.is_sign_negative() {
        FRAC_PI_2
    } else {
        -FRAC_PI_2
    };
    // m's parity from the low mantissa bit of x + 1.5·2^52, which rounds x to the
    // nearest integer (x is within ¼ of m, so no tie; an f64 → i64 conversion, or
    // f64::round, has no vector instruction on AVX2 and had kept these lanes scalar)
    let mt = (ln_fk.im + off) / TAU + 6_755_399_441_055_744.0;
    // 1/√F_k = conj(√F_k)/|F_k|
    let sign = if mt.to_bits() & 1 == 0 { 1.0 } else { -1.0 };
    let f = sign / r;
    C64::new(u * f, -v * f)
}

/// [`inv_sqrt_fk`] of every (F_k, Ln F_k) pair in vector lanes
/// ([`super::elementary::map_lanes`]), bit for bit.
fn inv_sqrt_fk_all(pairs: &[(C64, C64)]) -> Vec<C64> {
    map_lanes(
        pairs,
        |(fk, _)| in_sqrt_range(fk),
        |(fk, lf)| inv_sqrt_kernel(fk, lf),
        |(fk, lf)| inv_sqrt_fk(fk, lf),
    )
}

/// e₁ᵀ exp(C (t_j − t₀)) Y₀, stepping with exp(C h) on the uniform grid (the
/// exponential once, then a fixed-size matrix–vector product per sample).
fn frozen(s: &Samples, y0: &[f64; MAX_ORDER], t: &[f64]) -> Result<Vec<Option<f64>>, f64> {
    let n = s.n;
    let len = t.len();
    let Some(Some(eq)) = s.eq.first() else {
        return Ok(vec![None; len]);
    };
    let mut c = DMatrix::<f64>::zeros(n, n);
    for r in 0..n - 1 {
        c[(r, r + 1)] = 1.0;
    }
    for j in 0..n {
        c[(n - 1, j)] = -eq.a[j];
    }
    let h = if len > 1 { t[1] - t[0] } else { 0.0 };
    let ch = c * h;
    let norm = ch.iter().map(|x| x.abs()).fold(0.0, f64::max) * n as f64;
    if !(norm <= MAX_EXP_NORM) {
        return Err(norm);
    }
    let e = ch.exp();
    let mut step = [[0.0; MAX_ORDER]; MAX_ORDER];
    for (r, row) in step.iter_mut().enumerate().take(n) {
        for (col, x) in row.iter_mut().enumerate().take(n) {
            *x = e[(r, col)];
        }
    }
    let mut y = *y0;
    let mut out = Vec::with_capacity(len);
    for _ in 0..len {
        out.push(Some(y[0]).filter(|v| v.is_finite()));
        let mut next = [0.0; MAX_ORDER];
        for (col, &yc) in y.iter().enumerate().take(n) {
            for (r, nr) in next.iter_mut().enumerate().take(n) {
                *nr += step[r][col] * yc;
            }
        }
        y = next;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inv_sqrt_fk_is_exp_of_minus_half_the_continued_log() {
        // every quadrant, the negative real axis from both sides, several windings
        let fks = [
            C64::new(2.0, 0.5),
            C64::new(-3.0, 0.25),
            C64::new(-3.0, -0.25),
            C64::new(0.5, -4.0),
            C64::new(-2.0, 0.0),
            C64::new(-2.0, -0.0),
            C64::new(1e-3, 0.0),
        ];
        for fk in fks {
            let arg = fk.im.atan2(fk.re);
            for m in -3..=3 {
                let lf = C64::new(fk.norm().ln(), arg + std::f64::consts::TAU * m as f64);
                let want = (-0.5 * lf).exp();
                let got = inv_sqrt_fk(fk, lf);
                assert!(
                    (got - want).norm() <= 1e-14 * want.norm(),
                    "F_k {fk}, m {m}: {got} vs {want}"
                );
            }
        }
        // out of the squaring range it takes the exponential
        let fk = C64::new(1e200, -1e199);
        let lf = C64::new(fk.norm().ln(), fk.im.atan2(fk.re) - std::f64::consts::TAU);
        let want = (-0.5 * lf).exp();
        assert!((inv_sqrt_fk(fk, lf) - want).norm() <= 1e-14 * want.norm());
    }
}
