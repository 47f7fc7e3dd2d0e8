//! The figure widget: [`paint_figure`] paints a [`Figure`] into an egui `Ui`.
//!
//! One code path for the window and for headless images: axes, grid, ticks, text,
//! legends and colour bars are egui shapes; curves, markers, heatmaps and surfaces
//! go through one [`PanelCallback`] per panel. Paint order per 2D panel:
//! grid → bands → GPU layers (heatmap, reference lines, curves, arrows, markers)
//! → frame, ticks, labels, cursor, legend, colour bar.

use std::f32::consts::FRAC_PI_2;

use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Shape, Stroke, StrokeKind, Vec2};

use crate::render::callback::{PanelCallback, PanelDrawData};
use crate::render::colormap::{Colormap, normalize};
use crate::render::data::{
    Color, Figure, LegendKind, LineColor, MarkerShape, OrbitCamera, PanelContent, Plot2D,
    RefLineKind, Surface3D,
};
use crate::render::heatmap::HeatmapDrawData;
use crate::render::labels;
use crate::render::layout::{
    PlotLayout, SharedX, Stacking, format_tick, layout_plot_stacked, metrics, natural_left,
};
use crate::render::lines::{LineDrawData, LineStyle, LineVertex};
use crate::render::markers::{MarkerDrawData, MarkerInstance, shape_id};
use crate::render::scale::Scale;
use crate::render::surface::{SurfaceDrawData, height_range, to_box};

const TEXT: Color32 = Color32::from_rgb(32, 32, 32);
const AXIS: Color32 = Color32::from_rgb(90, 90, 90);
const GRID: Color32 = Color32::from_rgb(228, 228, 228);
const BACKGROUND: Color32 = Color32::WHITE;
/// Behind a label drawn over a 3D surface: white, a little of the surface showing.
const LABEL_BACKING: Color32 = Color32::from_rgba_premultiplied(220, 220, 220, 220);

/// Interactive state of a figure that the explorer keeps between frames.
/// Headless rendering uses `FigureView::default()` (the figure's own ranges and
/// cameras).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FigureView {
    pub panels: Vec<PanelView>,
}

/// Pan/zoom of a 2D panel or orbit of a 3D panel. `None` = the figure's default.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PanelView {
    /// `(x_range, y_range)` overriding the plot's ranges.
    pub range: Option<((f64, f64), (f64, f64))>,
    pub camera: Option<OrbitCamera>,
}

pub(crate) fn c32(c: Color) -> Color32 {
    let [r, g, b, a] = c.0;
    Color32::from_rgba_unmultiplied(r, g, b, a)
}

/// Screen rect of panel `rect` (normalized) inside the figure area `area`.
pub fn panel_rect(area: Rect, rect: [f32; 4]) -> Rect {
    let p = |x: f32, y: f32| {
        Pos2::new(
            area.min.x + area.width() * x.clamp(0.0, 1.0),
            area.min.y + area.height() * y.clamp(0.0, 1.0),
        )
    };
    Rect::from_two_pos(p(rect[0], rect[1]), p(rect[2], rect[3]))
}

/// Paints `figure` into `rect` of `ui` and handles pan/zoom (drag, scroll,
/// double-click resets) and orbit (drag, scroll) through `view`.
///
/// Needs [`crate::render::install`] to have been called on the egui-wgpu renderer
/// that will render this frame; without it the GPU layers are skipped (and an
/// error is logged) but the text still appears.
pub fn paint_figure(
    ui: &mut egui::Ui,
    rect: Rect,
    figure: &Figure,
    view: &mut FigureView,
) -> egui::Response {
    let response = ui.allocate_rect(rect, Sense::click_and_drag());
    let painter = ui.painter_at(rect);
    let ppp = ui.ctx().pixels_per_point();
    painter.rect_filled(rect, 0.0, BACKGROUND);
    let area = panels_area(rect, figure);
    if let Some(title) = &figure.title {
        paint_title(
            &painter,
            title,
            metrics::TITLE_FONT + 2.0,
            Pos2::new(rect.center().x, rect.min.y + 6.0),
            (rect.min.x, rect.max.x),
        );
    }
    view.panels
        .resize(figure.panels.len(), PanelView::default());
    let pointer = ui.input(|i| i.pointer.hover_pos());
    let scroll = ui.input(|i| i.smooth_scroll_delta.y);
    // the layout of the panel before, for a strip that aligns with it
    let mut previous: Option<PlotLayout> = None;
    // the margin the strips that share theirs take (once a frame, and again when a
    // pan or zoom moves a strip's range)
    let mut left = shared_left(area, figure, &view.panels);
    for (index, panel) in figure.panels.iter().enumerate() {
        let prect = panel_rect(area, panel.rect);
        let over = response.hovered() && pointer.is_some_and(|p| prect.contains(p));
        match &panel.content {
            PanelContent::Plot2D(plot) => {
                let before = previous.take();
                let layout = |views: &[PanelView], left: Option<f32>| {
                    plot_layout(area, figure, index, views, before.as_ref(), left)
                };
                let mut lay = layout(&view.panels, left);
                if over && let Some(l) = &lay {
                    let moved = interact_2d(&response, pointer, scroll, l, &mut view.panels[index]);
                    if moved {
                        if plot.align_with_previous {
                            share_time_axis(&mut view.panels, index, before.as_ref());
                            ui.ctx().request_repaint();
                        }
                        // laid out again with the view it moved to
                        left = shared_left(area, figure, &view.panels);
                        lay = layout(&view.panels, left);
                    }
                }
                if let Some(lay) = lay {
                    // a legend over the data fades while the pointer is on it
                    let on_legend = over
                        && pointer.zip(lay.legend_rect).is_some_and(|(p, r)| {
                            p.x >= r[0] && p.x <= r[2] && p.y >= r[1] && p.y <= r[3]
                        });
                    let fade = on_legend && lay.legend_over_plot();
                    paint_plot(&painter, plot, &lay, ppp, fade);
                    previous = Some(lay);
                }
            }
            PanelContent::Surface3D(surface) => {
                previous = None;
                let pv = &mut view.panels[index];
                let mut cam = pv.camera.unwrap_or(surface.camera);
                if over {
                    let d = response.drag_delta();
                    if d != Vec2::ZERO || scroll != 0.0 || response.double_clicked() {
                        cam.yaw -= d.x * 0.01;
                        cam.pitch += d.y * 0.01;
                        cam.distance *= (-scroll * 0.002).exp();
                        pv.camera = if response.double_clicked() {
                            None
                        } else {
                            Some(cam.clamped())
                        };
                    }
                }
                let cam = pv.camera.unwrap_or(surface.camera);
                paint_surface(&painter, surface, prect, &cam, ppp);
            }
        }
    }
    response
}

/// The width of a text at a font size, as this painter lays it out.
fn text_measure(painter: &egui::Painter) -> impl Fn(&str, f32) -> f32 + '_ {
    |t: &str, s: f32| {
        painter
            .layout_no_wrap(t.to_string(), FontId::proportional(s), TEXT)
            .size()
            .x
    }
}

/// Narrowest title font, as a fraction of its size, before a title is cut short.
const TITLE_SHRINK: f32 = 0.8;

/// A title centred at `top` (the centre of its top edge), kept inside the panel's
/// x extent `within`: moved sideways where it would stick out on one side (a plot
/// area off the panel's centre, beside a legend column), set smaller (down to
/// [`TITLE_SHRINK`]) where it is wider than the panel, and cut at a word with "…"
/// where even that is too wide. (The explorer's panels are a quarter of the window:
/// the extended-space title lost its first words to the panel's left edge.)
fn paint_title(painter: &egui::Painter, text: &str, size: f32, top: Pos2, within: (f32, f32)) {
    const MARGIN: f32 = 4.0;
    let room = (within.1 - within.0 - 2.0 * MARGIN).max(1.0);
    let measure = text_measure(painter);
    let (shown, font) = fit_title(text, size, room, &measure);
    let w = measure(&shown, font);
    let lo = within.0 + MARGIN + 0.5 * w;
    let hi = within.1 - MARGIN - 0.5 * w;
    let x = if lo <= hi {
        top.x.clamp(lo, hi)
    } else {
        0.5 * (within.0 + within.1)
    };
    painter.text(
        Pos2::new(x, top.y),
        Align2::CENTER_TOP,
        shown,
        FontId::proportional(font),
        TEXT,
    );
}

