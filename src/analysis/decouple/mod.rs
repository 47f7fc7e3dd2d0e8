//! Exact decoupling of x' = A(t) x into the scalar equation of one output.
//!
//! With c₀ the output's row, c_{k+1} = c_k' + c_k A(t) gives y^(k) = c_k x. The
//! observability matrix O = [c₀ … c_{n−1}] maps the state to (y, …, y^(n−1)), so
//! y^(n) = c_n O⁻¹ (y, …, y^(n−1)) and the monic coefficients are a = −c_n O⁻¹
//! (paper Eqs. 4.16–4.26 do this by hand). Every c_k carries the time derivatives of
//! A exactly through [`Jet`]s; a and a' come from two triangular solves with the LU
//! of O's value (the jet of a to first order needs only O and O').
//!
//! Where det O vanishes the scalar equation has a regular singular point: the
//! coefficients do not exist there, and [`Decoupler::at`] says so instead of
//! returning infinities.

use crate::model::{Field, Jet, LinearModel, Output};

/// Jet length: A(t) to order 4 gives c₄ to first order, enough for a and a' at n = 4.
pub const JET: usize = 5;
/// The largest order of a scalar equation (3-DOF: four states).
pub const MAX_ORDER: usize = 4;

/// Below this |det O| / Π‖c_k‖ (Hadamard's bound) the decoupling is treated as
/// singular: a_j would carry fewer than ~3 correct digits.
pub const SINGULAR_REL_DET: f64 = 1e-13;

/// The scalar equation y^(n) + a_{n−1} y^(n−1) + … + a₀ y = 0 at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EquationPoint<T: Field> {
    pub n: usize,
    /// a₀ … a_{n−1} (unused entries zero).
    pub a: [T; MAX_ORDER],
    /// da_j/dt.
    pub da: [T; MAX_ORDER],
    /// det O divided by Hadamard's bound: a smooth, signed measure of singularity.
    pub det_rel: T,
}

/// The decoupling is singular at this instant.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("the decoupled equation is singular at t = {t} (|det O| relative {det_rel:.3e})")]
pub struct Singular {
    pub t: f64,
    pub det_rel: f64,
}

/// Builds the scalar equation of one output of a model, at any t (real or complex).
#[derive(Clone, Debug)]
pub struct Decoupler<'m> {
    model: &'m LinearModel,
    idx: &'static [usize],
    out_row: usize,
}

impl<'m> Decoupler<'m> {
    pub fn new(model: &'m LinearModel, output: Output) -> Self {
        let idx = model.subsystem(output);
        let out = output.state_index();
        let out_row = idx.iter().position(|&i| i == out).unwrap_or(0);
        Self {
            model,
            idx,
            out_row,
        }
    }

    pub fn order(&self) -> usize {
        self.idx.len()
    }

