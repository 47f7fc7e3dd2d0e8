#![allow(clippy::excessive_precision)] // the tableau is kept digit for digit as published
//! Dormand–Prince 8(5,3) with its 7th-order dense output (Hairer, Nørsett & Wanner,
//! *Solving ODEs I*, §II.10; coefficient values as published with DOP853).
//!
//! Written here rather than taken from a crate because the exact response is sampled
//! on the scenario's grid through the dense output, on a fixed-size state without
//! allocation, inside a 1 ms recompute budget; the Rust ODE crates either allocate per
//! step or step to every output point.

/// A failure, with where it happened.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum IntegrationError {
    #[error("the step size underflowed at t = {t} (the solution is too stiff or blows up)")]
    StepSizeUnderflow { t: f64 },
    #[error("the solution became non-finite at t = {t} (it blew up)")]
    NonFinite { t: f64 },
    #[error("more than {steps} steps were needed before t = {t}")]
    TooManySteps { t: f64, steps: usize },
}

impl IntegrationError {
    /// Where the integration stopped.
    pub fn t(&self) -> f64 {
        match *self {
            Self::StepSizeUnderflow { t }
            | Self::NonFinite { t }
            | Self::TooManySteps { t, .. } => t,
        }
    }
}

/// Tolerances: err_i ≤ atol + rtol·|y_i| per step.
#[derive(Clone, Copy, Debug)]
pub struct Tolerance {
    pub rtol: f64,
    pub atol: f64,
}

const C: [f64; 16] = [
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510,
    0.281649658092772603273242802490,
    0.333333333333333333333333333333,
    0.25,
    0.307692307692307692307692307692,
    0.651282051282051282051282051282,
    0.6,
    0.857142857142857142857142857142,
    1.0,
    1.0,
    0.1,
    0.2,
    0.777777777777777777777777777778,
];

