//! Snapshots of every view of three paper scenarios, as `vtol render` draws them
//! (single-sampled; tolerances in `render::snapshot::Tolerance`; regenerate with
//! `UPDATE_SNAPSHOTS=1`), and geometry checks: the locus branches are drawn where
//! the roots are.

use vtol_transition::analysis::{Solution, solve};
use vtol_transition::render::figure::panel_layout;
use vtol_transition::render::snapshot::{
    Tolerance, check_not_blank, check_snapshot, test_renderer,
};
use vtol_transition::render::{FigureView, HeadlessRenderer, ImageOptions, RgbaImage};
use vtol_transition::scenario::Scenario;
use vtol_transition::views::{self, View, ViewOptions};

const SCENARIOS: [&str; 3] = [
    "table1-2dof-u",
    "table1-3dof-u-mw1",
    "table1-3dof-theta-mw1",
];

fn solution(name: &str) -> Solution {
    let p = format!(
        "{}/assets/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    solve(&Scenario::from_file(std::path::Path::new(&p)).unwrap()).unwrap()
}

/// Snapshot sizes: half the `vtol render` defaults (the layout is the same at any
/// size; smaller images keep the repository and the test fast).
fn size(v: View) -> (u32, u32) {
    let (w, h) = v.default_size();
    (w * 2 / 3, h * 2 / 3)
}

fn render(r: &mut HeadlessRenderer, sol: &Solution, v: View, opts: &ViewOptions) -> RgbaImage {
    let (width, height) = size(v);
    let fig = views::figure(sol, v, opts);
    let img = r
        .render(
            &fig,
            &ImageOptions {
                width,
                height,
                pixels_per_point: 1.0,
                sample_count: 1,
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
    // every view fills a good part of its image with something other than white
    check_not_blank(&img, 0.05).unwrap_or_else(|e| panic!("{} {}: {e}", sol.name, v.name()));
    img
}

#[test]
fn every_view_of_three_paper_scenarios_matches_its_snapshot() {
    let Some(mut r) = test_renderer() else { return };
    let mut failures = Vec::new();
    for name in SCENARIOS {
        let sol = solution(name);
        let opts = ViewOptions {
            cursor_t: Some(20.0),
            ..Default::default()
        };
        for v in View::ALL {
            let img = render(&mut r, &sol, v, &opts);
            if let Err(e) = check_snapshot(&format!("{name}-{}", v.name()), &img, Tolerance::STRICT)
            {
                failures.push(e.to_string());
            }
        }
    }
    // the rasterizer's build shows in the pixels (Mesa 22.3.6's deb12u1 llvmpipe drew
    // the surface's grid lines ~20k pixels off its deb12u2): name it with the failure
    let info = r.adapter_info();
    assert!(
        failures.is_empty(),
        "rendered on {} ({:?}, {} {}):\n{}",
        info.name,
        info.backend,
        info.driver,
        info.driver_info,
        failures.join("\n")
    );
}

fn rgb_dist(a: [u8; 4], b: [u8; 3]) -> i32 {
    (0..3).map(|i| (a[i] as i32 - b[i] as i32).abs()).sum()
}

#[test]
fn locus_branches_are_drawn_where_the_roots_are() {
    let Some(mut r) = test_renderer() else { return };
    let sol = solution("table1-2dof-u");
    let opts = ViewOptions {
        damping_grid: false,
        ..Default::default()
    };
    let img = render(&mut r, &sol, View::Locus, &opts);
    let fig = views::figure(&sol, View::Locus, &opts);
    let (w, h) = size(View::Locus);
    let rect = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(w as f32, h as f32));
    let lay = panel_layout(rect, &fig, 0, &FigureView::default()).expect("2D panel");
    let t = &lay.transform;
    // a few samples of every branch, away from the markers at the ends: the pixel
    // there is not white/grey background but a viridis (time) colour
    let mut hits = 0;
    let mut tried = 0;
    for i in 0..sol.order {
        for j in [300usize, 700, 1100] {
            let k = sol.roots[j].as_ref().unwrap()[i];
            let s = t.to_screen([k.re, k.im]);
            let (x, y) = (s[0].round() as u32, s[1].round() as u32);
            tried += 1;
            let near = (0..=2).any(|dx| {
                (0..=2).any(|dy| {
                    img.get(x + dx - 1, y + dy - 1).is_some_and(|c| {
                        let grey = (c[0] as i32 - c[1] as i32).abs() < 12
                            && (c[1] as i32 - c[2] as i32).abs() < 12;
                        !grey && rgb_dist(c, [255, 255, 255]) > 60
                    })
                })
            });
            if near {
                hits += 1;
            }
        }
    }
    assert_eq!(
        hits, tried,
        "branch pixels found at {hits} of {tried} root positions"
    );
    // and a point well away from every branch is background
    let s = t.to_screen([
        t.x_range.0 + 0.02 * (t.x_range.1 - t.x_range.0),
        t.y_range.1 * 0.9,
    ]);
    let c = img.get(s[0] as u32, s[1] as u32).unwrap();
    assert!(
        rgb_dist(c, [255, 255, 255]) < 60,
        "background expected, got {c:?}"
    );
}

/// The most frequent colour of a pixel column between two rows (the band's fill,
/// where a curve or a grid line crosses the column only here and there).
fn column_mode(img: &RgbaImage, x: u32, y0: u32, y1: u32) -> [u8; 4] {
    let mut counts: std::collections::HashMap<[u8; 4], usize> = Default::default();
    for y in y0..y1 {
        if let Some(c) = img.get(x, y) {
            *counts.entry(c).or_default() += 1;
        }
    }
    counts
        .into_iter()
        .max_by_key(|&(_, n)| n)
        .map(|(c, _)| c)
        .expect("pixels in the column")
}

/// The response view's bands keep their colours in the image: orange at a transition
/// point, neutral grey at a singular point, a faint sky blue in a bridge window.
/// (Headless once rendered egui into an sRGB texture, where egui's gamma-space
/// translucent fills came out washed: the orange band read (217, 212, 211), the same
/// grey as a singular point.)
#[test]
fn response_bands_keep_their_colours() {
    let Some(mut r) = test_renderer() else { return };
    let sol = solution("table1-3dof-theta-mw1");
    let opts = ViewOptions::default();
    let img = render(&mut r, &sol, View::Response, &opts);
    let fig = views::figure(&sol, View::Response, &opts);
    let (w, h) = size(View::Response);
    let rect = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(w as f32, h as f32));
    // the last panel, V(t): one curve, the bands the full height of its plot
    let last = fig.panels.len() - 1;
    let lay = panel_layout(rect, &fig, last, &FigureView::default()).expect("2D panel");
    let t = &lay.transform;
    let fill_at = |time: f64| {
        let (ylo, yhi) = t.y_range;
        let top = t.to_screen([time, yhi])[1].ceil() as u32 + 2;
        let bottom = t.to_screen([time, ylo])[1].floor() as u32 - 2;
        column_mode(
            &img,
            t.to_screen([time, ylo])[0].round() as u32,
            top,
            bottom,
        )
    };
    let tp = sol.transition_points.first().expect("a transition point").t;
    let sp = sol.singular_points.first().expect("a singular point").t;
    let (a, b) = *sol.bridge_windows.first().expect("a bridge window");
    let orange = fill_at(tp);
    let grey = fill_at(sp);
    // the bridge window away from both kinds of band
    let events: Vec<f64> = (sol.transition_points.iter().map(|p| p.t))
        .chain(sol.singular_points.iter().map(|p| p.t))
        .collect();
    let gap = (1..10)
        .map(|i| a + (b - a) * f64::from(i) / 10.0)
        .find(|m| events.iter().all(|e| (e - m).abs() > 1.0))
        .expect("a time in the bridge window away from the events");
    let blue = fill_at(gap);
    let outside = fill_at(0.5 * (b + sol.t.last().unwrap()));
    let (r0, g0, b0) = (orange[0] as i32, orange[1] as i32, orange[2] as i32);
    assert!(
        r0 - b0 > 30 && r0 > g0 && g0 > b0,
        "transition band at t = {tp:.2} s is not orange: {orange:?}"
    );
    let spread = grey[..3].iter().map(|&c| c as i32).max().unwrap()
        - grey[..3].iter().map(|&c| c as i32).min().unwrap();
    assert!(
        spread < 20 && rgb_dist(grey, [255, 255, 255]) > 60,
        "singular band at t = {sp:.2} s is not a visible grey: {grey:?}"
    );
    assert!(
        rgb_dist(orange, [grey[0], grey[1], grey[2]]) > 40,
        "transition {orange:?} and singular {grey:?} bands look alike"
    );
    assert!(
        blue[2] > blue[0] && rgb_dist(blue, [outside[0], outside[1], outside[2]]) > 8,
        "bridge window at t = {gap:.2} s is not tinted blue: {blue:?} (outside {outside:?})"
    );
}
