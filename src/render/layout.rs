//! CPU-side plot layout: data ranges, nice ticks, the data→screen transform and
//! where the legend and colour bar go. No GPU, no egui: the same numbers drive the
//! egui text, the GPU geometry and the geometry tests.

use crate::render::data::{LegendEntry, LegendKind, Plot2D};

/// Affine map from data coordinates to screen points (y down) inside `rect`.
///
/// Computed in `f64` so that data far from the origin keeps its precision; only
/// the final screen positions become `f32`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotTransform {
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    /// `[x0, y0, x1, y1]` in screen points.
    pub rect: [f32; 4],
}

impl PlotTransform {
    /// Data → screen points.
    pub fn to_screen(&self, p: [f64; 2]) -> [f64; 2] {
        let [x0, y0, x1, y1] = self.rect.map(f64::from);
        let sx = (p[0] - self.x_range.0) / span(self.x_range);
        let sy = (p[1] - self.y_range.0) / span(self.y_range);
        [x0 + sx * (x1 - x0), y1 - sy * (y1 - y0)]
    }
    /// Screen points → data.
    pub fn to_data(&self, s: [f64; 2]) -> [f64; 2] {
        let [x0, y0, x1, y1] = self.rect.map(f64::from);
        let sx = (s[0] - x0) / (x1 - x0).max(f64::MIN_POSITIVE);
        let sy = (y1 - s[1]) / (y1 - y0).max(f64::MIN_POSITIVE);
        [
            self.x_range.0 + sx * span(self.x_range),
            self.y_range.0 + sy * span(self.y_range),
        ]
    }
}

fn span(r: (f64, f64)) -> f64 {
    let s = r.1 - r.0;
    if s.abs() < 1e-300 { 1.0 } else { s }
}

/// Tick positions at 1-2-5 steps covering `range`, roughly `target` of them (at
/// twice such a step where the one step gives a single tick and the next smaller
/// one too many).
pub fn nice_ticks(range: (f64, f64), target: usize) -> Vec<f64> {
    let (lo, hi) = (range.0.min(range.1), range.0.max(range.1));
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return Vec::new();
    }
    let mut step = nice_step((hi - lo) / target.max(1) as f64);
    let count = |step: f64| (hi / step).floor() - (lo / step).ceil() + 1.0;
    // three labelled ticks where the next smaller step allows, also on a short
    // strip; but two rather than the five or six that a step from 5 to 2 can give
    // (an unseen case's 55-point θ strip: 0.00 … −0.08, labels touching)
    let most = (target + 2).max(4) as f64;
    for _ in 0..8 {
        let n = count(step);
        if n >= 3.0 || (n >= 2.0 && count(smaller_step(step)) > most) {
            break;
        }
        step = smaller_step(step);
    }
    // from one tick to too many (a step of 5e4 gives one on ±4.5e4, 2e4 gives five,
    // which stood 14 points apart on an explorer's error strip): twice the step
    // gives three
    if count(step) > most && count(2.0 * step) >= 3.0 {
        step *= 2.0;
    }
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last.min(first + 100))
        .map(|k| {
            let v = k as f64 * step;
            if v.abs() < step * 1e-9 { 0.0 } else { v }
        })
        .collect()
}

/// The next 1-2-5 step below `step` (itself a 1-2-5 step): 5 → 2 → 1 → 0.5.
fn smaller_step(step: f64) -> f64 {
    let mag = 10f64.powf(step.log10().floor());
    let m = (step / mag).round();
    if m >= 5.0 {
        2.0 * mag
    } else if m >= 2.0 {
        mag
    } else {
        0.5 * mag
    }
}

