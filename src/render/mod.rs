//! The rendering engine: wgpu renderers fed with prepared draw data, and an egui
//! widget that lays plots out. It knows nothing of the equations; a view maps a
//! solved scenario onto [`Figure`] and this module draws it.
//!
//! - [`data`]: the draw-data types ([`Figure`], [`Plot2D`], [`Surface3D`], …).
//! - [`paint_figure`]: the egui widget (window and headless share it).
//! - [`LineRenderer`], [`MarkerRenderer`], [`HeatmapRenderer`], [`SurfaceRenderer`]:
//!   long-lived pipelines (one WGSL file each in `shaders/`), installed once with
//!   [`install`] into egui-wgpu's callback resources.
//! - [`labels`]: where marker labels go (inside the frame, off other text, markers
//!   and curves).
//! - [`headless`]: offscreen rendering to images and PNG.
//! - [`snapshot`]: image comparison for tests.
//!
//! Colour: draw data is sRGB with straight alpha; shaders compute in linear light
//! and output premultiplied alpha. The target is not sRGB, in the explorer (egui-wgpu
//! picks such a surface format) and headless alike: egui blends in gamma space and
//! is drawn wrongly into an `*Srgb` target (translucent fills fade), so the shaders
//! encode sRGB themselves where the target does not ([`TargetFormat`]'s
//! `SRGB_ENCODE` constant); an `*Srgb` target still works for them.
//!
//! # Using the widget in a window (egui-winit + egui-wgpu)
//!
//! ```text
//! // once, after creating the surface/device:
//! let target = TargetFormat { color: surface_format /* egui-wgpu's: not sRGB */,
//!                             depth: Some(DEPTH_FORMAT), sample_count: 1 };
//! let mut renderer = egui_wgpu::Renderer::new(&device, target.color,
//!     egui_wgpu::RendererOptions { msaa_samples: target.sample_count,
//!                                  depth_stencil_format: target.depth, ..Default::default() });
//! render::install(&mut renderer, &device, target);
//! // every frame, inside the egui pass:
//! let rect = ui.available_rect_before_wrap();
//! let response = render::paint_figure(ui, rect, &figure, &mut figure_view);
//! // then the usual update_texture / update_buffers / render into a pass whose
//! // depth attachment is a DEPTH_FORMAT texture cleared to 1.0.
//! ```
//!
//! [`figure::panel_layout`] gives the same data↔screen transform the widget used,
//! for hover read-outs; [`FigureView`] holds pan/zoom/orbit between frames.
//!
//! # Performance
//!
//! Curves are mapped to pixels, clipped and decimated on the CPU each frame
//! (points closer than half a pixel to the previous kept one are dropped, see
//! [`lines`]), so the GPU sees at most a few segments per pixel of curve length
//! however many samples there are. Heatmap grids and surface meshes are uploaded
//! each frame; cache them by content if that ever shows in a profile.

pub mod callback;
pub mod colormap;
pub mod data;
pub mod demo;
pub mod error;
pub mod figure;
pub mod gpu;
pub mod headless;
pub mod heatmap;
pub mod labels;
pub mod layout;
pub mod lines;
pub mod markers;
pub mod scale;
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
pub use scale::Scale;
pub use surface::SurfaceRenderer;
