//! The rendering engine: wgpu renderers fed with prepared draw data, and an egui
//! widget that lays plots out. It knows nothing of the equations; a view maps a
//! solved scenario onto [`Figure`] and this module draws it.
//!
//! - [`data`]: the draw-data types ([`Figure`], [`Plot2D`], [`Surface3D`], …).
//! - [`paint_figure`]: the egui widget (window and headless share it).
//! - [`LineRenderer`], [`MarkerRenderer`], [`HeatmapRenderer`], [`SurfaceRenderer`]:
//!   long-lived pipelines (one WGSL file each in `shaders/`), installed once with
//!   [`install`] into egui-wgpu's callback resources.
//! - [`headless`]: offscreen rendering to images and PNG.
//! - [`snapshot`]: image comparison for tests.
//!
//! Colour: draw data is sRGB with straight alpha; shaders work in linear light with
//! premultiplied alpha and render into an `*Srgb` target.

pub mod callback;
pub mod colormap;
pub mod data;
pub mod demo;
pub mod error;
pub mod figure;
pub mod gpu;
pub mod headless;
pub mod heatmap;
pub mod layout;
pub mod lines;
pub mod markers;
pub mod snapshot;
pub mod surface;

pub use callback::{RenderResources, install};
pub use colormap::Colormap;
pub use data::*;
pub use error::RenderError;
pub use figure::{FigureView, PanelView, paint_figure};
pub use gpu::{DEPTH_FORMAT, TargetFormat};
pub use headless::{AdapterPreference, HeadlessRenderer, ImageOptions, RgbaImage, render_to_png};
pub use heatmap::HeatmapRenderer;
pub use lines::LineRenderer;
pub use markers::MarkerRenderer;
pub use surface::SurfaceRenderer;
