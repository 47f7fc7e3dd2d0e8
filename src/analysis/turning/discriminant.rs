//! disc_k F(k, t) and its t-derivative from the coefficients: the closed forms for
//! n = 2, 3, 4 in dual numbers over ℂ, and the Sylvester determinant they are tested
//! against.

use crate::analysis::decouple::{Decoupler, MAX_ORDER};
use num_complex::Complex64 as C64;

/// A dual number over ℂ: a value and its t-derivative.
#[derive(Clone, Copy, Debug)]
struct Dual {
    v: C64,
    d: C64,
}

impl Dual {
    fn new(v: C64, d: C64) -> Self {
        Self { v, d }
    }
    fn c(x: f64) -> Self {
        Self::new(C64::new(x, 0.0), C64::new(0.0, 0.0))
    }
    fn add(self, o: Self) -> Self {
        Self::new(self.v + o.v, self.d + o.d)
    }
    fn sub(self, o: Self) -> Self {
        Self::new(self.v - o.v, self.d - o.d)
    }
    fn mul(self, o: Self) -> Self {
        Self::new(self.v * o.v, self.d * o.v + self.v * o.d)
    }
    fn div(self, o: Self) -> Self {
        Self::new(self.v / o.v, (self.d * o.v - self.v * o.d) / (o.v * o.v))
    }
    fn scale(self, s: f64) -> Self {
        Self::new(self.v * s, self.d * s)
    }
}

/// disc_k F and its t-derivative for the monic F of degree n with coefficients
/// a₀ … a_{n−1} and their derivatives. `None` for n < 2 (no discriminant zeros).
///
/// The closed forms for n = 2, 3, 4 (the only orders a decoupling produces), in dual
/// numbers so the t-derivative comes with the value: about a tenth of the work of the
/// Sylvester elimination ([`sylvester_discriminant`]), which they equal.
pub fn discriminant(a: &[C64], da: &[C64], n: usize) -> Option<(C64, C64)> {
    let c = |j: usize| Dual::new(a[j], da[j]);
    let det = match n {
        2 => {
            // k² + b k + c: b² − 4c
            let (b, c0) = (c(1), c(0));
            b.mul(b).sub(c0.scale(4.0))
        }
        3 => {
            // k³ + b k² + c k + d: b²c² − 4c³ − 4b³d − 27d² + 18bcd
            let (b, cc, d) = (c(2), c(1), c(0));
            let bb = b.mul(b);
            let cc2 = cc.mul(cc);
            let t1 = bb.mul(cc2);
            let t2 = cc2.mul(cc).scale(4.0);
            let t3 = bb.mul(b).mul(d).scale(4.0);
            let t4 = d.mul(d).scale(27.0);
            let t5 = b.mul(cc).mul(d).scale(18.0);
            t1.sub(t2).sub(t3).sub(t4).add(t5)
        }
        4 => {
            // k⁴ + b k³ + c k² + d k + e, grouped in powers of e
            let (b, cc, d, e) = (c(3), c(2), c(1), c(0));
            let b2 = b.mul(b);
            let c2 = cc.mul(cc);
            let d2 = d.mul(d);
            let bd = b.mul(d);
            let bc = b.mul(cc);
            // e²: −27b⁴ + 144b²c − 128c² − 192bd
            let e2 = b2
                .mul(b2)
                .scale(-27.0)
                .add(b2.mul(cc).scale(144.0))
                .sub(c2.scale(128.0))
                .sub(bd.scale(192.0));
            // e¹: 16c⁴ − 4b²c³ + 18b³cd − 80bc²d + 144cd² − 6b²d²
            let e1 = c2
                .mul(c2)
                .scale(16.0)
                .sub(b2.mul(c2).mul(cc).scale(4.0))
                .add(b2.mul(bc).mul(d).scale(18.0))
                .sub(bc.mul(cc).mul(d).scale(80.0))
                .add(cc.mul(d2).scale(144.0))
                .sub(b2.mul(d2).scale(6.0));
            // e⁰: d²(b²c² − 4c³ − 4b³d − 27d² + 18bcd), the cubic's discriminant
            let e0 = d2.mul(
                b2.mul(c2)
                    .sub(c2.mul(cc).scale(4.0))
                    .sub(b2.mul(bd).scale(4.0))
                    .sub(d2.scale(27.0))
                    .add(bc.mul(d).scale(18.0)),
            );
            e.mul(e)
                .mul(e)
                .scale(256.0)
                .add(e2.mul(e).mul(e))
                .add(e1.mul(e))
                .add(e0)
        }
        _ => return sylvester_discriminant(a, da, n),
    };
    (det.v.re.is_finite() && det.v.im.is_finite() && det.d.re.is_finite() && det.d.im.is_finite())
        .then_some((det.v, det.d))
}

