//! PLACEHOLDER views drawn with egui's own painter, until the wgpu renderer
//! (`src/render/`) lands; the lead swaps these bodies for the renderer's figure
//! widget. Kept deliberately plain: polylines and dots in a rect, with the view
//! interaction (pan, zoom, orbit, double-click reset, hover read-out) the real
//! widget needs too.
//!
//! Views: root locus (σ, ω), response y(t), velocity V(t), a 3-D locus (σ, ω, t)
//! to orbit, and the aircraft side view.

use super::settings::Layout;
use super::state::Demo;
use crate::analysis::Solution;
use egui::{Align2, Color32, FontId, Pos2, Rect, Response, Sense, Shape, Stroke, Ui, Vec2, pos2};
use num_complex::Complex64;
use std::sync::{Arc, Weak};

/// Branch colours (also what the end-to-end test looks for in the locus panel).
pub const BRANCH_COLOURS: [Color32; 4] = [
    Color32::from_rgb(255, 140, 0),
    Color32::from_rgb(60, 170, 255),
    Color32::from_rgb(80, 220, 100),
    Color32::from_rgb(230, 80, 220),
];
pub const EXACT_COLOUR: Color32 = Color32::from_rgb(250, 250, 250);
pub const CURSOR_COLOUR: Color32 = Color32::from_rgb(255, 220, 60);
const FROZEN_COLOUR: Color32 = Color32::from_rgb(120, 200, 255);
const PIN_ALPHA: f32 = 0.3;

/// Axis-aligned data bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub x: (f64, f64),
    pub y: (f64, f64),
}

impl Bounds {
    fn padded(self, f: f64) -> Self {
        let px = (self.x.1 - self.x.0).abs().max(1e-9) * f;
        let py = (self.y.1 - self.y.0).abs().max(1e-9) * f;
        Self {
            x: (self.x.0 - px, self.x.1 + px),
            y: (self.y.0 - py, self.y.1 + py),
        }
    }

    fn screen_of(&self, rect: Rect, x: f64, y: f64) -> Pos2 {
        let fx = (x - self.x.0) / (self.x.1 - self.x.0);
        let fy = (y - self.y.0) / (self.y.1 - self.y.0);
        // Far off-screen points are pulled in so huge values (a blow-up) still tessellate.
        let lim = 4.0 * rect.width().max(rect.height()) as f64;
        let sx = (rect.left() as f64 + fx * rect.width() as f64)
            .clamp(rect.left() as f64 - lim, rect.right() as f64 + lim);
        let sy = (rect.bottom() as f64 - fy * rect.height() as f64)
            .clamp(rect.top() as f64 - lim, rect.bottom() as f64 + lim);
        pos2(sx as f32, sy as f32)
    }

    fn data_at(&self, rect: Rect, p: Pos2) -> (f64, f64) {
        let fx = ((p.x - rect.left()) / rect.width()) as f64;
        let fy = ((rect.bottom() - p.y) / rect.height()) as f64;
        (
            self.x.0 + fx * (self.x.1 - self.x.0),
            self.y.0 + fy * (self.y.1 - self.y.0),
        )
    }
}

/// Bounds over the central 96 % of the values (a pole's huge values don't flatten the plot).
fn robust_range(mut v: Vec<f64>) -> Option<(f64, f64)> {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let lo = v[(v.len() as f64 * 0.01) as usize];
    let hi = v[((v.len() as f64 * 0.99) as usize).min(v.len() - 1)];
    // Everything not far outside the central 98 % (a pole's values are).
    let span = (hi - lo).max(1e-9);
    let (lo, hi) = v
        .iter()
        .filter(|x| **x >= lo - 2.0 * span && **x <= hi + 2.0 * span)
        .fold((lo, hi), |(a, b), x| (a.min(*x), b.max(*x)));
    if hi - lo < 1e-12 {
        Some((lo - 1.0, hi + 1.0))
    } else {
        Some((lo, hi))
    }
}

/// Pan and zoom state of one 2D view; `None` follows the data.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlotView {
    pub bounds: Option<Bounds>,
}