/// The text and font size of a title `room` wide at most, `measure(text, size)` its
/// width: as it is; else smaller, down to [`TITLE_SHRINK`]; else also cut after the
/// last word that leaves room for " …".
fn fit_title(
    text: &str,
    size: f32,
    room: f32,
    measure: impl Fn(&str, f32) -> f32,
) -> (String, f32) {
    let w = measure(text, size);
    if w <= room {
        return (text.to_string(), size);
    }
    let font = (size * room / w).max(size * TITLE_SHRINK);
    if measure(text, font) <= room {
        return (text.to_string(), font);
    }
    let words: Vec<&str> = text.split(' ').collect();
    let shown = (1..words.len())
        .rev()
        .map(|k| format!("{} …", words[..k].join(" ")))
        .find(|c| measure(c, font) <= room)
        .unwrap_or_else(|| "…".into());
    (shown, font)
}

/// The part of the figure rect the panels share (below the figure title).
fn panels_area(rect: Rect, figure: &Figure) -> Rect {
    let mut area = rect;
    if figure.title.is_some() {
        area.min.y += metrics::TITLE_FONT + 14.0;
    }
    area
}

/// Layout of 2D panel `index` when `figure` is painted into `rect` with `view`:
/// exactly what [`paint_figure`] uses, for hit-testing (screen → data) in the
/// explorer and for geometry tests. `None` for a 3D panel or a bad index.
pub fn panel_layout(
    rect: Rect,
    figure: &Figure,
    index: usize,
    view: &FigureView,
) -> Option<PlotLayout> {
    let area = panels_area(rect, figure);
    let left = shared_left(area, figure, &view.panels);
    plot_layout(area, figure, index, &view.panels, None, left)
}

/// The left edge the plots that share their margin ([`Plot2D::share_left_margin`])
/// start at: the largest of their [`natural_left`]s, `None` where none shares it.
fn shared_left(area: Rect, figure: &Figure, views: &[PanelView]) -> Option<f32> {
    figure
        .panels
        .iter()
        .enumerate()
        .filter_map(|(i, p)| match &p.content {
            PanelContent::Plot2D(q) if q.share_left_margin => Some(natural_left(
                q,
                to_arr(panel_rect(area, p.rect)),
                views.get(i).and_then(|v| v.range),
            )),
            _ => None,
        })
        .reduce(f32::max)
}

/// The layout of 2D panel `index` in the panels' `area`, with the pan/zoom of
/// `views`: [`layout_plot`], the plot area's x extent taken from the panel before
/// where the plot asks for it ([`Plot2D::align_with_previous`]) — from `previous`,
/// that panel's layout, where the caller has it (the frame loop), else laid out
/// anew; `shared_left` is [`shared_left`]'s margin.
fn plot_layout(
    area: Rect,
    figure: &Figure,
    index: usize,
    views: &[PanelView],
    previous: Option<&PlotLayout>,
    shared_left: Option<f32>,
) -> Option<PlotLayout> {
    let panel = figure.panels.get(index)?;
    let PanelContent::Plot2D(plot) = &panel.content else {
        return None;
    };
    let prect = panel_rect(area, panel.rect);
    let range = views.get(index).and_then(|v| v.range);
    let shared_x = if plot.align_with_previous && index > 0 {
        match previous {
            Some(l) => Some(SharedX::of(l)),
            None => plot_layout(area, figure, index - 1, views, None, shared_left)
                .map(|l| SharedX::of(&l)),
        }
    } else {
        None
    };
    let strip_bottom = figure
        .panels
        .get(index + 1)
        .and_then(|next| match &next.content {
            PanelContent::Plot2D(p) if p.align_with_previous => {
                Some(panel_rect(area, next.rect).max.y)
            }
            _ => None,
        });
    let stacking = Stacking {
        shared_x,
        strip_bottom,
        min_left: shared_left.filter(|_| plot.share_left_margin),
    };
    Some(layout_plot_stacked(plot, to_arr(prect), range, stacking))
}

fn to_arr(r: Rect) -> [f32; 4] {
    [r.min.x, r.min.y, r.max.x, r.max.y]
}

fn interact_2d(
    response: &egui::Response,
    pointer: Option<Pos2>,
    scroll: f32,
    lay: &PlotLayout,
    pv: &mut PanelView,
) -> bool {
    let t = &lay.transform;
    let (mut xr, mut yr) = (t.x_range, t.y_range);
    let mut changed = false;
    let d = response.drag_delta();
    if d != Vec2::ZERO {
        let w = f64::from(t.rect[2] - t.rect[0]).max(1.0);
        let h = f64::from(t.rect[3] - t.rect[1]).max(1.0);
        let dx = -f64::from(d.x) * (xr.1 - xr.0) / w;
        let dy = f64::from(d.y) * (yr.1 - yr.0) / h;
        xr = (xr.0 + dx, xr.1 + dx);
        yr = (yr.0 + dy, yr.1 + dy);
        changed = true;
    }
    if let (Some(p), true) = (pointer, scroll != 0.0) {
        let c = t.to_data([f64::from(p.x), f64::from(p.y)]);
        let f = f64::from((-scroll * 0.002).exp());
        xr = (c[0] + (xr.0 - c[0]) * f, c[0] + (xr.1 - c[0]) * f);
        yr = (c[1] + (yr.0 - c[1]) * f, c[1] + (yr.1 - c[1]) * f);
        changed = true;
    }
    if response.double_clicked() {
        pv.range = None;
        true
    } else if changed {
        pv.range = Some((xr, yr));
        true
    } else {
        false
    }
}

/// Hands the time range a strip's pan or zoom gave it (panel `index`) to the plot
/// above, whose time axis it shares ([`Plot2D::align_with_previous`]): the strip
/// takes its x range from there, so both move together. A double click on the strip
/// resets both.
fn share_time_axis(panels: &mut [PanelView], index: usize, above: Option<&PlotLayout>) {
    let (Some(above), Some(above_view)) = (above, index.checked_sub(1)) else {
        return;
    };
    panels[above_view].range = panels[index]
        .range
        .map(|(x, _)| (x, above.transform.y_range));
}

/// [`vertical_text`] at most `room` long: smaller, then cut at a word
/// ([`fit_title`]); the y titles and colour-bar labels of the explorer's short
/// panels ran off them.
fn vertical_fitted(painter: &egui::Painter, center: Pos2, text: &str, size: f32, room: f32) {
    let measure = text_measure(painter);
    let (shown, font) = fit_title(text, size, room.max(1.0), measure);
    vertical_text(painter, center, &shown, FontId::proportional(font), TEXT);
}

/// Text rotated 90° counter-clockwise, centred at `center`.
fn vertical_text(painter: &egui::Painter, center: Pos2, text: &str, font: FontId, color: Color32) {
    let galley = painter.layout_no_wrap(text.to_string(), font, color);
    paint_upright(painter, center, galley, color);
}

/// A laid-out text rotated 90° counter-clockwise, centred at `center`.
fn paint_upright(
    painter: &egui::Painter,
    center: Pos2,
    galley: std::sync::Arc<egui::Galley>,
    color: Color32,
) {
    let pos = center - galley.size() * 0.5;
    painter.add(
        egui::epaint::TextShape::new(pos, galley, color)
            .with_angle_and_anchor(-FRAC_PI_2, Align2::CENTER_CENTER),
    );
}