/// The 1-2-5 step not smaller than `raw`.
pub fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let m = if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// Tick label text with as many decimals as the step needs.
pub fn format_tick(v: f64, ticks: &[f64]) -> String {
    let step = if ticks.len() >= 2 {
        (ticks[1] - ticks[0]).abs()
    } else {
        v.abs().max(1.0)
    };
    let max_abs = ticks.iter().fold(0.0f64, |m, t| m.max(t.abs()));
    if max_abs >= 1e5 || (step < 1e-3 && max_abs > 0.0) {
        // zero is "0", not 0.0e0; mantissas are whole on every tick of a 1-2-5 step
        // of the ticks' own magnitude (−1e5, −5e4, 0), and take one decimal only
        // where a tick needs it (1.5e5)
        if v == 0.0 {
            return "0".into();
        }
        let whole = ticks
            .iter()
            .all(|t| *t == 0.0 || format!("{t:.1e}").contains(".0e"));
        return if whole {
            format!("{v:.0e}")
        } else {
            format!("{v:.1e}")
        };
    }
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// Font sizes and margins in points: one place for the look of every plot.
pub mod metrics {
    pub const TICK_FONT: f32 = 11.0;
    pub const LABEL_FONT: f32 = 12.5;
    pub const TITLE_FONT: f32 = 14.0;
    pub const LEGEND_FONT: f32 = 11.5;
    /// Width of a digit relative to the font size, for the proportional default
    /// font; used to reserve room for labels before egui lays them out.
    pub const CHAR_WIDTH: f32 = 0.58;
    pub const LEGEND_ROW: f32 = 17.0;
    pub const LEGEND_SWATCH: f32 = 26.0;
    pub const COLORBAR_WIDTH: f32 = 14.0;
    pub const TICK_LEN: f32 = 4.0;
}

/// Estimated width in points of `text` at `size` (see [`metrics::CHAR_WIDTH`]).
pub fn text_width(text: &str, size: f32) -> f32 {
    text.chars().count() as f32 * size * metrics::CHAR_WIDTH
}

/// Where everything of a [`Plot2D`] goes inside its panel.
#[derive(Clone, Debug)]
pub struct PlotLayout {
    pub transform: PlotTransform,
    pub x_ticks: Vec<f64>,
    /// Drawn positions of the y ticks; their labels, in data units through the y
    /// axis's [`Scale`], are [`Self::y_tick_labels`].
    pub y_ticks: Vec<f64>,
    pub y_tick_labels: Vec<String>,
    /// Legend box: right of the plot area, or in a corner free of data, or above the
    /// plot (see [`layout_plot`]).
    pub legend_rect: Option<[f32; 4]>,
    /// `(entry, row centre-left position)`.
    pub legend: Vec<(LegendEntry, [f32; 2])>,
    pub colorbar_rect: Option<[f32; 4]>,
    /// Top of the plot's title (its x comes from the plot area, kept in `panel`);
    /// `None` where there is no title or the panel is too short for one
    /// ([`MIN_TITLED_PLOT`]).
    pub title_y: Option<f32>,
    /// The x extent the title stays within: the panel's, or a shared-axis strip's
    /// up to its plot area's right edge (right of it may stand the legend of the
    /// plot above, reaching down beside the strip).
    pub title_x: (f32, f32),
    /// The x tick labels and title are drawn ([`Plot2D::x_labels_on_next`] off).
    pub x_labels: bool,
    /// The panel the plot was laid out in (titles stay inside it).
    pub panel: [f32; 4],
}

impl PlotLayout {
    /// The legend box lies over the plot area (a corner box, the small panels' last
    /// resort: it may hide data there), not beside or above it.
    pub fn legend_over_plot(&self) -> bool {
        let p = self.transform.rect;
        self.legend_rect
            .is_some_and(|l| l[0] < p[2] && l[2] > p[0] && l[1] < p[3] && l[3] > p[1])
    }
}

/// Fallback data range: finite extents of everything drawn, padded by 4 %.
pub fn data_ranges(plot: &Plot2D) -> ((f64, f64), (f64, f64)) {
    let mut bx = Bounds::default();
    let mut by = Bounds::default();
    for l in &plot.lines {
        for p in &l.points {
            if p[0].is_finite() && p[1].is_finite() {
                bx.add(p[0]);
                by.add(p[1]);
            }
        }
    }
    for m in &plot.markers {
        bx.add(m.pos[0]);
        by.add(m.pos[1]);
    }
    for b in &plot.bands {
        bx.add(b.x0);
        bx.add(b.x1);
    }
    if let Some(h) = &plot.heatmap {
        bx.add(h.x_range.0);
        bx.add(h.x_range.1);
        by.add(h.y_range.0);
        by.add(h.y_range.1);
    }
    let pad = |b: Bounds, explicit: bool| {
        let (lo, hi) = b.get();
        if explicit {
            return (lo, hi);
        }
        let s = (hi - lo) * 0.04;
        (lo - s, hi + s)
    };
    let heat_only = plot.lines.is_empty() && plot.markers.is_empty() && plot.heatmap.is_some();
    (pad(bx, heat_only), pad(by, heat_only))
}

#[derive(Clone, Copy)]
struct Bounds(f64, f64);
impl Default for Bounds {
    fn default() -> Self {
        Self(f64::INFINITY, f64::NEG_INFINITY)
    }
}
impl Bounds {
    fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.0 = self.0.min(v);
            self.1 = self.1.max(v);
        }
    }
    fn get(self) -> (f64, f64) {
        if self.0 > self.1 {
            (0.0, 1.0)
        } else if self.1 - self.0 < 1e-12 * self.0.abs().max(1.0) {
            (self.0 - 0.5, self.1 + 0.5)
        } else {
            (self.0, self.1)
        }
    }
}

