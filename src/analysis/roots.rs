//! Roots of the characteristic polynomial F(k, t) = kⁿ + a_{n−1}kⁿ⁻¹ + … + a₀ and
//! their assignment to continuous branches.
//!
//! On the grid each root is polished by Newton from its branch prediction (real
//! arithmetic for a real prediction, one root of an exact conjugate pair), accepted
//! only when every root converged close to its own prediction and all are distinct;
//! otherwise — next to a transition point, where a real pair turns complex — by
//! Aberth–Ehrlich simultaneous iteration, seeded with the predictions, which never
//! returns the same root twice. Real coefficients give real roots and conjugate
//! pairs; the roots are then made exactly so (a real root has im = 0, a pair is
//! exactly conjugate) so that the number of real roots — which changes at a
//! transition point — is well defined.
//! Branches are matched to predictions by the permutation with the least total
//! chordal distance (the distance on the Riemann sphere), so a root going through
//! infinity at a singular point stays on its branch.

use super::decouple::MAX_ORDER;
use num_complex::Complex64 as C64;

pub type Roots = [C64; MAX_ORDER];

/// |z| without `hypot` (which is slow and guards against overflow we cannot reach
/// with these magnitudes).
#[inline]
pub fn abs(z: C64) -> f64 {
    (z.re * z.re + z.im * z.im).sqrt()
}

/// p(z) and p'(z) of the monic polynomial with coefficients a₀ … a_{n−1}.
#[inline]
pub fn eval_monic(a: &[C64], n: usize, z: C64) -> (C64, C64) {
    let mut p = C64::new(1.0, 0.0);
    let mut dp = C64::new(0.0, 0.0);
    for j in (0..n).rev() {
        dp = dp * z + p;
        p = p * z + a[j];
    }
    (p, dp)
}

/// |F| and |F_k| of the monic F (coefficients `a`) at k, each relative to the size
/// of F's terms Σ |a_j| |k|^j (with a_n = 1): both at rounding level at a double root.
pub fn double_root_residuals(a: &[C64], n: usize, k: C64) -> (f64, f64) {
    let (f, fk) = eval_monic(a, n, k);
    let mut scale = k.norm().powi(n as i32);
    for (j, aj) in a[..n].iter().enumerate() {
        scale += aj.norm() * k.norm().powi(j as i32);
    }
    (f.norm() / scale, fk.norm() / scale)
}

/// Simultaneous root iteration from `z` (updated in place). Returns false if it did
/// not converge within the sweep limit.
pub fn aberth(a: &[C64], n: usize, z: &mut [C64]) -> bool {
    // a₀ = … = a_{m−1} = 0 exactly: F = k^m (k^{n−m} + … + a_m), m roots exactly 0
    // (every derivative zeroed, say). Aberth would creep to a multiple zero root
    // linearly and never pass the residual test below, whose scale vanishes with k.
    let m = a[..n]
        .iter()
        .take_while(|c| **c == C64::new(0.0, 0.0))
        .count();
    if m > 0 {
        z[n - m..n].fill(C64::new(0.0, 0.0));
        return m == n || aberth(&a[m..], n - m, &mut z[..n - m]);
    }
    if n == 1 {
        z[0] = -a[0];
        return z[0].re.is_finite() && z[0].im.is_finite();
    }
    // Seeds on the real axis (or in exact conjugate pairs) keep a real polynomial's
    // iteration real, so a real pair that turned complex could never be found: turn
    // every seed slightly off its symmetric position.
    for (i, zi) in z.iter_mut().enumerate().take(n) {
        let r = 1e-3 * (1.0 + abs(*zi));
        *zi += C64::new(0.3 * r * (i as f64 + 1.0), r * (1.0 + 0.7 * i as f64));
    }
    // Distinct starting points are required by the method.
    for i in 0..n {
        for j in 0..i {
            if abs(z[i] - z[j]) <= 1e-12 * (1.0 + abs(z[i])) {
                z[i] += C64::new(1e-7, 1e-7) * (1.0 + z[i].norm()) * (i as f64);
            }
        }
    }
    let mut done = [false; MAX_ORDER];
    let mut last_step = [f64::INFINITY; MAX_ORDER];
    for _sweep in 0..80 {
        let mut all = true;
        for i in 0..n {
            if done[i] {
                continue;
            }
            let (p, dp) = eval_monic(a, n, z[i]);
            if p == C64::new(0.0, 0.0) {
                done[i] = true;
                continue;
            }
            let ratio = p / dp;
            let mut s = C64::new(0.0, 0.0);
            for j in 0..n {
                if j != i {
                    s += 1.0 / (z[i] - z[j]);
                }
            }
            let w = ratio / (1.0 - ratio * s);
            if !(w.re.is_finite() && w.im.is_finite()) {
                all = false;
                continue;
            }
            z[i] -= w;
            let step = abs(w);
            let size = abs(z[i]).max(1e-300);
            // converged: at rounding level, or no longer shrinking once tiny
            if step <= 4.0 * f64::EPSILON * size
                || (step <= 1e-11 * size && step > 0.5 * last_step[i])
            {
                done[i] = true;
            } else {
                all = false;
            }
            last_step[i] = step;
        }
        if all {
            return true;
        }
    }
    // Not converged within the sweep limit: accept only if every residual is at the
    // rounding level of the polynomial's evaluation.
    z[..n].iter().all(|&x| {
        let (p, _) = eval_monic(a, n, x);
        let scale: f64 = (0..n)
            .map(|j| abs(a[j]) * abs(x).powi(j as i32))
            .sum::<f64>()
            + abs(x).powi(n as i32);
        abs(p) <= 1e-12 * scale
    })
}