/// disc_k F and its t-derivative as (−1)^{n(n−1)/2} × the Sylvester determinant of F
/// and F_k, by elimination in dual numbers: the general construction, kept as the
/// oracle the closed forms of [`discriminant`] are tested against.
pub fn sylvester_discriminant(a: &[C64], da: &[C64], n: usize) -> Option<(C64, C64)> {
    if !(2..=MAX_ORDER).contains(&n) {
        return None;
    }
    // F: coefficients of k^n … k^0; F_k: of k^{n−1} … k^0.
    let mut f = [Dual::c(0.0); MAX_ORDER + 1];
    f[0] = Dual::c(1.0);
    for p in 0..n {
        f[n - p] = Dual::new(a[p], da[p]);
    }
    let mut fk = [Dual::c(0.0); MAX_ORDER];
    for (i, slot) in fk.iter_mut().enumerate().take(n) {
        // coefficient of k^{n−1−i} in F_k: (n − i) × coefficient of k^{n−i} in F
        *slot = f[i].scale((n - i) as f64);
    }
    let size = 2 * n - 1;
    let mut m = [[Dual::c(0.0); 2 * MAX_ORDER - 1]; 2 * MAX_ORDER - 1];
    for r in 0..n - 1 {
        for (i, fi) in f.iter().enumerate().take(n + 1) {
            m[r][r + i] = *fi;
        }
    }
    for r in 0..n {
        for (i, gi) in fk.iter().enumerate().take(n) {
            m[n - 1 + r][r + i] = *gi;
        }
    }
    // det by Gaussian elimination with partial pivoting on the values
    let mut det = Dual::c(1.0);
    for k in 0..size {
        let mut p = k;
        for i in k + 1..size {
            if m[i][k].v.l1_norm() > m[p][k].v.l1_norm() {
                p = i;
            }
        }
        if m[p][k].v == C64::new(0.0, 0.0) {
            return Some((C64::new(0.0, 0.0), C64::new(0.0, 0.0)));
        }
        if p != k {
            m.swap(p, k);
            det = det.scale(-1.0);
        }
        let piv = m[k][k];
        det = det.mul(piv);
        let pivot_row = m[k];
        for row in m[k + 1..size].iter_mut() {
            let fct = row[k].div(piv);
            for (x, &pk) in row[k..size].iter_mut().zip(&pivot_row[k..size]) {
                *x = x.sub(fct.mul(pk));
            }
        }
    }
    let sign = if (n * (n - 1) / 2).is_multiple_of(2) {
        1.0
    } else {
        -1.0
    };
    let det = det.scale(sign);
    (det.v.re.is_finite() && det.v.im.is_finite() && det.d.re.is_finite() && det.d.im.is_finite())
        .then_some((det.v, det.d))
}

/// disc_k F(·, t) and d/dt at complex t.
pub fn disc_at(dec: &Decoupler, t: C64) -> Option<(C64, C64)> {
    let eq = dec.at::<C64>(t).ok()?;
    discriminant(&eq.a, &eq.da, eq.n)
}
