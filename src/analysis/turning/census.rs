//! The census of the turning points in the strip by the argument principle, and the
//! search for the zeros it counts that the seeded Newton runs missed.

use super::discriminant::{disc_at, discriminant};
use super::seeds::Newton;
use super::{MAX_IM, Unlocated};
use crate::analysis::decouple::Decoupler;
use crate::analysis::roots;
use num_complex::Complex64 as C64;
use std::f64::consts::TAU;

/// Bottom of the census rectangle (s): zeros closer to the real axis are the sharp
/// near-misses whose gap minima seed them (and the transition points lie on it).
pub(super) const CENSUS_BOTTOM: f64 = 0.01;
/// The most arg det O^{2n−2} disc F may turn over one accepted step of the contour.
const CENSUS_TURN: f64 = std::f64::consts::FRAC_PI_4;
/// The longest step along the contour (s). The steps are bounded by
/// [`CENSUS_REACH`] and checked by [`Census::step_log`]; this cap only keeps a step
/// on a line far from every zero finite. At 0.5 s the top line (Im t = 3 s) took a
/// step every 0.5 s: 308 evaluations on table1-3dof-u-mw1, now 150, with the same
/// counts and turning points on the shipped, unseen, pole and quick-tanh cases (and
/// more located within the budget on a quick tanh, t_scale = 1 s: 11 of 22, had 8).
const CENSUS_STEP: f64 = 8.0;
/// A step of the contour reaches at most this multiple of |D/D'| at its start (the
/// distance to a lone simple zero). The end values alone had let a 0.5 s step pass
/// 0.01 s over two zeros 0.17 s apart and read their −2π as 0: the rates at its ends
/// nearly cancel, and so do the zeros' parts of the change in log |D|.
const CENSUS_REACH: f64 = 1.0;
/// Below this step (s) the contour is taken to pass through a zero: no count.
const CENSUS_MIN_STEP: f64 = 1e-7;
/// Evaluations the census may spend (≈ 1 µs each); beyond, it stops where it is.
pub(super) const CENSUS_BUDGET: usize = 4000;
/// Where a rectangle is cut, as fractions of its side: the middle, or off it where
/// a zero lies on the cut (the count along it fails).
const SPLITS: [f64; 3] = [0.5, 0.5 + 0.0618, 0.5 - 0.0854];
/// Columns of the strip this wide (s) are searched by [`Census::locate`].
const CENSUS_COLUMN: f64 = 0.5;
/// Cells of this size (s, in Re and Im) are not bisected further: Newton runs from
/// their centre.
const CENSUS_CELL: f64 = 0.25;
/// An edge of the strip closer than this (s) to a pole of A(t) is moved inwards to
/// this distance from it (a start at t = 0 puts the tanh law's poles on the left
/// edge); the zeros in the sliver left out are not counted.
pub(super) const POLE_MARGIN: f64 = 1e-3;
/// The half-side (s) of the square whose winding measures a pole's order, at most.
const POLE_RADIUS: f64 = 1e-2;

/// Takes a converged zero: into `known` (with its conjugate), and into `found`
/// where it lies in the strip.
type Accept<'f> = dyn Fn(C64, &mut Vec<C64>, &mut Vec<C64>) + 'f;

/// The census of the complex turning points in the strip, after the seeded search.
///
/// The seeds come from the real axis, and Newton from them goes where its basins
/// lead: on unseen cases a zero with η = 0.013, 0.57 s off the axis between two
/// transition points, lay in their basins and was found only by chance. The argument
/// principle counts the zeros of det O^{2n−2} · disc F — analytic through the
/// singular points, where disc F has poles of order 2n − 2 — inside Re t ∈ window,
/// Im t ∈ [[`CENSUS_BOTTOM`], [`MAX_IM`]]. Where a column of the strip holds one zero
/// more than were found, its contour's first moment less the zeros found places it
/// (to ~1e-2 s on the shipped and unseen cases) and deflated Newton runs from there;
/// otherwise (or where that Newton run fails) the column is bisected (one new
/// contour per split: counts and moments are additive), down to cells of
/// [`CENSUS_CELL`] where deflated Newton runs from the centre. Poles of A(t) itself
/// at complex t (the tanh law's, and where V(t) is a zero of a derivative's
/// denominator) would lower the counts: their orders are measured once
/// ([`Self::strip`]) and added back in every count and moment, and an edge passing
/// next to one is moved off it. The census never reports a zero that is none: each
/// is a converged Newton run.
pub(super) struct Census<'a, 'm> {
    dec: &'a Decoupler<'m>,
    n: usize,
    evals: usize,
    /// Poles of A(t) inside the strip, with the order of D's pole there.
    pub(super) poles: Vec<(C64, i64)>,
}