/// Makes roots of a real polynomial exactly real or exactly conjugate.
pub fn realify(z: &mut [C64], n: usize, a: &[C64]) {
    let tol = |x: C64| 1e-9 * (1.0 + abs(x));
    let mut used = [false; MAX_ORDER];
    for i in 0..n {
        if used[i] {
            continue;
        }
        if z[i].im.abs() <= tol(z[i]) {
            continue;
        }
        // find conjugate partner
        let mut best = None;
        let mut bd = f64::INFINITY;
        for j in 0..n {
            if j != i && !used[j] && z[j].im * z[i].im < 0.0 {
                let d = abs(z[j] - z[i].conj());
                if d < bd {
                    bd = d;
                    best = Some(j);
                }
            }
        }
        if let Some(j) = best
            && bd <= 1e-6 * (1.0 + abs(z[i]))
        {
            let m = 0.5 * (z[i] + z[j].conj());
            z[i] = m;
            z[j] = m.conj();
            used[i] = true;
            used[j] = true;
        }
    }
    for i in 0..n {
        if !used[i] && z[i].im.abs() <= tol(z[i]) {
            let mut x = z[i].re;
            // a few real Newton steps keep it a root after dropping the imaginary part
            for _ in 0..3 {
                let (p, dp) = eval_monic(a, n, C64::new(x, 0.0));
                if dp.re == 0.0 || !(p.re / dp.re).is_finite() {
                    break;
                }
                let step = p.re / dp.re;
                if step.abs() > 1e-6 * (1.0 + x.abs()) {
                    break; // near a double root: Newton is not to be trusted
                }
                x -= step;
            }
            z[i] = C64::new(x, 0.0);
        }
    }
}

/// Chordal distance on the Riemann sphere (finite for points near infinity).
#[inline]
pub fn chordal(z: C64, w: C64) -> f64 {
    let d = abs(z - w);
    if !d.is_finite() {
        return 0.0;
    }
    d / ((1.0 + z.norm_sqr()).sqrt() * (1.0 + w.norm_sqr()).sqrt())
}

const PERMS3: [[usize; 3]; 6] = [
    [0, 1, 2],
    [0, 2, 1],
    [1, 0, 2],
    [1, 2, 0],
    [2, 0, 1],
    [2, 1, 0],
];

/// Reorders `found` so that found[i] is the root nearest branch prediction `pred[i]`
/// in total chordal distance.
pub fn match_to(pred: &[C64], found: &[C64], n: usize) -> Roots {
    let p = matching(pred, found, n);
    let mut out = [C64::new(0.0, 0.0); MAX_ORDER];
    for i in 0..n {
        out[i] = found[p[i]];
    }
    out
}