/// `fade_legend`: the legend is drawn faint (the pointer is on a legend box that
/// lies over the data, so that the data under it can be read).
fn paint_plot(
    painter: &egui::Painter,
    plot: &Plot2D,
    lay: &PlotLayout,
    ppp: f32,
    fade_legend: bool,
) {
    let t = lay.transform;
    let pr = Rect::from_min_max(
        Pos2::new(t.rect[0], t.rect[1]),
        Pos2::new(t.rect[2], t.rect[3]),
    );
    if pr.width() < 2.0 || pr.height() < 2.0 {
        return;
    }
    let sx = |x: f64| t.to_screen([x, t.y_range.0])[0] as f32;
    let sy = |y: f64| t.to_screen([t.x_range.0, y])[1] as f32;
    let clip = painter.with_clip_rect(pr.intersect(painter.clip_rect()));

    // Grid.
    for &x in &lay.x_ticks {
        clip.line_segment(
            [Pos2::new(sx(x), pr.min.y), Pos2::new(sx(x), pr.max.y)],
            Stroke::new(1.0, GRID),
        );
    }
    for &y in &lay.y_ticks {
        clip.line_segment(
            [Pos2::new(pr.min.x, sy(y)), Pos2::new(pr.max.x, sy(y))],
            Stroke::new(1.0, GRID),
        );
    }
    // Bands.
    for b in &plot.bands {
        let (a, c) = (
            sx(b.x0.min(b.x1)),
            sx(b.x0.max(b.x1)).max(sx(b.x0.min(b.x1)) + 1.0),
        );
        if a.is_finite() && c.is_finite() {
            clip.rect_filled(
                Rect::from_min_max(Pos2::new(a, pr.min.y), Pos2::new(c, pr.max.y)),
                0.0,
                c32(b.color),
            );
        }
    }

    // GPU layers.
    let data = plot_draw_data(plot, lay, ppp);
    let vp = [
        pr.min.x * ppp,
        pr.min.y * ppp,
        pr.width() * ppp,
        pr.height() * ppp,
    ];
    clip.add(egui_wgpu::Callback::new_paint_callback(
        pr,
        PanelCallback::new(data, vp),
    ));

    // Cursor.
    if let Some(cx) = plot.cursor_x {
        let x = sx(cx);
        if x >= pr.min.x && x <= pr.max.x {
            clip.line_segment(
                [Pos2::new(x, pr.min.y), Pos2::new(x, pr.max.y)],
                Stroke::new(1.5, Color32::from_rgb(60, 60, 60)),
            );
        }
    }
    // Annotations, then the marker labels around them ([`labels`]: inside the
    // frame, off other text, markers and curves, nearest their own marker; one
    // label for markers drawn over each other). A marker outside the frame (panned
    // away) has no label: shifted inside, it would name a place it is not.
    let small = FontId::proportional(metrics::TICK_FONT);
    let screen = |p: [f64; 2]| {
        let p = t.to_screen(p);
        [p[0] as f32, p[1] as f32]
    };
    let mut text: Vec<labels::Rect> = lay
        .legend_rect
        .filter(|_| lay.legend_over_plot())
        .into_iter()
        .collect();
    for a in &plot.annotations {
        let [x, y] = screen(a.pos);
        let r = clip.text(
            Pos2::new(x, y),
            Align2::LEFT_BOTTOM,
            &a.text,
            small.clone(),
            c32(a.color),
        );
        text.push(to_arr(r));
    }
    if plot.markers.iter().any(|m| m.label.is_some()) {
        let frame = to_arr(pr);
        let marks: Vec<labels::Mark> = plot
            .markers
            .iter()
            .map(|m| {
                let ([x, y], r) = (screen(m.pos), 0.5 * m.size_px);
                let look = plot
                    .markers
                    .iter()
                    .position(|o| (o.shape, o.filled, o.color) == (m.shape, m.filled, m.color))
                    .unwrap_or(0);
                labels::Mark {
                    rect: [x - r, y - r, x + r, y + r],
                    look,
                }
            })
            .collect();
        let mut curves: Vec<labels::Segment> = Vec::new();
        for l in &plot.lines {
            labels::curve_segments(l.points.iter().map(|&p| screen(p)), &mut curves);
        }
        let wanted: Vec<labels::MarkerLabel> = plot
            .markers
            .iter()
            .zip(&marks)
            .filter(|(_, k)| {
                let b = k.rect;
                b[2] >= frame[0] && b[0] <= frame[2] && b[3] >= frame[1] && b[1] <= frame[3]
            })
            .filter_map(|(m, k)| {
                Some(labels::MarkerLabel {
                    anchor: screen(m.pos),
                    radius: 0.5 * m.size_px,
                    look: k.look,
                    text: m.label.clone()?,
                })
            })
            .collect();
        let merged = labels::merge_coincident(&wanted);
        let galleys: Vec<_> = merged
            .iter()
            .map(|l| clip.layout_no_wrap(l.text.clone(), small.clone(), TEXT))
            .collect();
        let boxes: Vec<labels::LabelBox> = merged
            .iter()
            .zip(&galleys)
            .map(|(l, g)| labels::LabelBox {
                anchor: l.anchor,
                radius: l.radius,
                look: l.look,
                size: [g.size().x, g.size().y],
            })
            .collect();
        let scene = labels::Scene {
            frame,
            text: &text,
            marks: &marks,
            curves: &curves,
        };
        for ((r, g), b) in labels::place_labels(&scene, &boxes)
            .into_iter()
            .zip(galleys)
            .zip(&boxes)
        {
            if let Some([p, q]) = labels::leader(b, r, &marks) {
                clip.line_segment(
                    [Pos2::new(p[0], p[1]), Pos2::new(q[0], q[1])],
                    Stroke::new(0.8, AXIS),
                );
            }
            clip.galley(Pos2::new(r[0], r[1]), g, TEXT);
        }
    }

    // Frame, ticks, tick labels.
    painter.rect_stroke(pr, 0.0, Stroke::new(1.0, AXIS), StrokeKind::Outside);
    let tick_font = FontId::proportional(metrics::TICK_FONT);
    for &x in &lay.x_ticks {
        let px = sx(x);
        painter.line_segment(
            [
                Pos2::new(px, pr.max.y),
                Pos2::new(px, pr.max.y + metrics::TICK_LEN),
            ],
            Stroke::new(1.0, AXIS),
        );
        if lay.x_labels {
            painter.text(
                Pos2::new(px, pr.max.y + metrics::TICK_LEN + 2.0),
                Align2::CENTER_TOP,
                format_tick(x, &lay.x_ticks),
                tick_font.clone(),
                TEXT,
            );
        }
    }
    let mut y_label_w = 0.0f32;
    for (&y, label) in lay.y_ticks.iter().zip(&lay.y_tick_labels) {
        let py = sy(y);
        painter.line_segment(
            [
                Pos2::new(pr.min.x - metrics::TICK_LEN, py),
                Pos2::new(pr.min.x, py),
            ],
            Stroke::new(1.0, AXIS),
        );
        let r = painter.text(
            Pos2::new(pr.min.x - metrics::TICK_LEN - 3.0, py),
            Align2::RIGHT_CENTER,
            label,
            tick_font.clone(),
            TEXT,
        );
        y_label_w = y_label_w.max(r.width());
    }
    if lay.x_labels {
        painter.text(
            Pos2::new(
                pr.center().x,
                pr.max.y + metrics::TICK_LEN + metrics::TICK_FONT + 6.0,
            ),
            Align2::CENTER_TOP,
            plot.x_axis.title(),
            FontId::proportional(metrics::LABEL_FONT),
            TEXT,
        );
    }
    let [_, py0, _, py1] = lay.panel;
    // (below the title: a long label, "Δθ, signed log scale [rad]" on the explorer's
    // short error strip, had run over its first word)
    let top = lay
        .title_y
        .map_or(py0, |y| y + metrics::TITLE_FONT + 4.0)
        .min(pr.center().y);
    vertical_fitted(
        painter,
        Pos2::new(
            pr.min.x - metrics::TICK_LEN - 6.0 - y_label_w - metrics::LABEL_FONT * 0.6,
            pr.center().y,
        ),
        &plot.y_axis.title(),
        metrics::LABEL_FONT,
        (pr.center().y - top).min(py1 - pr.center().y) * 2.0 - 4.0,
    );
    if let Some(title_y) = lay.title_y {
        paint_title(
            painter,
            &plot.title,
            metrics::TITLE_FONT,
            Pos2::new(pr.center().x, title_y),
            lay.title_x,
        );
    }

    // Legend.
    if let Some(lr) = lay.legend_rect {
        let lr = Rect::from_min_max(Pos2::new(lr[0], lr[1]), Pos2::new(lr[2], lr[3]));
        // Translucent, so a legend inside a narrow plot still shows the data; faint
        // while the pointer is on it there.
        let alpha = if fade_legend { LEGEND_FADE } else { 1.0 };
        painter.rect_filled(
            lr,
            3.0,
            Color32::from_rgba_unmultiplied(250, 250, 250, 215).gamma_multiply(alpha),
        );
        painter.rect_stroke(
            lr,
            3.0,
            Stroke::new(1.0, Color32::from_rgb(200, 200, 200)),
            StrokeKind::Inside,
        );
        let font = FontId::proportional(metrics::LEGEND_FONT);
        for (e, pos) in &lay.legend {
            let y = pos[1];
            let x0 = pos[0];
            let x1 = x0 + metrics::LEGEND_SWATCH - 6.0;
            let col = c32(e.color).gamma_multiply(alpha);
            match &e.kind {
                LegendKind::Line | LegendKind::Reference => {
                    let stroke = Stroke::new(2.0, col);
                    match &e.dash {
                        Some(d) if d.len() >= 2 => {
                            painter.extend(Shape::dashed_line(
                                &[Pos2::new(x0, y), Pos2::new(x1, y)],
                                stroke,
                                d[0].max(1.0),
                                d[1].max(1.0),
                            ));
                        }
                        _ => {
                            painter.line_segment([Pos2::new(x0, y), Pos2::new(x1, y)], stroke);
                        }
                    }
                }
                LegendKind::Marker { shape, filled } => {
                    legend_marker(painter, Pos2::new(0.5 * (x0 + x1), y), *shape, *filled, col)
                }
                LegendKind::Band => {
                    painter.rect_filled(
                        Rect::from_center_size(
                            Pos2::new(0.5 * (x0 + x1), y),
                            Vec2::new(x1 - x0, 10.0),
                        ),
                        1.0,
                        col,
                    );
                }
            }
            painter.text(
                Pos2::new(x0 + metrics::LEGEND_SWATCH, y),
                Align2::LEFT_CENTER,
                &e.label,
                font.clone(),
                TEXT.gamma_multiply(alpha),
            );
        }
    }

    // Colour bar.
    if let (Some(cb), Some(r)) = (&plot.colorbar, lay.colorbar_rect) {
        let r = Rect::from_min_max(Pos2::new(r[0], r[1]), Pos2::new(r[2], r[3]));
        paint_colorbar(
            painter,
            r,
            cb.colormap,
            cb.range,
            cb.scale,
            &crate::render::data::Axis::new(cb.label.clone(), cb.unit.clone()).title(),
        );
    }
}

