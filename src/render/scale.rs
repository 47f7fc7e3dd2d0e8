//! How an axis maps data values to drawn positions: linear, or signed-logarithmic
//! for heights that span orders of magnitude and both signs.
//!
//! The signed log is matplotlib's "symlog" in the smooth form
//! d = sign(v) · log₁₀(1 + |v|/L): linear within ~L of zero (so zero and sign
//! changes stay where they are), one unit of d per decade beyond. The data handed
//! to a renderer is already in display coordinates d (a view transforms its values
//! with [`Scale::forward`]); the scale is needed again only to place and label the
//! ticks in data units. Written by hand: the plotting crates that have a symlog
//! (plotters, egui_plot) bring their own drawing, and the mapping is two lines.

use super::layout::{format_tick, nice_ticks};

/// The mapping of an axis (or a colour bar) from data value to drawn coordinate.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Scale {
    /// Drawn as the value itself.
    #[default]
    Linear,
    /// d = sign(v) log₁₀(1 + |v|/`linear`): `linear` (> 0) is the width of the
    /// near-linear band around zero, in data units.
    SymLog { linear: f64 },
}

impl Scale {
    /// `label` as an axis or colour bar names it on this scale: with ", signed log
    /// scale" after it where it is one (the ticks alone, ±10^m, would not tell a
    /// reader that the heights between them are not linear).
    pub fn labelled(self, label: &str) -> String {
        match self {
            Scale::Linear => label.to_string(),
            Scale::SymLog { .. } => format!("{label}, signed log scale"),
        }
    }

    /// The signed log scale that shows `decades` decades below `peak` (its
    /// near-linear band `peak`·10^−`decades` wide), or [`Scale::Linear`] where that
    /// band is not a positive finite number (a peak of 0, or so small that the band
    /// underflows: its mapping would divide by zero).
    pub fn symlog_below(peak: f64, decades: i32) -> Scale {
        let linear = peak * 10f64.powi(-decades);
        if linear > 0.0 && linear.is_finite() {
            Scale::SymLog { linear }
        } else {
            Scale::Linear
        }
    }

    /// The drawn coordinate of data value `v`.
    pub fn forward(self, v: f64) -> f64 {
        match self {
            Scale::Linear => v,
            Scale::SymLog { linear } => {
                v.signum() * (v.abs() / linear).ln_1p() / std::f64::consts::LN_10
            }
        }
    }

    /// The data value drawn at `d` ([`Self::forward`]'s inverse).
    pub fn inverse(self, d: f64) -> f64 {
        match self {
            Scale::Linear => d,
            Scale::SymLog { linear } => {
                d.signum() * linear * (d.abs() * std::f64::consts::LN_10).exp_m1()
            }
        }
    }

    /// [`Self::forward`] as the f32 the renderers take, NaN where it is missing: a
    /// finite value beyond f32's range saturates at ±f32::MAX (drawn at the end of
    /// its colour or height range, like any value past it) instead of becoming an
    /// infinity, which the renderers leave out; a value that is not finite itself
    /// (missing, or past f64's range: e^τ overflowed) is NaN, the one mark of a gap
    /// in the drawn data.
    pub fn drawn_f32(self, v: f64) -> f32 {
        let d = self.forward(v);
        if d.is_finite() {
            d.clamp(-f64::from(f32::MAX), f64::from(f32::MAX)) as f32
        } else {
            f32::NAN
        }
    }

    /// [`Self::forward`] for the f64 coordinates of curves, NaN where not finite
    /// (the curve breaks there, as [`Self::drawn_f32`]'s gaps).
    pub fn drawn(self, v: f64) -> f64 {
        let d = self.forward(v);
        if d.is_finite() { d } else { f64::NAN }
    }