/// The assignment of [`match_to`]: found[p[i]] is the root that continues branch i.
pub fn matching(pred: &[C64], found: &[C64], n: usize) -> [usize; MAX_ORDER] {
    if let Some(p) = unambiguous(pred, found, n) {
        return p;
    }
    let mut out = [0, 1, 2, 3];
    match n {
        2 => {
            let d0 = chordal(pred[0], found[0]) + chordal(pred[1], found[1]);
            let d1 = chordal(pred[0], found[1]) + chordal(pred[1], found[0]);
            if d1 < d0 {
                out = [1, 0, 2, 3];
            }
        }
        3 => {
            let mut best = (f64::INFINITY, 0);
            for (pi, p) in PERMS3.iter().enumerate() {
                let d: f64 = (0..3).map(|i| chordal(pred[i], found[p[i]])).sum();
                if d < best.0 {
                    best = (d, pi);
                }
            }
            out[..3].copy_from_slice(&PERMS3[best.1]);
        }
        4 => {
            let mut cost = [[0.0; MAX_ORDER]; MAX_ORDER];
            for i in 0..n {
                for j in 0..n {
                    cost[i][j] = chordal(pred[i], found[j]);
                }
            }
            let mut best = (f64::INFINITY, [0usize, 1, 2, 3]);
            let mut p = [0usize, 1, 2, 3];
            permute(&mut p, 0, &cost, &mut best);
            out = best.1;
        }
        _ => {}
    }
    out
}

/// The nearest-root assignment when it is a permutation and every prediction's
/// nearest root is less than half as far as its second nearest (then it is also the
/// least-total-distance assignment); `None` sends the caller to the full search.
fn unambiguous(pred: &[C64], found: &[C64], n: usize) -> Option<[usize; MAX_ORDER]> {
    let mut p = [0usize; MAX_ORDER];
    let mut taken = [false; MAX_ORDER];
    for i in 0..n {
        let (mut b1, mut b2, mut arg) = (f64::INFINITY, f64::INFINITY, 0);
        for j in 0..n {
            let d = (pred[i] - found[j]).norm_sqr();
            if d < b1 {
                b2 = b1;
                b1 = d;
                arg = j;
            } else if d < b2 {
                b2 = d;
            }
        }
        if !(b1.is_finite() && b1 * 4.0 < b2) || taken[arg] {
            return None;
        }
        taken[arg] = true;
        p[i] = arg;
    }
    Some(p)
}

fn permute(
    p: &mut [usize; 4],
    k: usize,
    cost: &[[f64; MAX_ORDER]; MAX_ORDER],
    best: &mut (f64, [usize; 4]),
) {
    if k == 4 {
        let d = (0..4).map(|i| cost[i][p[i]]).sum::<f64>();
        if d < best.0 {
            *best = (d, *p);
        }
        return;
    }
    for i in k..4 {
        p.swap(k, i);
        permute(p, k + 1, cost, best);
        p.swap(k, i);
    }
}

/// Starting points for a polynomial with no previous roots: a circle of radius
/// |a₀|^{1/n}, turned off the real axis so no start is a symmetric fixed point.
pub fn initial_guess(a: &[C64], n: usize) -> Roots {
    let mut z = [C64::new(0.0, 0.0); MAX_ORDER];
    let mut r = abs(a[0]).powf(1.0 / n as f64);
    if !(r.is_finite() && r > 1e-8) {
        r = 1.0 + a[..n].iter().map(|x| abs(*x)).fold(0.0, f64::max).min(1e6);
    }
    for (i, zi) in z.iter_mut().enumerate().take(n) {
        let ang = 0.4 + 2.0 * std::f64::consts::PI * i as f64 / n as f64;
        *zi = C64::from_polar(r, ang);
    }
    z
}

/// Squared distance from each of the first `n` roots to its nearest other one.
#[inline]
pub fn nearest2(z: &Roots, n: usize) -> [f64; MAX_ORDER] {
    let mut d2 = [f64::INFINITY; MAX_ORDER];
    for i in 0..n {
        for j in i + 1..n {
            let d = (z[i] - z[j]).norm_sqr();
            d2[i] = d2[i].min(d);
            d2[j] = d2[j].min(d);
        }
    }
    d2
}

/// The two branches that are real at one sample and not at the other, where exactly
/// two are: a transition point lies between the samples. (Roots are exactly real or
/// exactly conjugate after [`realify`], so Im k = 0 is the test.) The events scan
/// and the samples' orientation rule both start from it.
pub fn realness_change(ra: &Roots, rb: &Roots, n: usize) -> Option<(usize, usize)> {
    let mut changed = [0usize; 2];
    let mut count = 0;
    for i in 0..n {
        if (ra[i].im == 0.0) != (rb[i].im == 0.0) {
            if count == 2 {
                return None;
            }
            changed[count] = i;
            count += 1;
        }
    }
    (count == 2).then_some((changed[0], changed[1]))
}

/// No two of the first `n` roots coincide (to ~1e-9 relative): Newton did not run
/// two predictions into one root.
fn distinct(z: &Roots, n: usize) -> bool {
    (0..n).all(|i| (0..i).all(|j| (z[i] - z[j]).norm_sqr() > 1e-18 * (1.0 + z[i].norm_sqr())))
}