/// How much of a legend over the data shows while the pointer is on it.
const LEGEND_FADE: f32 = 0.15;

fn legend_marker(painter: &egui::Painter, c: Pos2, shape: MarkerShape, filled: bool, col: Color32) {
    let s = Stroke::new(1.8, col);
    let r = 4.5;
    let fill = if filled { col } else { Color32::TRANSPARENT };
    let poly = |pts: Vec<Pos2>| Shape::convex_polygon(pts, fill, s);
    match shape {
        MarkerShape::Cross => {
            painter.line_segment([c + Vec2::new(-r, -r), c + Vec2::new(r, r)], s);
            painter.line_segment([c + Vec2::new(-r, r), c + Vec2::new(r, -r)], s);
        }
        MarkerShape::Circle => {
            painter.circle(c, r, fill, s);
        }
        MarkerShape::Square => {
            let h = r * 0.82;
            painter.add(poly(vec![
                c + Vec2::new(-h, -h),
                c + Vec2::new(h, -h),
                c + Vec2::new(h, h),
                c + Vec2::new(-h, h),
            ]));
        }
        MarkerShape::Diamond => {
            painter.add(poly(vec![
                c + Vec2::new(0.0, -r),
                c + Vec2::new(r, 0.0),
                c + Vec2::new(0.0, r),
                c + Vec2::new(-r, 0.0),
            ]));
        }
        MarkerShape::Triangle => {
            painter.add(poly(vec![
                c + Vec2::new(0.0, -r),
                c + Vec2::new(r * 0.87, r * 0.5),
                c + Vec2::new(-r * 0.87, r * 0.5),
            ]));
        }
    }
}

/// A vertical colour bar in `r` with ticks and the rotated label to its right.
/// The ticks of a colour bar `height` points tall: one per 40 points, 2 to 8
/// (drawn position, label).
fn colorbar_ticks(range: (f64, f64), height: f32, scale: Scale) -> Vec<(f64, String)> {
    scale.ticks(range, ((height / 40.0) as usize).clamp(2, 8))
}

fn paint_colorbar(
    painter: &egui::Painter,
    r: Rect,
    cmap: Colormap,
    range: (f64, f64),
    scale: Scale,
    label: &str,
) {
    let mut mesh = egui::Mesh::default();
    let steps = 64u32;
    for k in 0..=steps {
        let f = k as f32 / steps as f32;
        let y = r.max.y - f * r.height();
        let col = c32(cmap.sample(f64::from(f)));
        mesh.colored_vertex(Pos2::new(r.min.x, y), col);
        mesh.colored_vertex(Pos2::new(r.max.x, y), col);
        if k > 0 {
            let i = 2 * k;
            mesh.add_triangle(i - 2, i - 1, i);
            mesh.add_triangle(i - 1, i + 1, i);
        }
    }
    painter.add(Shape::mesh(mesh));
    painter.rect_stroke(r, 0.0, Stroke::new(1.0, AXIS), StrokeKind::Outside);
    let ticks = colorbar_ticks(range, r.height(), scale);
    let font = FontId::proportional(metrics::TICK_FONT);
    let mut w = 0.0f32;
    for (v, label) in ticks {
        let y = r.max.y - normalize(v, range) as f32 * r.height();
        painter.line_segment(
            [Pos2::new(r.max.x, y), Pos2::new(r.max.x + 3.0, y)],
            Stroke::new(1.0, AXIS),
        );
        let tr = painter.text(
            Pos2::new(r.max.x + 5.0, y),
            Align2::LEFT_CENTER,
            label,
            font.clone(),
            TEXT,
        );
        w = w.max(tr.width());
    }
    // (the bar spans the plot's height; its label may reach past the ends into the
    // margins above and below)
    vertical_fitted(
        painter,
        Pos2::new(r.max.x + 10.0 + w + metrics::LABEL_FONT * 0.5, r.center().y),
        label,
        metrics::LABEL_FONT,
        r.height() + 40.0,
    );
}