/// The lower-triangular stage matrix, rows 1 … 15 (row 12 = the 8th-order weights).
#[rustfmt::skip]
const A: [[f64; 15]; 16] = {
    let mut a = [[0.0; 15]; 16];
    a[1][0] = 5.26001519587677318785587544488e-2;
    a[2][0] = 1.97250569845378994544595329183e-2;
    a[2][1] = 5.91751709536136983633785987549e-2;
    a[3][0] = 2.95875854768068491816892993775e-2;
    a[3][2] = 8.87627564304205475450678981324e-2;
    a[4][0] = 2.41365134159266685502369798665e-1;
    a[4][2] = -8.84549479328286085344864962717e-1;
    a[4][3] = 9.24834003261792003115737966543e-1;
    a[5][0] = 3.7037037037037037037037037037e-2;
    a[5][3] = 1.70828608729473871279604482173e-1;
    a[5][4] = 1.25467687566822425016691814123e-1;
    a[6][0] = 3.7109375e-2;
    a[6][3] = 1.70252211019544039314978060272e-1;
    a[6][4] = 6.02165389804559606850219397283e-2;
    a[6][5] = -1.7578125e-2;
    a[7][0] = 3.70920001185047927108779319836e-2;
    a[7][3] = 1.70383925712239993810214054705e-1;
    a[7][4] = 1.07262030446373284651809199168e-1;
    a[7][5] = -1.53194377486244017527936158236e-2;
    a[7][6] = 8.27378916381402288758473766002e-3;
    a[8][0] = 6.24110958716075717114429577812e-1;
    a[8][3] = -3.36089262944694129406857109825;
    a[8][4] = -8.68219346841726006818189891453e-1;
    a[8][5] = 2.75920996994467083049415600797e1;
    a[8][6] = 2.01540675504778934086186788979e1;
    a[8][7] = -4.34898841810699588477366255144e1;
    a[9][0] = 4.77662536438264365890433908527e-1;
    a[9][3] = -2.48811461997166764192642586468;
    a[9][4] = -5.90290826836842996371446475743e-1;
    a[9][5] = 2.12300514481811942347288949897e1;
    a[9][6] = 1.52792336328824235832596922938e1;
    a[9][7] = -3.32882109689848629194453265587e1;
    a[9][8] = -2.03312017085086261358222928593e-2;
    a[10][0] = -9.3714243008598732571704021658e-1;
    a[10][3] = 5.18637242884406370830023853209;
    a[10][4] = 1.09143734899672957818500254654;
    a[10][5] = -8.14978701074692612513997267357;
    a[10][6] = -1.85200656599969598641566180701e1;
    a[10][7] = 2.27394870993505042818970056734e1;
    a[10][8] = 2.49360555267965238987089396762;
    a[10][9] = -3.0467644718982195003823669022;
    a[11][0] = 2.27331014751653820792359768449;
    a[11][3] = -1.05344954667372501984066689879e1;
    a[11][4] = -2.00087205822486249909675718444;
    a[11][5] = -1.79589318631187989172765950534e1;
    a[11][6] = 2.79488845294199600508499808837e1;
    a[11][7] = -2.85899827713502369474065508674;
    a[11][8] = -8.87285693353062954433549289258;
    a[11][9] = 1.23605671757943030647266201528e1;
    a[11][10] = 6.43392746015763530355970484046e-1;
    a[12][0] = 5.42937341165687622380535766363e-2;
    a[12][5] = 4.45031289275240888144113950566;
    a[12][6] = 1.89151789931450038304281599044;
    a[12][7] = -5.8012039600105847814672114227;
    a[12][8] = 3.1116436695781989440891606237e-1;
    a[12][9] = -1.52160949662516078556178806805e-1;
    a[12][10] = 2.01365400804030348374776537501e-1;
    a[12][11] = 4.47106157277725905176885569043e-2;
    a[13][0] = 5.61675022830479523392909219681e-2;
    a[13][6] = 2.53500210216624811088794765333e-1;
    a[13][7] = -2.46239037470802489917441475441e-1;
    a[13][8] = -1.24191423263816360469010140626e-1;
    a[13][9] = 1.5329179827876569731206322685e-1;
    a[13][10] = 8.20105229563468988491666602057e-3;
    a[13][11] = 7.56789766054569976138603589584e-3;
    a[13][12] = -8.298e-3;
    a[14][0] = 3.18346481635021405060768473261e-2;
    a[14][5] = 2.83009096723667755288322961402e-2;
    a[14][6] = 5.35419883074385676223797384372e-2;
    a[14][7] = -5.49237485713909884646569340306e-2;
    a[14][10] = -1.08347328697249322858509316994e-4;
    a[14][11] = 3.82571090835658412954920192323e-4;
    a[14][12] = -3.40465008687404560802977114492e-4;
    a[14][13] = 1.41312443674632500278074618366e-1;
    a[15][0] = -4.28896301583791923408573538692e-1;
    a[15][5] = -4.69762141536116384314449447206;
    a[15][6] = 7.68342119606259904184240953878;
    a[15][7] = 4.06898981839711007970213554331;
    a[15][8] = 3.56727187455281109270669543021e-1;
    a[15][12] = -1.39902416515901462129418009734e-3;
    a[15][13] = 2.9475147891527723389556272149;
    a[15][14] = -9.15095847217987001081870187138;
    a
};

/// Difference of the 8th-order weights and the 3rd-order embedded ones.
const E3: [f64; 12] = {
    let mut e = [0.0; 12];
    let mut i = 0;
    while i < 12 {
        e[i] = A[12][i];
        i += 1;
    }
    e[0] -= 0.244094488188976377952755905512;
    e[8] -= 0.733846688281611857341361741547;
    e[11] -= 0.220588235294117647058823529412e-1;
    e
};

const E5: [f64; 12] = [
    0.1312004499419488073250102996e-1,
    0.0,
    0.0,
    0.0,
    0.0,
    -0.1225156446376204440720569753e1,
    -0.4957589496572501915214079952,
    0.1664377182454986536961530415e1,
    -0.3503288487499736816886487290,
    0.3341791187130174790297318841,
    0.8192320648511571246570742613e-1,
    -0.2235530786388629525884427845e-1,
];