/// The earlier root of which root i is the exact conjugate, if any (real
/// coefficients: its partials, amplitudes and logarithms are the conjugates).
#[inline]
pub fn earlier_conjugate(z: &Roots, i: usize) -> Option<usize> {
    (0..i).find(|&m| z[i].im != 0.0 && z[m] == z[i].conj())
}

/// p(x), p'(x) and ½p''(x) of the real monic polynomial at real x.
#[inline]
fn eval_real<const N: usize>(a: &[f64], x: f64) -> (f64, f64, f64) {
    let mut p = 1.0;
    let mut dp = 0.0;
    let mut hp = 0.0;
    for j in (0..N).rev() {
        hp = hp * x + dp;
        dp = dp * x + p;
        p = p * x + a[j];
    }
    (p, dp, hp)
}

/// p(z), p'(z) and ½p''(z) of the real monic polynomial at complex z (real
/// coefficients: half the multiplications of [`eval_monic`]).
#[inline]
fn eval_real_at<const N: usize>(a: &[f64], z: C64) -> (C64, C64, C64) {
    let mut p = C64::new(1.0, 0.0);
    let mut dp = C64::new(0.0, 0.0);
    let mut hp = C64::new(0.0, 0.0);
    for j in (0..N).rev() {
        hp = hp * z + dp;
        dp = dp * z + p;
        p *= z;
        p.re += a[j];
    }
    (p, dp, hp)
}

/// Newton's stopping rule (squared, relative to |z|²): done at a step of 4 ulps, or
/// one step after a step below 1e-7 ([`polish_all`], [`solve_matched_complex`]);
/// [`polish_all`] also stops at a step below 1e-7 whose quadratic-convergence
/// successor ½|p''/p'| step² is below 4 ulps.
const TOL2: f64 = 16.0 * f64::EPSILON * f64::EPSILON;
const CLOSE2: f64 = 1e-14;

/// Newton from several predictions at once (the iterations are independent, so
/// running them in lockstep lets their dependency chains overlap). A root is done
/// once its step is at the rounding level, or one step after a step below 1e-7
/// relative (quadratic convergence leaves an error ~1e-14 after it, and the final
/// step takes that to rounding), which saves the iteration that would only confirm
/// convergence — or right after that small step when the error it leaves,
/// ≈ ½|p''/p'| step², is already below rounding (on the 3-DOF u grid, from the
/// Adams–Bashforth predictions of [`super::samples`]: 1.1 evaluations a root). A real
/// start is iterated in real arithmetic, so its root is exactly real. `None` if any
/// does not converge in 8 steps.
#[inline]
fn polish_all<const N: usize>(
    a: &[f64],
    z: &mut [C64; MAX_ORDER],
    which: &[bool; MAX_ORDER],
) -> Option<()> {
    // 0: not iterated, 1: running, 2: last step, 3: done
    let mut state = [0u8; MAX_ORDER];
    for i in 0..N {
        if which[i] {
            state[i] = 1;
        }
    }
    for _ in 0..8 {
        let mut running = false;
        for i in 0..N {
            if state[i] == 0 || state[i] == 3 {
                continue;
            }
            // |½p''/p'|², the constant of Newton's quadratic convergence: the next
            // step would be ≈ |½p''/p'| step² (a ratio of squared moduli: one real
            // division, not a complex one; decoupling + roots −2 %, exports unchanged)
            let (step2, size2, k2) = if z[i].im == 0.0 {
                let (p, dp, hp) = eval_real::<N>(a, z[i].re);
                let step = p / dp;
                z[i].re -= step;
                let k = hp / dp;
                (step * step, z[i].re * z[i].re, k * k)
            } else {
                let (p, dp, hp) = eval_real_at::<N>(a, z[i]);
                let step = p / dp;
                z[i] -= step;
                (
                    step.norm_sqr(),
                    z[i].norm_sqr(),
                    hp.norm_sqr() / dp.norm_sqr(),
                )
            };
            if !step2.is_finite() {
                return None;
            }
            // done: a step at rounding level; the step after a small one; or a small
            // step after which quadratic convergence leaves less than rounding
            if state[i] == 2
                || step2 <= TOL2 * size2
                || (step2 <= CLOSE2 * size2 && k2 * step2 * step2 <= TOL2 * size2)
            {
                state[i] = 3;
            } else {
                if step2 <= CLOSE2 * size2 {
                    state[i] = 2;
                }
                running = true;
            }
        }
        if !running {
            return Some(());
        }
    }
    None
}