/// Lays out `plot` in `panel` (`[x0,y0,x1,y1]` in points). `view` overrides the
/// ranges (pan/zoom of the explorer).
pub fn layout_plot(
    plot: &Plot2D,
    panel: [f32; 4],
    view: Option<((f64, f64), (f64, f64))>,
) -> PlotLayout {
    layout_plot_stacked(plot, panel, view, Stacking::default())
}

/// The time axis a strip shares with the plot above it: the plot area's x extent
/// in points and its x range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SharedX {
    pub extent: (f32, f32),
    pub range: (f64, f64),
}

impl SharedX {
    /// The time axis of the plot laid out as `lay`.
    pub fn of(lay: &PlotLayout) -> Self {
        let t = &lay.transform;
        Self {
            extent: (t.rect[0], t.rect[2]),
            range: t.x_range,
        }
    }
}

/// Height in points a panel's plot area keeps at least before its title is dropped:
/// the explorer's error strip under the response, with all seven views on, had room
/// for its title and its plot but not for its time axis labels, which were clipped
/// (its y title still names it).
pub const MIN_TITLED_PLOT: f32 = 40.0;

/// How a plot stacks with its neighbours in a figure.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stacking {
    /// The time axis of the plot above, which this strip shares.
    pub shared_x: Option<SharedX>,
    /// The bottom (in points) of the strip below that shares this plot's time axis:
    /// the legend column, which names the styles of both, may reach down beside it.
    pub strip_bottom: Option<f32>,
    /// The plot area starts no further left than this (points): the largest
    /// [`natural_left`] of the strips stacked with it ([`Plot2D::share_left_margin`]).
    pub min_left: Option<f32>,
}

/// What a plot's layout starts from, before its legend is placed: the ranges, the
/// title and x labels, and the plot area's top, bottom and left edge (the y tick
/// labels' width reserved from the first guess of ticks).
struct Frame {
    auto_x: (f64, f64),
    xr: (f64, f64),
    yr: (f64, f64),
    x_labels: bool,
    titled: bool,
    top: f32,
    bottom: f32,
    left: f32,
}

fn frame(plot: &Plot2D, panel: [f32; 4], view: Option<((f64, f64), (f64, f64))>) -> Frame {
    use metrics::*;
    let (auto_x, auto_y) = data_ranges(plot);
    let (mut xr, mut yr) = view.unwrap_or((
        plot.x_axis.range.unwrap_or(auto_x),
        plot.y_axis.range.unwrap_or(auto_y),
    ));
    if xr.1 <= xr.0 || !xr.0.is_finite() || !xr.1.is_finite() {
        xr = auto_x;
    }
    if yr.1 <= yr.0 || !yr.0.is_finite() || !yr.1.is_finite() {
        yr = auto_y;
    }
    let [px0, py0, _, py1] = panel;
    let x_labels = !plot.x_labels_on_next;
    let bottom = py1
        - if x_labels {
            TICK_FONT + LABEL_FONT + 16.0
        } else {
            TICK_LEN + 4.0
        };
    let titled = !plot.title.is_empty() && bottom - (py0 + TITLE_FONT + 12.0) >= MIN_TITLED_PLOT;
    let top = py0 + if titled { TITLE_FONT + 12.0 } else { 8.0 };
    let y_label_w = plot
        .y_axis
        .scale
        .ticks(yr, ((bottom - top) / 45.0).max(2.0) as usize)
        .iter()
        .map(|(_, label)| text_width(label, TICK_FONT))
        .fold(0.0f32, f32::max);
    Frame {
        auto_x,
        xr,
        yr,
        x_labels,
        titled,
        top,
        bottom,
        left: px0 + LABEL_FONT + 10.0 + y_label_w + TICK_LEN + 4.0,
    }
}

/// The left edge (in points) of `plot`'s area laid out alone in `panel` with the
/// ranges `view`: the margin its y tick labels and title need. Stacked strips that
/// share a time axis take the largest of theirs ([`Stacking::min_left`]).
pub fn natural_left(plot: &Plot2D, panel: [f32; 4], view: Option<((f64, f64), (f64, f64))>) -> f32 {
    frame(plot, panel, view).left
}

