//! Exact decoupling of x' = A(t) x into the scalar equation of one output.
//!
//! With c₀ the output's row, c_{k+1} = c_k' + c_k A(t) gives y^(k) = c_k x. The
//! observability matrix O = [c₀ … c_{n−1}] maps the state to (y, …, y^(n−1)), so
//! y^(n) = c_n O⁻¹ (y, …, y^(n−1)) and the monic coefficients are a = −c_n O⁻¹
//! (paper Eqs. 4.16–4.26 do this by hand). Every c_k carries the time derivatives of
//! A exactly through [`Jet`]s; a and a' come from one Gaussian elimination on O and
//! O' together ([`eliminate`]: the jet of a to first order needs only those).
//!
//! Where det O vanishes the scalar equation has a regular singular point: the
//! coefficients do not exist there, and [`Decoupler::at`] says so instead of
//! returning infinities.
//!
//! Cost (it runs at every sample and quadrature node, ~2500 times a recompute):
//! the order n is a const parameter of the inner functions, so the jets have
//! exactly n + 1 terms and every loop unrolls; and the products c_k[i] A[i][j] are
//! planned once per scenario from the structural zeros of A and of the rows (the
//! same recursion run on [`Shape`]), a constant entry of A costing a scaling rather
//! than a convolution. On the grid ([`Decoupler::at_all`]) four or eight samples share one
//! pass in the lanes of [`Lanes`], which the compiler vectorises: the 3-DOF u
//! equation takes ~0.2 µs a sample there, half the time of one at a time (perf;
//! the instruction count is not lower, the vector code retires more per cycle).

mod eliminate;

pub use eliminate::Pivot;
use eliminate::{FirstOrderSystem, solve_first_order, solve_first_order_with_det_rate};
use num_complex::Complex64 as C64;

use crate::model::system::JetMatrix;
use crate::model::{Field, Jet, LANES, Lanes, LinearModel, Output, Shape};

/// The largest order of a scalar equation (3-DOF: four states).
pub const MAX_ORDER: usize = 4;

/// Below this |det O| / Π‖c_k‖ (Hadamard's bound) the decoupling is treated as
/// singular: a_j would carry fewer than ~3 correct digits.
pub const SINGULAR_REL_DET: f64 = 1e-13;

/// A singular value of the row-scaled O below this fraction of the largest counts
/// as zero in [`Decoupler::observability_rank`]: well above the rounding of an exact
/// zero (~1e-16), and the det O of [`SINGULAR_REL_DET`] is the product of all n.
pub const RANK_TOL: f64 = 1e-9;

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

/// The products c_k[i] A[i][j] the rows recursion needs, per k: only entries of A
/// that can be nonzero ([`LinearModel::sparsity`]) times entries of c_k that can be
/// nonzero (the same recursion run once on [`Shape`]). In the 3-DOF u equation this
/// cuts the work of c₂ and c₃ by half or more; the result is identical.
#[derive(Clone, Copy, Debug)]
struct Plan {
    /// (i, j, A[i][j] varies in t), for k = 1 … n − 1.
    terms: [[(usize, usize, bool); MAX_ORDER * MAX_ORDER]; MAX_ORDER],
    len: [usize; MAX_ORDER],
}

/// Builds the scalar equation of one output of a model, at any t (real or complex).
#[derive(Clone, Debug)]
pub struct Decoupler<'m> {
    model: &'m LinearModel,
    idx: &'static [usize],
    out_row: usize,
    plan: Plan,
}

impl<'m> Decoupler<'m> {
    pub fn new(model: &'m LinearModel, output: Output) -> Self {
        let idx = model.subsystem(output);
        let out = output.state_index();
        let out_row = idx.iter().position(|&i| i == out).unwrap_or(0);
        let sp = model.sparsity();
        let mut dense = Plan {
            terms: [[(0, 0, false); MAX_ORDER * MAX_ORDER]; MAX_ORDER],
            len: [0; MAX_ORDER],
        };
        for (i, &si) in idx.iter().enumerate() {
            for (j, &sj) in idx.iter().enumerate() {
                if sp.nonzero[si][sj] {
                    for k in 0..MAX_ORDER {
                        dense.terms[k][dense.len[k]] = (i, j, sp.varying[si][sj]);
                        dense.len[k] += 1;
                    }
                }
            }
        }
        let mut d = Self {
            model,
            idx,
            out_row,
            plan: dense,
        };
        let live = with_order!(d.order(), N => d.live_rows::<N, { N + 1 }>());
        let mut plan = dense;
        for k in 0..MAX_ORDER {
            plan.len[k] = 0;
            for q in 0..dense.len[k] {
                let term = dense.terms[k][q];
                if live[k][term.0] {
                    plan.terms[k][plan.len[k]] = term;
                    plan.len[k] += 1;
                }
            }
        }
        d.plan = plan;
        d
    }

