//! Perceptual colormaps, evaluated on the CPU (per-vertex colours, colour bars) and
//! uploaded as a small lookup texture for per-pixel use (heatmap, surface).
//!
//! Viridis and plasma use the degree-6 polynomial fits of the matplotlib maps by
//! Matt Zucker (shadertoy "WlfXRN", CC0); the fit is within a few 8-bit steps
//! (largest, ~3, at the ends).
//! Both are perceptually uniform and readable in grey and by colour-blind readers.

use crate::render::data::Color;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Colormap {
    /// Dark blue → green → yellow; the default for time.
    #[default]
    Viridis,
    /// Dark blue → magenta → yellow.
    Plasma,
    /// Blue → white → red, for signed quantities centred on zero.
    Diverging,
}

const VIRIDIS: [[f64; 3]; 7] = [
    [
        0.277_727_327_223_417_7,
        0.005_407_344_544_966_578,
        0.334_099_805_335_306_1,
    ],
    [
        0.105_093_043_108_577_4,
        1.404_613_529_898_575,
        1.384_590_162_594_685,
    ],
    [
        -0.330_861_828_725_556_3,
        0.214_847_559_468_213,
        0.095_095_163_028_236_59,
    ],
    [
        -4.634_230_498_983_486,
        -5.799_100_973_351_585,
        -19.332_440_956_279_87,
    ],
    [
        6.228_269_936_347_081,
        14.179_933_366_805_09,
        56.690_552_600_681_05,
    ],
    [
        4.776_384_997_670_288,
        -13.745_145_377_746_01,
        -65.353_032_633_372_34,
    ],
    [
        -5.435_455_855_934_631,
        4.645_852_612_178_535,
        26.312_435_249_583_2,
    ],
];

const PLASMA: [[f64; 3]; 7] = [
    [
        0.058_732_343_923_997_02,
        0.023_336_708_925_656_64,
        0.543_340_182_674_875_4,
    ],
    [
        2.176_514_634_195_958,
        0.238_383_417_126_018_2,
        0.753_960_459_978_403_6,
    ],
    [
        -2.689_460_476_458_034,
        -7.455_851_135_738_909,
        3.110_799_939_717_086,
    ],
    [
        6.130_348_345_893_603,
        42.346_188_147_722_7,
        -28.518_854_653_321_58,
    ],
    [
        -11.107_436_190_622_71,
        -82.666_311_094_280_45,
        60.139_847_672_682_63,
    ],
    [
        10.023_065_576_470_65,
        71.413_617_700_953_5,
        -54.072_186_555_600_67,
    ],
    [
        -3.658_713_842_777_788,
        -22.931_534_654_611_49,
        18.191_907_785_398_28,
    ],
];

fn poly(c: &[[f64; 3]; 7], t: f64) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (k, o) in out.iter_mut().enumerate() {
        let mut acc = 0.0;
        for row in c.iter().rev() {
            acc = acc * t + row[k];
        }
        *o = acc;
    }
    out
}

fn to_u8(x: f64) -> u8 {
    (x.clamp(0.0, 1.0) * 255.0).round() as u8
}

impl Colormap {
    /// Colour at `t` in `0..=1` (clamped; NaN gives the low end).
    pub fn sample(self, t: f64) -> Color {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let rgb = match self {
            Self::Viridis => poly(&VIRIDIS, t),
            Self::Plasma => poly(&PLASMA, t),
            Self::Diverging => {
                // Linear interpolation between ColorBrewer RdBu end points and white
                // in sRGB; adequate for a signed colour bar.
                let blue = [0.129, 0.400, 0.674];
                let red = [0.698, 0.094, 0.169];
                let white = [0.969, 0.969, 0.969];
                let (a, b, s) = if t < 0.5 {
                    (blue, white, t * 2.0)
                } else {
                    (white, red, t * 2.0 - 1.0)
                };
                [
                    a[0] + (b[0] - a[0]) * s,
                    a[1] + (b[1] - a[1]) * s,
                    a[2] + (b[2] - a[2]) * s,
                ]
            }
        };
        Color::rgb(to_u8(rgb[0]), to_u8(rgb[1]), to_u8(rgb[2]))
    }

    /// Colour of `value` within `range` (`range.0` maps to 0, `range.1` to 1).
    pub fn sample_color(self, value: f64, range: (f64, f64)) -> Color {
        self.sample(normalize(value, range))
    }

    /// `n` sRGB RGBA8 texels, for the lookup texture.
    pub fn lut(self, n: usize) -> Vec<[u8; 4]> {
        let d = (n.max(2) - 1) as f64;
        (0..n.max(2)).map(|i| self.sample(i as f64 / d).0).collect()
    }
}

/// `(v - lo) / (hi - lo)`, 0.5 for an empty range.
pub fn normalize(v: f64, range: (f64, f64)) -> f64 {
    let span = range.1 - range.0;
    if span.abs() < f64::MIN_POSITIVE || !span.is_finite() {
        0.5
    } else {
        (v - range.0) / span
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_end_points_match_matplotlib() {
        // matplotlib viridis(0) = #440154, viridis(1) = #fde725; the polynomial fit
        // is within 4 steps of 255 (it is a least-squares fit, worst at the ends).
        let lo = Colormap::Viridis.sample(0.0).0;
        let hi = Colormap::Viridis.sample(1.0).0;
        for (a, b) in lo.iter().zip([0x44u8, 0x01, 0x54, 255]) {
            assert!((i32::from(*a) - i32::from(b)).abs() <= 4, "{lo:?}");
        }
        for (a, b) in hi.iter().zip([0xfdu8, 0xe7, 0x25, 255]) {
            assert!((i32::from(*a) - i32::from(b)).abs() <= 4, "{hi:?}");
        }
    }

    #[test]
    fn viridis_lightness_increases() {
        let lum = |c: Color| {
            let l = c.to_linear_premultiplied();
            0.2126 * l[0] + 0.7152 * l[1] + 0.0722 * l[2]
        };
        let lut = Colormap::Viridis.lut(32);
        for w in lut.windows(2) {
            assert!(lum(Color(w[1])) > lum(Color(w[0])));
        }
    }
}