/// Builds the GPU layers of a 2D plot in physical pixels relative to the plot rect.
pub fn plot_draw_data(plot: &Plot2D, lay: &PlotLayout, ppp: f32) -> PanelDrawData {
    let t = lay.transform;
    let ppp64 = f64::from(ppp);
    let ox = f64::from(t.rect[0]);
    let oy = f64::from(t.rect[1]);
    let to_px = |p: [f64; 2]| {
        let s = t.to_screen(p);
        [(s[0] - ox) * ppp64, (s[1] - oy) * ppp64]
    };
    let w = f64::from(t.rect[2] - t.rect[0]) * ppp64;
    let h = f64::from(t.rect[3] - t.rect[1]) * ppp64;
    let clip = [0.0, 0.0, w, h];
    let mut out = PanelDrawData::default();

    if let Some(hm) = &plot.heatmap {
        let (nx, ny) = (hm.nx.max(1), hm.ny.max(1));
        let hx = if nx > 1 {
            0.5 * (hm.x_range.1 - hm.x_range.0) / (nx - 1) as f64
        } else {
            0.5
        };
        let hy = if ny > 1 {
            0.5 * (hm.y_range.1 - hm.y_range.0) / (ny - 1) as f64
        } else {
            0.5
        };
        let a = to_px([hm.x_range.0 - hx, hm.y_range.1 + hy]);
        let b = to_px([hm.x_range.1 + hx, hm.y_range.0 - hy]);
        let vr = hm.value_range.unwrap_or_else(|| finite_range(&hm.values));
        out.heatmap = Some(HeatmapDrawData {
            nx: hm.nx as u32,
            ny: hm.ny as u32,
            values: hm.values.clone(),
            rect_px: [a[0] as f32, a[1] as f32, b[0] as f32, b[1] as f32],
            value_range: (vr.0 as f32, vr.1 as f32),
            colormap: hm.colormap,
        });
    }

    let mut lines = LineDrawData::default();
    let mut markers = MarkerDrawData::default();
    let dash_px = |d: &Option<Vec<f32>>| {
        let mut out = [0.0f32; 4];
        if let Some(d) = d {
            for (o, v) in out.iter_mut().zip(d.iter()) {
                *o = v.max(0.0) * ppp;
            }
            if out[1] == 0.0 && out[0] > 0.0 {
                out[1] = out[0];
            }
        }
        out
    };
    let (xr, yr) = (t.x_range, t.y_range);
    let far = 4.0 * ((xr.1 - xr.0).abs() + (yr.1 - yr.0).abs());
    for r in &plot.ref_lines {
        let style = LineStyle {
            width_px: r.width_px * ppp,
            dash_px: dash_px(&r.dash),
            arrow_spacing_px: None,
        };
        let color = r.color.to_linear_premultiplied();
        let vertex = |p: [f64; 2]| {
            Some(LineVertex {
                pos: to_px(p),
                color,
            })
        };
        let (a, b) = match r.kind {
            RefLineKind::Vertical(x) => ([x, yr.0 - far], [x, yr.1 + far]),
            RefLineKind::Horizontal(y) => ([xr.0 - far, y], [xr.1 + far, y]),
            RefLineKind::Circle { center, radius } => {
                // 256 chords: under 0.1 px error for radii up to ~400 px.
                let verts = (0..=256).map(|k| {
                    let a = std::f64::consts::TAU * f64::from(k) / 256.0;
                    vertex([center[0] + radius * a.cos(), center[1] + radius * a.sin()])
                });
                lines.add_polyline(verts, style, clip, &mut markers.markers);
                continue;
            }
            RefLineKind::Through { from, to }
            | RefLineKind::Ray {
                origin: from,
                toward: to,
            } => {
                let d = [to[0] - from[0], to[1] - from[1]];
                let n = d[0].hypot(d[1]);
                if !(n > 0.0 && n.is_finite()) {
                    continue;
                }
                let e = [d[0] / n * far, d[1] / n * far];
                let start = if matches!(r.kind, RefLineKind::Ray { .. }) {
                    from
                } else {
                    [from[0] - e[0], from[1] - e[1]]
                };
                (start, [from[0] + e[0], from[1] + e[1]])
            }
        };
        lines.add_polyline([vertex(a), vertex(b)], style, clip, &mut markers.markers);
    }
    for s in &plot.lines {
        let style = LineStyle {
            width_px: s.width_px * ppp,
            dash_px: dash_px(&s.dash),
            arrow_spacing_px: s.arrows.then_some(150.0 * ppp),
        };
        match &s.color {
            LineColor::Solid(c) => {
                let color = c.to_linear_premultiplied();
                lines.add_polyline(
                    s.points.iter().map(|p| {
                        Some(LineVertex {
                            pos: to_px(*p),
                            color,
                        })
                    }),
                    style,
                    clip,
                    &mut markers.markers,
                );
            }
            LineColor::Mapped {
                values,
                colormap,
                range,
            } => {
                // 256-entry linear lookup instead of the polynomial per vertex:
                // indistinguishable on screen, several times cheaper for 200k points.
                let lut: Vec<[f32; 4]> = colormap
                    .lut(256)
                    .into_iter()
                    .map(|c| Color(c).to_linear_premultiplied())
                    .collect();
                let verts = s.points.iter().enumerate().map(|(i, p)| {
                    let v = values.get(i).copied().unwrap_or(f64::NAN);
                    let t = normalize(v, *range);
                    let k = if t.is_nan() {
                        0
                    } else {
                        (t.clamp(0.0, 1.0) * 255.0).round() as usize
                    };
                    Some(LineVertex {
                        pos: to_px(*p),
                        color: lut.get(k).copied().unwrap_or([0.0, 0.0, 0.0, 1.0]),
                    })
                });
                lines.add_polyline(verts, style, clip, &mut markers.markers);
            }
        }
    }
    for m in &plot.markers {
        let p = to_px(m.pos);
        if !(p[0].is_finite() && p[1].is_finite()) {
            continue;
        }
        let r = (m.size_px * 0.5 * ppp).max(1.0);
        let stroke = match m.shape {
            MarkerShape::Cross => 2.2 * ppp,
            _ if m.filled => 0.0,
            _ => 1.8 * ppp,
        };
        let rot = if m.shape == MarkerShape::Triangle {
            -FRAC_PI_2
        } else {
            FRAC_PI_2
        };
        // A white halo keeps markers readable on top of curves.
        let halo_stroke = if stroke > 0.0 {
            stroke + 2.5 * ppp
        } else {
            0.0
        };
        let halo_r = if stroke > 0.0 { r } else { r + 1.2 * ppp };
        markers.markers.push(MarkerInstance::new(
            [p[0] as f32, p[1] as f32],
            halo_r,
            rot,
            shape_id(m.shape),
            halo_stroke,
            [1.0, 1.0, 1.0, 1.0],
        ));
        markers.markers.push(MarkerInstance::new(
            [p[0] as f32, p[1] as f32],
            r,
            rot,
            shape_id(m.shape),
            stroke,
            m.color.to_linear_premultiplied(),
        ));
    }
    out.lines = lines;
    out.markers = markers;
    out
}

fn finite_range(v: &[f32]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.iter().filter(|x| x.is_finite()) {
        lo = lo.min(f64::from(*x));
        hi = hi.max(f64::from(*x));
    }
    if lo > hi { (0.0, 1.0) } else { (lo, hi) }
}

/// Screen rect of the 3D viewport inside a surface panel (room for title and
/// colour bar).
pub fn surface_viewport(s: &Surface3D, panel: Rect) -> Rect {
    let mut r = panel.shrink(4.0);
    if !s.title.is_empty() {
        r.min.y += metrics::TITLE_FONT + 8.0;
    }
    if s.colorbar {
        r.max.x -= surface_colorbar_room(s, r.height());
    }
    r
}

/// The width kept right of a surface's viewport for its colour bar: the gap and the
/// bar, its tick labels (estimated as [`paint_colorbar`] will choose them for a bar
/// 0.7 of `height` tall) and its upright label — 70 points at least. A fixed 70 had
/// let the label of a bar with ticks like 1.0e-12 run into the next panel's axis
/// title.
fn surface_colorbar_room(s: &Surface3D, height: f32) -> f32 {
    let range = crate::render::surface::height_range(s);
    let ticks = colorbar_ticks(range, 0.7 * height, s.z_axis.scale);
    // (a sign or a point is about half a digit wide: `text_width`'s digit width for
    // every character had taken "-0.5" for 26 points, and a small panel's room had
    // shrunk for nothing)
    let w = ticks
        .iter()
        .map(|(_, label)| {
            let narrow = label
                .chars()
                .filter(|c| matches!(c, '.' | '-' | '+'))
                .count();
            crate::render::layout::text_width(label, metrics::TICK_FONT)
                - 0.5 * narrow as f32 * metrics::TICK_FONT * metrics::CHAR_WIDTH
        })
        .fold(0.0f32, f32::max);
    (8.0 + metrics::COLORBAR_WIDTH + 10.0 + w + metrics::LABEL_FONT).max(70.0)
}