/// [`layout_plot`] stacked with its neighbours ([`Stacking`]): a strip under a plot
/// takes that plot's x extent and x range; a plot above a strip may put its legend
/// beside both.
pub fn layout_plot_stacked(
    plot: &Plot2D,
    panel: [f32; 4],
    view: Option<((f64, f64), (f64, f64))>,
    stacking: Stacking,
) -> PlotLayout {
    use metrics::*;
    let shared = stacking.shared_x;
    let Frame {
        auto_x,
        mut xr,
        yr,
        x_labels,
        titled,
        top,
        bottom,
        left,
    } = frame(plot, panel, view);
    if let Some(sh) = shared {
        xr = sh.range;
        if xr.1 <= xr.0 || !xr.0.is_finite() || !xr.1.is_finite() {
            xr = auto_x;
        }
    }
    let left = left.max(stacking.min_left.unwrap_or(f32::MIN));
    let x_extent = shared.map(|sh| sh.extent);
    let [px0, py0, px1, py1] = panel;

    let colorbar_w = plot.colorbar.as_ref().map_or(0.0, |cb| {
        let w = cb
            .scale
            .ticks(cb.range, 5)
            .iter()
            .map(|(_, label)| text_width(label, TICK_FONT))
            .fold(0.0f32, f32::max);
        COLORBAR_WIDTH + 6.0 + w + LABEL_FONT + 14.0
    });
    let (xr0, yr0) = (xr, yr);
    // the plot area with a legend column `column_w` wide to its right
    let area = |column_w: f32| {
        if let Some((l, r)) = x_extent {
            return [l, top.round(), r, bottom.max(top + 30.0).round()];
        }
        let mut right = px1 - 10.0 - column_w - colorbar_w;
        if right - left < 40.0 {
            right = left + 40.0;
        }
        [left, top, right, bottom.max(top + 30.0)].map(|v| v.round())
    };

    // The legend, in the first of these places that takes it:
    // 1. its column right of the plot, unless that would squeeze the data (wider
    //    than a share of the panel);
    // 2. the plot's emptiest corner if that corner is free of data (in as many
    //    columns as the plot's height needs);
    // 3. rows above the plot, which then give up their height (a crowded response
    //    would otherwise hide its most eventful stretch under the box), unless that
    //    would take more than 40 % of it;
    // then 1.–3. again without the rows of the reference lines
    // ([`LegendKind::Reference`]); then, for the explorer's small panels, also with
    // the compact labels ([`compact_label`]: the parenthetical remarks dropped):
    // 4. the column, up to a larger share of the panel;
    // 5. and 6. the corner, and rows that may take half the plot's height (a short
    //    plot beats one whose data lie under the legend);
    // 7. last, the emptiest corner after all (the box is translucent), or rows across
    //    the top of the plot where even that is too wide.
    let full = plot.legend_entries();
    let column_of =
        |entries: &[LegendEntry]| widest_entry(entries).max(plot.legend_width.unwrap_or(0.0));
    // (stacked strips with a shared legend column keep it outside a little longer)
    let share = if plot.legend_width.is_some() {
        0.45
    } else {
        0.35
    };
    let width = px1 - px0;
    // As many rows as the panel holds below the plot's top (the column may reach
    // into the x labels' margin, and beside a strip below that shares the time
    // axis), then more columns: a taller legend ran over the strip's title and data
    // with all seven explorer views on.
    let column_bottom = stacking.strip_bottom.unwrap_or(py1).max(py1);
    let column_rows = ((column_bottom - top - 10.0) / LEGEND_ROW).floor().max(1.0) as usize;
    // Stacked strips that share a legend width keep one column where more would be
    // wider than that width, so that their plot areas still line up (the column then
    // runs on into the margin of the x labels, as it did before).
    let beside = |entries: &[LegendEntry], share: f32| {
        let mut rows = column_rows.min(entries.len());
        let w = if rows == entries.len() {
            column_of(entries)
        } else {
            let (_, w, _) = legend_columns(entries, rows, 0.0);
            match plot.legend_width {
                Some(shared) if w + 4.0 > shared => {
                    rows = entries.len();
                    column_of(entries)
                }
                shared => (w + 4.0).max(shared.unwrap_or(0.0)),
            }
        };
        (x_extent.is_none() && w <= share * width).then_some(Column { width: w, rows })
    };
    let fitted = |rect: [f32; 4]| {
        let (x, y) = fit_aspect(plot, rect, xr0, yr0);
        PlotTransform {
            x_range: x,
            y_range: y,
            rect,
        }
    };
    let inside = fitted(area(0.0));
    // (the entries as shown, and where)
    let placement = if full.is_empty() {
        None
    } else if let Some(c) = beside(&full, share) {
        Some((full, Placement::Column(c)))
    } else if let Some(p) = inside_legend(plot, &inside, &full, 0.6) {
        Some((full, p))
    } else {
        // the rows without the reference lines', which give way first: the data
        // need the room more
        let rest: Vec<LegendEntry> = full
            .iter()
            .filter(|e| e.kind != LegendKind::Reference)
            .cloned()
            .collect();
        // the same two places for them, with their full labels (the explorer's
        // locus panel had gone to a narrow column of compact labels beside a
        // narrower plot)
        let uncut = (!rest.is_empty() && rest.len() < full.len())
            .then(|| match beside(&rest, share) {
                Some(c) => Some(Placement::Column(c)),
                None => inside_legend(plot, &inside, &rest, 0.6),
            })
            .flatten();
        match uncut {
            Some(p) => Some((rest, p)),
            None => {
                let compact: Vec<LegendEntry> = rest
                    .iter()
                    .map(|e| LegendEntry {
                        label: compact_label(&e.label).to_string(),
                        ..e.clone()
                    })
                    .collect();
                (!compact.is_empty()).then(|| {
                    let p = match beside(&compact, share.max(0.4)) {
                        Some(c) => Placement::Column(c),
                        None => inside_legend(plot, &inside, &compact, 0.5)
                            .unwrap_or_else(|| forced_legend(plot, &inside, &compact)),
                    };
                    (compact, p)
                })
            }
        }
    };
    let column_w = match &placement {
        Some((_, Placement::Column(c))) => c.width,
        _ => 0.0,
    };
    let mut rect = area(column_w);
    let mut legend_entries = Vec::new();
    let mut legend_rect = None;
    if let Some((entries, p)) = placement {
        let (offsets, r) = match p {
            Placement::Column(Column { width, rows }) => {
                let (offsets, bw, bh) = legend_columns(&entries, rows, width);
                let (lx, ly) = (rect[2] + 8.0, rect[1]);
                (offsets, [lx, ly, lx + bw, ly + bh])
            }
            Placement::Corner(offsets, r) => (offsets, r),
            Placement::Above(offsets, band) => {
                let band_rect = [rect[0], rect[1], rect[2], rect[1] + band];
                rect[1] = (rect[1] + band + 6.0).round();
                (offsets, band_rect)
            }
        };
        legend_entries = entries
            .into_iter()
            .zip(offsets)
            .map(|(e, o)| (e, [r[0] + o[0], r[1] + o[1]]))
            .collect();
        legend_rect = Some(r);
    }
    let t = fitted(rect);
    let (xr, yr) = (t.x_range, t.y_range);
    let legend = legend_entries;

    let x_ticks = nice_ticks(xr, ((rect[2] - rect[0]) / 80.0).max(2.0) as usize);
    // (on a linear axis the ticks of [`nice_ticks`], labelled by [`format_tick`])
    let (y_ticks, y_tick_labels) = plot
        .y_axis
        .scale
        .ticks(yr, ((rect[3] - rect[1]) / 45.0).max(2.0) as usize)
        .into_iter()
        .unzip();

    let colorbar_rect = plot.colorbar.as_ref().map(|_| {
        let cx = rect[2] + column_w + 12.0;
        [cx, rect[1], cx + COLORBAR_WIDTH, rect[3]]
    });
    PlotLayout {
        transform: PlotTransform {
            x_range: xr,
            y_range: yr,
            rect,
        },
        x_ticks,
        y_ticks,
        y_tick_labels,
        legend_rect,
        legend,
        colorbar_rect,
        title_y: titled.then_some(py0 + 4.0),
        title_x: (px0, if shared.is_some() { rect[2] } else { px1 }),
        x_labels,
        panel,
    }
}

