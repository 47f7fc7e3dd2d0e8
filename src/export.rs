//! The JSON of `vtol export` (`../shared/spec/export.md`): every array on the time
//! grid, complex numbers as [re, im], and `null` wherever a value does not exist —
//! never NaN.
//!
//! [`Export`] serialises a [`Solution`] in place, streaming every array from the
//! solution's own vectors. Building a `serde_json::Value` tree first had cost ~80
//! bytes a number: 4.0 GB resident for a 10⁶-sample scenario (the most scenario.md
//! allows), whose solution itself takes 1.5 GB. The document's fields are declared
//! in alphabetical order, the order the `Value` tree's map wrote them in, so the
//! bytes are the same as before.

use crate::analysis::{Row, Solution};
use num_complex::Complex64 as C64;
use serde::{Serialize, Serializer};

/// A number, `null` if not finite.
struct Num(f64);

impl Serialize for Num {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.0.is_finite() {
            s.serialize_f64(self.0)
        } else {
            s.serialize_none()
        }
    }
}

/// A complex number as [re, im], `null` if either part is not finite.
struct Cpx(C64);

impl Serialize for Cpx {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let z = self.0;
        if z.re.is_finite() && z.im.is_finite() {
            [z.re, z.im].serialize(s)
        } else {
            s.serialize_none()
        }
    }
}

/// Numbers as an array.
struct Nums<'a>(&'a [f64]);

impl Serialize for Nums<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|&x| Num(x)))
    }
}

/// A response on the grid: `null` where it has no value.
struct Series<'a>(&'a [Option<f64>]);

impl Serialize for Series<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|x| x.map(Num)))
    }
}

/// The equation's coefficients per sample: a row, or `null` for the whole row where
/// the decoupling is singular (or any coefficient is not finite).
struct Coefficients<'a>(&'a [Option<Row<f64>>]);

impl Serialize for Coefficients<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|c| {
            c.as_ref()
                .filter(|v| v.iter().all(|x| x.is_finite()))
                .map(|v| Nums(v))
        }))
    }
}

/// The roots per sample, a row of `order` nulls where there are none.
struct RootRows<'a>(&'a [Option<Row<C64>>], usize);

impl Serialize for RootRows<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let nulls: Vec<Option<Cpx>> = (0..self.1).map(|_| None).collect();
        s.collect_seq(self.0.iter().map(|r| match r {
            Some(v) => RowOf::Values(v),
            None => RowOf::Nulls(&nulls),
        }))
    }
}

enum RowOf<'a> {
    Values(&'a Row<C64>),
    Nulls(&'a [Option<Cpx>]),
}

impl Serialize for RowOf<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            RowOf::Values(v) => s.collect_seq(v.iter().map(|&z| Cpx(z))),
            RowOf::Nulls(n) => n.serialize(s),
        }
    }
}

/// Per-sample rows of complex values that may each be missing (clocks, amplitudes).
struct ComplexRows<'a>(&'a [Row<Option<C64>>]);

impl Serialize for ComplexRows<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(OptionalRow))
    }
}

struct OptionalRow<'a>(&'a Row<Option<C64>>);

impl Serialize for OptionalRow<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|z| z.map(Cpx)))
    }
}

#[derive(Serialize)]
struct Responses<'a> {
    bridged: Series<'a>,
    composite: Series<'a>,
    composite_gamma1: Series<'a>,
    exact: Series<'a>,
    fast: Series<'a>,
    frozen: Series<'a>,
}

#[derive(Serialize)]
struct State<'a> {
    q: Series<'a>,
    theta: Series<'a>,
    u: Series<'a>,
    w: Series<'a>,
}

#[derive(Serialize)]
struct Transition {
    branches: [usize; 2],
    root: Cpx,
    t: Num,
}

#[derive(Serialize)]
struct SingularDetail {
    branch: usize,
    residue: Num,
    t: Num,
}

#[derive(Serialize)]
struct TurningPoint {
    branches: [usize; 2],
    eta: Num,
    root: Cpx,
    t: Cpx,
}

/// The export document of one solution; serialise it with `serde_json`.
pub struct Export<'a>(pub &'a Solution);

/// The document's fields, alphabetically (see the module doc).
#[derive(Serialize)]
struct Document<'a> {
    amplitudes: ComplexRows<'a>,
    bridge_windows: Vec<[Num; 2]>,
    bridged_fraction: Num,
    clocks: ComplexRows<'a>,
    coefficients: Coefficients<'a>,
    complex_turning_points: Vec<TurningPoint>,
    dof: u32,
    name: &'a str,
    order: usize,
    output: &'a str,
    responses: Responses<'a>,
    roots: RootRows<'a>,
    singular_point_details: Vec<SingularDetail>,
    singular_points: Vec<Num>,
    state: State<'a>,
    t: Nums<'a>,
    transition_points: Vec<Transition>,
    velocity: Nums<'a>,
    warnings: &'a [String],
}