impl<'a, 'm> Census<'a, 'm> {
    pub(super) fn new(dec: &'a Decoupler<'m>, n: usize) -> Self {
        Census {
            dec,
            n,
            evals: 0,
            poles: Vec::new(),
        }
    }

    /// disc F, its logarithmic derivative and det O at t.
    fn value(&mut self, t: C64) -> Option<CensusValue> {
        self.evals += 1;
        if self.evals > CENSUS_BUDGET {
            return None;
        }
        let c = self.dec.coefficients_and_det(t)?;
        let (d, dd) = discriminant(&c.a, &c.da, self.n)?;
        let v = CensusValue {
            d,
            rate: dd / d,
            det: c.det,
            det_rate: c.det_rate,
        };
        let ok = |z: C64| z.re.is_finite() && z.im.is_finite() && z != C64::new(0.0, 0.0);
        let finite = |z: C64| z.re.is_finite() && z.im.is_finite();
        (ok(d) && ok(c.det) && finite(v.rate) && finite(self.log_rate(&v))).then_some(v)
    }

    /// (d/dt) log det O^{2n−2} · disc F at a value.
    fn log_rate(&self, v: &CensusValue) -> C64 {
        v.rate + (2 * self.n - 2) as f64 * v.det_rate
    }

    /// The change of log det O^{2n−2} · disc F over one step from `v0` to `v1` in
    /// direction `dir` (unit), of length h, its argument continued, or `None` if the
    /// step is too long to tell. The change of log disc F — its argument unwrapped against the
    /// prediction — must agree with the trapezoid of its rate h/2 (D'/D)·dir, as a
    /// complex number, to [`CENSUS_TURN`]; so must log det O's with its power (the
    /// principal value alone had read one edge's 5.84 rad as −0.44). What the end
    /// values cannot see, two zeros passed in one step, [`CENSUS_REACH`] keeps out.
    fn step_log(&self, v0: &CensusValue, v1: &CensusValue, dir: C64, h: f64) -> Option<C64> {
        let power = (2 * self.n - 2) as f64;
        // the change of log of `ratio`'s numerator over its denominator, continued
        // by the prediction, and how far from it
        let unwrapped = |ratio: C64, predicted: C64| {
            let principal = ratio.arg();
            let turn = principal + TAU * ((predicted.im - principal) / TAU).round();
            let change = C64::new(roots::abs(ratio).ln(), turn);
            (change, roots::abs(change - predicted))
        };
        let predicted_d = 0.5 * h * (v0.rate + v1.rate) * dir;
        let predicted_det = 0.5 * h * (v0.det_rate + v1.det_rate) * dir;
        let (log_d, err_d) = unwrapped(v1.d / v0.d, predicted_d);
        let (log_det, err_det) = unwrapped(v1.det / v0.det, predicted_det);
        let ok = err_d <= CENSUS_TURN
            && predicted_d.im.abs() <= std::f64::consts::PI
            && power * err_det <= CENSUS_TURN
            && power * predicted_det.im.abs() <= std::f64::consts::PI;
        ok.then_some(log_d + power * log_det)
    }