/// Gap between a corner legend and the plot's frame (points).
const CORNER_INSET: f32 = 6.0;

/// A label without its parenthetical remarks, for a legend in a small panel:
/// "composite, Eq. 2.12 (RMS error 0.0956)" → "composite, Eq. 2.12", "start, t = 1 s
/// (×)" → "start, t = 1 s". A label that is all parentheses stays as it is.
pub fn compact_label(label: &str) -> &str {
    let trimmed = label.trim_end();
    if let Some(body) = trimmed.strip_suffix(')') {
        // the opening bracket of the last group, counting nested pairs back
        let mut depth = 1usize;
        for (i, c) in body.char_indices().rev() {
            match c {
                ')' => depth += 1,
                '(' => {
                    depth -= 1;
                    if depth == 0 {
                        let head = body[..i].trim_end();
                        return if head.is_empty() { label } else { head };
                    }
                }
                _ => {}
            }
        }
    }
    label
}

/// A legend right of the plot: the width it takes, and its rows (more entries go
/// into further columns).
#[derive(Clone, Copy)]
struct Column {
    width: f32,
    rows: usize,
}

/// Where a legend goes.
enum Placement {
    /// Right of the plot.
    Column(Column),
    /// A box in a corner of the plot: the entries' offsets and the box.
    Corner(Vec<[f32; 2]>, [f32; 4]),
    /// Rows above the plot, which gives up their height: the offsets and the band's
    /// height.
    Above(Vec<[f32; 2]>, f32),
}