    /// Ticks over the drawn `range`, about `target` of them: (drawn position,
    /// label in data units). Linear: the 1-2-5 ticks of [`nice_ticks`]. Signed log:
    /// 0 and ±10^m, every decade or every few decades (counted down from the
    /// largest) so that there are at most `target` + 1, the smallest decade at least
    /// 3 L (drawn ≥ 0.6 from zero, clear of the zero tick's label) and, thinned, at
    /// least half a stride from zero.
    pub fn ticks(self, range: (f64, f64), target: usize) -> Vec<(f64, String)> {
        let Scale::SymLog { linear } = self else {
            let ticks = nice_ticks(range, target);
            return ticks.iter().map(|&v| (v, format_tick(v, &ticks))).collect();
        };
        let (lo, hi) = (range.0.min(range.1), range.0.max(range.1));
        if !(lo.is_finite() && hi.is_finite() && linear > 0.0 && hi > lo) {
            return Vec::new();
        }
        let top = self.inverse(lo.abs().max(hi.abs())).abs();
        let first = (3.0 * linear).log10().ceil() as i32;
        let last = top.log10().floor() as i32;
        let decades: Vec<i32> = (first..=last.max(first - 1)).collect();
        // the decades each side that fall in range, thinned to a stride counted down
        // from the largest (so that the peak's decade is labelled); with a stride
        // above one, a decade drawn closer to zero than half a stride is left out too
        // (the smallest decades crowd zero: "0.1, 0, −0.1" within a few points on a
        // short strip)
        let in_range = |v: f64| {
            let d = self.forward(v);
            lo <= d && d <= hi
        };
        let kept = |stride: i32| {
            decades
                .iter()
                .copied()
                .filter(move |&m| {
                    (last - m) % stride == 0
                        && (stride == 1 || self.forward(10f64.powi(m)) >= 0.5 * stride as f64)
                })
                .collect::<Vec<i32>>()
        };
        let count = |stride: i32| {
            kept(stride)
                .iter()
                .map(|&m| {
                    let v = 10f64.powi(m);
                    usize::from(in_range(v)) + usize::from(in_range(-v))
                })
                .sum::<usize>()
                + usize::from(in_range(0.0))
        };
        let stride = (1..=8)
            .find(|&s| count(s) <= target.max(2) + 1)
            .unwrap_or(8);
        let kept = kept(stride);
        let mut out: Vec<(f64, String)> = Vec::new();
        for &m in kept.iter().rev() {
            let v = -(10f64.powi(m));
            if in_range(v) {
                out.push((self.forward(v), decade_label(-1.0, m)));
            }
        }
        if in_range(0.0) {
            out.push((0.0, "0".to_string()));
        }
        for &m in &kept {
            let v = 10f64.powi(m);
            if in_range(v) {
                out.push((self.forward(v), decade_label(1.0, m)));
            }
        }
        out
    }
}

