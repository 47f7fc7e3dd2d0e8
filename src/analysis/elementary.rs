//! e^x, sin x and cos x, and the complex exponential, one at a time or a slice at
//! a time in vector lanes.
//!
//! The approximations take two complex exponentials per branch and sample (e^τ and
//! the amplitude e^{ln A}): about 12 000 a recompute of the 3-DOF u case, where
//! libm's exp and sine/cosine, called one at a time, were a third of the stage.
//! Stable Rust has no vector libm (`std::simd` is nightly, and the SIMD math crates
//! build on it), so the kernels are written here, branch-free, and a slice is
//! evaluated [`LANES`] values at a time, which the compiler turns into vector code.
//! The scalar functions run the same operations in the same order, so a value is
//! the same bit for bit whichever way it was taken (the bridged response relies on
//! that when it reuses the sums' e^τ).
//!
//! - e^x: fdlibm's algorithm (as in musl's exp before 2017): x = k ln 2 + r with
//!   |r| ≤ ½ ln 2 (ln 2 in a 32-bit head, so k ln 2_hi is exact, and a tail), the
//!   rational form 1 + 2r/(R(r²) − r) of e^r with fdlibm's degree-5 Remez R, then
//!   the factor 2^k put into the exponent bits; error below 1 ulp. Where e^x is
//!   subnormal, overflows or x is not finite (|x| > 708) the library takes it.
//! - sin x, cos x: x reduced by the nearest multiple of π/2 (Cody–Waite, π/2 in a
//!   33-bit head and a tail: exact products for |x| < 2^19 π/2) and the fdlibm/musl
//!   kernels (degree 13 sine, degree 14 cosine, error < 1 ulp on [−π/4, π/4]); the
//!   reduction's tail is dropped, an absolute error below 2^−53 — no larger than the
//!   rounding of x itself. |x| ≥ 8e5 or x not finite: the library.

use crate::model::LANES;
use num_complex::Complex64 as C64;

/// Below this |x| e^x is taken by the kernel ([`exp`]): k = round(x / ln 2) then
/// lies in [−1022, 1022], so 2^k is a normal number and e^x is neither subnormal
/// nor infinite.
const EXP_RANGE: f64 = 708.0;

/// Below this |x| sine and cosine are taken by the kernel ([`sin_cos`]).
const TRIG_RANGE: f64 = 8.0e5;

/// 1.5 · 2^52: adding and subtracting it rounds to the nearest integer.
const TOINT: f64 = 6_755_399_441_055_744.0;

/// e^x for |x| ≤ [`EXP_RANGE`] (the caller checks), branch-free.
#[inline(always)]
#[allow(clippy::excessive_precision)] // fdlibm's coefficients as published
fn exp_kernel(x: f64) -> f64 {
    const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-1; // 32 bits of ln 2
    const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10; // ln 2 − LN2_HI
    const INV_LN2: f64 = std::f64::consts::LOG2_E; // fdlibm's invln2, the same f64
    const P1: f64 = 1.666_666_666_666_660_190_37e-1;
    const P2: f64 = -2.777_777_777_701_559_338_42e-3;
    const P3: f64 = 6.613_756_321_437_934_361_17e-5;
    const P4: f64 = -1.653_390_220_546_525_153_90e-6;
    const P5: f64 = 4.138_136_797_057_238_460_39e-8;
    // (kt's low mantissa bits are k in two's complement: the integer is read from
    // them, as an f64 → i64 conversion has no vector instruction before AVX-512)
    let kt = x * INV_LN2 + TOINT;
    let k = kt - TOINT;
    let hi = x - k * LN2_HI;
    let lo = k * LN2_LO;
    let r = hi - lo;
    let rr = r * r;
    let c = r - rr * (P1 + rr * (P2 + rr * (P3 + rr * (P4 + rr * P5))));
    let y = 1.0 + (r * c / (2.0 - c) - lo + hi);
    // 2^k: k is an integer in [−1022, 1022], its biased exponent in [1, 2045]; the
    // shift keeps the low 12 bits of kt's, 2^51 + k + 1023 ≡ k + 1023 (mod 2^12)
    let scale = f64::from_bits(kt.to_bits().wrapping_add(1023) << 52);
    y * scale
}

/// e^x (the library's outside |x| ≤ 708, and for NaN).
#[inline]
pub fn exp(x: f64) -> f64 {
    if x.abs() <= EXP_RANGE {
        exp_kernel(x)
    } else {
        x.exp()
    }
}