    /// Which entries of c_k can be nonzero: the rows recursion on [`Shape`].
    fn live_rows<const NO: usize, const J: usize>(&self) -> [[bool; MAX_ORDER]; MAX_ORDER] {
        let mut c = [[Jet::<Shape, J>::zero(); NO]; J];
        self.rows_into(Shape::Nonzero, &mut c);
        let mut live = [[false; MAX_ORDER]; MAX_ORDER];
        for k in 0..NO {
            for i in 0..NO {
                live[k][i] = c[k][i].c[..J - k].contains(&Shape::Nonzero);
            }
        }
        live
    }

    pub fn order(&self) -> usize {
        self.idx.len()
    }

    /// The model it decouples.
    pub fn model(&self) -> &'m LinearModel {
        self.model
    }

    /// The state indices (into (u, w, θ, q)) of the coupled subsystem.
    pub fn subsystem(&self) -> &'static [usize] {
        self.idx
    }

    /// Rows c₀ … c_n as jets of length J = n + 1: A(t) to order n, so c_k is valid
    /// to order n + 1 − k and c_n to first order (a and a'). The order is a const
    /// parameter so every loop below unrolls ([`Self::at`] dispatches on it).
    fn rows<T: Field, const NO: usize, const J: usize>(&self, t: T) -> [[Jet<T, J>; NO]; J] {
        let mut c = [[Jet::<T, J>::zero(); NO]; J];
        self.rows_into(t, &mut c);
        c
    }

    /// [`Self::rows`] into the caller's array (which must be zero on entry).
    #[inline]
    fn rows_into<T: Field, const NO: usize, const J: usize>(
        &self,
        t: T,
        c: &mut [[Jet<T, J>; NO]; J],
    ) {
        let mut full = [[Jet::<T, J>::zero(); 4]; 4];
        self.rows_reusing(t, c, &mut full);
    }

    /// [`Self::rows_into`] with the caller's A(t) scratch, so that a loop zeroes its
    /// buffers once instead of at every point: `c` and `full` must be zero on the
    /// first call, and may then be passed again as this left them. That holds because
    /// every call writes the same entries (c₀'s output entry, every entry of c₁ … c_n,
    /// and the entries of A that [`LinearModel::a_jet_into`] assigns) and no other.
    #[inline(always)]
    fn rows_reusing<T: Field, const NO: usize, const J: usize>(
        &self,
        t: T,
        c: &mut [[Jet<T, J>; NO]; J],
        full: &mut JetMatrix<T, J>,
    ) {
        self.model.a_jet_into(t, full);
        let idx: [usize; NO] = std::array::from_fn(|i| self.idx[i]);
        c[0][self.out_row] = Jet::constant(T::one());
        // c₁ = c₀ A is the output's row of A.
        for j in 0..NO {
            c[1][j] = full[idx[self.out_row]][idx[j]];
        }
        // c_{k+1} = c_k' + c_k A, valid to order J − 1 − k: only those orders.
        for k in 1..NO {
            let (lo, hi) = c.split_at_mut(k + 1);
            let (ck, next) = (&lo[k], &mut hi[0]);
            for j in 0..NO {
                next[j] = ck[j].diff();
            }
            let terms = &self.plan.terms[k][..self.plan.len[k]];
            match J - k {
                1 => Self::accumulate::<T, NO, J, 1>(terms, &idx, full, ck, next),
                2 => Self::accumulate::<T, NO, J, 2>(terms, &idx, full, ck, next),
                3 => Self::accumulate::<T, NO, J, 3>(terms, &idx, full, ck, next),
                _ => Self::accumulate::<T, NO, J, 4>(terms, &idx, full, ck, next),
            }
        }
    }

    /// next += c_k A over the structurally nonzero entries, orders below M only.
    #[inline(always)]
    fn accumulate<T: Field, const NO: usize, const J: usize, const M: usize>(
        terms: &[(usize, usize, bool)],
        idx: &[usize; NO],
        full: &[[Jet<T, J>; 4]; 4],
        ck: &[Jet<T, J>; NO],
        next: &mut [Jet<T, J>; NO],
    ) {
        // (the masks and remainders prove the indices in range: no bounds checks in
        // the hot loop; a constant entry of A costs M products, a varying one a
        // truncated convolution)
        for &(i, j, varying) in terms {
            let aij = &full[idx[i % NO] & 3][idx[j % NO] & 3];
            if varying {
                ck[i % NO].mul_add_trunc::<M>(aij, false, &mut next[j % NO]);
            } else {
                ck[i % NO].mul_add_trunc::<M>(aij, true, &mut next[j % NO]);
            }
        }
    }

    /// The observability matrix O(t) (rows c₀ … c_{n−1}), values only.
    pub fn observability(&self, t: f64) -> [[f64; MAX_ORDER]; MAX_ORDER] {
        fn go<const NO: usize, const J: usize>(
            d: &Decoupler,
            t: f64,
        ) -> [[f64; MAX_ORDER]; MAX_ORDER] {
            let c = d.rows::<f64, NO, J>(t);
            let mut o = [[0.0; MAX_ORDER]; MAX_ORDER];
            for k in 0..NO {
                for j in 0..NO {
                    o[k][j] = c[k][j].value();
                }
            }
            o
        }
        with_order!(self.order(), N => go::<N, { N + 1 }>(self, t))
    }

    /// The numerical rank of O(t): its singular values above [`RANK_TOL`] of the
    /// largest once each row c_k is scaled to unit length (the rows carry the units
    /// of y, y′, y″, …). Below the order where the output does not see the whole
    /// state: it then obeys an equation of that lower order.
    pub fn observability_rank(&self, t: f64) -> usize {
        let n = self.order();
        let o = self.observability(t);
        let m = nalgebra::DMatrix::from_fn(n, n, |i, j| {
            let norm = o[i][..n].iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm > 0.0 { o[i][j] / norm } else { 0.0 }
        });
        let sv = m.singular_values();
        let top = sv.max();
        if !(top.is_finite() && top > 0.0) {
            return 0;
        }
        sv.iter().filter(|&&x| x > RANK_TOL * top).count()
    }

    /// Where det O vanishes identically on [start, end] — at every probe, spread
    /// at irrational fractions of the window so that no grid holds them — the rank
    /// of O there (the largest at the probes, below the order). `None` where O is
    /// regular at a probe, or its rows overflow there.
    pub fn identically_singular(&self, start: f64, end: f64) -> Option<usize> {
        const PROBES: [f64; 4] = [0.1234567, 0.3819660, 0.6180340, 0.8765432];
        let mut rank = 0;
        for f in PROBES {
            let t = start + f * (end - start);
            let d = self.det_rel(t);
            if !(d.is_finite() && d.abs() < SINGULAR_REL_DET) {
                return None;
            }
            rank = rank.max(self.observability_rank(t));
        }
        (rank < self.order()).then_some(rank)
    }

    /// The scalar equation at t, or [`Singular`] where det O vanishes.
    pub fn at<T: Pivot>(&self, t: T) -> Result<EquationPoint<T>, Singular> {
        with_order!(self.order(), N => self.at_n::<T, N, { N + 1 }>(t))
    }

    fn at_n<T: Pivot, const NO: usize, const J: usize>(
        &self,
        t: T,
    ) -> Result<EquationPoint<T>, Singular> {
        let mut c = [[Jet::<T, J>::zero(); NO]; J];
        self.rows_into(t, &mut c);
        let (m0, m1, r0, r1) = Self::first_order_system(&c);
        let (a0, a1, det) = solve_first_order(m0, m1, r0, r1);
        let hadamard2 = Self::hadamard2::<NO>(|j, k| m0[j][k].norm_sqr());
        Self::finish(a0, a1, det, hadamard2.sqrt(), t.re())
    }

    /// [`Self::at`] at every instant of `t`, [`LANES`] at a time in the lanes of
    /// [`Lanes`]: the rows recursion and the solve run once per lane batch (each
    /// lane pivoting on its own values). Lane arithmetic is the scalar arithmetic in
    /// the same order, so the results are those of `at`, bit for bit.
    pub fn at_all(&self, t: &[f64]) -> Vec<Result<EquationPoint<f64>, Singular>> {
        with_order!(self.order(), N => self.at_all_n::<N, { N + 1 }>(t))
    }

    fn at_all_n<const NO: usize, const J: usize>(
        &self,
        t: &[f64],
    ) -> Vec<Result<EquationPoint<f64>, Singular>> {
        let mut out = Vec::with_capacity(t.len());
        let mut chunks = t.chunks_exact(LANES);
        let mut c = [[Jet::<Lanes, J>::zero(); NO]; J];
        let mut full = [[Jet::<Lanes, J>::zero(); 4]; 4];
        for ch in &mut chunks {
            self.rows_reusing(Lanes(std::array::from_fn(|l| ch[l])), &mut c, &mut full);
            let (m0, m1, r0, r1) = Self::first_order_system(&c);
            let (a0, a1, det) = solve_first_order(m0, m1, r0, r1);
            for (l, &tl) in ch.iter().enumerate() {
                let hadamard2 = Self::hadamard2::<NO>(|j, k| m0[j][k].0[l] * m0[j][k].0[l]);
                out.push(Self::finish(
                    a0.map(|x| x.0[l]),
                    a1.map(|x| x.0[l]),
                    det.0[l],
                    hadamard2.sqrt(),
                    tl,
                ));
            }
        }
        for &tj in chunks.remainder() {
            out.push(self.at_n::<f64, NO, J>(tj));
        }
        out
    }

    /// a O = −c_n transposed, to first order in t: Oᵀ = M₀ + εM₁ and
    /// −c_nᵀ = r₀ + εr₁ (subscripts: Taylor order), from the rows c₀ … c_n.
    #[inline(always)]
    fn first_order_system<T: Field, const NO: usize, const J: usize>(
        c: &[[Jet<T, J>; NO]; J],
    ) -> FirstOrderSystem<T, NO> {
        let m0 = std::array::from_fn(|j| std::array::from_fn(|k| c[k][j].c[0]));
        let m1 = std::array::from_fn(|j| std::array::from_fn(|k| c[k][j].c[1]));
        let r0 = std::array::from_fn(|j| -c[NO][j].c[0]);
        let r1 = std::array::from_fn(|j| -c[NO][j].c[1]);
        (m0, m1, r0, r1)
    }

    /// Π_k ‖c_k‖² (Hadamard's bound on det O, squared) from |Oᵀ[j][k]|².
    #[inline(always)]
    fn hadamard2<const NO: usize>(abs2: impl Fn(usize, usize) -> f64) -> f64 {
        let mut hadamard2 = 1.0;
        for k in 0..NO {
            let mut norm2 = 0.0;
            for j in 0..NO {
                norm2 += abs2(j, k);
            }
            hadamard2 *= norm2;
        }
        hadamard2
    }

    /// The equation from the solve, or [`Singular`] where det O is below
    /// [`SINGULAR_REL_DET`] of its Hadamard bound or the solve is not finite.
    #[inline(always)]
    fn finish<T: Field, const NO: usize>(
        a0: [T; NO],
        a1: [T; NO],
        det: T,
        hadamard: f64,
        t: f64,
    ) -> Result<EquationPoint<T>, Singular> {
        let det_rel = det * T::from_f64(1.0 / hadamard);
        if !(hadamard > 0.0)
            || !det_rel.is_finite()
            || det_rel.magnitude() < SINGULAR_REL_DET
            || !a0.iter().chain(&a1).all(|x| x.is_finite())
        {
            return Err(Singular {
                t,
                det_rel: exactly_singular_is_zero(det_rel.magnitude()),
            });
        }
        let mut a = [T::zero(); MAX_ORDER];
        let mut da = [T::zero(); MAX_ORDER];
        a[..NO].copy_from_slice(&a0);
        da[..NO].copy_from_slice(&a1);
        Ok(EquationPoint {
            n: NO,
            a,
            da,
            det_rel,
        })
    }

    /// det O / Hadamard bound at real t, defined also where [`Self::at`] refuses:
    /// its sign changes bracket the singular points. The same elimination and bound
    /// as [`Self::at`]'s test, so both see one quantity. NaN where the rows of O
    /// overflow (a derivative's polynomial of degree 49 at V = 150), 0 where O is
    /// exactly singular.
    pub fn det_rel(&self, t: f64) -> f64 {
        fn go<const NO: usize, const J: usize>(d: &Decoupler, t: f64) -> f64 {
            let (m0, m1, r0, r1) = Decoupler::first_order_system(&d.rows::<f64, NO, J>(t));
            let hadamard = Decoupler::hadamard2::<NO>(|j, k| m0[j][k] * m0[j][k]).sqrt();
            if hadamard == 0.0 {
                return 0.0;
            }
            if !hadamard.is_finite() {
                // the rows overflow: nothing is known of det O here
                return f64::NAN;
            }
            exactly_singular_is_zero(solve_first_order(m0, m1, r0, r1).2 * (1.0 / hadamard))
        }
        with_order!(self.order(), N => go::<N, { N + 1 }>(self, t))
    }

    /// d det O / dt at real t, as det O · d ln det O/dt from the elimination's exact
    /// rates: the vanishing pivot's value cancels from the product, so it stays
    /// accurate next to a zero of det O (where d ln det O/dt alone blows up). 0 where
    /// det O is exactly zero. Its sign change locates a zero of det O of even order,
    /// which det O itself touches without one ([`super::events`]).
    pub fn det_slope(&self, t: f64) -> f64 {
        self.coefficients_and_det(C64::new(t, 0.0))
            .map_or(0.0, |c| (c.det * c.det_rate).re)
    }

    /// The coefficients a₀ … a_{n−1}, their t-derivatives and det O (with its log
    /// rate) at complex t,
    /// without the singularity test of [`Self::at`]: det O^{2n−2} times the
    /// discriminant of F is analytic through the zeros of det O, where the
    /// discriminant itself has poles (the complex turning points' census in
    /// [`super::turning`] counts its zeros). `None` where a value is not finite (det O
    /// exactly zero).
    pub fn coefficients_and_det(&self, t: C64) -> Option<CoefficientsAndDet> {
        fn go<const NO: usize, const J: usize>(
            d: &Decoupler,
            t: C64,
        ) -> Option<CoefficientsAndDet> {
            let (m0, m1, r0, r1) = Decoupler::first_order_system(&d.rows::<C64, NO, J>(t));
            let (a0, a1, det, det_rate) = solve_first_order_with_det_rate(m0, m1, r0, r1);
            if !(a0.iter().chain(&a1).all(|x| x.is_finite()) && det.is_finite()) {
                return None;
            }
            let mut out = CoefficientsAndDet {
                a: [C64::new(0.0, 0.0); MAX_ORDER],
                da: [C64::new(0.0, 0.0); MAX_ORDER],
                det,
                det_rate,
            };
            out.a[..NO].copy_from_slice(&a0);
            out.da[..NO].copy_from_slice(&a1);
            Some(out)
        }
        with_order!(self.order(), N => go::<N, { N + 1 }>(self, t))
    }
}