/// Dense-output coefficients for the 4th … 7th interpolant terms.
#[rustfmt::skip]
const D: [[f64; 16]; 4] = [
    [-0.84289382761090128651353491142e1, 0.0, 0.0, 0.0, 0.0, 0.56671495351937776962531783590, -0.30689499459498916912797304727e1, 0.23846676565120698287728149680e1, 0.21170345824450282767155149946e1, -0.87139158377797299206789907490, 0.22404374302607882758541771650e1, 0.63157877876946881815570249290, -0.88990336451333310820698117400e-1, 0.18148505520854727256656404962e2, -0.91946323924783554000451984436e1, -0.44360363875948939664310572000e1],
    [0.10427508642579134603413151009e2, 0.0, 0.0, 0.0, 0.0, 0.24228349177525818288430175319e3, 0.16520045171727028198505394887e3, -0.37454675472269020279518312152e3, -0.22113666853125306036270938578e2, 0.77334326684722638389603898808e1, -0.30674084731089398182061213626e2, -0.93321305264302278729567221706e1, 0.15697238121770843886131091075e2, -0.31139403219565177677282850411e2, -0.93529243588444783865713862664e1, 0.35816841486394083752465898540e2],
    [0.19985053242002433820987653617e2, 0.0, 0.0, 0.0, 0.0, -0.38703730874935176555105901742e3, -0.18917813819516756882830838328e3, 0.52780815920542364900561016686e3, -0.11573902539959630126141871134e2, 0.68812326946963000169666922661e1, -0.10006050966910838403183860980e1, 0.77771377980534432092869265740, -0.27782057523535084065932004339e1, -0.60196695231264120758267380846e2, 0.84320405506677161018159903784e2, 0.11992291136182789328035130030e2],
    [-0.25693933462703749003312586129e2, 0.0, 0.0, 0.0, 0.0, -0.15418974869023643374053993627e3, -0.23152937917604549567536039109e3, 0.35763911791061412378285349910e3, 0.93405324183624310003907691704e2, -0.37458323136451633156875139351e2, 0.10409964950896230045147246184e3, 0.29840293426660503123344363579e2, -0.43533456590011143754432175058e2, 0.96324553959188282948394950600e2, -0.39177261675615439165231486172e2, -0.14972683625798562581422125276e3],
];

const MAX_STEPS: usize = 1_000_000;

