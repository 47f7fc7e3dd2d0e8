use super::*;
use crate::analysis::Row;
use crate::analysis::solve;
use crate::render::{LineColor, PanelContent, Scale};
use crate::scenario::Scenario;
use num_complex::Complex64 as C64;

fn sol(name: &str) -> Solution {
    let p = format!(
        "{}/assets/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    solve(&Scenario::from_file(std::path::Path::new(&p)).unwrap()).unwrap()
}

/// The first mode that is a conjugate pair at time.start (the surface's default
/// before it showed the dominant mode).
fn first_pair(s: &Solution) -> Option<usize> {
    modes(s)
        .into_iter()
        .find(|m| m.oscillatory)
        .map(|m| m.branch)
}

/// An unseen scenario given as TOML text, solved.
fn sol_text(text: &str) -> Solution {
    solve(&Scenario::from_toml_str(text, "unseen.toml").unwrap()).unwrap()
}

#[test]
fn locus_has_one_time_coloured_branch_per_root_and_marks_events() {
    let s = sol("table1-3dof-u-mw1");
    let p = locus_plot(&s, &ViewOptions::default());
    let branches: Vec<_> = p
        .lines
        .iter()
        .filter(|l| matches!(l.color, LineColor::Mapped { .. }))
        .collect();
    assert_eq!(branches.len(), 4);
    assert!(branches.iter().all(|l| l.arrows));
    // the pole branch breaks at the singular point
    assert!(
        branches
            .iter()
            .any(|l| l.points.iter().any(|p| p[0].is_nan()))
    );
    let legend = p.legend_entries();
    for want in [
        "transition point (double root)",
        "root branch (colour: time)",
    ] {
        assert!(
            legend.iter().any(|e| e.label == want),
            "legend lacks {want}"
        );
    }
    // ranges include the stability boundary
    let (x0, x1) = p.x_axis.range.unwrap();
    assert!(x0 < 0.0 && x1 > 0.0);
}

/// η is printed on the turning points the bridge integrates across, and only there:
/// a weak one (η raised above the bridge's limit here) keeps its markers, unlabelled.
#[test]
fn locus_labels_the_strong_turning_points_only() {
    let mut s = sol("table1-3dof-u-mw1");
    let limit = crate::analysis::bridge::ETA_BRIDGE;
    assert!(s.complex_turning_points.iter().all(|c| c.eta <= limit));
    let labels = |s: &Solution| {
        let p = locus_plot(s, &ViewOptions::default());
        let tp: Vec<_> = p
            .markers
            .iter()
            .filter(|m| m.shape == crate::render::MarkerShape::Triangle)
            .map(|m| m.label.is_some())
            .collect();
        (tp.len(), tp.iter().filter(|&&l| l).count())
    };
    let n = s.complex_turning_points.len();
    assert_eq!(labels(&s), (2 * n, n));
    s.complex_turning_points[0].eta = 2.0 * limit;
    assert_eq!(labels(&s), (2 * n, n - 1));
}

#[test]
fn response_view_has_a_legend_entry_for_every_curve_and_exact_range() {
    let s = sol("table1-2dof-u");
    let panels = response_panels(&s, &ViewOptions::default(), [0.0, 0.0, 1.0, 1.0], true);
    assert_eq!(panels.len(), 5);
    let PanelContent::Plot2D(p) = &panels[0].content else {
        panic!()
    };
    let legend = p.legend_entries();
    assert_eq!(p.lines.len(), 6, "five responses and bridged");
    for l in &p.lines {
        let label = l.label.as_ref().unwrap();
        assert!(legend.iter().any(|e| &e.label == label));
    }
    // the vertical range comes from the exact response, not the frozen blow-up: its
    // least and greatest values (and zero), with 0.3 of its peak either side
    let (lo, hi) = p.y_axis.range.unwrap();
    let exact: Vec<f64> = s.responses.exact.iter().flatten().copied().collect();
    let m = exact.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let least = exact.iter().fold(0.0f64, |a, &b| a.min(b));
    let most = exact.iter().fold(0.0f64, |a, &b| a.max(b));
    assert!(least < -0.1 * m, "the 2-DOF u response swings both ways");
    assert!(
        (hi - (most + 0.3 * m)).abs() < 1e-12,
        "{hi} vs {most} + 0.3 × {m}"
    );
    assert!(
        (lo - (least - 0.3 * m)).abs() < 1e-12,
        "{lo} vs {least} − 0.3 × {m}"
    );
}

/// Past a singular point the γ = 1 sum is ≈ 0 by export.md's convention (see
/// `gamma1_vanishes_past_singular`): the legend says so where it is, and only there.
/// The 3-DOF u case's sum is zero to rounding from t_s = 11.43 s to t_c = 16.36 s
/// and below 1e-4 of the response after it; the 2-DOF u and the M_w row (ii) cases
/// have no singular point.
#[test]
fn the_gamma1_legend_says_where_the_sum_vanishes_past_a_singular_point() {
    use crate::render::layout::compact_label;
    for (name, vanishes) in [
        ("table1-3dof-u-mw1", true),
        ("table1-3dof-u-mw1-caption20", true),
        ("table1-2dof-u", false),
        ("table1-3dof-u-mw2", false),
    ] {
        let s = sol(name);
        assert_eq!(
            super::response::gamma1_vanishes_past_singular(&s),
            vanishes,
            "{name}"
        );
        let panels = response_panels(&s, &ViewOptions::default(), [0.0, 0.0, 1.0, 1.0], false);
        let PanelContent::Plot2D(p) = &panels[0].content else {
            panic!()
        };
        let label = p
            .lines
            .iter()
            .filter_map(|l| l.label.as_deref())
            .find(|l| l.starts_with("composite, γ = 1"))
            .expect("a γ = 1 line");
        assert_eq!(label.contains("≈ 0 past t_s"), vanishes, "{name}: {label}");
        assert_eq!(compact_label(label), "composite, γ = 1", "{name}: {label}");
    }
    // the same sum with every value after t_s sizeable is not ≈ 0
    let mut s = sol("table1-3dof-u-mw1");
    let ts = s.singular_points[0].t;
    for (t, y) in s.t.iter().zip(&mut s.responses.composite_gamma1) {
        if *t > ts {
            *y = y.map(|_| 1.0);
        }
    }
    assert!(!super::response::gamma1_vanishes_past_singular(&s));
}

#[test]
fn surface_trajectory_height_is_the_mode_contribution() {
    let s = sol("table1-2dof-u");
    let surf = mode_surface(&s, &ViewOptions::default());
    let mode = first_pair(&s).unwrap();
    let c = s.c_composite[mode];
    let traj = &surf.lines_3d[0].points;
    for j in [0, 500, 1500] {
        let want = 2.0 * (c * s.amplitudes[j][mode].unwrap() * s.clocks[j][mode].unwrap().exp()).re;
        assert!((traj[j][2] - want).abs() < 1e-9 * want.abs().max(1.0));
    }
    assert_eq!(surf.heights.len(), surf.nx * surf.ny);
}

/// A real mode's height along its trajectory is its contribution Re(c A e^τ) also
/// where its clock is complex: past the singular point of Table 1's 3-DOF u case
/// the pole branch's clock carries −iπρ (export.md), and the height had dropped
/// that phase (Re(c A) e^{Re τ}: the sign of the contribution flipped there).
#[test]
fn a_real_mode_height_keeps_the_phase_of_its_clock() {
    let s = sol("table1-3dof-u-mw1");
    let k0 = s.roots[0].unwrap();
    let mut phased = 0;
    for mode in (0..s.order).filter(|&i| k0[i].im == 0.0) {
        let opts = ViewOptions {
            surface_mode: Some(mode),
            ..Default::default()
        };
        let surf = mode_surface(&s, &opts);
        let c = s.c_composite[mode];
        for (j, p) in surf.lines_3d[0].points.iter().enumerate() {
            let (Some(a), Some(tau)) = (s.amplitudes[j][mode], s.clocks[j][mode]) else {
                continue;
            };
            let want = (c * a * tau.exp()).re;
            let got = surf.z_axis.scale.inverse(p[2]);
            assert!(
                (got - want).abs() <= 1e-9 * want.abs().max(1e-12),
                "mode {mode} at t = {}: {got} against {want}",
                s.t[j],
            );
            phased += usize::from(tau.im.abs() > 1.0);
        }
    }
    assert!(
        phased > 100,
        "no real branch with a phase: {phased} samples"
    );
}

/// An unseen 2-DOF θ case whose pitch diverges (k = 0.415 at start, θ to −8e4 rad
/// over the window): its views span orders of magnitude.
const DIVERGING: &str = r#"
name = "2-DOF θ, pitch divergence"
dof = 2
output = "theta"
[time]
start = 0.0
end = 33.636
samples = 2001
[velocity]
law = "hyperbolic"
v0 = 12.198
v1 = 138.023
t_half = 19.851
[derivatives]
X_u = { num = [-0.1277, -0.00044] }
M_q = { num = [-0.6409, -0.00429] }
M_u = { num = [-0.0033, -0.000167] }
[initial]
state = { u = 1.0, w = 0.0, theta = 0.0, q = 0.0 }
"#;

/// A real mode that grows while its amplitude decays spans orders of magnitude over
/// its surface (Re(E(τ₀)) e^{τ₁} over the whole τ₁ range at every τ₀): drawn on a
/// signed log scale, labelled so, with the trajectory on the same scale, and no
/// longer flat (on a linear one ¾ of it was within 1 % of zero and the trajectory
/// lay on that sheet until its last seconds). An unseen 2-DOF θ case whose pitch
/// diverges (θ to −8e4 rad). Table 1's 2-DOF w case, a mode decaying through e^{−30},
/// is drawn so too; the oscillatory modes of the paper's other cases stay linear
/// (3-DOF u (ii)'s, flat on 0.68 of its surface, below [`surface::FLAT_SHARE_OSCILLATORY`]).
#[test]
fn a_real_mode_spanning_decades_is_drawn_on_a_signed_log_scale() {
    let diverging = sol_text(DIVERGING);
    for (name, s) in [
        ("diverging", diverging),
        ("table1-2dof-w", sol("table1-2dof-w")),
    ] {
        let surf = mode_surface(&s, &ViewOptions::default());
        let scale = surf.z_axis.scale;
        assert!(matches!(scale, Scale::SymLog { .. }), "{name}: {scale:?}");
        assert!(
            surf.z_axis.label.contains("signed log"),
            "{name}: {}",
            surf.z_axis.label
        );
        let mode = surface::dominant_mode(&s).unwrap();
        let c = s.c_composite[mode];
        let mut checked = 0;
        for (j, p) in surf.lines_3d[0].points.iter().enumerate().step_by(40) {
            let (Some(a), Some(tau)) = (s.amplitudes[j][mode], s.clocks[j][mode]) else {
                continue;
            };
            let want = (c * a * tau.exp()).re;
            assert!(
                (scale.inverse(p[2]) - want).abs() <= 1e-9 * want.abs().max(1e-300),
                "{name} at t = {}: {} against {want}",
                s.t[j],
                scale.inverse(p[2])
            );
            checked += 1;
        }
        assert!(checked > 40, "{name}: {checked}");
        // drawn, far less of the surface lies on its flat floor than on a linear
        // scale (what is left flat is below the LOG_DECADES shown: 2-DOF w's mode
        // decays through 13 decades)
        let flat_share = |h: &[f64]| {
            let peak = h.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            h.iter().filter(|x| x.abs() < 1e-2 * peak).count() as f64 / h.len() as f64
        };
        let drawn: Vec<f64> = surf.heights.iter().map(|&x| f64::from(x)).collect();
        let linear: Vec<f64> = drawn.iter().map(|&d| scale.inverse(d)).collect();
        let (was, is) = (flat_share(&linear), flat_share(&drawn));
        assert!(
            was > surface::FLAT_SHARE && is < 0.5 && is < was - 0.3,
            "{name}: flat {was} → {is}"
        );
    }
    for name in [
        "table1-2dof-u",
        "table1-2dof-theta",
        "table1-3dof-u-mw1",
        "table1-3dof-u-mw2",
    ] {
        let surf = mode_surface(&sol(name), &ViewOptions::default());
        assert_eq!(surf.z_axis.scale, Scale::Linear, "{name}");
        assert_eq!(surf.z_axis.label, "mode contribution", "{name}");
    }
}

/// An unseen 2-DOF u case unstable at cruise: its pair splits at t = 14.35 s into
/// two real roots, one growing to 0.45/s, and u grows to 3e5 (tick labels from
/// 3.0e5 down to 200 across the response view's strips).
const SPLITS_AND_GROWS: &str = r#"
name = "2-DOF u, a pair that splits and grows"
dof = 2
output = "u"
[time]
start = 0.9972659627946215
end = 52.546
samples = 2001
[velocity]
law = "linear"
v0 = 4.717
accel = 4.044
[derivatives]
X_u = { num = [-0.2737, -0.00194] }
M_q = { num = [-0.2060, -0.00567] }
M_u = { num = [0.0129, -0.000199] }
[initial]
state = { u = 1.0, w = 0.0, theta = 0.0, q = 0.0 }
"#;

/// An oscillatory mode is drawn on a signed log scale only where its surface is
/// flatter still ([`surface::FLAT_SHARE_OSCILLATORY`]): an unseen 2-DOF u case whose
/// pair splits at t = 14.35 s into two real roots, one growing to 0.45/s and the
/// response to 3e5, had a linear surface flat but for a wall at its end. Along the
/// trajectory the height read back through the scale is the pair's contribution,
/// 2 Re(c A e^τ) while conjugate and the two branches' terms added after the split.
/// Table 1's 3-DOF u (ii) case, a decaying oscillation flat on 0.68 of its surface,
/// stays linear (the test above).
#[test]
fn an_oscillatory_mode_growing_through_decades_is_drawn_on_a_signed_log_scale() {
    let s = sol_text(SPLITS_AND_GROWS);
    let surf = mode_surface(&s, &ViewOptions::default());
    let scale = surf.z_axis.scale;
    assert!(matches!(scale, Scale::SymLog { .. }), "{scale:?}");
    assert!(surf.z_axis.label.contains("signed log"));
    let mode = surface::dominant_mode(&s).unwrap();
    let k0 = s.roots[0].unwrap();
    assert!(k0[mode].im != 0.0, "the mode shown is the pair");
    let m = (0..s.order).find(|&i| k0[i] == k0[mode].conj()).unwrap();
    let term = |j: usize, i: usize| -> Option<C64> {
        Some(s.c_composite[i] * s.amplitudes[j][i]? * s.clocks[j][i]?.exp())
    };
    let (mut paired, mut split) = (0, 0);
    for (j, p) in surf.lines_3d[0].points.iter().enumerate().step_by(20) {
        let (Some(a), Some(b)) = (term(j, mode), term(j, m)) else {
            continue;
        };
        let conj = s.amplitudes[j][m] == s.amplitudes[j][mode].map(|z| z.conj())
            && s.clocks[j][m] == s.clocks[j][mode].map(|z| z.conj());
        let want = if conj { 2.0 * a.re } else { a.re + b.re };
        let got = scale.inverse(p[2]);
        assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1e-12),
            "t = {}: {got} against {want}",
            s.t[j]
        );
        if conj {
            paired += 1;
        } else {
            split += 1;
        }
    }
    assert!(
        paired > 10 && split > 10,
        "{paired} conjugate, {split} split samples"
    );
}