/// The legend with these entries in the plot's emptiest corner if the box fits and
/// covers no data, else in rows above if those leave the plot the fraction `keep` of
/// its height; `None` if neither.
fn inside_legend(
    plot: &Plot2D,
    t: &PlotTransform,
    entries: &[LegendEntry],
    keep: f32,
) -> Option<Placement> {
    let rect = t.rect;
    let (offsets, [w, h]) = corner_columns(t, entries);
    let fits = w <= rect[2] - rect[0] - 2.0 * CORNER_INSET;
    let ((lx, ly), covered) = emptiest_corner(plot, t, w, h);
    if fits && covered == 0 {
        return Some(Placement::Corner(offsets, [lx, ly, lx + w, ly + h]));
    }
    let (above, band) = legend_rows(entries, rect[2] - rect[0]);
    let keeps = rect[3] - (rect[1] + band + 6.0) >= (keep * (rect[3] - rect[1])).max(30.0);
    keeps.then_some(Placement::Above(above, band))
}

/// The last resort: the legend in the emptiest corner whatever it covers, or in rows
/// across the top of the plot where the box is wider than the plot.
fn forced_legend(plot: &Plot2D, t: &PlotTransform, entries: &[LegendEntry]) -> Placement {
    let rect = t.rect;
    let inset = CORNER_INSET;
    let (offsets, [w, h]) = corner_columns(t, entries);
    if w <= rect[2] - rect[0] - 2.0 * inset {
        let ((lx, ly), _) = emptiest_corner(plot, t, w, h);
        return Placement::Corner(offsets, [lx, ly, lx + w, ly + h]);
    }
    let (rows_at, band) = legend_rows(entries, rect[2] - rect[0] - 2.0 * inset);
    let (x0, y0) = (rect[0] + inset, rect[1] + inset);
    Placement::Corner(rows_at, [x0, y0, rect[2] - inset, y0 + band])
}

/// A corner box for the entries: as many rows as the plot's height holds, then
/// more columns; the offsets and the box's [width, height].
fn corner_columns(t: &PlotTransform, entries: &[LegendEntry]) -> (Vec<[f32; 2]>, [f32; 2]) {
    use metrics::*;
    let rect = t.rect;
    let fit = ((rect[3] - rect[1] - 2.0 * CORNER_INSET - 8.0) / LEGEND_ROW).floor();
    let rows = (fit.max(1.0) as usize).min(entries.len());
    let (offsets, w, h) = legend_columns(entries, rows, widest_entry(entries));
    (offsets, [w, h])
}

/// The width of one legend entry: swatch, label and gap.
fn entry_width(e: &LegendEntry) -> f32 {
    legend_entry_width(&e.label)
}

/// The width of a legend entry with this label (swatch, label and gap): what a
/// view needs to give stacked strips one legend width that holds every entry
/// ([`Plot2D::legend_width`]).
pub fn legend_entry_width(label: &str) -> f32 {
    metrics::LEGEND_SWATCH + text_width(label, metrics::LEGEND_FONT) + 14.0
}

/// The width of a legend column holding `entries`.
fn widest_entry(entries: &[LegendEntry]) -> f32 {
    entries.iter().map(entry_width).fold(0.0f32, f32::max)
}