    /// Walks the segment z0 → z1 in steps short enough for [`Self::step_log`]
    /// (halved where one is not, doubled up to [`CENSUS_STEP`] after one that is),
    /// handing `visit` each accepted point's distance from z0 and the [`Piece`] from
    /// z0 to it; returns the whole segment's piece.
    fn walk(&mut self, z0: C64, z1: C64, mut visit: impl FnMut(f64, Piece)) -> Option<Piece> {
        let len = roots::abs(z1 - z0);
        let dir = (z1 - z0) / len;
        let mut v0 = self.value(z0)?;
        visit(0.0, Piece::default());
        let (mut s, mut h) = (0.0, CENSUS_STEP.min(len));
        let mut total = Piece::default();
        while s < len {
            // no farther than the nearest zero is likely to be (|D/D'|, Newton's
            // estimate): the end values cannot see two zeros passed in one step
            let h_now = h
                .min(len - s)
                .min(CENSUS_REACH / roots::abs(self.log_rate(&v0)));
            let z = if s + h_now >= len {
                z1
            } else {
                z0 + dir * (s + h_now)
            };
            let v1 = self.value(z)?;
            let Some(dlog) = self.step_log(&v0, &v1, dir, h_now) else {
                h = 0.5 * h_now;
                if h < CENSUS_MIN_STEP {
                    return None;
                }
                continue;
            };
            let (r0, r1) = (self.log_rate(&v0), self.log_rate(&v1));
            total = total.then(Piece::step(dir * h_now, dlog, r0, r1));
            s += h_now;
            v0 = v1;
            visit(s, total);
            h = (2.0 * h_now).min(CENSUS_STEP);
        }
        Some(total)
    }

    /// The [`Piece`] of the segment z0 → z1.
    pub(super) fn piece(&mut self, z0: C64, z1: C64) -> Option<Piece> {
        self.walk(z0, z1, |_, _| {})
    }

    /// The zeros inside the rectangle with corners lo, hi (none on its edges).
    pub(super) fn count(&mut self, lo: C64, hi: C64) -> Option<i64> {
        self.zeros(lo, hi).map(|z| z.count)
    }

    /// The zeros inside the rectangle with corners lo, hi: how many, and their sum.
    fn zeros(&mut self, lo: C64, hi: C64) -> Option<Zeros> {
        let (b, d) = (C64::new(hi.re, lo.im), C64::new(lo.re, hi.im));
        let contour = self
            .piece(lo, b)?
            .then(self.piece(b, hi)?)
            .then(self.piece(hi, d)?)
            .then(self.piece(d, lo)?);
        self.zeros_inside(&contour, lo, hi)
    }

    /// Finds the zeros the count says `found` lacks in the strip (each converged
    /// zero goes to `accept`); [`Unlocated`] where some are still missing at the end.
    ///
    /// The strip's bottom and top edges are traced once, left to right, keeping
    /// every accepted point with its [`Piece`] from the line's start ([`Line`]); a
    /// column [x_a, x_b] of the strip then costs its two vertical edges (each traced
    /// once and kept) and one evaluation per end on each line
    /// ([`Self::locate_columns`]).
    pub(super) fn complete(
        &mut self,
        t0: f64,
        t1: f64,
        known: &mut Vec<C64>,
        found: &mut Vec<C64>,
        accept: &Accept<'_>,
    ) -> Option<Unlocated> {
        if !(t1 > t0) {
            return None;
        }
        let (lo, hi) = self.strip(t0, t1)?;
        let (x0, x1, y0, y1) = (lo.re, hi.re, lo.im, hi.im);
        let bottom = self.trace_line(y0, x0, x1)?;
        let top = self.trace_line(y1, x0, x1)?;
        let mut strip = Strip {
            bottom,
            top,
            sides: Vec::new(),
        };
        let zeros = self.column(&mut strip, x0, x1)?;
        self.locate_columns(&mut strip, x0, x1, zeros, known, found, accept);
        let located = found
            .iter()
            .filter(|z| z.re > x0 && z.re < x1 && z.im > y0 && z.im < y1)
            .count();
        (zeros.count > located as i64).then_some(Unlocated {
            counted: zeros.count,
            located,
            budget_spent: self.evals > CENSUS_BUDGET,
        })
    }

