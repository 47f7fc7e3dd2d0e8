//! Draw data: plain, renderer-agnostic descriptions of what to draw.
//!
//! Nothing here knows about wgpu, egui or the equations of the paper. A view
//! (`Solution → Figure`) fills these structs each frame; the renderers in this module
//! turn them into GPU work. All coordinates are in *data* units unless the field name
//! says `_px` (physical pixels are never stored; `_px` means logical points, which
//! are scaled by pixels-per-point at draw time).

use crate::render::colormap::Colormap;
use crate::render::scale::Scale;

/// An sRGB colour with straight (not premultiplied) alpha, as designers write it.
///
/// The renderers convert to linear, premultiplied colour on the way to the GPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Color(pub [u8; 4]);

impl Color {
    /// Opaque colour from sRGB bytes.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Self {
        Self([r, g, b, 255])
    }
    /// The same colour with a new alpha (0 transparent … 255 opaque).
    pub const fn with_alpha(self, a: u8) -> Self {
        Self([self.0[0], self.0[1], self.0[2], a])
    }
    pub const BLACK: Self = Self::rgb(0, 0, 0);
    pub const WHITE: Self = Self::rgb(255, 255, 255);
    pub const GRAY: Self = Self::rgb(120, 120, 120);
    /// Okabe & Ito (2008) palette: distinguishable under the common colour-vision
    /// deficiencies. Order chosen so that the first few are also far apart in
    /// lightness (blue, vermillion, bluish green, orange, reddish purple, sky blue,
    /// black, yellow).
    pub const PALETTE: [Self; 8] = [
        Self::rgb(0, 114, 178),
        Self::rgb(213, 94, 0),
        Self::rgb(0, 158, 115),
        Self::rgb(230, 159, 0),
        Self::rgb(204, 121, 167),
        Self::rgb(86, 180, 233),
        Self::rgb(0, 0, 0),
        Self::rgb(240, 228, 66),
    ];
    /// `PALETTE[i % 8]`: a default colour for the i-th series.
    pub fn palette(i: usize) -> Self {
        Self::PALETTE[i % Self::PALETTE.len()]
    }
    /// Linear-light RGBA with premultiplied alpha, what the shaders blend with.
    pub fn to_linear_premultiplied(self) -> [f32; 4] {
        let a = f32::from(self.0[3]) / 255.0;
        [
            srgb_to_linear(self.0[0]) * a,
            srgb_to_linear(self.0[1]) * a,
            srgb_to_linear(self.0[2]) * a,
            a,
        ]
    }
}

/// The sRGB electro-optical transfer function (IEC 61966-2-1).
pub fn srgb_to_linear(c: u8) -> f32 {
    let c = f32::from(c) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A whole image: panels laid out in normalized coordinates.
#[derive(Clone, Debug, Default)]
pub struct Figure {
    pub panels: Vec<Panel>,
    /// Optional title across the top of the figure.
    pub title: Option<String>,
}

/// One panel of a [`Figure`].
#[derive(Clone, Debug)]
pub struct Panel {
    /// `[x0, y0, x1, y1]` in `0..=1` of the figure, y down (like the screen).
    pub rect: [f32; 4],
    pub content: PanelContent,
}

#[derive(Clone, Debug)]
pub enum PanelContent {
    Plot2D(Box<Plot2D>),
    Surface3D(Box<Surface3D>),
}

/// A physical axis: what is plotted, its unit, and optionally a fixed range.
#[derive(Clone, Debug, Default)]
pub struct Axis {
    pub label: String,
    /// Unit shown in brackets after the label, e.g. `"1/s"`; empty for none.
    pub unit: String,
    /// Fixed `(min, max)`. `None` fits the data. Data outside a fixed range is
    /// clipped at the plot border, so one blowing-up approximation cannot crush the
    /// scale of the others.
    pub range: Option<(f64, f64)>,
    /// How the values given are drawn: they are already in drawn coordinates, the
    /// scale places and labels the ticks in data units ([`Scale`]). Linear unless
    /// a view says otherwise (the extended-space surface, for heights spanning
    /// orders of magnitude).
    pub scale: Scale,
}

impl Axis {
    pub fn new(label: impl Into<String>, unit: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            unit: unit.into(),
            range: None,
            scale: Scale::Linear,
        }
    }
    pub fn with_scale(mut self, scale: Scale) -> Self {
        self.scale = scale;
        self
    }
    pub fn with_range(mut self, min: f64, max: f64) -> Self {
        self.range = Some((min, max));
        self
    }
    /// `"label [unit]"`, or just the label.
    pub fn title(&self) -> String {
        Self::with_unit(&self.label, &self.unit)
    }

    /// [`Axis::title`] with the words before a defining equation dropped, for a
    /// panel too small for the whole: "fast clock phase φ = Im τ₁ [rad]" → "φ = Im τ₁
    /// [rad]". A label without " = " stays whole.
    pub fn compact_title(&self) -> String {
        let label = match self.label.find(" = ") {
            Some(eq) => {
                let head = &self.label[..eq];
                let symbol = head.rfind(' ').map_or(0, |i| i + 1);
                &self.label[symbol..]
            }
            None => &self.label,
        };
        Self::with_unit(label, &self.unit)
    }

    fn with_unit(label: &str, unit: &str) -> String {
        if unit.is_empty() {
            label.to_string()
        } else {
            format!("{label} [{unit}]")
        }
    }
}