/// ±10^m as a tick label: plain from 0.001 to 1000, "1e5" beyond.
fn decade_label(sign: f64, m: i32) -> String {
    let minus = if sign < 0.0 { "-" } else { "" };
    if (0..=3).contains(&m) {
        format!("{minus}{}", 10i64.pow(m as u32))
    } else if (-3..0).contains(&m) {
        format!("{minus}{:.*}", (-m) as usize, 10f64.powi(m))
    } else {
        format!("{minus}1e{m}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symlog_is_odd_monotone_and_inverted_by_its_inverse() {
        let s = Scale::SymLog { linear: 0.02 };
        let mut last = f64::NEG_INFINITY;
        for k in -400..=400 {
            let v = (k as f64 / 40.0).powi(3) * 1e3;
            let d = s.forward(v);
            assert!(d > last, "not increasing at {v}");
            last = d;
            assert_eq!(s.forward(-v), -d);
            // round trip to rounding of exp/ln over the range (|v| up to 1e6)
            assert!(
                (s.inverse(d) - v).abs() <= 1e-12 * (1.0 + v.abs()),
                "{v}: {}",
                s.inverse(d)
            );
        }
        // one drawn unit per decade far from zero, linear with slope 1/(L ln 10) at it
        let far = s.forward(2e5) - s.forward(2e4);
        assert!((far - 1.0).abs() < 1e-6, "{far}");
        let near = s.forward(1e-9) / 1e-9;
        assert!((near - 1.0 / (0.02 * std::f64::consts::LN_10)).abs() < 1e-6 * near);
    }

    #[test]
    fn symlog_ticks_are_signed_decades_labelled_in_data_units() {
        let s = Scale::SymLog { linear: 0.1 };
        // drawn range of −1e5 … 3: 0 and the decades 1 (≥ 3 L = 0.3) … 1e5
        let ticks = s.ticks((s.forward(-1e5), s.forward(3.0)), 8);
        let labels: Vec<&str> = ticks.iter().map(|(_, l)| l.as_str()).collect();
        assert_eq!(
            labels,
            ["-1e5", "-1e4", "-1000", "-100", "-10", "-1", "0", "1"]
        );
        for (d, l) in &ticks {
            let v: f64 = l.parse().unwrap();
            assert!((s.forward(v) - d).abs() < 1e-12, "{l} drawn at {d}");
        }
        // fewer wanted: every other decade, down from the largest
        let thin = s.ticks((s.forward(-1e5), s.forward(3.0)), 4);
        let labels: Vec<&str> = thin.iter().map(|(_, l)| l.as_str()).collect();
        assert_eq!(labels, ["-1e5", "-1000", "-10", "0"]);
        // fewer still: every third
        let sparse = s.ticks((s.forward(-1e5), s.forward(3.0)), 2);
        let labels: Vec<&str> = sparse.iter().map(|(_, l)| l.as_str()).collect();
        assert_eq!(labels, ["-1e5", "-100", "0"]);
        // small decades keep their decimals
        let s = Scale::SymLog { linear: 1e-4 };
        let labels: Vec<String> = s
            .ticks((0.0, s.forward(0.05)), 8)
            .into_iter()
            .map(|x| x.1)
            .collect();
        assert_eq!(labels, ["0", "0.001", "0.01"]);
    }

    #[test]
    fn a_band_that_underflows_leaves_the_scale_linear() {
        assert_eq!(
            Scale::symlog_below(2e5, 6),
            Scale::SymLog { linear: 2e5 * 1e-6 }
        );
        for peak in [0.0, 1e-320, f64::INFINITY, f64::NAN] {
            assert_eq!(Scale::symlog_below(peak, 6), Scale::Linear, "{peak}");
        }
    }

    #[test]
    fn drawn_values_saturate_instead_of_overflowing_f32() {
        assert_eq!(Scale::Linear.drawn_f32(1e39), f32::MAX);
        assert_eq!(Scale::Linear.drawn_f32(-1e300), -f32::MAX);
        assert_eq!(Scale::Linear.drawn_f32(0.5), 0.5);
        assert!(Scale::Linear.drawn_f32(f64::NAN).is_nan());
        assert!(Scale::Linear.drawn_f32(f64::INFINITY).is_nan());
        assert!(Scale::Linear.drawn(f64::NEG_INFINITY).is_nan());
        assert_eq!(Scale::Linear.drawn(-2.5), -2.5);
        let log = Scale::SymLog { linear: 1.0 };
        assert!((log.drawn_f32(1e39) - 39.0).abs() < 1e-5);
    }

    #[test]
    fn a_log_scale_says_so_in_its_label() {
        assert_eq!(Scale::Linear.labelled("f"), "f");
        assert_eq!(
            Scale::SymLog { linear: 1.0 }.labelled("f"),
            "f, signed log scale"
        );
    }

    #[test]
    fn linear_ticks_are_the_nice_ticks() {
        let t = Scale::Linear.ticks((-0.3, 1.2), 5);
        let want = nice_ticks((-0.3, 1.2), 5);
        assert_eq!(t.iter().map(|x| x.0).collect::<Vec<_>>(), want);
        assert_eq!(t[0].1, format_tick(want[0], &want));
    }
}
