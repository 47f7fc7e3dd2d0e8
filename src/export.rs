//! The JSON of `vtol export` (`../shared/spec/export.md`): every array on the time
//! grid, complex numbers as [re, im], and `null` wherever a value does not exist —
//! never NaN.

use crate::analysis::Solution;
use num_complex::Complex64 as C64;
use serde_json::{Map, Value, json};

fn num(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

fn opt(x: Option<f64>) -> Value {
    x.map(num).unwrap_or(Value::Null)
}

fn cpx(z: C64) -> Value {
    if z.re.is_finite() && z.im.is_finite() {
        json!([z.re, z.im])
    } else {
        Value::Null
    }
}

fn opt_cpx(z: Option<C64>) -> Value {
    z.map(cpx).unwrap_or(Value::Null)
}

/// The export document.
pub fn to_json(sol: &Solution) -> Value {
    let mut m = Map::new();
    m.insert("name".into(), json!(sol.name));
    m.insert(
        "dof".into(),
        json!(sol.dof.map(|d| d.number()).unwrap_or(0)),
    );
    m.insert(
        "output".into(),
        json!(sol.output.map(|o| o.name()).unwrap_or("")),
    );
    m.insert("order".into(), json!(sol.order));
    m.insert(
        "t".into(),
        Value::Array(sol.t.iter().map(|&x| num(x)).collect()),
    );
    m.insert(
        "velocity".into(),
        Value::Array(sol.velocity.iter().map(|&x| num(x)).collect()),
    );
    m.insert(
        "coefficients".into(),
        Value::Array(
            sol.coefficients
                .iter()
                .map(|c| match c {
                    Some(v) if v.iter().all(|x| x.is_finite()) => {
                        Value::Array(v.iter().map(|&x| num(x)).collect())
                    }
                    _ => Value::Null,
                })
                .collect(),
        ),
    );
    m.insert(
        "roots".into(),
        Value::Array(
            sol.roots
                .iter()
                .map(|r| match r {
                    Some(v) => Value::Array(v.iter().map(|&z| cpx(z)).collect()),
                    None => Value::Array(vec![Value::Null; sol.order]),
                })
                .collect(),
        ),
    );
    m.insert(
        "clocks".into(),
        Value::Array(
            sol.clocks
                .iter()
                .map(|r| Value::Array(r.iter().map(|&z| opt_cpx(z)).collect()))
                .collect(),
        ),
    );
    m.insert(
        "amplitudes".into(),
        Value::Array(
            sol.amplitudes
                .iter()
                .map(|r| Value::Array(r.iter().map(|&z| opt_cpx(z)).collect()))
                .collect(),
        ),
    );
    let resp = &sol.responses;
    let series = |v: &Vec<Option<f64>>| Value::Array(v.iter().map(|&x| opt(x)).collect());
    m.insert(
        "responses".into(),
        json!({
            "exact": series(&resp.exact),
            "frozen": series(&resp.frozen),
            "fast": series(&resp.fast),
            "composite": series(&resp.composite),
            "composite_gamma1": series(&resp.composite_gamma1),
            "bridged": series(&resp.bridged),
        }),
    );
    m.insert(
        "state".into(),
        json!({
            "u": series(&sol.state[0]),
            "w": series(&sol.state[1]),
            "theta": series(&sol.state[2]),
            "q": series(&sol.state[3]),
        }),
    );
    m.insert(
        "transition_points".into(),
        Value::Array(
            sol.transition_points
                .iter()
                .map(|p| {
                    json!({
                        "t": num(p.t),
                        "root": cpx(p.root),
                        "branches": [p.branches.0, p.branches.1],
                    })
                })
                .collect(),
        ),
    );
    m.insert(
        "singular_points".into(),
        Value::Array(sol.singular_points.iter().map(|p| num(p.t)).collect()),
    );
    m.insert(
        "singular_point_details".into(),
        Value::Array(
            sol.singular_points
                .iter()
                .map(|p| json!({"t": num(p.t), "branch": p.branch, "residue": num(p.residue)}))
                .collect(),
        ),
    );
    m.insert(
        "complex_turning_points".into(),
        Value::Array(
            sol.complex_turning_points
                .iter()
                .map(|p| {
                    json!({
                        "t": cpx(p.t),
                        "root": cpx(p.root),
                        "eta": num(p.eta),
                        "branches": [p.branches.0, p.branches.1],
                    })
                })
                .collect(),
        ),
    );
    m.insert(
        "bridge_windows".into(),
        Value::Array(
            sol.bridge_windows
                .iter()
                .map(|&(a, b)| json!([num(a), num(b)]))
                .collect(),
        ),
    );
    m.insert("bridged_fraction".into(), num(sol.bridged_fraction));
    m.insert("warnings".into(), json!(sol.warnings));
    Value::Object(m)
}