    /// The census rectangle over the window [t0, t1]: Im t ∈ [[`CENSUS_BOTTOM`],
    /// [`MAX_IM`]], each edge that passes within [`POLE_MARGIN`] of a pole of A(t)
    /// moved inwards off it; the order of every pole inside is measured into
    /// `self.poles`. `None` where a pole's order cannot be measured (the counts would
    /// be off by it).
    pub(super) fn strip(&mut self, t0: f64, t1: f64) -> Option<(C64, C64)> {
        // the strip, its edges moved off the poles of A(t) next to them
        let m = POLE_MARGIN;
        let mut candidates: Vec<C64> = Vec::new();
        for p in self
            .dec
            .model()
            .complex_pole_candidates(CENSUS_BOTTOM - m, MAX_IM + m)
        {
            // (two derivatives with one denominator give the same candidate twice)
            let new = !candidates.iter().any(|&q| roots::abs(q - p) < 1e-9);
            if new && p.re >= t0 - m && p.re <= t1 + m {
                candidates.push(p);
            }
        }
        let (mut x0, mut x1, mut y0, mut y1) = (t0, t1, CENSUS_BOTTOM, MAX_IM);
        for p in &candidates {
            if (p.re - t0).abs() < m {
                x0 = x0.max(p.re + m);
            }
            if (p.re - t1).abs() < m {
                x1 = x1.min(p.re - m);
            }
            if (p.im - CENSUS_BOTTOM).abs() < m {
                y0 = y0.max(p.im + m);
            }
            if (p.im - MAX_IM).abs() < m {
                y1 = y1.min(p.im - m);
            }
        }
        if !(x1 > x0 && y1 > y0) {
            return None;
        }
        let inside: Vec<C64> = candidates
            .iter()
            .copied()
            .filter(|p| p.re > x0 && p.re < x1 && p.im > y0 && p.im < y1)
            .collect();
        for (j, &p) in inside.iter().enumerate() {
            let nearest = inside
                .iter()
                .enumerate()
                .filter(|&(k, _)| k != j)
                .map(|(_, &q)| roots::abs(q - p))
                .chain([p.re - x0, x1 - p.re, p.im - y0, y1 - p.im])
                .fold(f64::INFINITY, f64::min);
            let r = POLE_RADIUS.min(nearest / 3.0);
            let corner = C64::new(r, r);
            // the square around it holds no zero (a zero that close would be a
            // cancellation): its winding is minus the pole's order
            let w = self.count(p - corner, p + corner)?;
            if w < 0 {
                self.poles.push((p, -w));
            }
        }
        Some((C64::new(x0, y0), C64::new(x1, y1)))
    }

    /// The zeros in the rectangle lo–hi from the contour's winding and moment
    /// (`contour` starting at lo), with the poles of A(t) inside added back: the
    /// argument principle counts zeros less poles (with their orders).
    fn zeros_inside(&self, contour: &Piece, lo: C64, hi: C64) -> Option<Zeros> {
        let mut z = Zeros::inside(contour, lo)?;
        for &(p, order) in &self.poles {
            if p.re > lo.re && p.re < hi.re && p.im > lo.im && p.im < hi.im {
                z.count += order;
                z.sum += p * order as f64;
            }
        }
        Some(z)
    }

    /// Traces arg det O^{2n−2} · disc F along Im t = y from x0 to x1.
    fn trace_line(&mut self, y: f64, x0: f64, x1: f64) -> Option<Line> {
        let mut pts = Vec::new();
        self.walk(C64::new(x0, y), C64::new(x1, y), |s, piece| {
            pts.push(LinePoint { x: x0 + s, piece })
        })?;
        // the last point is x1 itself (the walk ends on it; x0 + s may round)
        if let Some(last) = pts.last_mut() {
            last.x = x1;
        }
        Some(Line { y, pts })
    }