impl PlotView {
    /// Applies this frame's drag (pan), scroll or pinch (zoom about the pointer) and
    /// double-click (reset) to the view; returns the bounds to draw with.
    pub fn interact(&mut self, ui: &Ui, resp: &Response, rect: Rect, auto: Bounds) -> Bounds {
        if resp.double_clicked() {
            self.bounds = None;
            return auto;
        }
        let mut b = self.bounds.unwrap_or(auto);
        if resp.dragged() {
            let d = resp.drag_delta();
            let sx = (b.x.1 - b.x.0) / rect.width() as f64;
            let sy = (b.y.1 - b.y.0) / rect.height() as f64;
            let (dx, dy) = (-(d.x as f64) * sx, d.y as f64 * sy);
            b.x = (b.x.0 + dx, b.x.1 + dx);
            b.y = (b.y.0 + dy, b.y.1 + dy);
            self.bounds = Some(b);
        }
        if let Some(p) = resp.hover_pos() {
            let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            let factor = (zoom as f64) * (scroll as f64 * 0.003).exp();
            if (factor - 1.0).abs() > 1e-6 {
                let (cx, cy) = b.data_at(rect, p);
                let z = 1.0 / factor;
                b.x = (cx + (b.x.0 - cx) * z, cx + (b.x.1 - cx) * z);
                b.y = (cy + (b.y.0 - cy) * z, cy + (b.y.1 - cy) * z);
                self.bounds = Some(b);
            }
        }
        b
    }
}

/// Orbit state of a 3D view.
#[derive(Clone, Debug, PartialEq)]
pub struct Orbit {
    pub yaw: f32,
    pub pitch: f32,
    pub zoom: f32,
}

impl Default for Orbit {
    fn default() -> Self {
        Self {
            yaw: 0.6,
            pitch: 0.35,
            zoom: 1.0,
        }
    }
}

/// All view states (reset together by the "reset views" shortcut).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Views {
    pub locus: PlotView,
    pub response: PlotView,
    pub velocity: PlotView,
    pub orbit: Orbit,
}

impl Views {
    pub fn reset(&mut self) {
        *self = Self::default();
    }
}

/// Everything the views read this frame.
pub struct Frame<'a> {
    /// Shared, so that a view can cache what it derives from this solution (see
    /// [`AircraftPath`]) and know when the solution is replaced.
    pub sol: &'a Arc<Solution>,
    pub pinned: Option<&'a Solution>,
    pub t: f64,
    pub idx: usize,
    pub demo: Option<&'a Demo>,
    pub layout: &'a Layout,
}

fn dim(c: Color32) -> Color32 {
    c.gamma_multiply(PIN_ALPHA)
}

fn nice_step(span: f64, n: f64) -> f64 {
    let raw = span.abs().max(1e-12) / n;
    let mag = 10f64.powf(raw.log10().floor());
    let r = raw / mag;
    mag * if r < 1.5 {
        1.0
    } else if r < 3.5 {
        2.0
    } else if r < 7.5 {
        5.0
    } else {
        10.0
    }
}