/// A legend box of columns of at most `rows` entries: each entry's row centre-left
/// offset from the box's top-left, and the box's width and height. One column is
/// `column_w` wide (the width reserved for the legend column).
fn legend_columns(
    entries: &[LegendEntry],
    rows: usize,
    column_w: f32,
) -> (Vec<[f32; 2]>, f32, f32) {
    use metrics::*;
    let rows = rows.max(1);
    if entries.len() <= rows {
        let offsets = (0..entries.len())
            .map(|i| [6.0, 4.0 + LEGEND_ROW * (i as f32 + 0.5)])
            .collect();
        return (
            offsets,
            column_w - 4.0,
            entries.len() as f32 * LEGEND_ROW + 8.0,
        );
    }
    let mut offsets = Vec::with_capacity(entries.len());
    let mut x = 0.0f32;
    for column in entries.chunks(rows) {
        for i in 0..column.len() {
            offsets.push([x + 6.0, 4.0 + LEGEND_ROW * (i as f32 + 0.5)]);
        }
        x += column.iter().map(entry_width).fold(0.0f32, f32::max);
    }
    (offsets, x, rows as f32 * LEGEND_ROW + 8.0)
}

/// A legend in rows across a band `width` wide, entries flowing left to right: each
/// entry's offset from the band's top-left, and the band's height.
fn legend_rows(entries: &[LegendEntry], width: f32) -> (Vec<[f32; 2]>, f32) {
    use metrics::*;
    let mut rows = 1usize;
    let mut x = 6.0;
    let mut at = Vec::with_capacity(entries.len());
    for e in entries {
        let ew = entry_width(e);
        if x + ew > width && x > 6.0 {
            rows += 1;
            x = 6.0;
        }
        at.push([x, 4.0 + LEGEND_ROW * (rows as f32 - 0.5)]);
        x += ew;
    }
    (at, rows as f32 * LEGEND_ROW + 8.0)
}

/// The ranges widened, for a plot with equal aspect, to the same data units per
/// point on both axes in `rect`; unchanged otherwise.
fn fit_aspect(
    plot: &Plot2D,
    rect: [f32; 4],
    xr: (f64, f64),
    yr: (f64, f64),
) -> ((f64, f64), (f64, f64)) {
    if !plot.equal_aspect {
        return (xr, yr);
    }
    let w = f64::from(rect[2] - rect[0]);
    let h = f64::from(rect[3] - rect[1]);
    let sx = (xr.1 - xr.0) / w;
    let sy = (yr.1 - yr.0) / h;
    if sx > sy {
        let c = 0.5 * (yr.0 + yr.1);
        let half = 0.5 * sx * h;
        (xr, (c - half, c + half))
    } else {
        let c = 0.5 * (xr.0 + xr.1);
        let half = 0.5 * sy * w;
        ((c - half, c + half), yr)
    }
}