/// Where a pair that was conjugate at time.start is no longer (a transition point
/// splits it into two real roots), the height along the trajectory is the sum of
/// both branches' terms, not twice one of them. Table 1's 3-DOF u pair is made to
/// split at the middle sample by moving its second branch's clock.
#[test]
fn a_split_pair_height_is_the_sum_of_both_branches() {
    let mut s = sol("table1-3dof-u-mw1");
    let mode = first_pair(&s).unwrap();
    let k0 = s.roots[0].unwrap();
    let m = (0..s.order).find(|&i| k0[i] == k0[mode].conj()).unwrap();
    let half = s.t.len() / 2;
    for j in half..s.t.len() {
        let row = &s.clocks[j];
        let mut v = [None; 4];
        v[..row.len()].copy_from_slice(row);
        v[m] = v[m].map(|z| z + 0.1);
        s.clocks[j] = Row::new(v, row.len());
    }
    let surf = mode_surface(&s, &ViewOptions::default());
    let term = |j: usize, i: usize| -> Option<f64> {
        Some((s.c_composite[i] * s.amplitudes[j][i]? * s.clocks[j][i]?.exp()).re)
    };
    let mut checked = 0;
    for (j, p) in surf.lines_3d[0].points.iter().enumerate().step_by(50) {
        let (Some(a), Some(b)) = (term(j, mode), term(j, m)) else {
            continue;
        };
        let want = if j < half { 2.0 * a } else { a + b };
        assert!(
            (p[2] - want).abs() <= 1e-9 * want.abs().max(1e-9),
            "t = {}: {} against {want}",
            s.t[j],
            p[2]
        );
        checked += usize::from(j >= half && (a - b).abs() > 1e-6 * a.abs());
    }
    assert!(checked > 5, "{checked} split samples checked");
}