    /// The piece of `line` from its left end to x.
    fn line_prefix(&mut self, line: &Line, x: f64) -> Option<Piece> {
        let k = line.pts.partition_point(|p| p.x <= x).saturating_sub(1);
        let p = line.pts[k];
        if p.x == x {
            return Some(p.piece);
        }
        Some(
            p.piece
                .then(self.piece(C64::new(p.x, line.y), C64::new(x, line.y))?),
        )
    }

    /// The piece of `line` from xa to xb (xa < xb).
    fn line_piece(&mut self, line: &Line, xa: f64, xb: f64) -> Option<Piece> {
        let (a, b) = (self.line_prefix(line, xa)?, self.line_prefix(line, xb)?);
        Some(a.until(b))
    }

    /// The piece up the vertical edge at x, traced once.
    fn side(&mut self, strip: &mut Strip, x: f64) -> Option<Piece> {
        if let Some(&(_, v)) = strip.sides.iter().find(|(sx, _)| *sx == x) {
            return Some(v);
        }
        let v = self.piece(C64::new(x, strip.bottom.y), C64::new(x, strip.top.y))?;
        strip.sides.push((x, v));
        Some(v)
    }

    /// The zeros in the column xa < Re t < xb of the strip: how many, and their sum.
    fn column(&mut self, strip: &mut Strip, xa: f64, xb: f64) -> Option<Zeros> {
        let bottom = self.line_piece(&strip.bottom, xa, xb)?;
        let top = self.line_piece(&strip.top, xa, xb)?;
        let right = self.side(strip, xb)?;
        let left = self.side(strip, xa)?;
        let contour = bottom
            .then(right)
            .then(top.reversed())
            .then(left.reversed());
        let (lo, hi) = (C64::new(xa, strip.bottom.y), C64::new(xb, strip.top.y));
        self.zeros_inside(&contour, lo, hi)
    }

    /// Finds the zeros the column x_a < Re t < x_b holds (`zeros`) and `found` lacks:
    /// one short, from the column's moment; else by bisecting it in Re, down to
    /// [`CENSUS_COLUMN`], and those by [`Self::locate`].
    fn locate_columns(
        &mut self,
        strip: &mut Strip,
        xa: f64,
        xb: f64,
        zeros: Zeros,
        known: &mut Vec<C64>,
        found: &mut Vec<C64>,
        accept: &Accept<'_>,
    ) {
        let (y0, y1) = (strip.bottom.y, strip.top.y);
        let (lo, hi) = (C64::new(xa, y0), C64::new(xb, y1));
        if self.settled_by_moment(lo, hi, zeros, known, found, accept) {
            return;
        }
        let count = zeros.count;
        if xb - xa <= CENSUS_COLUMN {
            self.locate(lo, hi, zeros, known, found, accept);
            return;
        }
        // a zero on the cut leaves no count: cut a little off the middle instead
        for f in SPLITS {
            let mid = xa + f * (xb - xa);
            if let Some(left) = self.column(strip, xa, mid) {
                let right = Zeros {
                    count: count - left.count,
                    sum: zeros.sum - left.sum,
                };
                self.locate_columns(strip, xa, mid, left, known, found, accept);
                self.locate_columns(strip, mid, xb, right, known, found, accept);
                return;
            }
        }
    }

    /// Whether the rectangle lo–hi, holding `zeros`, needs no more search: `found`
    /// has them all, or lacks one and the rectangle's first moment less the zeros
    /// found placed it (to the quadrature's accuracy, ~1e-2 s on the shipped cases)
    /// well enough for deflated Newton to converge to it inside.
    fn settled_by_moment(
        &mut self,
        lo: C64,
        hi: C64,
        zeros: Zeros,
        known: &mut Vec<C64>,
        found: &mut Vec<C64>,
        accept: &Accept<'_>,
    ) -> bool {
        let within = |z: &C64| z.re > lo.re && z.re < hi.re && z.im > lo.im && z.im < hi.im;
        let (mut have, mut sum) = (0, C64::new(0.0, 0.0));
        for z in found.iter().filter(|z| within(z)) {
            have += 1;
            sum += z;
        }
        if zeros.count <= have {
            return true;
        }
        if zeros.count > have + 1 {
            return false;
        }
        self.newton_into(zeros.sum - sum, lo, hi, known, found, accept)
    }