/// What [`Decoupler::coefficients_and_det`] gives.
#[derive(Clone, Copy, Debug)]
pub struct CoefficientsAndDet {
    pub a: [C64; MAX_ORDER],
    pub da: [C64; MAX_ORDER],
    pub det: C64,
    /// d ln det O / dt.
    pub det_rate: C64,
}

/// det O / Hadamard's bound, 0 where the elimination gave NaN. The rows are finite
/// (A(t) is checked), so a NaN comes from an exactly zero pivot — partial pivoting
/// found a whole column zero, O is exactly singular — whose 1/0 then meets a zero
/// (0 · ∞) in the rows below. Seen where V = 0 and a derivative vanishes with it at
/// time.start (3-DOF w and u equations from hover): the singular point is there, and
/// the sign-change scan and the messages need the 0 it stands for.
fn exactly_singular_is_zero(det_rel: f64) -> f64 {
    if det_rel.is_nan() { 0.0 } else { det_rel }
}

/// Solves the n×n real system m x = b (values only), or `None` if singular by the
/// decoupling's own test (|det m| below [`SINGULAR_REL_DET`] of Hadamard's bound, the
/// product of the row norms), so that O(t) is singular here exactly where
/// [`Decoupler::at`] reports it. The elimination is [`solve_first_order`]'s with zero
/// first-order parts: one pivoting solver for the crate (this one runs once per solve
/// and per bridge window).
pub fn solve_small(
    m: [[f64; MAX_ORDER]; MAX_ORDER],
    b: [f64; MAX_ORDER],
    n: usize,
) -> Option<[f64; MAX_ORDER]> {
    fn go<const NO: usize>(
        m: [[f64; MAX_ORDER]; MAX_ORDER],
        b: [f64; MAX_ORDER],
    ) -> Option<[f64; MAX_ORDER]> {
        let m0: [[f64; NO]; NO] = std::array::from_fn(|i| std::array::from_fn(|j| m[i][j]));
        let b0: [f64; NO] = std::array::from_fn(|i| b[i]);
        let (x, x1, det) = solve_first_order(m0, [[0.0; NO]; NO], b0, [0.0; NO]);
        // the bound over the rows of m (the c_k when m is O), as the decoupling takes
        // it over the columns of its Oᵀ: one measure of how singular O is
        let hadamard = Decoupler::hadamard2::<NO>(|j, k| m0[k][j] * m0[k][j]).sqrt();
        // the decoupling's own test and padding (the first-order part is zero)
        Decoupler::finish(x, x1, det, hadamard, 0.0)
            .ok()
            .map(|e| e.a)
    }
    if n == 0 {
        Some([0.0; MAX_ORDER])
    } else {
        with_order!(n, N => go::<N>(m, b))
    }
}

#[cfg(test)]
mod tests;