/// The surface shows by default the mode that carries most of the response. On
/// Table 1's 3-DOF u case that is the oscillatory pair; with its c_i made 10⁴
/// times smaller it is the larger real mode, which the first oscillatory mode (the
/// default before) is not.
#[test]
fn the_surface_shows_the_mode_that_carries_the_response() {
    let mut s = sol("table1-3dof-u-mw1");
    let pair = first_pair(&s).unwrap();
    assert_eq!(dominant_mode(&s), Some(pair));
    let before = modes(&s);
    assert_eq!(before.len(), 3, "the pair counts once: {before:?}");
    s.c_composite[pair] *= 1e-4;
    s.c_composite[pair + 1] *= 1e-4;
    let after = modes(&s);
    let largest_real = after
        .iter()
        .filter(|m| !m.oscillatory)
        .max_by(|a, b| a.share.total_cmp(&b.share))
        .unwrap();
    assert_eq!(dominant_mode(&s), Some(largest_real.branch));
    assert_ne!(dominant_mode(&s), first_pair(&s));
    let surf = mode_surface(&s, &ViewOptions::default());
    assert!(surf.title.contains("real mode"), "{}", surf.title);
    // the share is the mean envelope: the pair's dropped by the factor exactly
    let (b, a) = (before[1].share, after[1].share);
    assert!((a / b - 1e-4).abs() < 1e-12, "{a} / {b}");
}

/// The share the mode menu shows, against a closed form: with constant derivatives
/// the composite is the exact solution Σ dᵢ e^{kᵢ (t − t₀)}, its dᵢ from the
/// Vandermonde system of the initial values (solved here, not through the clocks
/// and amplitudes), so a mode's share is the mean of |w dᵢ e^{kᵢ (t − t₀)}|.
#[test]
fn a_mode_share_is_its_mean_envelope_at_constant_speed() {
    let s = sol_text(
        r#"
name = "2-DOF u, constant derivatives"
dof = 2
output = "u"
[time]
start = 0.0
end = 30.0
samples = 601
[velocity]
law = "linear"
v0 = 20.0
accel = 2.0
[derivatives]
X_u = { num = [-0.1] }
M_q = { num = [-0.5] }
M_u = { num = [0.01] }
[initial]
output = [0.0, 1.0, 0.0]
"#,
    );
    let k = s.roots[0].unwrap();
    let n = s.order;
    let v = nalgebra::DMatrix::<C64>::from_fn(n, n, |r, c| k[c].powi(r as i32));
    let y0 = nalgebra::DVector::<C64>::from_vec(vec![0.0.into(), 1.0.into(), 0.0.into()]);
    let d = v.lu().solve(&y0).unwrap();
    let found = modes(&s);
    assert_eq!(found.len(), 2, "{found:?}");
    for m in found {
        let i = m.branch;
        let w = if m.oscillatory { 2.0 } else { 1.0 };
        let want =
            s.t.iter()
                .map(|&t| (w * d[i] * (k[i] * t).exp()).norm())
                .sum::<f64>()
                / s.t.len() as f64;
        assert!(
            (m.share - want).abs() <= 1e-9 * want,
            "mode {i}: {} against {want}",
            m.share
        );
    }
}

/// Next to a singular point a pole branch's amplitude grows without bound; capped
/// at [`surface::SHARE_CAP`] × max |exact| a sample there cannot make a small mode
/// the largest.
#[test]
fn a_pole_does_not_make_a_mode_dominant() {
    let mut s = sol("table1-3dof-u-mw1");
    let pair = dominant_mode(&s).unwrap();
    let small = modes(&s)
        .into_iter()
        .filter(|m| !m.oscillatory)
        .min_by(|a, b| a.share.total_cmp(&b.share))
        .unwrap()
        .branch;
    let j = s.t.len() / 2;
    let with = |r: &Row<Option<C64>>, z: C64| {
        let mut v = [None; 4];
        v[..r.len()].copy_from_slice(r);
        v[small] = Some(z);
        Row::new(v, r.len())
    };
    s.amplitudes[j] = with(&s.amplitudes[j], C64::new(1e300, 0.0));
    s.clocks[j] = with(&s.clocks[j], C64::new(0.0, 0.0));
    assert_eq!(dominant_mode(&s), Some(pair));
    let m = modes(&s).into_iter().find(|m| m.branch == small).unwrap();
    let peak = crate::analysis::max_abs(&s.responses.exact);
    assert!(m.share <= surface::SHARE_CAP * peak, "{m:?}");
}