/// Newton from each prediction (one root of each conjugate pair, the other by
/// symmetry; a real prediction in real arithmetic, so its root is exactly real).
/// Accepted only if every root converged, stayed within a third of the distance to
/// the nearest other prediction, and the roots are distinct — otherwise the caller
/// falls back to Aberth's simultaneous iteration (which is also what finds a real
/// pair that has just turned complex, or the reverse).
///
/// Also says whether the roots are already as [`realify`] leaves them — what
/// [`already_real`] answers, without its search for the conjugates this routine
/// made itself. The roots go into `z` (written whatever the outcome): a returned
/// (roots, flag) pair had been copied through the stack in overlapping pieces, which
/// stalled the loads that read it back (store forwarding fails across them).
fn newton_from<const N: usize>(a: &[f64], pred: &Roots, z: &mut Roots) -> Option<bool> {
    *z = *pred;
    let sep2 = nearest2(pred, N);
    // the partner of an exact conjugate pair (Im < 0) is filled in afterwards
    let partner: [Option<usize>; MAX_ORDER] = std::array::from_fn(|i| {
        (i < N && pred[i].im < 0.0)
            .then(|| (0..N).find(|&j| j != i && pred[j] == pred[i].conj()))
            .flatten()
    });
    let lead: [bool; MAX_ORDER] = std::array::from_fn(|i| i < N && partner[i].is_none());
    polish_all::<N>(a, z, &lead)?;
    let mut moved2 = 0.0f64;
    for i in 0..N {
        if lead[i] {
            let d2 = (z[i] - pred[i]).norm_sqr();
            if !(d2 < sep2[i] / 9.0) {
                return None;
            }
            moved2 = moved2.max(d2);
        }
    }
    let mut mated = [false; MAX_ORDER];
    for i in 0..N {
        if let Some(j) = partner[i] {
            z[i] = z[j].conj();
            mated[j] = true;
        }
    }
    // Distinct by the triangle inequality where no root moved by more than a quarter
    // of the closest predictions' distance (a partner moved as its lead did): every
    // two are then half that distance apart, which here is far above [`distinct`]'s
    // threshold (a bound, not the test: the exact test runs where it is not met).
    let closest2 = sep2[..N].iter().fold(f64::INFINITY, |m, &d| m.min(d));
    let size2 = z[..N].iter().fold(0.0f64, |m, x| m.max(x.norm_sqr()));
    let apart = moved2 <= closest2 / 16.0 && closest2 > 4e-15 * (1.0 + size2);
    if !(apart || distinct(z, N)) {
        return None;
    }
    // [`already_real`]: a pair this routine made has its exact conjugate, so only the
    // size of its imaginary part is left to test (once, for the lead: the partner's
    // is the same number); any other complex root is tested in full
    let real = (0..N).all(|i| {
        z[i].im == 0.0
            || partner[i].is_some()
            || (z[i].im.abs() > 1e-9 * (1.0 + abs(z[i]))
                && (mated[i] || (0..N).any(|j| j != i && z[j] == z[i].conj())))
    });
    Some(real)
}

/// All roots of a monic polynomial with complex coefficients (the characteristic
/// polynomial at complex t), in the order of the predictions: Newton from each
/// prediction when every root converges within a third of the distance to the
/// nearest other prediction and the roots are distinct (then the order is the
/// predictions' by construction), else Aberth's iteration and a chordal matching.
pub fn solve_matched_complex(a: &[C64], n: usize, pred: &Roots) -> Option<Roots> {
    if let Some(z) = newton_complex(a, n, pred) {
        return Some(z);
    }
    let mut z = *pred;
    if !aberth(a, n, &mut z) {
        z = initial_guess(a, n);
        if !aberth(a, n, &mut z) {
            return None;
        }
    }
    Some(match_to(pred, &z, n))
}