    /// Deflated Newton from `seed`; a zero it converges to inside the rectangle
    /// lo–hi (or whose conjugate lies there) goes to `accept`. Only such a zero: the
    /// others are counted elsewhere.
    fn newton_into(
        &mut self,
        seed: C64,
        lo: C64,
        hi: C64,
        known: &mut Vec<C64>,
        found: &mut Vec<C64>,
        accept: &Accept<'_>,
    ) -> bool {
        let Newton::Converged(z) = self.newton_deflated(seed, known) else {
            return false;
        };
        let z = if z.im < 0.0 { z.conj() } else { z };
        let inside = z.re > lo.re && z.re < hi.re && z.im > lo.im && z.im < hi.im;
        if inside {
            accept(z, known, found);
        }
        inside
    }

    /// Bisects the rectangle lo–hi, holding `zeros`, until each part is settled by
    /// its moment ([`Self::settled_by_moment`]) or is a cell of [`CENSUS_CELL`], where
    /// deflated Newton runs from the centre (then the quarter points) until the cell
    /// has its zeros.
    fn locate(
        &mut self,
        lo: C64,
        hi: C64,
        zeros: Zeros,
        known: &mut Vec<C64>,
        found: &mut Vec<C64>,
        accept: &Accept<'_>,
    ) {
        let count = zeros.count;
        let within = |z: C64| z.re > lo.re && z.re < hi.re && z.im > lo.im && z.im < hi.im;
        let short = |found: &Vec<C64>| count > found.iter().filter(|z| within(**z)).count() as i64;
        if self.settled_by_moment(lo, hi, zeros, known, found, accept) {
            return;
        }
        let (w, h) = (hi.re - lo.re, hi.im - lo.im);
        if w <= CENSUS_CELL && h <= CENSUS_CELL {
            for (fx, fy) in [
                (0.5, 0.5),
                (0.25, 0.25),
                (0.75, 0.25),
                (0.25, 0.75),
                (0.75, 0.75),
            ] {
                let seed = C64::new(lo.re + fx * w, lo.im + fy * h);
                self.newton_into(seed, lo, hi, known, found, accept);
                if !short(found) {
                    return;
                }
            }
            return;
        }
        for f in SPLITS {
            let (first, second) = if w >= h {
                let mid = lo.re + f * w;
                ((lo, C64::new(mid, hi.im)), (C64::new(mid, lo.im), hi))
            } else {
                let mid = lo.im + f * h;
                ((lo, C64::new(hi.re, mid)), (C64::new(lo.re, mid), hi))
            };
            if let Some(z1) = self.zeros(first.0, first.1) {
                let z2 = Zeros {
                    count: count - z1.count,
                    sum: zeros.sum - z1.sum,
                };
                self.locate(first.0, first.1, z1, known, found, accept);
                self.locate(second.0, second.1, z2, known, found, accept);
                return;
            }
        }
    }

    /// Newton on disc F / Π (t − z) over the `known` zeros, which are then no fixed
    /// points: the census's search inside a cell that holds a zero not yet found
    /// (each iteration counts against [`CENSUS_BUDGET`]).
    fn newton_deflated(&mut self, t0: C64, known: &[C64]) -> Newton {
        let mut t = t0;
        for _ in 0..40 {
            self.evals += 1;
            if self.evals > CENSUS_BUDGET {
                return Newton::Failed;
            }
            let Some((d, dd)) = disc_at(self.dec, t) else {
                return Newton::Failed;
            };
            if d == C64::new(0.0, 0.0) {
                return Newton::Converged(t);
            }
            let mut log_d = dd / d;
            for &z in known {
                log_d -= 1.0 / (t - z);
            }
            let mut step = 1.0 / log_d;
            if !(step.re.is_finite() && step.im.is_finite()) {
                return Newton::Failed;
            }
            let s = roots::abs(step);
            if s > CENSUS_CELL {
                step *= CENSUS_CELL / s;
            }
            t -= step;
            if s <= 1e-10 * (1.0 + roots::abs(t)) {
                return Newton::Converged(t);
            }
        }
        Newton::Failed
    }
}