#[test]
fn impulse_map_is_empty_before_the_impulse() {
    let s = sol("table1-2dof-u");
    let p = impulse_plot(
        &s,
        &ViewOptions {
            impulse_grid: 40,
            ..Default::default()
        },
    );
    let h = p.heatmap.unwrap();
    assert!(h.values[h.nx - 1].is_nan(), "t < t_i has no response");
    assert!(h.values[(h.ny - 1) * h.nx].is_finite());
}

/// A map mostly white on a linear colour scale is coloured on a signed log scale,
/// its colour bar ticked in ỹ and labelled so: the diverging 2-DOF θ case (ỹ to 2e6
/// from early impulses) and Table 1's 2-DOF w case (an impulse decaying through
/// e^{−30}). Each cell is ỹ through the scale (f32 cells: 1e-5 relative); the
/// paper's oscillatory cases keep a linear scale.
#[test]
fn a_map_spanning_decades_is_coloured_on_a_signed_log_scale() {
    let opts = ViewOptions {
        impulse_grid: 60,
        ..Default::default()
    };
    for (name, s) in [
        ("diverging", sol_text(DIVERGING)),
        ("table1-2dof-w", sol("table1-2dof-w")),
    ] {
        let p = impulse_plot(&s, &opts);
        let cb = p.colorbar.as_ref().unwrap();
        let scale = cb.scale;
        assert!(matches!(scale, Scale::SymLog { .. }), "{name}: {scale:?}");
        assert!(cb.label.contains("signed log"), "{name}: {}", cb.label);
        let h = p.heatmap.as_ref().unwrap();
        assert_eq!(h.value_range, Some(cb.range), "{name}");
        let (g, len) = (h.nx, s.t.len());
        let idx = |a: usize| ((a as f64 / (g - 1) as f64) * (len - 1) as f64).round() as usize;
        let mut peak = 0.0f64;
        let mut checked = 0;
        for a in (0..g).step_by(7) {
            let c = s.impulse_coefficients(idx(a)).unwrap();
            for b in (a..g).step_by(5) {
                let want = s.impulse_eval(&c, idx(a), idx(b)).unwrap();
                let got = scale.inverse(f64::from(h.values[b * g + a]));
                assert!(
                    (got - want).abs() <= 1e-5 * want.abs() + 1e-300,
                    "{name}, t_i = {}, t = {}: {got} against {want}",
                    s.t[idx(a)],
                    s.t[idx(b)]
                );
                peak = peak.max(want.abs());
                checked += 1;
            }
        }
        assert!(checked > 30, "{name}: {checked}");
        // the bar reaches the map's largest |ỹ|, not the linear scale's percentile
        assert!(scale.inverse(cb.range.1) >= peak * (1.0 - 1e-6), "{name}");
        assert!(cb.range.0 == -cb.range.1, "{name}");
    }
    for name in [
        "table1-2dof-u",
        "table1-3dof-u-mw1",
        "table1-3dof-theta-mw1",
    ] {
        let p = impulse_plot(&sol(name), &opts);
        let cb = p.colorbar.unwrap();
        assert_eq!(cb.scale, Scale::Linear, "{name}");
        assert!(!cb.label.contains("log"), "{name}");
    }
}

#[test]
fn every_view_builds_for_every_shipped_scenario() {
    for name in [
        "table1-2dof-u",
        "table1-2dof-theta",
        "table1-2dof-w",
        "table1-3dof-u-mw1",
        "table1-3dof-u-mw2",
        "table1-3dof-theta-mw1",
        "table1-3dof-u-mw1-caption20",
    ] {
        let s = sol(name);
        for v in View::ALL {
            let f = figure(&s, v, &ViewOptions::default());
            assert!(!f.panels.is_empty(), "{name} {v:?}");
        }
    }
}

/// From a singular start (Table 1's 3-DOF u case from t = 0) the composite has no
/// clocks or amplitudes: the surface and the impulse response say they are empty
/// instead of showing a bare box; a case with a composite gets no such note.
#[test]
fn views_without_a_composite_say_they_are_empty() {
    let mut s = {
        let p = format!(
            "{}/assets/scenarios/table1-3dof-u-mw1.toml",
            env!("CARGO_MANIFEST_DIR")
        );
        Scenario::from_file(std::path::Path::new(&p)).unwrap()
    };
    s.time.start = 0.0;
    s.initial = crate::scenario::InitialCondition::State([1.0, 0.0, 0.0, 0.0]);
    let empty = solve(&s).unwrap();
    let full = sol("table1-3dof-u-mw1");
    let opts = ViewOptions::default();
    let note =
        |p: &crate::render::Plot2D| p.annotations.iter().any(|a| a.text.starts_with("empty"));
    assert!(mode_surface(&empty, &opts).title.contains("empty"));
    assert!(!mode_surface(&empty, &opts).colorbar && mode_surface(&full, &opts).colorbar);
    assert!(note(&impulse_plot(&empty, &opts)));
    assert!(!mode_surface(&full, &opts).title.contains("empty"));
    assert!(!note(&impulse_plot(&full, &opts)));
    // its bridged response starts from the state and continues past its window (it
    // had been null there, 47 %, which the legend said): drawn whole, no null note
    let panels = response_panels(&empty, &opts, [0.0, 0.0, 1.0, 1.0], false);
    let PanelContent::Plot2D(p) = &panels[0].content else {
        panic!("a plot");
    };
    let labels: Vec<String> = p.legend_entries().into_iter().map(|e| e.label).collect();
    assert!(
        labels
            .iter()
            .any(|l| l.starts_with("bridged") && !l.contains("null")),
        "{labels:?}"
    );
    // a grid of 2 samples (an unseen sweep's) says it is too short for the map
    let mut short = s.clone();
    short.time.start = 1.0;
    short.time.samples = 2;
    let two = solve(&short).unwrap();
    let plot = impulse_plot(&two, &opts);
    assert!(
        plot.annotations
            .iter()
            .any(|a| a.text.starts_with("2 samples: too few")),
        "{:?}",
        plot.annotations
    );
}