/// Where the label of a 3-D curve ending at `q` goes: above right of it, or above
/// left where the right would run past the viewport into the colour bar (a
/// trajectory ending at the box's right corner: its label lay over the bar's ticks).
fn curve_label_rect(q: Pos2, size: Vec2, viewport: Rect) -> Rect {
    let right = Align2::LEFT_BOTTOM.anchor_size(q + Vec2::new(6.0, -6.0), size);
    if right.max.x <= viewport.max.x {
        right
    } else {
        Align2::RIGHT_BOTTOM.anchor_size(q + Vec2::new(-6.0, -6.0), size)
    }
}

/// The axes of a surface panel as laid out for one viewport: lines, ticks and the
/// texts with their centres.
struct SurfaceAxes {
    lines: Vec<[Pos2; 2]>,
    texts: Vec<AxisText>,
}

struct AxisText {
    center: Pos2,
    galley: std::sync::Arc<egui::Galley>,
    /// Turned upright (the title of an axis that runs steeply on screen).
    upright: bool,
    /// An axis title, not a tick label.
    title: bool,
}

impl AxisText {
    /// Its box on screen.
    fn rect(&self) -> Rect {
        let s = self.galley.size();
        let size = if self.upright { Vec2::new(s.y, s.x) } else { s };
        Rect::from_center_size(self.center, size)
    }
}

/// The projection of box coordinates to screen points in the viewport `vr` (None
/// behind the camera).
fn surface_projection(vp: glam::Mat4, vr: Rect) -> impl Fn(glam::Vec3) -> Option<Pos2> {
    move |p: glam::Vec3| {
        let c = vp * p.extend(1.0);
        (c.w > 1e-4).then(|| {
            let n = c.truncate() / c.w;
            Pos2::new(
                vr.min.x + (n.x + 1.0) * 0.5 * vr.width(),
                vr.min.y + (1.0 - n.y) * 0.5 * vr.height(),
            )
        })
    }
}

/// Axis edges on the floor nearest the viewer and the z axis at the left-back corner,
/// with ticks and labels on the side away from the floor's centre, along the screen
/// normal of each axis. Each label is pushed out by its own extent along that normal
/// (half its width where the axis runs steeply on screen, half its height where it
/// runs flat), and the title clears the widest tick label, so no text overlaps the
/// axis or another label whatever the camera.
fn surface_axes(
    painter: &egui::Painter,
    s: &Surface3D,
    cam: &OrbitCamera,
    vr: Rect,
    zr: (f64, f64),
    compact: bool,
) -> SurfaceAxes {
    let title = |a: &crate::render::data::Axis| {
        if compact {
            a.compact_title()
        } else {
            a.title()
        }
    };
    let vp = cam.view_proj(vr.width() / vr.height());
    let project = surface_projection(vp, vr);
    let eye = cam.eye();
    let ys = if eye.y >= 0.0 { 1.0 } else { -1.0 };
    let xs = if eye.x >= 0.0 { 1.0 } else { -1.0 };
    let zf = -crate::render::surface::BOX[2];
    let center = project(glam::Vec3::new(0.0, 0.0, zf)).unwrap_or(vr.center());
    let font = FontId::proportional(metrics::TICK_FONT);
    let label_font = FontId::proportional(metrics::LABEL_FONT);
    let extent = |size: Vec2, n: Vec2| 0.5 * (n.x.abs() * size.x + n.y.abs() * size.y);
    let mut out = SurfaceAxes {
        lines: Vec::new(),
        texts: Vec::new(),
    };
    let mut axis = |from: glam::Vec3,
                    to: glam::Vec3,
                    range: (f64, f64),
                    scale: Scale,
                    title: String,
                    world: &dyn Fn(f64) -> glam::Vec3| {
        let (Some(a), Some(b)) = (project(from), project(to)) else {
            return;
        };
        out.lines.push([a, b]);
        let mid = Pos2::new(0.5 * (a.x + b.x), 0.5 * (a.y + b.y));
        let along = b - a;
        let mut n = if along.length() > 1e-3 {
            Vec2::new(-along.y, along.x).normalized()
        } else {
            (mid - center).normalized()
        };
        if n.dot(mid - center) < 0.0 {
            n = -n;
        }
        let mut reach = 4.0f32;
        // one tick per 24 points of the axis on screen, at most 5: six decades on the
        // short height axis of an explorer panel had stacked their labels
        let target = ((along.length() / 24.0) as usize).clamp(2, 5);
        for (v, label) in scale.ticks(range, target) {
            if let Some(p) = project(world(v)) {
                out.lines.push([p, p + n * 4.0]);
                let galley = painter.layout_no_wrap(label, font.clone(), TEXT);
                let e = extent(galley.size(), n);
                out.texts.push(AxisText {
                    center: p + n * (7.0 + e),
                    galley,
                    upright: false,
                    title: false,
                });
                reach = reach.max(7.0 + 2.0 * e);
            }
        }
        // a title along a steep axis is turned upright, like a 2D plot's y title
        let upright = along.y.abs() > 2.0 * along.x.abs();
        let galley = painter.layout_no_wrap(title, label_font.clone(), TEXT);
        let size = if upright {
            Vec2::new(galley.size().y, galley.size().x)
        } else {
            galley.size()
        };
        out.texts.push(AxisText {
            center: mid + n * (reach + 6.0 + extent(size, n)),
            galley,
            upright,
            title: true,
        });
    };
    let xw = |v: f64| {
        to_box(
            s,
            zr,
            [v, if ys > 0.0 { s.y_range.1 } else { s.y_range.0 }, zr.0],
        )
    };
    axis(
        glam::Vec3::new(-1.0, ys, zf),
        glam::Vec3::new(1.0, ys, zf),
        s.x_range,
        s.x_axis.scale,
        title(&s.x_axis),
        &xw,
    );
    let yw = |v: f64| {
        to_box(
            s,
            zr,
            [if xs > 0.0 { s.x_range.1 } else { s.x_range.0 }, v, zr.0],
        )
    };
    axis(
        glam::Vec3::new(xs, -1.0, zf),
        glam::Vec3::new(xs, 1.0, zf),
        s.y_range,
        s.y_axis.scale,
        title(&s.y_axis),
        &yw,
    );
    let zx = if xs > 0.0 { s.x_range.1 } else { s.x_range.0 };
    let zy = if ys > 0.0 { s.y_range.0 } else { s.y_range.1 };
    let zw = |v: f64| to_box(s, zr, [zx, zy, v]);
    axis(
        zw(zr.0),
        zw(zr.1),
        zr,
        s.z_axis.scale,
        title(&s.z_axis),
        &zw,
    );
    out
}

/// The viewport whose axes' texts all stay in `room`: the camera frames the box at a
/// fixed share of the viewport's height, while the texts keep their size in points,
/// so in a small panel they ran out of it (and, pushed back in, onto each other: the
/// two floor axes' titles, the z title over its tick labels). Each pass scales the
/// viewport, keeping its aspect, by what the texts' extent asks of the room, and moves
/// it so that they sit inside (the texts do not scale, so a few passes converge on
/// it); a panel whose texts fit keeps the whole room. Where the whole titles do not
/// fit, the compact ones ([`Axis::compact_title`](crate::render::data::Axis::compact_title))
/// try again. The viewport may reach past the room where nothing of the box is.
fn fit_surface_viewport(
    painter: &egui::Painter,
    s: &Surface3D,
    cam: &OrbitCamera,
    room: Rect,
    zr: (f64, f64),
) -> (Rect, SurfaceAxes) {
    let fit = |compact: bool| {
        let mut vr = room;
        let mut axes = surface_axes(painter, s, cam, vr, zr, compact);
        for _ in 0..8 {
            let Some(b) = texts_bounds(&axes.texts) else {
                break;
            };
            if room.expand(0.5).contains_rect(b) {
                let crowded = titles_overlap(&axes.texts);
                return (vr, axes, crowded);
            }
            let scale = (room.width() / b.width())
                .min(room.height() / b.height())
                .min(1.0);
            let c = vr.center();
            let scaled = Rect::from_min_max(c + (b.min - c) * scale, c + (b.max - c) * scale);
            let shift = Vec2::new(
                push_inside((scaled.min.x, scaled.max.x), (room.min.x, room.max.x)),
                push_inside((scaled.min.y, scaled.max.y), (room.min.y, room.max.y)),
            );
            let next = Rect::from_center_size(c + shift, vr.size() * scale);
            // (a panel too small for its labels keeps a usable box)
            if next.height() < 0.4 * room.height() {
                break;
            }
            vr = next;
            axes = surface_axes(painter, s, cam, vr, zr, compact);
        }
        let inside = texts_bounds(&axes.texts).is_none_or(|b| room.expand(0.5).contains_rect(b));
        let crowded = !inside || titles_overlap(&axes.texts);
        (vr, axes, crowded)
    };
    let (mut vr, mut axes, crowded) = fit(false);
    if crowded {
        (vr, axes, _) = fit(true);
    }
    keep_titles_apart(&mut axes.texts, room);
    (vr, axes)
}