/// Frame, grid, zero lines and tick labels.
fn axes(ui: &Ui, rect: Rect, b: &Bounds, x_label: &str, y_label: &str) {
    let p = ui.painter_at(rect);
    let weak = ui.visuals().weak_text_color();
    let grid = ui.visuals().widgets.noninteractive.bg_stroke.color;
    p.rect_filled(rect, 2.0, ui.visuals().extreme_bg_color);
    let font = FontId::proportional(10.0);
    // the axis names sit in the top-left and bottom-right corners: tick labels that
    // would run into them are left out
    let name_w = |s: &str| p.layout_no_wrap(s.to_string(), font.clone(), weak).size().x;
    let (x_name_w, y_name_bottom) = (name_w(x_label), rect.top() + 4.0 + 12.0);
    let sx = nice_step(b.x.1 - b.x.0, 6.0);
    let mut x = (b.x.0 / sx).ceil() * sx;
    while x <= b.x.1 {
        let s = b.screen_of(rect, x, b.y.0);
        let zero = x.abs() < sx * 1e-6;
        p.line_segment(
            [pos2(s.x, rect.top()), pos2(s.x, rect.bottom())],
            Stroke::new(if zero { 1.5 } else { 0.5 }, grid),
        );
        let label = fmt_tick(x, sx);
        if s.x + 2.0 + name_w(&label) < rect.right() - 8.0 - x_name_w {
            p.text(
                s + Vec2::new(2.0, -2.0),
                Align2::LEFT_BOTTOM,
                label,
                font.clone(),
                weak,
            );
        }
        x += sx;
    }
    let sy = nice_step(b.y.1 - b.y.0, 5.0);
    let mut y = (b.y.0 / sy).ceil() * sy;
    while y <= b.y.1 {
        let s = b.screen_of(rect, b.x.0, y);
        let zero = y.abs() < sy * 1e-6;
        p.line_segment(
            [pos2(rect.left(), s.y), pos2(rect.right(), s.y)],
            Stroke::new(if zero { 1.5 } else { 0.5 }, grid),
        );
        if s.y - 1.0 - 12.0 > y_name_bottom {
            p.text(
                s + Vec2::new(2.0, -1.0),
                Align2::LEFT_BOTTOM,
                fmt_tick(y, sy),
                font.clone(),
                weak,
            );
        }
        y += sy;
    }
    p.text(
        rect.right_bottom() - Vec2::new(4.0, 4.0),
        Align2::RIGHT_BOTTOM,
        x_label,
        font.clone(),
        weak,
    );
    p.text(
        rect.left_top() + Vec2::new(4.0, 4.0),
        Align2::LEFT_TOP,
        y_label,
        font,
        weak,
    );
}

fn fmt_tick(v: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!("{v:.decimals$}")
}

/// Nearest hover candidate within `radius` pixels.
struct Hover {
    pointer: Option<Pos2>,
    best: Option<(f32, String)>,
}

impl Hover {
    fn new(resp: &Response) -> Self {
        Self {
            pointer: resp.hover_pos().filter(|_| !resp.dragged()),
            best: None,
        }
    }

    fn offer(&mut self, p: Pos2, text: impl FnOnce() -> String) {
        if let Some(ptr) = self.pointer {
            let d = ptr.distance(p);
            if d < 10.0 && self.best.as_ref().is_none_or(|(b, _)| d < *b) {
                self.best = Some((d, text()));
            }
        }
    }

    fn show(self, resp: Response) {
        if let Some((_, text)) = self.best {
            resp.on_hover_text_at_pointer(text);
        }
    }
}

/// σ, ω, ζ, |k| of a root.
pub fn describe_root(k: Complex64) -> String {
    let wn = k.norm();
    let zeta = if wn > 0.0 { -k.re / wn } else { f64::NAN };
    format!(
        "σ = {:.4} 1/s, ω = {:.4} rad/s\nζ = {:.3}, |k| = {:.4} rad/s",
        k.re, k.im, zeta, wn
    )
}

fn view_rect(ui: &mut Ui) -> (Rect, Response) {
    let size = ui.available_size().max(Vec2::new(60.0, 60.0));
    let (rect, resp) = ui.allocate_exact_size(size, Sense::click_and_drag());
    (rect, resp)
}

fn flush(p: &egui::Painter, seg: &mut Vec<Pos2>, c: Color32, w: f32) {
    if seg.len() >= 2 {
        p.add(Shape::line(std::mem::take(seg), Stroke::new(w, c)));
    } else {
        seg.clear();
    }
}

/// A time series with gaps.
struct Trace<'a> {
    name: &'static str,
    values: TraceValues<'a>,
}

enum TraceValues<'a> {
    Plain(&'a [f64]),
}

impl TraceValues<'_> {
    fn get(&self, j: usize) -> Option<f64> {
        match self {
            TraceValues::Plain(v) => v.get(j).copied(),
        }
        .filter(|x| x.is_finite())
    }
}