/// An output with no equation anywhere (3-DOF u with M_w and Z_u zero, from the
/// state): the locus says it has no roots and why to look at the warnings, and the
/// response legend says which approximations are null throughout — the exact
/// response alone is drawn. The paper's case gets neither note.
#[test]
fn views_of_an_output_with_no_equation_say_what_is_missing() {
    let p = format!(
        "{}/assets/scenarios/table1-3dof-u-mw1.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut s = Scenario::from_file(std::path::Path::new(&p)).unwrap();
    for d in [crate::model::Derivative::Mw, crate::model::Derivative::Zu] {
        s.model
            .derivatives
            .set(d, crate::model::Rational::constant(0.0));
    }
    s.initial = crate::scenario::InitialCondition::State([1.0, 0.0, 0.0, 0.0]);
    let blind = solve(&s).unwrap();
    let full = sol("table1-3dof-u-mw1");
    let opts = ViewOptions::default();
    assert!(
        locus_plot(&blind, &opts)
            .title
            .contains("none, no equation")
    );
    assert!(!locus_plot(&full, &opts).title.contains("none"));
    let labels = |sol: &Solution| -> Vec<String> {
        let panels = response_panels(sol, &opts, [0.0, 0.0, 1.0, 1.0], false);
        let PanelContent::Plot2D(p) = &panels[0].content else {
            panic!("a plot");
        };
        p.legend_entries().into_iter().map(|e| e.label).collect()
    };
    let nulls = |l: &[String]| l.iter().filter(|x| x.contains("null throughout")).count();
    let blind_labels = labels(&blind);
    // frozen, fast, composite, γ = 1 and bridged
    assert_eq!(nulls(&blind_labels), 5, "{blind_labels:?}");
    assert_eq!(nulls(&labels(&full)), 0);
}

/// The data points of panel `k` of `fig` (lines and markers) under its legend box.
fn legend_covered(
    fig: &crate::render::Figure,
    k: usize,
    lay: &crate::render::layout::PlotLayout,
) -> usize {
    let PanelContent::Plot2D(p) = &fig.panels[k].content else {
        panic!("panel {k} is not a 2D plot")
    };
    let Some([x0, y0, x1, y1]) = lay.legend_rect.map(|r| r.map(f64::from)) else {
        return 0;
    };
    let [px0, py0, px1, py1] = lay.transform.rect.map(f64::from);
    let points = p.lines.iter().flat_map(|l| l.points.iter().copied());
    points
        .chain(p.markers.iter().map(|m| m.pos))
        .filter(|q| q[0].is_finite() && q[1].is_finite())
        .map(|q| lay.transform.to_screen(q))
        .filter(|s| s[0] >= px0 && s[0] <= px1 && s[1] >= py0 && s[1] <= py1)
        .filter(|s| s[0] >= x0 && s[0] <= x1 && s[1] >= y0 && s[1] <= y1)
        .count()
}

/// The response (with its error strip) and the locus of a shipped case as the
/// explorer lays them out in a cell of its own, without figure titles.
fn explorer_cells(name: &str) -> (crate::render::Figure, crate::render::Figure) {
    use crate::render::Figure;
    let s = sol(name);
    let opts = ViewOptions::default();
    let response = Figure {
        panels: response_panels(&s, &opts, [0.0, 0.0, 1.0, 1.0], false),
        title: None,
    };
    let locus = Figure {
        title: None,
        ..figure(&s, View::Locus, &opts)
    };
    (response, locus)
}

/// Below the sizes the explorer's default layout gives (its four views at 1100 × 700
/// points: cells of about 310 × 235), a legend may have to go over the data; the
/// explorer then fades it while the pointer is on it ([`PlotLayout::legend_over_plot`]
/// says when). Every legend that covers data must be one that fades, and one beside
/// the plot must not.
///
/// [`PlotLayout::legend_over_plot`]: crate::render::layout::PlotLayout::legend_over_plot
#[test]
fn a_legend_that_covers_data_is_one_that_fades_under_the_pointer() {
    use crate::render::FigureView;
    use crate::render::figure::panel_layout;
    let mut covering = 0;
    for name in ["table1-3dof-u-mw1", "table1-2dof-u"] {
        let (response, locus) = explorer_cells(name);
        for (w, h) in [
            (240.0, 180.0),
            (310.0, 235.0),
            (450.0, 300.0),
            (1000.0, 600.0),
        ] {
            let rect = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(w, h));
            let view = FigureView::default();
            for fig in [&response, &locus] {
                let lay = panel_layout(rect, fig, 0, &view).expect("a 2D plot");
                let lr = lay.legend_rect.expect("a legend");
                let p = lay.transform.rect;
                let beside = lr[0] >= p[2] || lr[3] <= p[1];
                assert_eq!(lay.legend_over_plot(), !beside, "{name} at {w}×{h}");
                if legend_covered(fig, 0, &lay) > 0 {
                    covering += 1;
                    assert!(
                        lay.legend_over_plot(),
                        "{name} at {w}×{h}: legend {lr:?} covers data but would not fade"
                    );
                }
            }
        }
    }
    // (the small cells do make legends cover data: the check above ran)
    assert!(covering > 0);
}

/// The explorer's panels are a quarter of its window (about 450 × 300 points at the
/// default 1400 × 900): there the response's legend went over its data, the locus's
/// over the roots near the origin, and the error strip's time axis must still line
/// up with the response's.
#[test]
fn small_panels_keep_their_legends_off_the_data_and_the_strips_aligned() {
    use crate::render::FigureView;
    use crate::render::figure::panel_layout;
    use crate::render::layout::metrics;
    let covered = legend_covered;
    for name in [
        "table1-3dof-u-mw1",
        "table1-3dof-theta-mw1",
        "table1-2dof-u",
    ] {
        let (response, locus) = explorer_cells(name);
        // (450 × 200: a cell of the explorer with all seven views on)
        for (w, h) in [
            (450.0, 200.0),
            (450.0, 300.0),
            (560.0, 330.0),
            (700.0, 420.0),
            (1000.0, 600.0),
        ] {
            let rect = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(w, h));
            let view = FigureView::default();
            let out = panel_layout(rect, &response, 0, &view).expect("response plot");
            let err = panel_layout(rect, &response, 1, &view).expect("error strip");
            let lr = out.legend_rect.expect("a legend");
            assert_eq!(
                covered(&response, 0, &out),
                0,
                "{name} at {w}×{h}: the response legend {lr:?} covers its data"
            );
            assert!(
                lr[0] >= 0.0 && lr[2] <= w,
                "{name} at {w}×{h}: legend {lr:?} leaves the panel"
            );
            let (pr, er) = (out.transform.rect, err.transform.rect);
            assert_eq!(
                (er[0], er[2], err.transform.x_range),
                (pr[0], pr[2], out.transform.x_range),
                "{name} at {w}×{h}: the error strip's time axis is not the response's"
            );
            assert!(err.legend_rect.is_none());
            // the legend keeps off both plots and inside the pair's panels; the time
            // axis is labelled once, under the strip, and its labels fit there
            assert!(
                lr[1] >= 0.0 && lr[3] <= h,
                "{name} at {w}×{h}: legend {lr:?} leaves the panels"
            );
            let overlaps =
                |p: [f32; 4]| lr[0] < p[2] && lr[2] > p[0] && lr[1] < p[3] && lr[3] > p[1];
            assert!(
                (lr[0] >= pr[0] && lr[2] <= pr[2] && lr[1] >= pr[1] && lr[3] <= pr[3])
                    || (!overlaps(pr) && !overlaps(er)),
                "{name} at {w}×{h}: legend {lr:?} beside the response {pr:?} runs over \
                 the strip {er:?}"
            );
            assert!(!out.x_labels && err.x_labels);
            let labels_bottom =
                er[3] + metrics::TICK_LEN + metrics::TICK_FONT + 6.0 + metrics::LABEL_FONT;
            assert!(
                labels_bottom <= h,
                "{name} at {w}×{h}: the strip's time labels end at {labels_bottom}, below \
                 its panel"
            );
            if let Some(top) = err.title_y {
                assert!(top + metrics::TITLE_FONT <= er[1], "{name} at {w}×{h}");
                assert!(
                    err.title_x.1 <= pr[2],
                    "{name} at {w}×{h}: title under the legend"
                );
            }

            let lay = panel_layout(rect, &locus, 0, &view).expect("locus plot");
            assert_eq!(
                covered(&locus, 0, &lay),
                0,
                "{name} at {w}×{h}: the locus legend {:?} covers roots",
                lay.legend_rect
            );
        }
    }
}