/// The shift that moves the span `(lo, hi)` inside `(room_lo, room_hi)` (centres it
/// where it is wider), with a 1-point gap.
fn push_inside((lo, hi): (f32, f32), (room_lo, room_hi): (f32, f32)) -> f32 {
    if hi - lo > room_hi - room_lo {
        0.5 * (room_lo + room_hi) - 0.5 * (lo + hi)
    } else if lo < room_lo {
        room_lo - lo + 1.0
    } else if hi > room_hi {
        room_hi - hi - 1.0
    } else {
        0.0
    }
}

/// The box around all the texts.
fn texts_bounds(texts: &[AxisText]) -> Option<Rect> {
    texts.iter().map(AxisText::rect).reduce(|a, b| a.union(b))
}

/// Whether two axis titles overlap.
fn titles_overlap(texts: &[AxisText]) -> bool {
    let titles: Vec<Rect> = texts
        .iter()
        .filter(|t| t.title)
        .map(AxisText::rect)
        .collect();
    titles
        .iter()
        .enumerate()
        .any(|(k, a)| titles[k + 1..].iter().any(|b| a.intersects(*b)))
}

/// The axis titles moved inside `room` where they still stick out, then apart
/// sideways where two overlap (in a panel too small for the fit, the two floor
/// axes' titles were pushed onto each other).
fn keep_titles_apart(texts: &mut [AxisText], room: Rect) {
    let inside = |t: &mut AxisText| {
        let half = 0.5 * t.rect().size();
        let clamp = |v: f32, lo: f32, hi: f32, h: f32| {
            if hi - lo > 2.0 * h {
                v.clamp(lo + h, hi - h)
            } else {
                0.5 * (lo + hi)
            }
        };
        t.center = Pos2::new(
            clamp(t.center.x, room.min.x, room.max.x, half.x),
            clamp(t.center.y, room.min.y, room.max.y, half.y),
        );
    };
    let titles: Vec<usize> = (0..texts.len()).filter(|&i| texts[i].title).collect();
    for &i in &titles {
        inside(&mut texts[i]);
    }
    for (k, &i) in titles.iter().enumerate() {
        for &j in &titles[k + 1..] {
            let (a, b) = (texts[i].rect(), texts[j].rect());
            if !a.intersects(b) {
                continue;
            }
            let overlap = a.max.x.min(b.max.x) - a.min.x.max(b.min.x);
            let (left, right) = if a.center().x <= b.center().x {
                (i, j)
            } else {
                (j, i)
            };
            texts[left].center.x -= 0.5 * overlap + 2.0;
            texts[right].center.x += 0.5 * overlap + 2.0;
            inside(&mut texts[left]);
            inside(&mut texts[right]);
        }
    }
}