fn draw_trace(
    p: &egui::Painter,
    rect: Rect,
    b: &Bounds,
    t: &[f64],
    tr: &Trace,
    c: Color32,
    mut hover: Option<&mut Hover>,
) {
    let mut seg = Vec::new();
    for (j, &tj) in t.iter().enumerate() {
        match tr.values.get(j) {
            Some(v) => {
                let s = b.screen_of(rect, tj, v);
                if let Some(h) = hover.as_deref_mut() {
                    h.offer(s, || format!("{}: {v:.5} at t = {tj:.3} s", tr.name));
                }
                seg.push(s);
            }
            None => flush(p, &mut seg, c, 1.5),
        }
    }
    flush(p, &mut seg, c, 1.5);
}

fn cursor_line(p: &egui::Painter, rect: Rect, b: &Bounds, t: f64) {
    let s = b.screen_of(rect, t, b.y.0);
    p.line_segment(
        [pos2(s.x, rect.top()), pos2(s.x, rect.bottom())],
        Stroke::new(1.5, CURSOR_COLOUR),
    );
}

/// The velocity schedule V(t) with the cursor.
pub fn velocity_view(ui: &mut Ui, view: &mut PlotView, f: &Frame) {
    let (rect, resp) = view_rect(ui);
    let sol = f.sol;
    let x = (
        *sol.t.first().unwrap_or(&0.0),
        *sol.t.last().unwrap_or(&1.0),
    );
    let y = robust_range(sol.velocity.clone()).unwrap_or((0.0, 1.0));
    let mut auto = Bounds { x, y }.padded(0.08);
    auto.x = x;
    let b = view.interact(ui, &resp, rect, auto);
    axes(ui, rect, &b, "t (s)", "V (ft/s)");
    let p = ui.painter_at(rect);
    let mut hover = Hover::new(&resp);
    let tr = Trace {
        name: "V",
        values: TraceValues::Plain(&sol.velocity),
    };
    if let Some(pin) = f.pinned {
        let ptr = Trace {
            name: "V",
            values: TraceValues::Plain(&pin.velocity),
        };
        draw_trace(&p, rect, &b, &pin.t, &ptr, dim(FROZEN_COLOUR), None);
    }
    draw_trace(&p, rect, &b, &sol.t, &tr, FROZEN_COLOUR, Some(&mut hover));
    cursor_line(&p, rect, &b, f.t);
    hover.show(resp);
}