/// Newton from each prediction, the roots in lockstep (as [`polish_all`]: their
/// iterations are independent, and run one root after the other each waited on its
/// own Horner chain and division). A root is done once its step is at the rounding
/// level or one step after a step below 1e-7 relative; `None` if one does not
/// converge in 10 steps, leaves a third of the way to the nearest other prediction,
/// or the roots are not distinct.
fn newton_complex(a: &[C64], n: usize, pred: &Roots) -> Option<Roots> {
    if !pred[..n]
        .iter()
        .all(|x| x.re.is_finite() && x.im.is_finite())
    {
        return None;
    }
    let mut z = *pred;
    let sep2 = nearest2(pred, n);
    // 0: running, 1: last step, 2: done
    let mut state = [0u8; MAX_ORDER];
    for _ in 0..10 {
        let mut running = false;
        for i in 0..n {
            if state[i] == 2 {
                continue;
            }
            let (p, dp) = eval_monic(a, n, z[i]);
            let step = p / dp;
            if !(step.re.is_finite() && step.im.is_finite()) {
                return None;
            }
            z[i] -= step;
            let (s2, z2) = (step.norm_sqr(), z[i].norm_sqr());
            if state[i] == 1 || s2 <= TOL2 * z2 {
                state[i] = 2;
            } else {
                if s2 <= CLOSE2 * z2 {
                    state[i] = 1;
                }
                running = true;
            }
        }
        if !running {
            break;
        }
    }
    for i in 0..n {
        if state[i] != 2 || !((z[i] - pred[i]).norm_sqr() < sep2[i] / 9.0) {
            return None;
        }
    }
    distinct(&z, n).then_some(z)
}

/// True when every root is exactly real or has an exact conjugate among the others
/// (nothing for [`realify`] to do). The general path's test; [`newton_from`] answers
/// it for its own roots, and the tests hold the two to the same answer.
#[cfg(test)]
fn already_real(z: &[C64], n: usize) -> bool {
    (0..n).all(|i| {
        z[i].im == 0.0
            || (z[i].im.abs() > 1e-9 * (1.0 + abs(z[i]))
                && (0..n).any(|j| j != i && z[j] == z[i].conj()))
    })
}

/// All roots of the real monic polynomial, in the order of the predictions.
pub fn solve_matched(a_real: &[f64], n: usize, pred: &Roots) -> Option<Roots> {
    let finite_pred = pred[..n]
        .iter()
        .all(|x| x.re.is_finite() && x.im.is_finite());
    let complex = || {
        let mut a = [C64::new(0.0, 0.0); MAX_ORDER];
        for j in 0..n {
            a[j] = C64::new(a_real[j], 0.0);
        }
        a
    };
    let mut z = *pred;
    let newton = if finite_pred {
        with_order!(n, N => newton_from::<N>(a_real, pred, &mut z))
    } else {
        None
    };
    if let Some(real) = newton {
        if !real {
            realify(&mut z, n, &complex());
        }
        return Some(z);
    }
    let a = complex();
    z = *pred;
    if !finite_pred {
        z = initial_guess(&a, n);
    }
    if !aberth(&a, n, &mut z) {
        let mut z2 = initial_guess(&a, n);
        if !aberth(&a, n, &mut z2) {
            return None;
        }
        z = z2;
    }
    realify(&mut z, n, &a);
    Some(match_to(pred, &z, n))
}

/// The double root k* of the monic F (coefficients `a`) at a transition or turning
/// point, polished by Newton on F_k (a simple zero there) from the mean k0 of the two
/// closest roots. That mean is good to only ~1e-9 (a double root is ill-conditioned
/// for a polynomial solver: it moved by 3e-9 with the starting point), which had left
/// a 1e-10 plateau in η's Chebyshev coefficients and made the exported double roots
/// depend on the path they were reached by. Real a and k0 stay real. `None` if
/// Newton leaves the neighbourhood of k0.
pub fn polish_double_root(a: &[C64], n: usize, k0: C64) -> Option<C64> {
    let mut k = k0;
    for _ in 0..3 {
        let (fk, fkk) = fk_fkk(a, n, k);
        let step = fk / fkk;
        if !(step.re.is_finite() && step.im.is_finite()) {
            return None;
        }
        k -= step;
    }
    (abs(k - k0) < 1e-3 * (1.0 + abs(k0))).then_some(k)
}

/// F_k and F_kk of the monic F (coefficients `a`, complex) at k, by power sums: the
/// double-root routines' derivatives ([`polish_double_root`], and P(t*) in
/// [`super::turning`]).
pub fn fk_fkk(a: &[C64], n: usize, k: C64) -> (C64, C64) {
    let one = C64::new(1.0, 0.0);
    let coef = |j: usize| if j == n { one } else { a[j] };
    let (mut fk, mut fkk) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
    let mut pw = one;
    for j in 1..=n {
        fk += coef(j) * j as f64 * pw;
        pw *= k;
    }
    let mut pw = one;
    for j in 2..=n {
        fkk += coef(j) * (j * (j - 1)) as f64 * pw;
        pw *= k;
    }
    (fk, fkk)
}