/// sin x and cos x for |x| < [`TRIG_RANGE`] (the caller checks), branch-free.
#[inline(always)]
#[allow(clippy::excessive_precision)] // the kernel coefficients as published
fn sin_cos_kernel(x: f64) -> (f64, f64) {
    use std::f64::consts::FRAC_2_PI;
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17; // first 33 bits of π/2
    const PIO2_1T: f64 = 6.077_100_506_506_192_249_30e-11; // π/2 − PIO2_1
    let kt = x * FRAC_2_PI + TOINT;
    let k = kt - TOINT;
    let r = (x - k * PIO2_1) - k * PIO2_1T;
    let z = r * r;
    // musl __sin (with y = 0)
    const S1: f64 = -1.666_666_666_666_663_243_48e-1;
    const S2: f64 = 8.333_333_333_322_489_461_24e-3;
    const S3: f64 = -1.984_126_982_985_794_931_34e-4;
    const S4: f64 = 2.755_731_370_707_006_767_89e-6;
    const S5: f64 = -2.505_076_025_340_686_341_95e-8;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    let w = z * z;
    let sr = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * r;
    let sn = r + v * (S1 + z * sr);
    // musl __cos (with y = 0)
    const C1: f64 = 4.166_666_666_666_660_190_37e-2;
    const C2: f64 = -1.388_888_888_887_410_957_49e-3;
    const C3: f64 = 2.480_158_728_947_672_941_78e-5;
    const C4: f64 = -2.755_731_435_139_066_330_35e-7;
    const C5: f64 = 2.087_572_321_298_174_827_90e-9;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    let cr = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let wc = 1.0 - hz;
    let cs = wc + (((1.0 - wc) - hz) + z * cr);
    // the quadrant k mod 4: odd swaps sine and cosine, 2 and 3 negate the sine,
    // 1 and 2 the cosine (as selects, so that lanes vectorise)
    // (from kt's bits, as in [`exp_kernel`]: 2^51 + k ≡ k (mod 4))
    let q = (kt.to_bits() & 3) as i64;
    let (s, c) = if q & 1 == 1 { (cs, sn) } else { (sn, cs) };
    let s = if q >= 2 { -s } else { s };
    let c = if q == 1 || q == 2 { -c } else { c };
    (s, c)
}

/// sin x and cos x (the library's for |x| ≥ 8e5 and non-finite x).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() < TRIG_RANGE {
        sin_cos_kernel(x)
    } else {
        x.sin_cos()
    }
}

/// e^z = e^{Re z} (cos Im z + i sin Im z). A real argument (the clock of a real
/// branch) gives e^{Re z} + 0i: cos 0 = 1 exactly, and +0 for the sine, which is
/// what the kernel gives for either zero.
#[inline]
pub fn exp_c(z: C64) -> C64 {
    let r = exp(z.re);
    if z.im == 0.0 {
        return C64::new(r, 0.0);
    }
    let (s, c) = sin_cos(z.im);
    C64::new(r * c, r * s)
}

/// `scalar` of every element, [`LANES`] at a time: `kernel` runs on every lane of a
/// chunk (branch-free, so the compiler emits vector code), and a lane that
/// `in_range` refuses is taken again by `scalar`, as is the remainder after the
/// chunks. Equal to `x.iter().map(scalar)` bit for bit where `kernel` is `scalar`'s
/// own arithmetic on the inputs `in_range` accepts (it must give some value, any,
/// on the others).
#[inline(always)]
pub fn map_lanes<I: Copy, O: Copy + Default>(
    x: &[I],
    in_range: impl Fn(I) -> bool,
    kernel: impl Fn(I) -> O,
    scalar: impl Fn(I) -> O,
) -> Vec<O> {
    let mut out = Vec::with_capacity(x.len());
    let mut chunks = x.chunks_exact(LANES);
    for ch in &mut chunks {
        let mut w = [O::default(); LANES];
        let mut ok = true;
        for l in 0..LANES {
            ok &= in_range(ch[l]);
            w[l] = kernel(ch[l]);
        }
        if !ok {
            for l in 0..LANES {
                if !in_range(ch[l]) {
                    w[l] = scalar(ch[l]);
                }
            }
        }
        out.extend_from_slice(&w);
    }
    out.extend(chunks.remainder().iter().map(|&v| scalar(v)));
    out
}

/// Where [`exp_c`] takes both kernels.
#[inline(always)]
fn in_exp_c_range(z: C64) -> bool {
    z.re.abs() <= EXP_RANGE && z.im.abs() < TRIG_RANGE
}

