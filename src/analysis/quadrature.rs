//! The fixed quadrature rules of the clocks ([`super::clocks`]) and of η
//! ([`super::turning`]), in one place: Gauss–Legendre of 4, 5, 7 and 8 points and
//! 4-point Gauss–Lobatto, as the classical nodes and weights on [−1, 1].
//!
//! The clocks integrate grid intervals and read [`Nodes::on_unit`], the same rules
//! mapped to [0, 1] at compile time; η's panels use c + h x directly.
//!
//! The tables are the correctly rounded values (computed at 50 digits, printed as
//! the shortest round-trip decimal) and each is checked against the degree it must
//! integrate exactly: that test found the 8-point weights η had used off by up to
//! 8e-16 (36 ulps) and the other tables by an ulp here and there.

/// An N-point rule on [−1, 1]: nodes ascending, their weights.
#[derive(Clone, Copy, Debug)]
pub struct Nodes<const N: usize> {
    pub x: [f64; N],
    pub w: [f64; N],
}

impl<const N: usize> Nodes<N> {
    /// The rule on [0, 1].
    pub const fn on_unit(&self) -> Self {
        let mut out = Self {
            x: [0.0; N],
            w: [0.0; N],
        };
        let mut i = 0;
        while i < N {
            out.x[i] = 0.5 + 0.5 * self.x[i];
            out.w[i] = 0.5 * self.w[i];
            i += 1;
        }
        out
    }
}

/// Gauss–Legendre, 4 points (degree 7).
pub const GAUSS_LEGENDRE_4: Nodes<4> = Nodes {
    x: [
        -0.861_136_311_594_052_6,
        -0.339_981_043_584_856_26,
        0.339_981_043_584_856_26,
        0.861_136_311_594_052_6,
    ],
    w: [
        0.347_854_845_137_453_85,
        0.652_145_154_862_546_1,
        0.652_145_154_862_546_1,
        0.347_854_845_137_453_85,
    ],
};

/// Gauss–Legendre, 5 points (degree 9).
pub const GAUSS_LEGENDRE_5: Nodes<5> = Nodes {
    x: [
        -0.906_179_845_938_664,
        -0.538_469_310_105_683_1,
        0.0,
        0.538_469_310_105_683_1,
        0.906_179_845_938_664,
    ],
    w: [
        0.236_926_885_056_189_08,
        0.478_628_670_499_366_47,
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_47,
        0.236_926_885_056_189_08,
    ],
};

/// Gauss–Legendre, 7 points (degree 13): the reference the clocks' window rules are
/// measured against.
pub const GAUSS_LEGENDRE_7: Nodes<7> = Nodes {
    x: [
        -0.949_107_912_342_758_5,
        -0.741_531_185_599_394_5,
        -0.405_845_151_377_397_2,
        0.0,
        0.405_845_151_377_397_2,
        0.741_531_185_599_394_5,
        0.949_107_912_342_758_5,
    ],
    w: [
        0.129_484_966_168_869_7,
        0.279_705_391_489_276_64,
        0.381_830_050_505_118_9,
        0.417_959_183_673_469_4,
        0.381_830_050_505_118_9,
        0.279_705_391_489_276_64,
        0.129_484_966_168_869_7,
    ],
};

/// Gauss–Legendre, 8 points (degree 15).
pub const GAUSS_LEGENDRE_8: Nodes<8> = Nodes {
    x: [
        -0.960_289_856_497_536_3,
        -0.796_666_477_413_626_7,
        -0.525_532_409_916_329,
        -0.183_434_642_495_649_8,
        0.183_434_642_495_649_8,
        0.525_532_409_916_329,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ],
    w: [
        0.101_228_536_290_376_26,
        0.222_381_034_453_374_48,
        0.313_706_645_877_887_27,
        0.362_683_783_378_362,
        0.362_683_783_378_362,
        0.313_706_645_877_887_27,
        0.222_381_034_453_374_48,
        0.101_228_536_290_376_26,
    ],
};

/// Gauss–Lobatto, 4 points (±1, ±1/√5; weights 1/6, 5/6; degree 5): its ends are
/// the interval's, so on a grid interval they are samples already solved.
pub const GAUSS_LOBATTO_4: Nodes<4> = Nodes {
    x: [-1.0, -0.447_213_595_499_957_9, 0.447_213_595_499_957_9, 1.0],
    w: [1.0 / 6.0, 5.0 / 6.0, 5.0 / 6.0, 1.0 / 6.0],
};

#[cfg(test)]
mod tests {
    use super::*;

    /// Σ w x^k against ∫_{−1}^{1} x^k dx.
    fn moment_error<const N: usize>(r: &Nodes<N>, k: i32) -> f64 {
        let got: f64 = r.x.iter().zip(&r.w).map(|(x, w)| w * x.powi(k)).sum();
        let want = if k % 2 == 1 {
            0.0
        } else {
            2.0 / (k + 1) as f64
        };
        (got - want).abs()
    }

    /// Each table integrates every monomial up to its degree to rounding (4 ulps of
    /// the moment: the tables are printed to 16–17 digits) and misses the next
    /// even one by the rule's known error, so a wrong digit or a wrong degree fails.
    fn check<const N: usize>(r: &Nodes<N>, degree: i32) {
        for k in 0..=degree {
            assert!(
                moment_error(r, k) <= 4.0 * f64::EPSILON,
                "{N} points, x^{k}: off by {}",
                moment_error(r, k)
            );
        }
        let next = degree + 1 + (degree + 1) % 2;
        assert!(
            moment_error(r, next) > 1e-6,
            "{N} points exact beyond degree {degree}"
        );
        assert!(r.x.windows(2).all(|p| p[0] < p[1]), "nodes ascending");
    }

    #[test]
    fn every_rule_has_its_degree() {
        check(&GAUSS_LEGENDRE_4, 7);
        check(&GAUSS_LEGENDRE_5, 9);
        check(&GAUSS_LEGENDRE_7, 13);
        check(&GAUSS_LEGENDRE_8, 15);
        check(&GAUSS_LOBATTO_4, 5);
    }

    #[test]
    fn unit_rules_integrate_on_zero_one() {
        // ∫₀¹ x^k dx = 1/(k + 1) to the same degree
        fn unit<const N: usize>(r: &Nodes<N>, degree: i32) {
            let u = r.on_unit();
            for k in 0..=degree {
                let got: f64 = u.x.iter().zip(&u.w).map(|(x, w)| w * x.powi(k)).sum();
                let want = 1.0 / (k + 1) as f64;
                assert!(
                    (got - want).abs() <= 4.0 * f64::EPSILON,
                    "{N} points, x^{k}"
                );
            }
        }
        unit(&GAUSS_LEGENDRE_5, 9);
        unit(&GAUSS_LEGENDRE_7, 13);
        unit(&GAUSS_LOBATTO_4, 5);
        // Lobatto's ends are the interval's exactly (the clocks read them off the grid)
        let l4 = GAUSS_LOBATTO_4.on_unit();
        assert_eq!((l4.x[0], l4.x[3]), (0.0, 1.0));
        assert_eq!(l4.w, [1.0 / 12.0, 5.0 / 12.0, 5.0 / 12.0, 1.0 / 12.0]);
    }
}