fn paint_surface(painter: &egui::Painter, s: &Surface3D, panel: Rect, cam: &OrbitCamera, ppp: f32) {
    let room = surface_viewport(s, panel);
    if room.width() < 4.0 || room.height() < 4.0 {
        return;
    }
    if !s.title.is_empty() {
        paint_title(
            painter,
            &s.title,
            metrics::TITLE_FONT,
            Pos2::new(room.center().x, panel.min.y + 4.0),
            (panel.min.x, panel.max.x),
        );
    }
    let zr = height_range(s);
    let (vr, axes) = fit_surface_viewport(painter, s, cam, room, zr);
    let aspect = vr.width() / vr.height();
    let mut data = PanelDrawData {
        surface: Some(SurfaceDrawData::build(s, cam, aspect)),
        ..Default::default()
    };
    let vp = data
        .surface
        .as_ref()
        .map(|d| d.view_proj)
        .unwrap_or_default();
    let project = surface_projection(vp, vr);
    let zf = -crate::render::surface::BOX[2];
    let floor = [
        (-1.0, -1.0),
        (1.0, -1.0),
        (1.0, 1.0),
        (-1.0, 1.0),
        (-1.0, -1.0),
    ];
    for w in floor.windows(2) {
        if let (Some(a), Some(b)) = (
            project(glam::Vec3::new(w[0].0, w[0].1, zf)),
            project(glam::Vec3::new(w[1].0, w[1].1, zf)),
        ) {
            painter.line_segment([a, b], Stroke::new(1.0, GRID));
        }
    }
    let font = FontId::proportional(metrics::TICK_FONT);
    for line in &axes.lines {
        painter.line_segment(*line, Stroke::new(1.0, AXIS));
    }
    for t in axes.texts {
        if t.upright {
            paint_upright(painter, t.center, t.galley, TEXT);
        } else {
            painter.galley(t.center - 0.5 * t.galley.size(), t.galley, TEXT);
        }
    }

    // 3D curves, projected on the CPU, drawn over the surface.
    let ox = vr.min.x;
    let oy = vr.min.y;
    let clip = [
        0.0,
        0.0,
        f64::from(vr.width() * ppp),
        f64::from(vr.height() * ppp),
    ];
    let mut lines = LineDrawData::default();
    let mut arrows = Vec::new();
    for l in &s.lines_3d {
        let color = l.color.to_linear_premultiplied();
        let verts = l.points.iter().map(|p| {
            let q = project(crate::render::surface::curve_point(s, zr, *p)?)?;
            Some(LineVertex {
                pos: [f64::from((q.x - ox) * ppp), f64::from((q.y - oy) * ppp)],
                color,
            })
        });
        lines.add_polyline(
            verts,
            LineStyle {
                width_px: l.width_px * ppp,
                dash_px: [0.0; 4],
                arrow_spacing_px: None,
            },
            clip,
            &mut arrows,
        );
    }
    data.lines = lines;
    data.markers.markers = arrows;
    let vpx = [
        vr.min.x * ppp,
        vr.min.y * ppp,
        vr.width() * ppp,
        vr.height() * ppp,
    ];
    painter
        .with_clip_rect(vr.intersect(panel).intersect(painter.clip_rect()))
        .add(egui_wgpu::Callback::new_paint_callback(
            vr,
            PanelCallback::new(data, vpx),
        ));
    // Labels of 3D curves at their last point drawn (inside the box).
    for l in &s.lines_3d {
        let last = l
            .points
            .iter()
            .rev()
            .find_map(|p| crate::render::surface::curve_point(s, zr, *p));
        let (Some(label), Some(b)) = (&l.label, last) else {
            continue;
        };
        if let Some(q) = project(b) {
            // on a light backing: drawn over the surface, the trajectory's orange
            // had faded into the ridges' yellow-green it ends among
            let galley = painter.layout_no_wrap(label.clone(), font.clone(), c32(l.color));
            let at = curve_label_rect(q, galley.size(), vr);
            painter.rect_filled(at.expand(1.5), 2.0, LABEL_BACKING);
            painter.galley(at.min, galley, c32(l.color));
        }
    }
    if s.colorbar {
        // in the room kept for it, right of the texts (the viewport may have moved in)
        let r = Rect::from_min_max(
            Pos2::new(room.max.x + 8.0, room.min.y + 0.15 * room.height()),
            Pos2::new(
                room.max.x + 8.0 + metrics::COLORBAR_WIDTH,
                room.max.y - 0.15 * room.height(),
            ),
        );
        paint_colorbar(
            painter,
            r,
            s.colormap,
            zr,
            s.z_axis.scale,
            &s.z_axis.title(),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A surface's colour bar keeps room for its tick labels and upright label: with
    /// heights of order 1e-12 (ticks like "8.0e-13", an unseen stiff case) the fixed
    /// 70 points had let its label run into the next panel; with ticks of a digit or
    /// two the room stays 70.
    #[test]
    fn a_surface_colour_bar_keeps_room_for_its_labels() {
        let panel = Rect::from_min_max(Pos2::new(0.0, 0.0), Pos2::new(700.0, 500.0));
        let surface = |range: (f64, f64)| Surface3D {
            z_range: Some(range),
            colorbar: true,
            ..Default::default()
        };
        let room = |range| panel.shrink(4.0).max.x - surface_viewport(&surface(range), panel).max.x;
        assert_eq!(room((0.0, 1.0)), 70.0);
        assert_eq!(room((-10.0, 10.0)), 70.0);
        // the bar (8 + 14), the ticks' gap (10), the widest tick label, "8e-13"
        // (whole mantissas drop their ".0", `format_tick`: 4 characters and the
        // sign at half their width), and the label's line (12.5)
        let tick = crate::render::layout::text_width("8e-13", metrics::TICK_FONT)
            - 0.5 * metrics::TICK_FONT * metrics::CHAR_WIDTH;
        assert!(
            room((0.0, 1e-12)) >= 8.0 + 14.0 + 10.0 + tick + 12.5,
            "{}",
            room((0.0, 1e-12))
        );
    }

    #[test]
    fn a_curve_label_stays_left_of_the_viewport_edge() {
        let vr = Rect::from_min_max(Pos2::new(0.0, 0.0), Pos2::new(500.0, 400.0));
        let size = Vec2::new(100.0, 14.0);
        let mid = curve_label_rect(Pos2::new(200.0, 200.0), size, vr);
        assert_eq!(mid.min, Pos2::new(206.0, 180.0));
        let edge = curve_label_rect(Pos2::new(450.0, 200.0), size, vr);
        assert!(edge.max.x <= vr.max.x && edge.max.x == 444.0, "{edge:?}");
    }

    /// Every character half the font size wide.
    fn mono(t: &str, size: f32) -> f32 {
        t.chars().count() as f32 * 0.5 * size
    }

    /// In the explorer's panels at 1100 × 700 (about 320 × 230 points) the surface's
    /// two floor titles overprinted each other and the z title its tick labels.
    #[test]
    fn a_small_surface_panel_keeps_its_axis_texts_inside_and_apart() {
        use crate::render::data::Axis;
        let mut s = crate::render::demo::demo_surface();
        s.x_axis = Axis::new("slow clock τ₀ = t", "s");
        s.y_axis = Axis::new("fast clock phase φ = Im τ₁", "rad");
        s.z_axis = Axis::new("mode contribution", "ft/s");
        let ctx = egui::Context::default();
        let out = ctx.run_ui(egui::RawInput::default(), |ui| {
            let painter = ui.ctx().layer_painter(egui::LayerId::background());
            for (w, h, compact) in [(320.0, 230.0, true), (900.0, 600.0, false)] {
                let panel = Rect::from_min_size(Pos2::ZERO, egui::vec2(w, h));
                let room = surface_viewport(&s, panel);
                let (vr, axes) =
                    fit_surface_viewport(&painter, &s, &s.camera, room, height_range(&s));
                let aspect = |r: Rect| r.width() / r.height();
                assert!((aspect(vr) - aspect(room)).abs() < 1e-3 && vr.height() <= room.height());
                let rects: Vec<(Rect, bool)> =
                    axes.texts.iter().map(|t| (t.rect(), t.title)).collect();
                for (r, _) in &rects {
                    assert!(
                        room.expand(0.5).contains_rect(*r),
                        "{w}×{h}: {r:?} sticks out"
                    );
                }
                // no title over another text
                for (i, (a, title)) in rects.iter().enumerate() {
                    for (b, _) in &rects[i + 1..] {
                        assert!(!(*title && a.intersects(*b)), "{w}×{h}: {a:?} over {b:?}");
                    }
                }
                let shown: Vec<String> = axes
                    .texts
                    .iter()
                    .filter(|t| t.title)
                    .map(|t| t.galley.text().to_string())
                    .collect();
                let full = shown.iter().any(|t| t.starts_with("fast clock phase"));
                assert_eq!(full, !compact, "{w}×{h}: {shown:?}");
                assert!(shown.iter().any(|t| t.starts_with("φ = Im τ₁") == compact));
            }
        });
        out.drop_without_applying_deltas();
    }

    #[test]
    fn compact_axis_titles_keep_the_symbol_and_its_definition() {
        use crate::render::data::Axis;
        let a = Axis::new("fast clock phase φ = Im τ₁", "rad");
        assert_eq!(a.compact_title(), "φ = Im τ₁ [rad]");
        assert_eq!(
            Axis::new("slow clock τ₀ = t", "s").compact_title(),
            "τ₀ = t [s]"
        );
        assert_eq!(Axis::new("x = y", "").compact_title(), "x = y");
        let plain = Axis::new("mode contribution", "ft/s");
        assert_eq!(plain.compact_title(), plain.title());
    }

    #[test]
    fn a_strip_hands_its_time_range_to_the_plot_above_and_resets_with_it() {
        use crate::render::data::Axis;
        let above = Plot2D {
            x_axis: Axis::new("t", "s").with_range(0.0, 60.0),
            y_axis: Axis::new("u", "ft/s").with_range(-2.0, 3.0),
            ..Default::default()
        };
        let lay = crate::render::layout::layout_plot(&above, [0.0, 0.0, 400.0, 200.0], None);
        let mut panels = vec![PanelView::default(); 2];
        panels[1].range = Some(((10.0, 20.0), (-0.5, 0.5)));
        share_time_axis(&mut panels, 1, Some(&lay));
        // the time range moves over; the plot above keeps its own y range
        assert_eq!(panels[0].range, Some(((10.0, 20.0), (-2.0, 3.0))));
        panels[1].range = None;
        share_time_axis(&mut panels, 1, Some(&lay));
        assert_eq!(panels[0].range, None);
        // no plot above (a strip first in its figure): nothing to hand over
        panels[1].range = Some(((1.0, 2.0), (0.0, 1.0)));
        share_time_axis(&mut panels, 0, Some(&lay));
        assert_eq!(panels[0].range, None);
    }

    #[test]
    fn a_title_fits_as_it_is_then_smaller_then_cut_at_a_word() {
        let text = "Extended space (Fig. 1): oscillatory mode 1"; // 43 chars: 301 at 14
        assert_eq!(fit_title(text, 14.0, 400.0, mono), (text.to_string(), 14.0));

        let (t, f) = fit_title(text, 14.0, 280.0, mono);
        assert_eq!(t, text);
        assert!((14.0 * TITLE_SHRINK..14.0).contains(&f) && mono(&t, f) <= 280.0);

        let room = 150.0;
        let (t, f) = fit_title(text, 14.0, room, mono);
        assert_eq!(f, 14.0 * TITLE_SHRINK);
        assert!(mono(&t, f) <= room, "{t}");
        let kept = t.strip_suffix(" …").expect("cut with an ellipsis");
        assert!(text.starts_with(kept), "{t}");
        // the longest cut that fits: one word more would not
        let next = text[kept.len()..]
            .split(' ')
            .find(|w| !w.is_empty())
            .unwrap();
        assert!(mono(&format!("{kept} {next} …"), f) > room);

        assert_eq!(fit_title("unbreakable", 14.0, 10.0, mono).0, "…");
    }
}