/// The number of zeros a closed contour's total turn (radians) stands for, or
/// `None` where it is not close to a whole number of turns.
fn winding(total: f64) -> Option<i64> {
    let w = total / TAU;
    ((w - w.round()).abs() < 0.1).then(|| w.round() as i64)
}

/// A point of a traced [`Line`], with the piece from the line's left end.
#[derive(Clone, Copy)]
struct LinePoint {
    x: f64,
    piece: Piece,
}

/// A traced path of the census, for D = det O^{2n−2} · disc F: the change of log D
/// along it (its imaginary part the turn, which counts zeros) and
/// ∫ (log D − log D(start)) dz (which places them). Pieces concatenate, so a closed
/// contour is put together from traced edges without evaluating D again.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Piece {
    integral: C64,
    pub(super) dz: C64,
    pub(super) dlog: C64,
}

impl Piece {
    /// One straight step dz over which log D changes by `dlog`, with (d/dz) log D
    /// `rate0`, `rate1` at its ends: ∫ log D dz by the trapezoid with the
    /// end-derivative correction (fourth order).
    pub(super) fn step(dz: C64, dlog: C64, rate0: C64, rate1: C64) -> Piece {
        Piece {
            integral: dz * dlog * 0.5 + dz * dz * (rate0 - rate1) / 12.0,
            dz,
            dlog,
        }
    }

    /// This path followed by `next`, which starts where it ends.
    pub(super) fn then(self, next: Piece) -> Piece {
        Piece {
            integral: self.integral + next.integral + self.dlog * next.dz,
            dz: self.dz + next.dz,
            dlog: self.dlog + next.dlog,
        }
    }

    /// The same path walked backwards.
    pub(super) fn reversed(self) -> Piece {
        Piece {
            integral: self.dlog * self.dz - self.integral,
            dz: -self.dz,
            dlog: -self.dlog,
        }
    }

    /// The rest of `longer` (which starts with this path) after this path.
    pub(super) fn until(self, longer: Piece) -> Piece {
        let dz = longer.dz - self.dz;
        Piece {
            integral: longer.integral - self.integral - self.dlog * dz,
            dz,
            dlog: longer.dlog - self.dlog,
        }
    }
}

/// The zeros of D inside a closed contour: how many, and their sum.
#[derive(Clone, Copy, Debug)]
pub(super) struct Zeros {
    pub(super) count: i64,
    pub(super) sum: C64,
}

impl Zeros {
    /// From a closed contour's piece, starting at z0. The count is the winding of
    /// log D; the sum is the first moment (1/2πi)∮ z D'/D dz, which by parts is
    /// z0 · count − (1/2πi)∮ log D dz (log D continued from z0, where it comes back
    /// raised by 2πi · count).
    pub(super) fn inside(contour: &Piece, z0: C64) -> Option<Zeros> {
        let count = winding(contour.dlog.im)?;
        let two_pi_i = C64::new(0.0, TAU);
        Some(Zeros {
            count,
            sum: z0 * count as f64 - contour.integral / two_pi_i,
        })
    }
}

/// disc F at a point of the census, with its D'/D, det O, and the log rate of both.
#[derive(Clone, Copy)]
struct CensusValue {
    d: C64,
    rate: C64,
    det: C64,
    /// (d/dt) log det O.
    det_rate: C64,
}

/// A horizontal edge of the census strip, traced once.
struct Line {
    y: f64,
    pts: Vec<LinePoint>,
}

/// The census strip: its traced bottom and top, and the vertical edges traced so
/// far (x, its piece upwards).
struct Strip {
    bottom: Line,
    top: Line,
    sides: Vec<(f64, Piece)>,
}