/// How a line is coloured.
#[derive(Clone, Debug)]
pub enum LineColor {
    Solid(Color),
    /// One scalar per point, mapped through `colormap` over `range`
    /// (e.g. root-locus branches coloured by time).
    Mapped {
        values: Vec<f64>,
        colormap: Colormap,
        range: (f64, f64),
    },
}

/// A polyline in data coordinates.
#[derive(Clone, Debug)]
pub struct LineSeries {
    /// A point with a non-finite coordinate breaks the line (gap), as the numerics
    /// export `null` where an approximation blows up.
    pub points: Vec<[f64; 2]>,
    pub color: LineColor,
    pub width_px: f32,
    /// Dash pattern in points, on/off pairs (at most 4 numbers are used);
    /// `None` for a solid line.
    pub dash: Option<Vec<f32>>,
    /// Labelled series get a legend entry.
    pub label: Option<String>,
    /// Arrowheads along the curve pointing in the direction of increasing index.
    pub arrows: bool,
}

impl LineSeries {
    pub fn new(points: Vec<[f64; 2]>, color: Color) -> Self {
        Self {
            points,
            color: LineColor::Solid(color),
            width_px: 2.0,
            dash: None,
            label: None,
            arrows: false,
        }
    }
    pub fn label(mut self, l: impl Into<String>) -> Self {
        self.label = Some(l.into());
        self
    }
    pub fn dash(mut self, pattern: &[f32]) -> Self {
        self.dash = Some(pattern.to_vec());
        self
    }
    pub fn width(mut self, w: f32) -> Self {
        self.width_px = w;
        self
    }
    pub fn arrows(mut self) -> Self {
        self.arrows = true;
        self
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MarkerShape {
    /// × (e.g. frozen roots at hover).
    Cross,
    /// Ring (e.g. frozen roots at cruise); filled when `Marker::filled`.
    Circle,
    Square,
    Diamond,
    Triangle,
}

#[derive(Clone, Debug)]
pub struct Marker {
    pub pos: [f64; 2],
    pub shape: MarkerShape,
    pub size_px: f32,
    pub color: Color,
    /// Filled shape or outline only (a cross is always an outline).
    pub filled: bool,
    /// Text drawn beside the marker (e.g. "t = 12.3 s").
    pub label: Option<String>,
    /// Legend row for this kind of marker (e.g. "frozen root, hover"); markers
    /// with the same legend text share one row.
    pub legend: Option<String>,
}

impl Marker {
    pub fn new(pos: [f64; 2], shape: MarkerShape, color: Color) -> Self {
        Self {
            pos,
            shape,
            size_px: 10.0,
            color,
            filled: false,
            label: None,
            legend: None,
        }
    }
}

/// A vertical band `x0..x1` across the whole plot height (transition and singular
/// points).
#[derive(Clone, Debug)]
pub struct VBand {
    pub x0: f64,
    pub x1: f64,
    pub color: Color,
    pub label: Option<String>,
}

/// Straight reference lines: the imaginary axis, constant damping rays, zero lines.
#[derive(Clone, Debug)]
pub enum RefLineKind {
    Vertical(f64),
    Horizontal(f64),
    /// Infinite line through `from` and `to` (both data coordinates).
    Through {
        from: [f64; 2],
        to: [f64; 2],
    },
    /// Ray from `origin` through `toward`, ending at the plot border.
    Ray {
        origin: [f64; 2],
        toward: [f64; 2],
    },
    /// Circle (e.g. constant natural frequency |λ| = ωn in the complex plane).
    Circle {
        center: [f64; 2],
        radius: f64,
    },
}

#[derive(Clone, Debug)]
pub struct RefLine {
    pub kind: RefLineKind,
    pub color: Color,
    pub width_px: f32,
    pub dash: Option<Vec<f32>>,
    pub label: Option<String>,
}

impl RefLine {
    pub fn new(kind: RefLineKind, color: Color) -> Self {
        Self {
            kind,
            color,
            width_px: 1.0,
            dash: None,
            label: None,
        }
    }
}

/// Colour bar beside a plot, explaining a colormap.
#[derive(Clone, Debug)]
pub struct ColorBar {
    pub colormap: Colormap,
    /// In drawn coordinates, like the values coloured.
    pub range: (f64, f64),
    pub label: String,
    pub unit: String,
    /// How the values coloured were mapped ([`Axis::scale`]): the ticks are placed
    /// and labelled through it.
    pub scale: Scale,
}

/// One legend row; [`Plot2D::legend_entries`] derives them from labelled items.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    pub label: String,
    pub color: Color,
    pub dash: Option<Vec<f32>>,
    pub kind: LegendKind,
}

#[derive(Clone, Debug, PartialEq)]
pub enum LegendKind {
    Line,
    Marker {
        shape: MarkerShape,
        filled: bool,
    },
    Band,
    /// A reference line (the stability boundary, damping rays, ωn circles, event
    /// lines), drawn like [`Self::Line`]; the first rows a legend gives up where it
    /// must be compact ([`super::layout`]: the explorer's small panels), where the
    /// data need the room more.
    Reference,
}

/// Free text at a data position.
#[derive(Clone, Debug)]
pub struct TextLabel {
    pub pos: [f64; 2],
    pub text: String,
    pub color: Color,
}

/// A colour-mapped grid, drawn under the lines of a [`Plot2D`].
#[derive(Clone, Debug)]
pub struct Heatmap {
    pub nx: usize,
    pub ny: usize,
    /// Row-major, `values[j * nx + i]` at `x_range.0 + i·dx`, `y_range.0 + j·dy`
    /// (cell centres span the ranges). Non-finite values are transparent.
    pub values: Vec<f32>,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    pub colormap: Colormap,
    /// `None`: min/max of the finite values.
    pub value_range: Option<(f64, f64)>,
}

/// A 2D plot: axes, grid, and layers drawn bottom-up
/// heatmap → bands → reference lines → lines → markers → text.
#[derive(Clone, Debug, Default)]
pub struct Plot2D {
    pub title: String,
    pub x_axis: Axis,
    pub y_axis: Axis,
    pub heatmap: Option<Heatmap>,
    pub bands: Vec<VBand>,
    pub ref_lines: Vec<RefLine>,
    pub lines: Vec<LineSeries>,
    pub markers: Vec<Marker>,
    pub annotations: Vec<TextLabel>,
    pub colorbar: Option<ColorBar>,
    /// Extra legend rows in addition to the derived ones.
    pub extra_legend: Vec<LegendEntry>,
    /// Same scale on both axes (complex plane).
    pub equal_aspect: bool,
    /// Vertical time cursor.
    pub cursor_x: Option<f64>,
    /// Smallest legend column width in points: stacked plots that share a time
    /// axis give the same value so their plot areas line up.
    pub legend_width: Option<f32>,
    /// The plot area spans the same x as the previous panel's: a strip stacked
    /// under a plot shares its time axis, wherever that plot's legend went (beside
    /// it, taking width, or inside), and its time range (pan and zoom move both).
    /// Such a plot's own legend never goes beside.
    pub align_with_previous: bool,
    /// The x tick labels and title are left to the strip below, which aligns with
    /// this plot ([`Plot2D::align_with_previous`]) and so shows the same range: the
    /// pair reads as one plot with a shared time axis, and in the explorer's short
    /// panels the response keeps for data the height its axis labels took.
    pub x_labels_on_next: bool,
    /// Plots of one figure that set this start their plot areas at the same x: the
    /// largest left margin any of them needs for its y tick labels. The response
    /// view's five stacked strips, whose tick labels differ in width (3.0e5, −10000,
    /// 200 on an unseen 2-DOF u case), had their time axes up to 20 points apart.
    pub share_left_margin: bool,
}

impl Plot2D {
    /// Legend rows: one per labelled line, then markers with a `legend` text,
    /// labelled bands, labelled reference lines and the extra entries, in drawing
    /// order; rows with the same text are merged. (The reference lines' labels had
    /// been drawn nowhere: the locus's damping rays and ωn circles and the impulse
    /// map's dashed transition-point lines went unexplained.)
    pub fn legend_entries(&self) -> Vec<LegendEntry> {
        let mut out: Vec<LegendEntry> = Vec::new();
        let mut push = |e: LegendEntry| {
            if !out.iter().any(|o| o.label == e.label) {
                out.push(e);
            }
        };
        for l in &self.lines {
            if let Some(label) = &l.label {
                let color = match &l.color {
                    LineColor::Solid(c) => *c,
                    LineColor::Mapped {
                        colormap, range, ..
                    } => colormap.sample_color(0.5 * (range.0 + range.1), *range),
                };
                push(LegendEntry {
                    label: label.clone(),
                    color,
                    dash: l.dash.clone(),
                    kind: LegendKind::Line,
                });
            }
        }
        for m in &self.markers {
            if let Some(label) = &m.legend {
                push(LegendEntry {
                    label: label.clone(),
                    color: m.color,
                    dash: None,
                    kind: LegendKind::Marker {
                        shape: m.shape,
                        filled: m.filled,
                    },
                });
            }
        }
        for b in &self.bands {
            if let Some(label) = &b.label {
                push(LegendEntry {
                    label: label.clone(),
                    color: b.color,
                    dash: None,
                    kind: LegendKind::Band,
                });
            }
        }
        for r in &self.ref_lines {
            if let Some(label) = &r.label {
                push(LegendEntry {
                    label: label.clone(),
                    color: r.color,
                    dash: r.dash.clone(),
                    kind: LegendKind::Reference,
                });
            }
        }
        for e in &self.extra_legend {
            push(e.clone());
        }
        out
    }
}

/// A polyline in the surface's own (x, y, height) coordinates.
#[derive(Clone, Debug)]
pub struct Line3D {
    /// `[x, y, height]`; non-finite points break the line.
    pub points: Vec<[f64; 3]>,
    pub color: Color,
    pub width_px: f32,
    pub label: Option<String>,
}

/// Orbit camera around `target` (in the normalized surface box
/// `[-1,1]×[-1,1]×[-0.5,0.5]`, z up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// Azimuth in radians, measured from +x toward +y.
    pub yaw: f32,
    /// Elevation in radians above the x-y plane.
    pub pitch: f32,
    pub distance: f32,
    pub target: [f32; 3],
    /// Vertical field of view in radians.
    pub fov_y: f32,
}

impl Default for OrbitCamera {
    /// Frames the whole normalized box from the front-left, slightly above, the way
    /// the paper's Fig. 1 looks at the extended space.
    fn default() -> Self {
        Self {
            yaw: -2.25,
            pitch: 0.5,
            distance: 4.9,
            target: [0.0, 0.0, -0.2],
            fov_y: 0.6,
        }
    }
}

/// A lit height-field surface with grid and contour lines and 3D axes.
#[derive(Clone, Debug, Default)]
pub struct Surface3D {
    pub title: String,
    pub nx: usize,
    pub ny: usize,
    /// Row-major `heights[j * nx + i]` at `x_range.0 + i·dx`, `y_range.0 + j·dy`.
    pub heights: Vec<f32>,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    /// `None`: min/max of the finite heights.
    pub z_range: Option<(f64, f64)>,
    pub colormap: Colormap,
    pub x_axis: Axis,
    pub y_axis: Axis,
    pub z_axis: Axis,
    pub lines_3d: Vec<Line3D>,
    pub camera: OrbitCamera,
    /// Colour bar for the height colouring.
    pub colorbar: bool,
}