/// ∂F/∂k, ∂²F/∂k², ∂F/∂t (fixed k) and ∂²F/∂k∂t at a root.
#[derive(Clone, Copy, Debug)]
pub struct Partials {
    pub fk: C64,
    pub fkk: C64,
    pub ft: C64,
    pub fkt: C64,
}

#[inline(always)]
pub fn partials(a: &[f64], da: &[f64], n: usize, k: C64) -> Partials {
    with_order!(n, N => partials_n::<N>(a, da, k))
}

/// [`partials`] for a const degree (the Horner loops unroll).
#[inline]
fn partials_n<const N: usize>(a: &[f64], da: &[f64], k: C64) -> Partials {
    // Horner in k for F_k = N k^{N−1} + Σ j a_j k^{j−1}, F_kk, F_t = Σ a_j' k^j and
    // F_kt = Σ j a_j' k^{j−1}.
    let nf = N as f64;
    let zero = C64::new(0.0, 0.0);
    let (mut fk, mut fkk, mut ft, mut fkt) = (C64::new(nf, 0.0), zero, zero, zero);
    if N >= 2 {
        fkk = C64::new(nf * (nf - 1.0), 0.0);
    }
    for j in (1..N).rev() {
        let jf = j as f64;
        fk = fk * k + jf * a[j];
        if j >= 2 {
            fkk = fkk * k + jf * (jf - 1.0) * a[j];
        }
        fkt = fkt * k + jf * da[j];
    }
    for j in (0..N).rev() {
        ft = ft * k + da[j];
    }
    Partials { fk, fkk, ft, fkt }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`newton_from`]'s shortcuts against the full tests they stand for: its
    /// "already real" flag is [`already_real`]'s answer, and it accepts only distinct
    /// roots, on random real quartics and cubics (real roots, conjugate pairs, pairs
    /// close to the real axis or to each other) from predictions near the roots —
    /// with the conjugate symmetry kept or broken.
    #[test]
    fn newton_from_answers_as_the_full_tests_do() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut accepted, mut complex_cases, mut to_realify) = (0, 0, 0);
        for case in 0..4000 {
            let n = if case % 2 == 0 { 4 } else { 3 };
            let mut r: Vec<C64> = Vec::new();
            while r.len() < n {
                let re = 4.0 * uniform() - 2.0;
                if r.len() + 2 <= n && uniform() < 0.5 {
                    // a pair, sometimes within 1e-9 of the real axis
                    let im = if uniform() < 0.1 {
                        1e-10
                    } else {
                        2.0 * uniform()
                    };
                    r.push(C64::new(re, im));
                    r.push(C64::new(re, -im));
                } else {
                    r.push(C64::new(re, 0.0));
                }
            }
            let c = super::super::fixtures::monic_from_roots(&r);
            let a: Vec<f64> = c.iter().map(|x| x.re).collect();
            let scale = 10f64.powf(-2.0 - 8.0 * uniform());
            let keep = uniform() < 0.7;
            let mut pred = [C64::new(0.0, 0.0); MAX_ORDER];
            for i in 0..n {
                let d = C64::new(uniform() - 0.5, uniform() - 0.5) * scale;
                pred[i] = if r[i].im == 0.0 {
                    C64::new(r[i].re + d.re, 0.0)
                } else {
                    r[i] + d
                };
            }
            if keep {
                for i in 1..n {
                    if r[i].im < 0.0 && r[i - 1] == r[i].conj() {
                        pred[i] = pred[i - 1].conj();
                    }
                }
            }
            let mut z = pred;
            let got = if n == 4 {
                newton_from::<4>(&a, &pred, &mut z)
            } else {
                newton_from::<3>(&a, &pred, &mut z)
            };
            if let Some(real) = got {
                accepted += 1;
                complex_cases += usize::from(z[..n].iter().any(|x| x.im != 0.0));
                to_realify += usize::from(!real);
                assert_eq!(real, already_real(&z, n), "case {case}: {:?}", &z[..n]);
                assert!(distinct(&z, n), "case {case}: {:?}", &z[..n]);
            }
        }
        // the comparison must have been made, on complex roots too, both answers
        assert!(
            accepted > 2000 && complex_cases > 1000 && to_realify > 100,
            "{accepted} {complex_cases} {to_realify}"
        );
    }

    #[test]
    fn quartic_with_known_roots() {
        // (k+1)(k−2)(k² + 2k + 5): roots −1, 2, −1 ± 2i
        // expand: (k² − k − 2)(k² + 2k + 5) = k⁴ + k³ + k² − 9k − 10
        let a = [-10.0, -9.0, 1.0, 1.0];
        let pred = [
            C64::new(-1.1, 0.0),
            C64::new(2.1, 0.0),
            C64::new(-1.0, 1.9),
            C64::new(-1.0, -1.9),
        ];
        let r = solve_matched(&a, 4, &pred).expect("roots");
        let want = [
            C64::new(-1.0, 0.0),
            C64::new(2.0, 0.0),
            C64::new(-1.0, 2.0),
            C64::new(-1.0, -2.0),
        ];
        for i in 0..4 {
            assert!((r[i] - want[i]).norm() < 1e-14, "{i}: {}", r[i]);
        }
        assert_eq!(r[0].im, 0.0);
        assert_eq!(r[2], r[3].conj());
    }

    #[test]
    fn exact_zero_roots_are_split_off() {
        // k³ (every derivative of the 2-DOF u equation zeroed) and k²(k + 3)(k − 0.5):
        // Aberth alone creeps to a multiple zero root and failed the residual test
        // (the roots expected in ascending order)
        let cases: [(&[f64], &[f64]); 2] = [
            (&[0.0, 0.0, 0.0], &[0.0, 0.0, 0.0]),
            (&[0.0, 0.0, -1.5, 2.5], &[-3.0, 0.0, 0.0, 0.5]),
        ];
        for (a, want) in cases {
            let n = a.len();
            let pred = [C64::new(f64::NAN, 0.0); MAX_ORDER];
            let z = solve_matched(a, n, &pred).expect("roots of a polynomial with zero roots");
            let mut got: Vec<f64> = z[..n].iter().map(|x| x.re).collect();
            got.sort_by(f64::total_cmp);
            assert!(z[..n].iter().all(|x| x.im == 0.0), "{z:?}");
            for (g, w) in got.iter().zip(want) {
                assert!(
                    (g - w).abs() <= 1e-15 * (1.0 + w.abs()),
                    "{got:?} vs {want:?}"
                );
            }
        }
    }

    #[test]
    fn complex_coefficients_keep_the_prediction_order() {
        // (k − r₀)(k − r₁)(k − r₂) with complex roots, coefficients from the roots
        let r = [
            C64::new(-0.3, 0.2),
            C64::new(0.7, -0.1),
            C64::new(-1.2, 0.5),
        ];
        let a = super::super::fixtures::monic_from_roots(&r);
        let zero = C64::new(0.0, 0.0);
        // close predictions, listed in another order: Newton keeps that order
        let pred = [
            r[2] + C64::new(0.01, 0.0),
            r[0] + C64::new(0.0, -0.02),
            r[1],
            zero,
        ];
        let got = solve_matched_complex(&a, 3, &pred).expect("roots");
        for (g, w) in got.iter().zip([r[2], r[0], r[1]]) {
            assert!((g - w).norm() < 1e-14, "{g} vs {w}");
        }
        // predictions too far for Newton (all three near one root): Aberth and the
        // matching still return every root once
        let far = [
            C64::new(0.7, -0.1),
            C64::new(0.71, -0.1),
            C64::new(0.69, -0.11),
            zero,
        ];
        let got = solve_matched_complex(&a, 3, &far).expect("roots");
        for w in r {
            assert!(
                got[..3].iter().any(|g| (g - w).norm() < 1e-12),
                "{w} missing"
            );
        }
    }

    #[test]
    fn chordal_matching_follows_a_root_through_infinity() {
        // prediction: a root at +1e6 about to pass through ∞, found at −1e6
        let pred = [C64::new(1e6, 0.0), C64::new(0.5, 0.0)];
        let found = [C64::new(0.49, 0.0), C64::new(-1e6, 0.0)];
        let m = match_to(&pred, &found, 2);
        assert_eq!(m[0], found[1]);
        assert_eq!(m[1], found[0]);
    }

    #[test]
    fn partials_match_numeric_forms() {
        let a = [0.3, -0.2, 0.5];
        let da = [0.01, 0.02, -0.03];
        let k = C64::new(0.4, 0.7);
        let p = partials(&a, &da, 3, k);
        let fk = 3.0 * k * k + 2.0 * a[2] * k + a[1];
        let fkk = 6.0 * k + 2.0 * a[2];
        let ft = da[2] * k * k + da[1] * k + da[0];
        let fkt = 2.0 * da[2] * k + da[1];
        assert!((p.fk - fk).norm() < 1e-15);
        assert!((p.fkk - fkk).norm() < 1e-15);
        assert!((p.ft - ft).norm() < 1e-15);
        assert!((p.fkt - fkt).norm() < 1e-15);
    }
}