/// The locus as a curve in (σ, ω, t), orthographic, orbited by dragging.
pub fn locus_3d_view(ui: &mut Ui, orbit: &mut Orbit, f: &Frame) {
    let (rect, resp) = view_rect(ui);
    if resp.double_clicked() {
        *orbit = Orbit::default();
    } else if resp.dragged() {
        let d = resp.drag_delta();
        orbit.yaw += d.x * 0.01;
        orbit.pitch = (orbit.pitch + d.y * 0.01).clamp(-1.5, 1.5);
    }
    if resp.hover_pos().is_some() {
        let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
        orbit.zoom = (orbit.zoom * zoom * (scroll * 0.003).exp()).clamp(0.2, 20.0);
    }
    let p = ui.painter_at(rect);
    p.rect_filled(rect, 2.0, ui.visuals().extreme_bg_color);
    let sol = f.sol;
    let all: Vec<Complex64> = sol
        .locus
        .iter()
        .flat_map(|b| b.points.iter().flatten().map(|p| p.1))
        .collect();
    let (Some(xr), Some(yr)) = (
        robust_range(all.iter().map(|k| k.re).collect()),
        robust_range(all.iter().map(|k| k.im).collect()),
    ) else {
        return;
    };
    let tr = (
        *sol.t.first().unwrap_or(&0.0),
        *sol.t.last().unwrap_or(&1.0),
    );
    let norm = |v: f64, r: (f64, f64)| (2.0 * (v - r.0) / (r.1 - r.0).max(1e-12) - 1.0) as f32;
    let (cy, sy, cp, sp) = (
        orbit.yaw.cos(),
        orbit.yaw.sin(),
        orbit.pitch.cos(),
        orbit.pitch.sin(),
    );
    let scale = rect.width().min(rect.height()) * 0.3 * orbit.zoom;
    let project = |x: f32, y: f32, z: f32| -> Pos2 {
        // x = σ, y = ω (up), z = t; yaw about the up axis, then pitch.
        let (x1, z1) = (x * cy - z * sy, x * sy + z * cy);
        let (y2, _z2) = (y * cp - z1 * sp, y * sp + z1 * cp);
        let q = rect.center() + Vec2::new(x1, -y2) * scale;
        pos2(q.x.clamp(-1e4, 1e4), q.y.clamp(-1e4, 1e4))
    };
    let weak = ui.visuals().weak_text_color();
    for (a, bb, label) in [
        ((-1.0, -1.0, -1.0), (1.0, -1.0, -1.0), "σ"),
        ((-1.0, -1.0, -1.0), (-1.0, 1.0, -1.0), "ω"),
        ((-1.0, -1.0, -1.0), (-1.0, -1.0, 1.0), "t"),
    ] {
        let (pa, pb) = (project(a.0, a.1, a.2), project(bb.0, bb.1, bb.2));
        p.line_segment([pa, pb], Stroke::new(1.0, weak));
        p.text(
            pb,
            Align2::CENTER_CENTER,
            label,
            FontId::proportional(12.0),
            weak,
        );
    }
    for (i, branch) in sol.locus.iter().enumerate() {
        let c = BRANCH_COLOURS[i % BRANCH_COLOURS.len()];
        let mut seg = Vec::new();
        for pt in &branch.points {
            match pt {
                Some((t, k)) if k.re.is_finite() && k.im.is_finite() => {
                    seg.push(project(norm(k.re, xr), norm(k.im, yr), norm(*t, tr)));
                }
                _ => flush(&p, &mut seg, c, 1.5),
            }
        }
        flush(&p, &mut seg, c, 1.5);
    }
    if let Some(Some(roots)) = sol.roots.get(f.idx) {
        for k in roots
            .iter()
            .filter(|k| k.re.is_finite() && k.im.is_finite())
        {
            p.circle_filled(
                project(norm(k.re, xr), norm(k.im, yr), norm(f.t, tr)),
                4.0,
                CURSOR_COLOUR,
            );
        }
    }
    p.text(
        rect.left_bottom() + Vec2::new(4.0, -4.0),
        Align2::LEFT_BOTTOM,
        "drag: orbit · scroll: zoom · double-click: reset",
        FontId::proportional(10.0),
        weak,
    );
}

/// What the aircraft view derives from a solution once, not every frame: the
/// displacements x = ∫u dt, z = ∫w dt (trapezoid) over the samples the exact
/// integration reached (all unless it blew up) and the scales. At 10⁶ samples the
/// per-frame version allocated 16 MB and ran 10⁶ steps a frame.
pub struct AircraftPath {
    /// The solution this was computed from (a weak reference keeps its address
    /// from being reused, so `ptr_eq` says whether it is still the current one).
    of: Weak<Solution>,
    x: Vec<f64>,
    z: Vec<f64>,
    /// max |x|, |z| (at least 1e-9) and max |θ| over the reached samples.
    max_d: f64,
    max_th: f64,
}

impl AircraftPath {
    fn of(sol: &Arc<Solution>) -> Self {
        let reached = sol.state[0].iter().take_while(|v| v.is_some()).count();
        let reached = if sol.t.len() == sol.state[0].len() {
            reached
        } else {
            0
        };
        let [u, w, theta, _q] = &sol.state;
        let at = |x: &[Option<f64>], j: usize| x[j].unwrap_or(0.0);
        let mut x = vec![0.0; reached];
        let mut z = vec![0.0; reached];
        for j in 1..reached {
            let dt = sol.t[j] - sol.t[j - 1];
            x[j] = x[j - 1] + 0.5 * (at(u, j) + at(u, j - 1)) * dt;
            z[j] = z[j - 1] + 0.5 * (at(w, j) + at(w, j - 1)) * dt;
        }
        let max_d = x
            .iter()
            .chain(&z)
            .fold(0.0f64, |m, v| m.max(v.abs()))
            .max(1e-9);
        let max_th = theta[..reached]
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        Self {
            of: Arc::downgrade(sol),
            x,
            z,
            max_d,
            max_th,
        }
    }
}