/// Top-left corner of a `w`×`h` legend box inside the plot, in the corner that
/// covers the fewest data points (ties: top right, top left, bottom right,
/// bottom left), with the number of probed points it covers.
fn emptiest_corner(plot: &Plot2D, t: &PlotTransform, w: f32, h: f32) -> ((f32, f32), usize) {
    let [x0, y0, x1, y1] = t.rect;
    let inset = CORNER_INSET;
    let corners = [
        (x1 - inset - w, y0 + inset),
        (x0 + inset, y0 + inset),
        (x1 - inset - w, y1 - inset - h),
        (x0 + inset, y1 - inset - h),
    ];
    let mut counts = [0usize; 4];
    let mut count = |p: [f64; 2]| {
        let s = t.to_screen(p);
        for (k, (cx, cy)) in corners.iter().enumerate() {
            let (cx, cy) = (f64::from(*cx), f64::from(*cy));
            if s[0] >= cx && s[0] <= cx + f64::from(w) && s[1] >= cy && s[1] <= cy + f64::from(h) {
                counts[k] += 1;
            }
        }
    };
    for l in &plot.lines {
        // About 2000 probes per curve are plenty to rank four corners.
        let stride = (l.points.len() / 2000).max(1);
        for p in l.points.iter().step_by(stride) {
            if p[0].is_finite() && p[1].is_finite() {
                count(*p);
            }
        }
    }
    for m in &plot.markers {
        count(m.pos);
    }
    let best = (0..4).min_by_key(|k| counts[*k]).unwrap_or(0);
    (corners[best], counts[best])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_strips_get_three_ticks_and_the_search_ends() {
        for (lo, hi) in [
            (-60.0, 60.0),
            (-1.3, 1.3),
            (0.0, 5.0),
            (-21.7, 21.7),
            (3.0, 3.0 + 1e-9),
        ] {
            let t = nice_ticks((lo, hi), 2);
            assert!(t.len() >= 3 || hi - lo < 1e-6, "{lo}..{hi}: {t:?}");
        }
    }

    /// A short strip keeps two ticks where the next smaller step would crowd it with
    /// five (θ from −0.09 to 0.005: −0.05, 0 and not 0.00 … −0.08), and still gets
    /// three or four where that step gives as many.
    #[test]
    fn short_strips_are_not_crowded() {
        assert_eq!(nice_ticks((-0.09, 0.005), 2), [-0.05, 0.0]);
        assert_eq!(nice_ticks((0.0, 5.0), 2), [0.0, 2.0, 4.0]);
        // four still fit (the 3-DOF u case's u, w strip: −20, −10, 0, 10)
        assert_eq!(nice_ticks((-20.0, 16.0), 2), [-20.0, -10.0, 0.0, 10.0]);
        // where the step from one tick to the next gives five (±4.5e4: 5e4, then
        // 2e4, an unseen case's error strip in the explorer), twice it gives three
        assert_eq!(nice_ticks((-4.5e4, 4.5e4), 2), [-4e4, 0.0, 4e4]);
        assert_eq!(nice_ticks((-4.5e4, 4.5e4), 5).len(), 5);
        // a taller axis steps down as before
        assert_eq!(nice_ticks((-0.09, 0.005), 5).len(), 5);
    }

    #[test]
    fn compact_labels_drop_the_last_parenthetical_remark() {
        for (full, short) in [
            (
                "composite, Eq. 2.12 (RMS error 0.09562)",
                "composite, Eq. 2.12",
            ),
            ("start, t = 1 s (×)", "start, t = 1 s"),
            (
                "complex turning point (closest approach at Re t*)",
                "complex turning point",
            ),
            ("f (g(x)) ", "f"),
            ("exact", "exact"),
            ("(only a remark)", "(only a remark)"),
            ("unbalanced)", "unbalanced)"),
            ("roots at t = 1.00 s", "roots at t = 1.00 s"),
        ] {
            assert_eq!(compact_label(full), short, "{full}");
        }
    }

    #[test]
    fn ticks_are_1_2_5() {
        assert_eq!(
            nice_ticks((0.0, 10.0), 5),
            vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
        );
        assert_eq!(nice_step(0.3), 0.5);
        assert_eq!(nice_step(0.07), 0.1);
        assert!(nice_ticks((f64::NAN, 1.0), 5).is_empty());
    }

    #[test]
    fn tick_format_has_no_negative_zero() {
        let t = nice_ticks((-1.0, 1.0), 4);
        let s: Vec<String> = t.iter().map(|v| format_tick(*v, &t)).collect();
        assert!(
            s.contains(&"0.0".to_string()) || s.contains(&"0".to_string()),
            "{s:?}"
        );
        assert!(!s.iter().any(|x| x == "-0" || x == "-0.0"));
    }

    /// Ticks of a large range in e-notation: zero as "0" and whole mantissas
    /// without a ".0" (the response of an unseen divergent case had
    /// "0.0e0, −5.0e4, −1.0e5"); a tick that needs a decimal keeps one on all.
    #[test]
    fn large_ticks_read_as_written_by_hand() {
        let fmt = |t: &[f64]| -> Vec<String> { t.iter().map(|v| format_tick(*v, t)).collect() };
        assert_eq!(fmt(&[-1e5, -5e4, 0.0]), ["-1e5", "-5e4", "0"]);
        assert_eq!(fmt(&[1e5, 1.5e5, 2e5]), ["1.0e5", "1.5e5", "2.0e5"]);
        assert_eq!(fmt(&[0.0, 2e-4, 4e-4]), ["0", "2e-4", "4e-4"]);
        let t = nice_ticks((-1.2e6, 1.2e6), 5);
        assert!(
            fmt(&t).iter().all(|s| !s.contains(".0e") && s != "0e0"),
            "{:?}",
            fmt(&t)
        );
    }

    #[test]
    fn transform_round_trips() {
        let t = PlotTransform {
            x_range: (-2.0, 3.0),
            y_range: (10.0, 20.0),
            rect: [100.0, 50.0, 600.0, 450.0],
        };
        let s = t.to_screen([-2.0, 10.0]);
        assert_eq!(s, [100.0, 450.0]);
        let d = t.to_data(t.to_screen([1.25, 17.5]));
        assert!((d[0] - 1.25).abs() < 1e-12 && (d[1] - 17.5).abs() < 1e-12);
    }
}