/// Integrates y' = f(t, y) from (t0, y0) and reports y at each of the increasing
/// times `out` (all ≥ t0) through `sink(index, y)`. Returns the number of steps.
pub fn integrate<const N: usize>(
    mut f: impl FnMut(f64, &[f64; N]) -> [f64; N],
    t0: f64,
    y0: [f64; N],
    out: &[f64],
    tol: Tolerance,
    mut sink: impl FnMut(usize, &[f64; N]),
) -> Result<usize, IntegrationError> {
    let Some(&t_end) = out.last() else {
        return Ok(0);
    };
    let mut next = 0;
    while next < out.len() && out[next] <= t0 {
        sink(next, &y0);
        next += 1;
    }
    if next == out.len() {
        return Ok(0);
    }
    let mut t = t0;
    let mut y = y0;
    let mut fy = f(t, &y);
    let mut h = initial_step(&mut f, t, &y, &fy, t_end - t0, tol);
    let mut k = [[0.0; N]; 16];
    let mut steps = 0;
    let mut factor_limit = 10.0;
    while next < out.len() {
        if steps >= MAX_STEPS {
            return Err(IntegrationError::TooManySteps { t, steps });
        }
        if h < 1e-14 * t.abs().max(1.0) {
            return Err(IntegrationError::StepSizeUnderflow { t });
        }
        let last = h >= t_end - t;
        let h_step = if last { t_end - t } else { h };
        k[0] = fy;
        for s in 1..12 {
            let yi = combine(&y, &k, &A[s], s, h_step);
            k[s] = f(t + C[s] * h_step, &yi);
        }
        let y_new = combine(&y, &k, &A[12], 12, h_step);
        // error estimate (Hairer's stretched 5th/3rd order combination)
        let mut err5 = 0.0;
        let mut err3 = 0.0;
        for i in 0..N {
            let sc = tol.atol + tol.rtol * y[i].abs().max(y_new[i].abs());
            let mut e5 = 0.0;
            let mut e3 = 0.0;
            for s in 0..12 {
                e5 += E5[s] * k[s][i];
                e3 += E3[s] * k[s][i];
            }
            err5 += (e5 / sc).powi(2);
            err3 += (e3 / sc).powi(2);
        }
        let err = if err5 == 0.0 && err3 == 0.0 {
            0.0
        } else {
            h_step.abs() * err5 / ((err5 + 0.01 * err3) * N as f64).sqrt()
        };
        if !err.is_finite() || !y_new.iter().all(|v| v.is_finite()) {
            if !y.iter().all(|v| v.is_finite()) {
                return Err(IntegrationError::NonFinite { t });
            }
            h *= 0.2;
            factor_limit = 1.0;
            continue;
        }
        if err > 1.0 {
            h = h_step * (0.9 * err.powf(-1.0 / 8.0)).max(0.2);
            factor_limit = 1.0;
            continue;
        }
        steps += 1;
        let t_new = if last { t_end } else { t + h_step };
        let f_new = f(t_new, &y_new);
        k[12] = f_new;
        // dense output: only when an output time falls in this step
        if out[next] <= t_new {
            for s in 13..16 {
                let yi = combine(&y, &k, &A[s], s, h_step);
                k[s] = f(t + C[s] * h_step, &yi);
            }
            let mut fc = [[0.0; N]; 7];
            for i in 0..N {
                let dy = y_new[i] - y[i];
                fc[0][i] = dy;
                fc[1][i] = h_step * k[0][i] - dy;
                fc[2][i] = 2.0 * dy - h_step * (f_new[i] + k[0][i]);
                for r in 0..4 {
                    let mut s_ = 0.0;
                    for s in 0..16 {
                        s_ += D[r][s] * k[s][i];
                    }
                    fc[3 + r][i] = h_step * s_;
                }
            }
            while next < out.len() && out[next] <= t_new {
                let x = (out[next] - t) / h_step;
                let mut yo = [0.0; N];
                for i in 0..N {
                    let mut acc = 0.0;
                    for (r, row) in fc.iter().enumerate().rev() {
                        acc += row[i];
                        if (6 - r) % 2 == 0 {
                            acc *= x;
                        } else {
                            acc *= 1.0 - x;
                        }
                    }
                    yo[i] = acc + y[i];
                }
                // the step's end can still be finite where its interpolant overflows
                // (the stage derivatives of a solution near f64::MAX): stop there
                if !yo.iter().all(|v| v.is_finite()) {
                    return Err(IntegrationError::NonFinite { t: out[next] });
                }
                sink(next, &yo);
                next += 1;
            }
        }
        t = t_new;
        y = y_new;
        fy = f_new;
        let fac = if err == 0.0 {
            factor_limit
        } else {
            (0.9 * err.powf(-1.0 / 8.0)).min(factor_limit)
        };
        h = h_step * fac.max(0.2);
        factor_limit = 10.0;
    }
    Ok(steps)
}

#[inline]
fn combine<const N: usize>(
    y: &[f64; N],
    k: &[[f64; N]; 16],
    a: &[f64; 15],
    s: usize,
    h: f64,
) -> [f64; N] {
    let mut out = *y;
    for (j, &aj) in a.iter().enumerate().take(s) {
        if aj != 0.0 {
            let c = h * aj;
            for i in 0..N {
                out[i] += c * k[j][i];
            }
        }
    }
    out
}