    /// The state indices (into (u, w, θ, q)) of the coupled subsystem.
    pub fn subsystem(&self) -> &'static [usize] {
        self.idx
    }

    /// Rows c₀ … c_n as jets (c_k valid to order JET − k).
    fn rows<T: Field>(&self, t: T) -> [[Jet<T, JET>; MAX_ORDER]; MAX_ORDER + 1] {
        let n = self.order();
        let full = self.model.a_jet::<T, JET>(t);
        let zero = Jet::<T, JET>::zero();
        let mut a = [[zero; MAX_ORDER]; MAX_ORDER];
        let mut nonzero = [[false; MAX_ORDER]; MAX_ORDER];
        let mut constant = [[false; MAX_ORDER]; MAX_ORDER];
        for i in 0..n {
            for j in 0..n {
                a[i][j] = full[self.idx[i]][self.idx[j]];
                nonzero[i][j] = a[i][j].c.iter().any(|&x| x != T::zero());
                constant[i][j] = a[i][j].c[1..].iter().all(|&x| x == T::zero());
            }
        }
        let mut c = [[zero; MAX_ORDER]; MAX_ORDER + 1];
        c[0][self.out_row] = Jet::constant(T::one());
        // c₁ = c₀ A is the output's row of A.
        c[1][..n].copy_from_slice(&a[self.out_row][..n]);
        // c_{k+1} = c_k' + c_k A, valid to order JET − 1 − k: only those orders.
        for k in 1..n {
            let valid = JET - k;
            let mut next = [zero; MAX_ORDER];
            for j in 0..n {
                next[j] = c[k][j].diff();
            }
            for i in 0..n {
                let ci = c[k][i];
                if ci.c.iter().all(|&x| x == T::zero()) {
                    continue;
                }
                for j in 0..n {
                    if nonzero[i][j] {
                        let (aij, cst, acc) = (&a[i][j], constant[i][j], &mut next[j]);
                        match valid {
                            1 => ci.mul_add_trunc::<1>(aij, cst, acc),
                            2 => ci.mul_add_trunc::<2>(aij, cst, acc),
                            3 => ci.mul_add_trunc::<3>(aij, cst, acc),
                            4 => ci.mul_add_trunc::<4>(aij, cst, acc),
                            _ => ci.mul_add_trunc::<JET>(aij, cst, acc),
                        }
                    }
                }
            }
            c[k + 1] = next;
        }
        c
    }

    /// The observability matrix O(t) (rows c₀ … c_{n−1}), values only.
    pub fn observability(&self, t: f64) -> [[f64; MAX_ORDER]; MAX_ORDER] {
        let c = self.rows::<f64>(t);
        let mut o = [[0.0; MAX_ORDER]; MAX_ORDER];
        for k in 0..self.order() {
            for j in 0..self.order() {
                o[k][j] = c[k][j].value();
            }
        }
        o
    }

    /// The scalar equation at t, or [`Singular`] where det O vanishes.
    pub fn at<T: Field>(&self, t: T) -> Result<EquationPoint<T>, Singular> {
        let n = self.order();
        let c = self.rows(t);
        // Solve a O = −c_n, i.e. Oᵀ aᵀ = −c_nᵀ, for the jet of a to first order:
        // O₀ a₀ = −b₀,  O₀ a₁ = −b₁ − O₁ a₀  (subscripts: Taylor order).
        let mut m = [[T::zero(); MAX_ORDER]; MAX_ORDER]; // m = O₀ᵀ
        let mut m1 = [[T::zero(); MAX_ORDER]; MAX_ORDER]; // O₁ᵀ
        let mut hadamard = 1.0;
        for k in 0..n {
            let mut norm2 = 0.0;
            for j in 0..n {
                m[j][k] = c[k][j].c[0];
                m1[j][k] = c[k][j].c[1];
                let mag = c[k][j].c[0].magnitude();
                norm2 += mag * mag;
            }
            hadamard *= norm2.sqrt();
        }
        let mut r0 = [T::zero(); MAX_ORDER];
        let mut r1 = [T::zero(); MAX_ORDER];
        for j in 0..n {
            r0[j] = -c[n][j].c[0];
            r1[j] = -c[n][j].c[1];
        }
        let lu = Lu::factor(m, n);
        let det_rel = lu.det() * T::from_f64(1.0 / hadamard);
        let t_re = t.re();
        if !(hadamard > 0.0) || !det_rel.is_finite() || det_rel.magnitude() < SINGULAR_REL_DET {
            return Err(Singular {
                t: t_re,
                det_rel: det_rel.magnitude(),
            });
        }
        let a0 = lu.solve(r0);
        // r1 − O₁ᵀ a₀
        let mut rhs = r1;
        for j in 0..n {
            for k in 0..n {
                rhs[j] -= m1[j][k] * a0[k];
            }
        }
        let a1 = lu.solve(rhs);
        let ok = a0[..n].iter().chain(&a1[..n]).all(|x| x.is_finite());
        if !ok {
            return Err(Singular {
                t: t_re,
                det_rel: det_rel.magnitude(),
            });
        }
        Ok(EquationPoint {
            n,
            a: a0,
            da: a1,
            det_rel,
        })
    }

    /// det O / Hadamard bound at real t, defined also where [`Self::at`] refuses:
    /// its sign changes bracket the singular points.
    pub fn det_rel(&self, t: f64) -> f64 {
        let n = self.order();
        let c = self.rows::<f64>(t);
        let mut m = [[0.0; MAX_ORDER]; MAX_ORDER];
        let mut hadamard = 1.0;
        for k in 0..n {
            let mut norm2 = 0.0;
            for j in 0..n {
                m[j][k] = c[k][j].value();
                norm2 += m[j][k] * m[j][k];
            }
            hadamard *= norm2.sqrt();
        }
        if hadamard == 0.0 {
            return 0.0;
        }
        Lu::factor(m, n).det() / hadamard
    }
}

/// LU with partial pivoting of a small dense matrix.
struct Lu<T: Field> {
    lu: [[T; MAX_ORDER]; MAX_ORDER],
    perm: [usize; MAX_ORDER],
    sign: f64,
    n: usize,
}

impl<T: Field> Lu<T> {
    fn factor(mut a: [[T; MAX_ORDER]; MAX_ORDER], n: usize) -> Self {
        let mut perm = [0, 1, 2, 3];
        let mut sign = 1.0;
        for k in 0..n {
            let mut p = k;
            let mut best = a[k][k].magnitude();
            for (i, row) in a.iter().enumerate().take(n).skip(k + 1) {
                let m = row[k].magnitude();
                if m > best {
                    best = m;
                    p = i;
                }
            }
            if p != k {
                a.swap(p, k);
                perm.swap(p, k);
                sign = -sign;
            }
            let piv = a[k][k];
            if piv == T::zero() {
                continue;
            }
            for i in k + 1..n {
                let f = a[i][k] / piv;
                a[i][k] = f;
                for j in k + 1..n {
                    let akj = a[k][j];
                    a[i][j] -= f * akj;
                }
            }
        }
        Self {
            lu: a,
            perm,
            sign,
            n,
        }
    }

    fn det(&self) -> T {
        let mut d = T::from_f64(self.sign);
        for k in 0..self.n {
            d *= self.lu[k][k];
        }
        d
    }

    fn solve(&self, b: [T; MAX_ORDER]) -> [T; MAX_ORDER] {
        let n = self.n;
        let mut x = [T::zero(); MAX_ORDER];
        for i in 0..n {
            let mut s = b[self.perm[i]];
            for j in 0..i {
                s -= self.lu[i][j] * x[j];
            }
            x[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = x[i];
            for j in i + 1..n {
                s -= self.lu[i][j] * x[j];
            }
            x[i] = s / self.lu[i][i];
        }
        x
    }
}

/// Solves the n×n real system m x = b (values only), or `None` if singular.
pub fn solve_small(
    m: [[f64; MAX_ORDER]; MAX_ORDER],
    b: [f64; MAX_ORDER],
    n: usize,
) -> Option<[f64; MAX_ORDER]> {
    let lu = Lu::factor(m, n);
    let mut scale = 0.0f64;
    for row in m.iter().take(n) {
        for x in row.iter().take(n) {
            scale = scale.max(x.abs());
        }
    }
    let mut min_piv = f64::INFINITY;
    for k in 0..n {
        min_piv = min_piv.min(lu.lu[k][k].abs());
    }
    if !(min_piv > 1e-14 * scale) {
        return None;
    }
    let x = lu.solve(b);
    x[..n].iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests;
