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