/// Side view of a tilt-wing aircraft pitching with θ(t) and displaced by ∫u, ∫w
/// along the exact response; the wing tilts from 90° (hover) towards 0° with V.
pub fn aircraft_view(ui: &mut Ui, f: &Frame) {
    let (rect, _resp) = view_rect(ui);
    let p = ui.painter_at(rect);
    p.rect_filled(rect, 2.0, Color32::from_rgb(24, 34, 48));
    let sol: &Solution = f.sol;
    // one cache for every aircraft panel: they all draw the current solution
    let id = egui::Id::unique("aircraft-path");
    let cached = ui.ctx().data(|d| d.get_temp::<Arc<AircraftPath>>(id));
    let path = match cached.filter(|c| c.of.ptr_eq(&Arc::downgrade(f.sol))) {
        Some(c) => c,
        None => {
            let c = Arc::new(AircraftPath::of(f.sol));
            ui.ctx().data_mut(|d| d.insert_temp(id, c.clone()));
            c
        }
    };
    let reached = path.x.len();
    if reached == 0 {
        return;
    }
    let (x, z, max_th) = (&path.x, &path.z, path.max_th);
    let [u, w, theta, _q] = &sol.state;
    // a state component at a sample below `reached` (where every one is Some)
    let at = |x: &[Option<f64>], j: usize| x[j].unwrap_or(0.0);
    let d_scale = (rect.width().min(rect.height()) as f64 * 0.3) / path.max_d;
    // Pitch drawn so that the largest |θ| shows as about 25°.
    let th_gain = if max_th > 0.0 {
        (0.45 / max_th).clamp(0.02, 50.0)
    } else {
        1.0
    };
    let j = f.idx.min(reached - 1);
    let pos =
        |j: usize| rect.center() + Vec2::new((x[j] * d_scale) as f32, (z[j] * d_scale) as f32);
    // Trail of the path so far.
    let trail: Vec<Pos2> = (0..=j)
        .step_by((j / 300).max(1))
        .map(pos)
        .chain(std::iter::once(pos(j)))
        .collect();
    if trail.len() >= 2 {
        p.add(Shape::line(
            trail,
            Stroke::new(1.0, Color32::from_gray(110)),
        ));
    }
    let c = pos(j);
    let th = (at(theta, j) * th_gain) as f32;
    let v = sol.velocity.get(j).copied().unwrap_or(0.0);
    let v_max = sol.velocity.iter().fold(1e-9f64, |m, v| m.max(v.abs()));
    let tilt = (std::f64::consts::FRAC_PI_2 * (1.0 - (v / v_max).clamp(0.0, 1.0))) as f32;
    let s = rect.width().min(rect.height()) * 0.09;
    // Nose-up θ turns the body counter-clockwise on screen (y points down).
    let rot = |dx: f32, dy: f32, a: f32| {
        let (ca, sa) = (a.cos(), a.sin());
        c + Vec2::new(dx * ca + dy * sa, -dx * sa + dy * ca) * s
    };
    let body: Vec<Pos2> = [
        (1.6, 0.0),
        (1.1, -0.25),
        (-1.2, -0.2),
        (-1.6, -0.15),
        (-1.6, 0.1),
        (1.1, 0.25),
    ]
    .iter()
    .map(|&(dx, dy)| rot(dx, dy, th))
    .collect();
    p.add(Shape::convex_polygon(
        body,
        Color32::from_rgb(200, 210, 225),
        Stroke::new(1.0, Color32::BLACK),
    ));
    // Tail fin.
    let fin = vec![
        rot(-1.2, -0.2, th),
        rot(-1.6, -0.9, th),
        rot(-1.6, -0.15, th),
    ];
    p.add(Shape::convex_polygon(
        fin,
        Color32::from_rgb(170, 180, 200),
        Stroke::new(1.0, Color32::BLACK),
    ));
    // The tilting wing: a chord through the pivot, rotated by tilt on top of θ.
    let wing_a = th + tilt;
    let pivot = rot(0.2, -0.25, th);
    let (ca, sa) = (wing_a.cos(), wing_a.sin());
    let chord = Vec2::new(ca, -sa) * s * 0.7;
    p.line_segment(
        [pivot - chord * 0.4, pivot + chord],
        Stroke::new(4.0, Color32::from_rgb(255, 140, 0)),
    );
    // Propeller disc at the wing's leading edge, normal to the chord.
    let hub = pivot + chord * 1.05;
    let normal = Vec2::new(-chord.y, chord.x) * 0.9;
    p.line_segment(
        [hub - normal, hub + normal],
        Stroke::new(2.0, Color32::from_gray(230)),
    );
    let weak = Color32::from_gray(180);
    p.text(
        rect.left_top() + Vec2::new(6.0, 4.0),
        Align2::LEFT_TOP,
        format!(
            "t = {:.2} s   V = {v:.1} ft/s   wing tilt ≈ {:.0}°\nθ = {:.4} rad{}   u = {:.3}  w = {:.3} ft/s",
            f.t,
            tilt.to_degrees(),
            at(theta, j),
            if (th_gain - 1.0).abs() > 1e-3 { format!(" (drawn ×{th_gain:.1})") } else { String::new() },
            at(u, j),
            at(w, j),
        ),
        FontId::proportional(11.0),
        weak,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_map_both_ways() {
        let b = Bounds {
            x: (-2.0, 2.0),
            y: (0.0, 10.0),
        };
        let r = Rect::from_min_size(pos2(10.0, 20.0), Vec2::new(100.0, 50.0));
        let s = b.screen_of(r, 0.0, 5.0);
        assert_eq!(s, pos2(60.0, 45.0));
        let (x, y) = b.data_at(r, s);
        assert!((x - 0.0).abs() < 1e-9 && (y - 5.0).abs() < 1e-9);
    }

    #[test]
    fn robust_range_ignores_a_pole() {
        let mut v: Vec<f64> = (0..1000).map(|i| i as f64 / 1000.0).collect();
        v.push(1e12);
        v.push(f64::NAN);
        let (lo, hi) = robust_range(v).unwrap();
        assert!(lo >= 0.0 && hi <= 1.0);
    }

    #[test]
    fn root_description_has_damping_and_frequency() {
        let d = describe_root(Complex64::new(-3.0, 4.0));
        assert!(d.contains("ζ = 0.600") && d.contains("|k| = 5.0000"), "{d}");
    }
}

#[cfg(test)]
mod aircraft_tests {
    use super::*;

    /// ∫u and ∫w by the trapezoid (exact for these linear w), over the samples the
    /// exact integration reached; the cache belongs to its own solution only.
    #[test]
    fn aircraft_path_integrates_the_reached_state_once_per_solution() {
        let mut sol = Solution {
            t: vec![0.0, 1.0, 2.0, 3.0],
            ..Default::default()
        };
        sol.state[0] = vec![Some(1.0); 4];
        sol.state[1] = vec![Some(0.0), Some(2.0), Some(4.0), None];
        sol.state[2] = vec![Some(0.1), Some(-0.3), Some(0.2), None];
        sol.state[0][3] = None;
        let sol = Arc::new(sol);
        let p = AircraftPath::of(&sol);
        assert_eq!(p.x, [0.0, 1.0, 2.0]);
        assert_eq!(p.z, [0.0, 1.0, 4.0]);
        assert_eq!((p.max_d, p.max_th), (4.0, 0.3));
        assert!(p.of.ptr_eq(&Arc::downgrade(&sol)));
        let same_content = Arc::new((*sol).clone());
        assert!(!p.of.ptr_eq(&Arc::downgrade(&same_content)));
    }
}