impl Serialize for Export<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let sol = self.0;
        let r = &sol.responses;
        Document {
            amplitudes: ComplexRows(&sol.amplitudes),
            bridge_windows: sol
                .bridge_windows
                .iter()
                .map(|&(a, b)| [Num(a), Num(b)])
                .collect(),
            bridged_fraction: Num(sol.bridged_fraction),
            clocks: ComplexRows(&sol.clocks),
            coefficients: Coefficients(&sol.coefficients),
            complex_turning_points: sol
                .complex_turning_points
                .iter()
                .map(|p| TurningPoint {
                    branches: [p.branches.0, p.branches.1],
                    eta: Num(p.eta),
                    root: Cpx(p.root),
                    t: Cpx(p.t),
                })
                .collect(),
            dof: sol.dof.map(|d| d.number()).unwrap_or(0),
            name: &sol.name,
            order: sol.order,
            output: sol.output.map(|o| o.name()).unwrap_or(""),
            responses: Responses {
                bridged: Series(&r.bridged),
                composite: Series(&r.composite),
                composite_gamma1: Series(&r.composite_gamma1),
                exact: Series(&r.exact),
                fast: Series(&r.fast),
                frozen: Series(&r.frozen),
            },
            roots: RootRows(&sol.roots, sol.order),
            singular_point_details: sol
                .singular_points
                .iter()
                .map(|p| SingularDetail {
                    branch: p.branch,
                    residue: Num(p.residue),
                    t: Num(p.t),
                })
                .collect(),
            singular_points: sol.singular_points.iter().map(|p| Num(p.t)).collect(),
            state: State {
                q: Series(&sol.state[3]),
                theta: Series(&sol.state[2]),
                u: Series(&sol.state[0]),
                w: Series(&sol.state[1]),
            },
            t: Nums(&sol.t),
            transition_points: sol
                .transition_points
                .iter()
                .map(|p| Transition {
                    branches: [p.branches.0, p.branches.1],
                    root: Cpx(p.root),
                    t: Num(p.t),
                })
                .collect(),
            velocity: Nums(&sol.velocity),
            warnings: &sol.warnings,
        }
        .serialize(s)
    }
}

/// The export document as a `serde_json::Value` (tests and the explorer's "copy
/// JSON", where the solution is small; the command line streams [`Export`]).
pub fn to_json(sol: &Solution) -> serde_json::Value {
    // to_value fails only on a map key that is not a string; the document has none
    serde_json::to_value(Export(sol)).unwrap_or(serde_json::Value::Null)
}

/// Writes the export document to `w` (buffered by the caller), compact as before.
pub fn write(sol: &Solution, w: impl std::io::Write) -> serde_json::Result<()> {
    serde_json::to_writer(w, &Export(sol))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{SingularPoint, TransitionPoint};

    /// A small solution with a value missing or not finite in every kind of field.
    fn solution() -> Solution {
        let nan = f64::NAN;
        let z = |re, im| C64::new(re, im);
        let mut sol = Solution {
            name: "test".into(),
            order: 2,
            t: vec![0.0, 0.5, 1.0],
            velocity: vec![0.0, nan, 2.0],
            coefficients: vec![
                Some(Row::new([1.0, 2.0, 0.0, 0.0], 2)),
                None,
                Some(Row::new([1.0, f64::INFINITY, 0.0, 0.0], 2)),
            ],
            roots: vec![
                Some(Row::new(
                    [z(-1.0, 0.5), z(-1.0, -0.5), z(0.0, 0.0), z(0.0, 0.0)],
                    2,
                )),
                None,
                Some(Row::new(
                    [z(nan, 0.0), z(2.0, 0.0), z(0.0, 0.0), z(0.0, 0.0)],
                    2,
                )),
            ],
            bridged_fraction: nan,
            warnings: vec!["w".into()],
            ..Default::default()
        };
        let row = Row::new([Some(z(0.25, -1.0)), None, None, None], 2);
        sol.clocks = vec![row; 3];
        sol.amplitudes = vec![row; 3];
        sol.responses.exact = vec![Some(1.0), None, Some(nan)];
        sol.responses.composite = vec![Some(0.5); 3];
        sol.state[1] = vec![Some(-3.0), Some(f64::NEG_INFINITY), None];
        sol.transition_points = vec![TransitionPoint {
            t: 0.75,
            root: z(-2.0, 0.0),
            branches: (0, 1),
            real_to_complex: true,
        }];
        sol.singular_points = vec![SingularPoint {
            t: 0.5,
            branch: 1,
            residue: nan,
        }];
        sol.bridge_windows = vec![(0.25, nan)];
        sol
    }

    #[test]
    fn streamed_json_writes_null_for_every_missing_or_non_finite_value() {
        let mut bytes = Vec::new();
        write(&solution(), &mut bytes).expect("writes");
        let text = String::from_utf8(bytes).expect("utf-8");
        assert!(!text.contains("NaN") && !text.contains("inf"), "{text}");
        let v: serde_json::Value = serde_json::from_str(&text).expect("parses");
        assert_eq!(v["velocity"], serde_json::json!([0.0, null, 2.0]));
        assert_eq!(
            v["coefficients"],
            serde_json::json!([[1.0, 2.0], null, null])
        );
        assert_eq!(
            v["roots"],
            serde_json::json!([
                [[-1.0, 0.5], [-1.0, -0.5]],
                [null, null],
                [null, [2.0, 0.0]]
            ])
        );
        assert_eq!(v["clocks"][2], serde_json::json!([[0.25, -1.0], null]));
        assert_eq!(
            v["responses"]["exact"],
            serde_json::json!([1.0, null, null])
        );
        assert_eq!(v["state"]["w"], serde_json::json!([-3.0, null, null]));
        assert!(v["bridged_fraction"].is_null());
        assert_eq!(v["bridge_windows"], serde_json::json!([[0.25, null]]));
        assert_eq!(v["singular_points"], serde_json::json!([0.5]));
        assert!(v["singular_point_details"][0]["residue"].is_null());
        assert_eq!(
            v["transition_points"][0]["branches"],
            serde_json::json!([0, 1])
        );
        // the explorer's Value (to_json) is the same document, byte for byte
        assert_eq!(serde_json::to_string(&to_json(&solution())).unwrap(), text);
    }
}