/// Hairer's starting-step heuristic.
fn initial_step<const N: usize>(
    f: &mut impl FnMut(f64, &[f64; N]) -> [f64; N],
    t: f64,
    y: &[f64; N],
    fy: &[f64; N],
    span: f64,
    tol: Tolerance,
) -> f64 {
    let sc = |i: usize| tol.atol + tol.rtol * y[i].abs();
    let d0 = (0..N).map(|i| (y[i] / sc(i)).powi(2)).sum::<f64>().sqrt() / (N as f64).sqrt();
    let d1 = (0..N).map(|i| (fy[i] / sc(i)).powi(2)).sum::<f64>().sqrt() / (N as f64).sqrt();
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let h0 = h0.min(span);
    let mut y1 = *y;
    for i in 0..N {
        y1[i] += h0 * fy[i];
    }
    let f1 = f(t + h0, &y1);
    let d2 = (0..N)
        .map(|i| ((f1[i] - fy[i]) / sc(i)).powi(2))
        .sum::<f64>()
        .sqrt()
        / (N as f64).sqrt()
        / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / 8.0)
    };
    (100.0 * h0).min(h1).min(span).max(1e-12)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: Tolerance = Tolerance {
        rtol: 1e-12,
        atol: 1e-14,
    };

    /// The typed tableau against the conditions every correct one meets: each row of
    /// A sums to its node c_i (stages 1 … 15, the dense-output ones included), the
    /// 8th-order weights (row 12) integrate t^{k−1} exactly for k ≤ 8 (Σ b_i c_i^{k−1}
    /// = 1/k), and the 5th- and 3rd-order error estimates weigh a constant to zero.
    /// A mistyped digit in most entries breaks one of them at far above 1e-15.
    #[test]
    fn tableau_meets_its_order_conditions() {
        // rounding of a sum: a few ε of Σ|terms| (rows 8–11 have entries up to 43
        // that cancel to c ≤ 1: there that is ~1e-14; the published decimals
        // themselves meet every condition to 1e-28)
        let tol = |terms: &mut dyn Iterator<Item = f64>| {
            8.0 * f64::EPSILON * terms.map(f64::abs).sum::<f64>()
        };
        for i in 1..16 {
            let sum: f64 = A[i].iter().sum();
            let tol = tol(&mut A[i].iter().copied());
            assert!(
                (sum - C[i]).abs() <= tol,
                "row {i}: Σ a = {sum}, c = {}",
                C[i]
            );
        }
        for k in 1..=8 {
            let term = |i: usize| A[12][i] * C[i].powi(k - 1);
            let q: f64 = (0..12).map(term).sum();
            let tol = tol(&mut (0..12).map(term));
            assert!((q - 1.0 / k as f64).abs() <= tol, "b · c^{}: {q}", k - 1);
        }
        let (e5, e3): (f64, f64) = (E5.iter().sum(), E3.iter().sum());
        let (t5, t3) = (tol(&mut E5.iter().copied()), tol(&mut E3.iter().copied()));
        assert!(e5.abs() <= t5 && e3.abs() <= t3, "error weights {e5}, {e3}");
    }

    #[test]
    fn harmonic_oscillator_with_dense_output() {
        // y'' = −ω²y: y = cos ωt; the dense output is checked between steps.
        let w = 1.7;
        let out: Vec<f64> = (0..=600).map(|i| i as f64 * 0.05).collect();
        let mut got = vec![[0.0; 2]; out.len()];
        integrate(
            |_, y: &[f64; 2]| [y[1], -w * w * y[0]],
            0.0,
            [1.0, 0.0],
            &out,
            TOL,
            |i, y| got[i] = *y,
        )
        .expect("integrates");
        for (i, &t) in out.iter().enumerate() {
            assert!(
                (got[i][0] - (w * t).cos()).abs() < 1e-9,
                "t={t}: {}",
                got[i][0]
            );
        }
    }

    #[test]
    fn eq_4_10_against_its_exact_solution_eq_4_14() {
        // y' = (1 − εt)/(1 + εt) y, y(0) = 1: y = e^{−t}(1 + εt)^{2/ε}.
        let eps = 0.1;
        let out: Vec<f64> = (0..=400).map(|i| i as f64 * 0.1).collect();
        let mut got = vec![0.0; out.len()];
        integrate(
            |t, y: &[f64; 1]| [(1.0 - eps * t) / (1.0 + eps * t) * y[0]],
            0.0,
            [1.0],
            &out,
            TOL,
            |i, y| got[i] = y[0],
        )
        .expect("integrates");
        for (i, &t) in out.iter().enumerate() {
            let exact = (-t + (2.0 / eps) * (1.0 + eps * t).ln()).exp();
            assert!(
                (got[i] - exact).abs() <= 1e-9 * exact.abs(),
                "t={t}: {} vs {exact}",
                got[i]
            );
        }
    }

    #[test]
    fn blow_up_is_an_error_not_a_panic() {
        // y' = y², y(0) = 1 blows up at t = 1.
        let out = [0.5, 2.0];
        let r = integrate(
            |_, y: &[f64; 1]| [y[0] * y[0]],
            0.0,
            [1.0],
            &out,
            TOL,
            |_, _| {},
        );
        assert!(r.is_err(), "{r:?}");
    }
}