/// The reference lines say what they are: the locus's stability boundary, damping
/// rays and ωn circles, and the impulse map's diagonal and dashed transition- and
/// singular-point lines are in the legends (their labels had been drawn nowhere). A
/// case without transition or singular points lists none.
#[test]
fn reference_lines_are_in_the_legends() {
    let opts = ViewOptions::default();
    let labels = |p: &crate::render::Plot2D| -> Vec<String> {
        p.legend_entries().into_iter().map(|e| e.label).collect()
    };
    let theta = sol("table1-3dof-theta-mw1");
    let locus = labels(&locus_plot(&theta, &opts));
    for want in ["stability boundary (Re k = 0)", "ζ = 0.2, 0.5, 0.8"] {
        assert!(locus.iter().any(|l| l == want), "{want}: {locus:?}");
    }
    assert!(locus.iter().any(|l| l.starts_with("ωn = ")), "{locus:?}");
    let impulse = labels(&impulse_plot(&theta, &opts));
    for want in ["t = t_i", "transition point"] {
        assert!(impulse.iter().any(|l| l == want), "{want}: {impulse:?}");
    }
    // one row for the three transition points' lines
    assert_eq!(
        impulse.iter().filter(|l| *l == "transition point").count(),
        1
    );
    let plain = labels(&impulse_plot(&sol("table1-2dof-u"), &opts));
    assert!(!plain.iter().any(|l| l == "transition point"), "{plain:?}");
    assert!(
        !plain.iter().any(|l| l.starts_with("singular point")),
        "{plain:?}"
    );
    // the singular point's column of the map (an impulse there is a large state) is
    // marked, at t_s
    let caption = impulse_plot(&sol("table1-3dof-u-mw1-caption20"), &opts);
    let at: Vec<f64> = caption
        .ref_lines
        .iter()
        .filter(|l| l.label.as_deref() == Some("singular point (det O = 0)"))
        .filter_map(|l| match l.kind {
            crate::render::RefLineKind::Vertical(x) => Some(x),
            _ => None,
        })
        .collect();
    assert_eq!(at.len(), 1, "{:?}", labels(&caption));
    assert!((at[0] - 160.0 / 7.0).abs() < 1e-9, "{at:?}");
}

/// Where a legend with its reference rows fits nowhere, those rows give way before
/// the labels are shortened: the explorer's locus panel (about 450 × 310 points)
/// keeps its full labels in rows above the plot, as it did before the reference
/// rows existed, instead of a column of compact labels beside a narrower plot. A
/// full-size locus keeps every row.
#[test]
fn reference_rows_give_way_before_the_labels_are_shortened() {
    use crate::render::FigureView;
    use crate::render::figure::panel_layout;
    let (_, locus) = explorer_cells("table1-3dof-u-mw1");
    let rows = |w: f32, h: f32| -> Vec<String> {
        let rect = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(w, h));
        let lay = panel_layout(rect, &locus, 0, &FigureView::default()).expect("a locus plot");
        lay.legend.into_iter().map(|(e, _)| e.label).collect()
    };
    let small = rows(450.0, 310.0);
    assert!(
        small.iter().any(|l| l == "root branch (colour: time)"),
        "{small:?}"
    );
    assert!(
        !small.iter().any(|l| l.starts_with("stability boundary")),
        "{small:?}"
    );
    let large = rows(1200.0, 900.0);
    assert!(
        large.iter().any(|l| l == "stability boundary (Re k = 0)"),
        "{large:?}"
    );
}

/// The frozen solution of the M_w (ii) case grows without bound (RMS error 3e5):
/// it is drawn up to its first sample beyond OFF_SCALE × the exact peak and no
/// further, in both strips, and its legend says from when; the lines that stay on
/// scale (exact, bridged) are drawn whole and say nothing of it.
#[test]
fn an_approximation_off_scale_ends_where_it_leaves_and_says_so() {
    let s = sol("table1-3dof-u-mw2");
    let panels = response_panels(&s, &ViewOptions::default(), [0.0, 0.0, 1.0, 1.0], true);
    let (PanelContent::Plot2D(resp), PanelContent::Plot2D(err)) =
        (&panels[0].content, &panels[1].content)
    else {
        panic!()
    };
    let peak = crate::analysis::max_abs(&s.responses.exact);
    let cut = super::response::off_scale_from(&s.responses.frozen, peak).expect("off scale");
    // the first sample beyond the bound, by a scan of its own
    let bound = super::response::OFF_SCALE * peak;
    assert!(s.responses.frozen[cut].unwrap().abs() > bound);
    assert!(
        s.responses.frozen[..cut]
            .iter()
            .flatten()
            .all(|y| y.abs() <= bound)
    );
    let last_drawn =
        |l: &crate::render::LineSeries| l.points.iter().rposition(|p| p[1].is_finite());
    let frozen = resp
        .lines
        .iter()
        .find(|l| l.label.as_deref().is_some_and(|x| x.starts_with("frozen")))
        .unwrap();
    let label = frozen.label.as_deref().unwrap();
    assert!(
        label.contains(&format!("off scale from t = {:.1} s", s.t[cut])),
        "{label}"
    );
    assert_eq!(last_drawn(frozen), Some(cut));
    let frozen_err = err
        .lines
        .iter()
        .find(|l| l.label.as_deref() == Some("frozen"))
        .unwrap();
    assert_eq!(last_drawn(frozen_err), Some(cut));
    for name in ["exact", "bridged"] {
        let l = resp
            .lines
            .iter()
            .find(|l| l.label.as_deref().is_some_and(|x| x.starts_with(name)))
            .unwrap();
        assert!(!l.label.as_deref().unwrap().contains("off scale"), "{name}");
        assert_eq!(last_drawn(l), Some(s.t.len() - 1), "{name}");
    }
}

/// The legend's errors are relative (RMS(approximation − exact) / RMS(exact)) and
/// say so: read as an absolute error beside the θ axis, the frozen solution's 1870
/// on an unseen 3-DOF θ case would have been 1870 rad. Each entry's number is the
/// one `relative_rms_error` gives, on every shipped case.
#[test]
fn legend_errors_are_relative_and_say_so() {
    use crate::analysis::relative_rms_error;
    for name in [
        "table1-2dof-u",
        "table1-2dof-theta",
        "table1-3dof-u-mw1",
        "table1-3dof-u-mw2",
        "table1-3dof-theta-mw1",
    ] {
        let s = sol(name);
        let panels = response_panels(&s, &ViewOptions::default(), [0.0, 0.0, 1.0, 1.0], true);
        let PanelContent::Plot2D(resp) = &panels[0].content else {
            panic!()
        };
        let r = &s.responses;
        let mut checked = 0;
        for (prefix, a) in [
            ("frozen (", &r.frozen),
            ("fast clock only (", &r.fast),
            ("composite, Eq. 2.12 (", &r.composite),
            ("composite, γ = 1 (", &r.composite_gamma1),
            ("bridged (", &r.bridged),
        ] {
            let Some(label) = resp
                .lines
                .iter()
                .filter_map(|l| l.label.as_deref())
                .find(|l| l.starts_with(prefix))
            else {
                panic!("{name}: no legend entry {prefix}…)");
            };
            let Some(e) = relative_rms_error(a, &r.exact) else {
                continue;
            };
            let want = super::locus::fmt(e);
            assert!(
                label.contains(&format!("rel. RMS error {want}"))
                    || label.contains(&format!("rel. RMS {want}")),
                "{name}: {label:?} does not give the relative error {want}"
            );
            checked += 1;
        }
        assert!(checked >= 4, "{name}: only {checked} errors checked");
    }
}