/// [`exp_c`] of every element in vector lanes ([`map_lanes`]), bit for bit.
pub fn exp_c_all(z: &[C64]) -> Vec<C64> {
    map_lanes(
        z,
        in_exp_c_range,
        |z| {
            // (clamped so that a refused lane computes harmless numbers)
            let r = exp_kernel(z.re.clamp(-EXP_RANGE, EXP_RANGE));
            let (s, c) = sin_cos_kernel(if z.im.abs() < TRIG_RANGE { z.im } else { 0.0 });
            let real = z.im == 0.0;
            C64::new(if real { r } else { r * c }, if real { 0.0 } else { r * s })
        },
        exp_c,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The distance in units in the last place between two finite positive f64s.
    fn ulps(a: f64, b: f64) -> u64 {
        a.to_bits().abs_diff(b.to_bits())
    }

    #[test]
    fn exp_is_within_one_ulp_of_the_library() {
        // across the kernel's range, near its ends and near 0, and past its ends
        // (the library's own values there)
        let mut worst = 0;
        let mut x = -710.0;
        while x < 710.0 {
            for y in [x, x * 1e-3, x * 1e-9, x + 0.346_573_590_279_972_6] {
                let (e, e0) = (exp(y), y.exp());
                worst = worst.max(ulps(e, e0));
                assert!(ulps(e, e0) <= 1, "exp {y}: {e} vs {e0}");
            }
            x += 0.012_345_678_9;
        }
        // fdlibm's bound is < 1 ulp from the true value; against the library's
        // (itself rounded) they differ by one at most, and agree mostly
        assert!(worst <= 1);
        for y in [0.0, -0.0, 708.0, -708.0, 709.7, -745.0, -800.0, 1e300] {
            assert!(ulps(exp(y), y.exp()) <= 1, "exp {y}");
        }
        assert_eq!(exp(0.0), 1.0);
        assert!(exp(f64::NAN).is_nan());
        assert_eq!(exp(f64::INFINITY), f64::INFINITY);
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
    }

    #[test]
    fn sin_cos_agrees_with_the_library_to_rounding() {
        // absolute error of a few ulp of 1, across quadrants, signs and the
        // fallback range
        let mut x = -2.0e6;
        while x < 2.0e6 {
            for y in [x, x * 1e-6, x * 1e-3, x + std::f64::consts::FRAC_PI_4] {
                let (s, c) = sin_cos(y);
                let (s0, c0) = y.sin_cos();
                assert!((s - s0).abs() <= 4e-16, "sin {y}: {s} vs {s0}");
                assert!((c - c0).abs() <= 4e-16, "cos {y}: {c} vs {c0}");
            }
            x += 1_234.567_891;
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert!(sin_cos(f64::NAN).0.is_nan());
        // odd and even exactly (conjugate clocks give conjugate exponentials)
        for y in [0.3, 2.0, 17.25, 1e4, -5e5] {
            let ((s, c), (sm, cm)) = (sin_cos(y), sin_cos(-y));
            assert_eq!((sm, cm), (-s, c), "{y}");
        }
    }

    #[test]
    fn exp_c_is_the_complex_exponential() {
        for (re, im) in [(0.0, 0.0), (1.5, -2.0), (-30.0, 400.0), (5.0, -1e5)] {
            let z = C64::new(re, im);
            let (a, b) = (exp_c(z), z.exp());
            assert!((a - b).norm() <= 1e-15 * b.norm(), "{z}: {a} vs {b}");
        }
        // conjugate arguments give exactly conjugate values (the pairs rely on it)
        let z = C64::new(0.3, 17.25);
        assert_eq!(exp_c(z.conj()), exp_c(z).conj());
        // a real argument (the shortcut) gives e^x and exactly what the kernel
        // gives for a zero angle, down to the sign of the zero
        for z in [C64::new(-2.5, 0.0), C64::new(-2.5, -0.0)] {
            let e = exp_c(z);
            let (s, c) = sin_cos(z.im);
            assert_eq!(e.re, exp(z.re) * c);
            assert_eq!(e.im.to_bits(), (exp(z.re) * s).to_bits());
        }
    }

    #[test]
    fn exp_c_all_is_exp_c_bit_for_bit() {
        // in-range values, real arguments of both zeros, and every kind of lane the
        // kernels refuse (huge, subnormal-result, non-finite), in chunks and the
        // remainder
        let mut z: Vec<C64> = (0..97)
            .map(|i| {
                let x = i as f64;
                C64::new((x * 0.37).sin() * 40.0, (x * 1.3).cos() * 300.0)
            })
            .collect();
        z[3].im = 0.0;
        z[4].im = -0.0;
        z[10] = C64::new(750.0, 1.0);
        z[11] = C64::new(-720.0, -2.0);
        z[12] = C64::new(1.0, 2e6);
        z[13] = C64::new(f64::NAN, 1.0);
        z[14] = C64::new(0.5, f64::INFINITY);
        z[95] = C64::new(-1e3, 0.0);
        let all = exp_c_all(&z);
        assert_eq!(all.len(), z.len());
        for (i, (&zi, &e)) in z.iter().zip(&all).enumerate() {
            let want = exp_c(zi);
            let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
            assert!(
                same(e.re, want.re) && same(e.im, want.im),
                "element {i} ({zi}): {e} vs {want}"
            );
        }
    }
}