/// The trajectory across the extended space reads as a path over the surface, not a
/// spike: the camera looks across the trajectory's ground track (φ grows about
/// linearly with τ₀, from one corner of the box to the opposite one), so the track
/// leaves the screen's vertical, along which the climbs over the ridges run, by a
/// clear angle. The old azimuth (−2.25 rad, along the box's diagonal) drew the track
/// 8° from vertical: on Table 1's 3-DOF u case the path over four ridges stood as one
/// jagged orange stroke. 33° now (the same on every case, as the track runs from
/// corner to corner); at least 25° asked, on every shipped case with a mode to show.
#[test]
fn surface_trajectory_runs_across_the_view() {
    use crate::render::surface::{height_range, to_box};
    for name in [
        "table1-2dof-u",
        "table1-3dof-u-mw1",
        "table1-3dof-u-mw1-caption20",
        "table1-3dof-theta-mw1",
    ] {
        let surf = mode_surface(&sol(name), &ViewOptions::default());
        let traj = &surf.lines_3d[0].points;
        let z = height_range(&surf);
        let vp = surf.camera.view_proj(1.4);
        // the ground track's ends, on the screen
        let screen = |p: [f64; 3]| {
            let q = vp * to_box(&surf, z, [p[0], p[1], z.0]).extend(1.0);
            glam::Vec2::new(q.x / q.w, q.y / q.w / 1.4)
        };
        let (a, b) = (screen(traj[0]), screen(*traj.last().unwrap()));
        let d = b - a;
        let from_vertical = d.x.abs().atan2(d.y.abs()).to_degrees();
        assert!(from_vertical >= 25.0, "{name}: {from_vertical:.1}°");
    }
}

/// Every point the locus legend names (start crosses, end circles, transition and
/// complex turning points) lies inside the plane drawn. The central-99 % range had
/// cut an unseen case's start roots off: a 3-DOF w transition from V = 5 ft/s on a
/// tanh law, whose complex pair starts at Im k = ±1.18 and falls fast, so its
/// largest |Im k| were all in the 0.5 % trimmed.
#[test]
fn the_locus_shows_every_point_its_legend_names() {
    let unseen = r#"
name = "3-DOF w, tanh from hover"
dof = 3
output = "w"
[time]
start = 0.5
end = 40.0
samples = 1501
[velocity]
law = "tanh"
v0 = 5.0
v1 = 120.0
t_scale = 12.0
[derivatives]
X_u = { num = [-0.05, -0.001] }
X_w = { num = [0.02] }
Z_w = { num = [-0.2, -0.005] }
Z_u = { num = [-0.1, -0.002], den = [1.0, 0.01] }
M_q = { num = [-0.5, -0.004] }
M_u = { num = [0.01, 0.0002] }
M_w = { num = [-0.001, -0.0001] }
M_wdot = { num = [-0.0005] }
[initial]
state = { u = 1.0, w = 0.0, theta = 0.0, q = 0.0 }
"#;
    let mut cases = vec![("unseen".to_string(), sol_text(unseen))];
    for name in [
        "table1-3dof-u-mw1",
        "table1-3dof-theta-mw1",
        "table1-2dof-u",
    ] {
        cases.push((name.to_string(), sol(name)));
    }
    for (name, s) in &cases {
        let p = locus_plot(s, &ViewOptions::default());
        let (x0, x1) = p.x_axis.range.unwrap();
        let (y0, y1) = p.y_axis.range.unwrap();
        let named: Vec<_> = p.markers.iter().filter(|m| m.legend.is_some()).collect();
        assert!(
            named.len() >= 2 * s.order,
            "{name}: {} markers",
            named.len()
        );
        for m in named {
            let [x, y] = m.pos;
            assert!(
                (x0..=x1).contains(&x) && (y0..=y1).contains(&y),
                "{name}: {:?} at ({x:.3}, {y:.3}) outside [{x0:.3}, {x1:.3}] × [{y0:.3}, {y1:.3}]",
                m.legend
            );
        }
    }
}

/// The response view's five stacked strips (response, error, u and w, θ, V) share
/// one time axis: the same plot-area left and right edges and the same range. Their
/// y tick labels differ in width — on this unseen 2-DOF u case 3.0e5, −10000 and
/// 200 — and each strip had reserved only its own, so the time axes were up to 20
/// points apart.
#[test]
fn the_response_view_strips_share_one_time_axis() {
    use crate::render::figure::panel_layout;
    use crate::render::{Figure, FigureView};
    let mut cases = vec![("unseen".to_string(), sol_text(SPLITS_AND_GROWS))];
    for name in ["table1-3dof-u-mw1", "table1-2dof-w"] {
        cases.push((name.to_string(), sol(name)));
    }
    for (name, s) in &cases {
        let figure = Figure {
            panels: response_panels(s, &ViewOptions::default(), [0.0, 0.0, 1.0, 1.0], true),
            ..Default::default()
        };
        assert_eq!(figure.panels.len(), 5, "{name}");
        // (this response grows to 3e5 and never dips below −0.3 % of that: its range
        // is mostly above zero, not ±1.3 × its peak)
        if name == "unseen"
            && let PanelContent::Plot2D(p) = &figure.panels[0].content
        {
            let (lo, hi) = p.y_axis.range.unwrap();
            assert!(lo < 0.0 && -lo < 0.35 * hi, "{name}: range {lo} … {hi}");
        }
        for (w, h) in [(1200.0, 1400.0), (900.0, 1050.0), (700.0, 900.0)] {
            let rect = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(w, h));
            let view = FigureView::default();
            let lays: Vec<_> = (0..5)
                .map(|i| panel_layout(rect, &figure, i, &view).expect("a plot"))
                .collect();
            let axis = |i: usize| {
                let t = &lays[i].transform;
                (t.rect[0], t.rect[2], t.x_range)
            };
            for i in 1..5 {
                assert_eq!(
                    axis(i),
                    axis(0),
                    "{name} at {w}×{h}: strip {i}'s time axis is not the response's"
                );
            }
            // the V strip reads from hover (V = 0) up, in a few ticks: the 3-DOF u
            // case's V(1 s) = 13.6 ft/s had given it 20, 40, … 120 in 50 points
            let v = &lays[4];
            assert!(
                v.transform.y_range.0 <= 0.0,
                "{name}: V from {:?}",
                v.transform.y_range
            );
            assert!(v.y_ticks.contains(&0.0), "{name}: V ticks {:?}", v.y_ticks);
            assert!(
                v.y_ticks.len() <= 4,
                "{name} at {w}×{h}: V ticks {:?}",
                v.y_ticks
            );
        }
    }
}

/// The plot of each strip of the full response view, in order: the response, its
/// errors, u and w, θ, V.
fn response_strips(s: &Solution) -> Vec<crate::render::Plot2D> {
    response_panels(s, &ViewOptions::default(), [0.0, 0.0, 1.0, 1.0], true)
        .into_iter()
        .map(|p| match p.content {
            PanelContent::Plot2D(p) => *p,
            _ => panic!("a response strip is a 2-D plot"),
        })
        .collect()
}

/// A response that diverges through decades is flat on a linear scale for most of
/// the window (the unseen 2-DOF θ case: θ below 1 % of its −8e4 rad until 22 of
/// 34 s): its response, error and state strips are drawn on the signed log scale,
/// labelled so, every line read back through the scale is the solution's values,
/// and the ticks are signed decades in data units. V stays linear, and every paper
/// case keeps linear strips (their snapshots are unchanged).
#[test]
fn a_response_diverging_through_decades_is_drawn_on_a_signed_log_scale() {
    let s = sol_text(DIVERGING);
    let strips = response_strips(&s);
    for (k, p) in strips.iter().enumerate().take(4) {
        let scale = p.y_axis.scale;
        let Scale::SymLog { linear } = scale else {
            panic!("strip {k} ({}): {scale:?}", p.title);
        };
        assert!(p.y_axis.label.contains("signed log"), "{}", p.y_axis.label);
        // its band: 10^-LOG_DECADES of the strip's peak
        assert!(linear > 0.0 && linear < 1e-4 * 8e4, "strip {k}: {linear}");
        let lay = crate::render::layout::layout_plot(p, [0.0, 0.0, 800.0, 300.0], None);
        assert!(
            lay.y_tick_labels.len() >= 3,
            "strip {k}: {:?}",
            lay.y_tick_labels
        );
        for (&d, label) in lay.y_ticks.iter().zip(&lay.y_tick_labels) {
            let v: f64 = label.parse().unwrap();
            assert!((scale.forward(v) - d).abs() < 1e-12, "{label} at {d}");
        }
    }
    assert_eq!(strips[4].y_axis.scale, Scale::Linear, "V");
    // the explorer's short error strip says it in short, under the response's full
    // label
    let short = response_panels(&s, &ViewOptions::default(), [0.0, 0.0, 1.0, 1.0], false);
    let PanelContent::Plot2D(err) = &short[1].content else {
        panic!("the error strip is a 2-D plot")
    };
    assert!(matches!(err.y_axis.scale, Scale::SymLog { .. }));
    assert_eq!(err.y_axis.title(), "Δθ, log [rad]");
    // the lines are the values on the scale: exact (response strip), u (state), θ
    let read_back = |p: &crate::render::Plot2D, line: usize, want: &[Option<f64>]| {
        let scale = p.y_axis.scale;
        let mut checked = 0;
        for (pt, w) in p.lines[line].points.iter().zip(want).step_by(50) {
            let Some(w) = *w else { continue };
            let got = scale.inverse(pt[1]);
            assert!(
                (got - w).abs() <= 1e-9 * w.abs().max(1e-12),
                "{}: {got} against {w}",
                p.title
            );
            checked += 1;
        }
        assert!(checked > 30, "{}: {checked}", p.title);
    };
    let exact_line = strips[0]
        .lines
        .iter()
        .position(|l| l.label.as_deref() == Some("exact (numerical integral)"))
        .unwrap();
    read_back(&strips[0], exact_line, &s.responses.exact);
    read_back(&strips[2], 0, &s.state[0]);
    read_back(&strips[3], 0, &s.state[2]);
    // on the log scale, most of the response rises clear of the flat floor it lay on
    let drawn: Vec<f64> = strips[0].lines[exact_line]
        .points
        .iter()
        .map(|p| p[1])
        .collect();
    let peak = drawn.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let flat = drawn.iter().filter(|x| x.abs() < 1e-2 * peak).count();
    assert!(flat * 10 < drawn.len(), "{flat} of {} flat", drawn.len());

    for name in [
        "table1-2dof-u",
        "table1-2dof-theta",
        "table1-2dof-w",
        "table1-3dof-u-mw1",
        "table1-3dof-u-mw1-caption20",
        "table1-3dof-u-mw2",
        "table1-3dof-theta-mw1",
    ] {
        for p in response_strips(&sol(name)) {
            assert_eq!(p.y_axis.scale, Scale::Linear, "{name}: {}", p.title);
        }
    }
}

/// [`response::growth_scale`]'s rule on lines with closed forms over 1001 samples:
/// e^{t/2} on t ∈ [0, 20] (below 1 % of its peak e^{10} until t = 10.8, 54 % of the
/// window) switches; an oscillation with the same envelope, e^{t/2} sin 3t, needs
/// more than [`response::FLAT_SHARE_OSCILLATING`] of the window flat and stays
/// linear, and so does e^{t} sin 3t (flat until t = 15.4, 77 %), while
/// e^{1.5 t} sin 3t (flat until 16.9 s, 85 %) switches. A decay, largest at the
/// start, never does; nor does a line of zeros or nulls.
#[test]
fn a_strip_switches_to_the_log_scale_only_where_its_first_part_is_flat() {
    let t: Vec<f64> = (0..=1000).map(|j| 0.02 * j as f64).collect();
    let line = |f: &dyn Fn(f64) -> f64| t.iter().map(|&x| Some(f(x))).collect::<Vec<_>>();
    let is_log = |a: &[Option<f64>]| matches!(response::growth_scale(&[a]), Scale::SymLog { .. });
    assert!(is_log(&line(&|x| (0.5 * x).exp())));
    assert!(is_log(&line(&|x| -(0.5 * x).exp())));
    assert!(!is_log(&line(&|x| (0.5 * x).exp() * (3.0 * x).sin())));
    assert!(!is_log(&line(&|x| x.exp() * (3.0 * x).sin())));
    assert!(is_log(&line(&|x| (1.5 * x).exp() * (3.0 * x).sin())));
    assert!(!is_log(&line(&|x| (-0.5 * x).exp())));
    assert!(!is_log(&line(&|_| 0.0)));
    assert!(!is_log(&vec![None; 1001]));
    // two lines: the earlier to show decides (w visible from the start keeps u, w
    // linear however late u grows)
    let u = line(&|x| (0.5 * x).exp());
    let w = line(&|_| 2e-2 * 10f64.exp());
    assert!(matches!(
        response::growth_scale(&[&u]),
        Scale::SymLog { .. }
    ));
    assert_eq!(response::growth_scale(&[&u, &w]), Scale::Linear);
}

/// A pinned result's exact response is drawn on the live response strip's scale:
/// read back through it, it is the pinned solution's values, on a signed log strip
/// (the live case diverging) as on a linear one.
#[test]
fn a_pinned_response_is_drawn_on_the_live_strip_scale() {
    let diverging = sol_text(DIVERGING);
    let paper = sol("table1-2dof-theta");
    for (live, pinned, log) in [(&diverging, &paper, true), (&paper, &diverging, false)] {
        let mut fig = figure(live, View::Response, &ViewOptions::default());
        overlay_pinned(&mut fig, pinned, View::Response);
        let PanelContent::Plot2D(p) = &fig.panels[0].content else {
            panic!("the response strip is a 2-D plot")
        };
        let scale = p.y_axis.scale;
        assert_eq!(matches!(scale, Scale::SymLog { .. }), log, "{scale:?}");
        let line = &p.lines[0];
        assert_eq!(line.label.as_deref(), Some("pinned result (exact)"));
        let mut checked = 0;
        for (pt, want) in line.points.iter().zip(&pinned.responses.exact).step_by(50) {
            let Some(want) = *want else { continue };
            let got = scale.inverse(pt[1]);
            assert!(
                (got - want).abs() <= 1e-9 * want.abs().max(1e-12),
                "{got} against {want}"
            );
            checked += 1;
        }
        assert!(checked > 30, "{checked}");
    }
}
