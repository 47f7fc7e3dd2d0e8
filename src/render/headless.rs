//! Rendering without a window: a device of its own, an offscreen texture, read
//! back into an [`RgbaImage`] and optionally written as PNG.
//!
//! The same [`crate::render::paint_figure`] that the explorer calls runs here in
//! an offscreen egui `Context`; egui's shapes and the GPU layers are rendered by
//! `egui_wgpu::Renderer` into an `Rgba8Unorm` texture holding sRGB values (plus an
//! MSAA texture and a `Depth32Float` buffer), so the PNG carries the labels too.
//!
//! # Choosing the adapter (copy into the README)
//!
//! Headless rendering needs no display, only a wgpu adapter:
//!
//! - `WGPU_BACKEND=vulkan` uses Vulkan (on a machine without a GPU: Mesa's
//!   lavapipe, Debian package `mesa-vulkan-drivers`);
//! - `WGPU_BACKEND=gl` uses OpenGL ES through EGL (Mesa's llvmpipe, packages
//!   `libegl1 libgl1-mesa-dri`);
//! - unset: every backend compiled in; a software (CPU) adapter is preferred
//!   when [`AdapterPreference::Software`] is asked for (tests, snapshots) and a
//!   hardware one for [`AdapterPreference::Hardware`].
//!
//! `WGPU_ADAPTER_NAME=llvmpipe` (a substring) picks one adapter by name.

use std::path::Path;
use std::sync::{Arc, Mutex};

use crate::render::Figure;
use crate::render::callback::install;
use crate::render::error::{ADAPTER_HELP, RenderError};
use crate::render::figure::{FigureView, paint_figure};
use crate::render::gpu::{DEPTH_FORMAT, TargetFormat};

/// Colour format of headless images: not sRGB, like the explorer's surface
/// (egui-wgpu picks a non-sRGB one), so that the PNG is what the explorer shows.
/// egui blends in gamma space and expects such a target: into an `*Srgb` texture it
/// converts its premultiplied colours to linear, which crushes translucent fills —
/// the transition points' orange bands (70/255) came out as the singular points'
/// grey ((217, 212, 211) over the plot's (243, 243, 243)). The wgpu renderers encode
/// sRGB themselves on such a target (`SRGB_ENCODE`), and the bytes read back are
/// sRGB, ready for PNG.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// An 8-bit sRGB RGBA image, rows top to bottom, no padding.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RgbaImage {
    pub width: u32,
    pub height: u32,
    pub data: Vec<u8>,
}

impl RgbaImage {
    /// Pixel at `(x, y)`; `None` outside.
    pub fn get(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = ((y * self.width + x) * 4) as usize;
        self.data.get(i..i + 4).and_then(|s| s.try_into().ok())
    }

    pub fn save_png(&self, path: &Path) -> Result<(), RenderError> {
        let io = |source| RenderError::Io {
            path: path.to_path_buf(),
            source,
        };
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let file = std::fs::File::create(path).map_err(io)?;
        let png_err = |e: png::EncodingError| RenderError::Png {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), self.width, self.height);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let mut w = enc.write_header().map_err(png_err)?;
        w.write_image_data(&self.data).map_err(png_err)?;
        w.finish().map_err(png_err)
    }

    pub fn load_png(path: &Path) -> Result<Self, RenderError> {
        let file = std::fs::File::open(path).map_err(|source| RenderError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let perr = |e: png::DecodingError| RenderError::Png {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let mut dec = png::Decoder::new(std::io::BufReader::new(file));
        dec.set_transformations(png::Transformations::EXPAND | png::Transformations::ALPHA);
        let mut reader = dec.read_info().map_err(perr)?;
        let size = reader
            .output_buffer_size()
            .ok_or_else(|| RenderError::Png {
                path: path.to_path_buf(),
                message: "image too large".into(),
            })?;
        let mut buf = vec![0; size];
        let info = reader.next_frame(&mut buf).map_err(perr)?;
        buf.truncate(info.buffer_size());
        if info.color_type != png::ColorType::Rgba || info.bit_depth != png::BitDepth::Eight {
            return Err(RenderError::Png {
                path: path.to_path_buf(),
                message: format!(
                    "expected 8-bit RGBA, got {:?} {:?}",
                    info.color_type, info.bit_depth
                ),
            });
        }
        Ok(Self {
            width: info.width,
            height: info.height,
            data: buf,
        })
    }
}

/// Which kind of adapter to prefer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdapterPreference {
    /// A CPU rasterizer (lavapipe, llvmpipe, WARP): reproducible snapshots.
    Software,
    /// A discrete or integrated GPU when there is one.
    Hardware,
}

/// Size and scale of one headless image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageOptions {
    pub width: u32,
    pub height: u32,
    /// egui points → pixels; 2.0 for a "retina" image.
    pub pixels_per_point: f32,
    /// MSAA sample count (1 = off; snapshots use 1).
    pub sample_count: u32,
}

impl Default for ImageOptions {
    fn default() -> Self {
        Self {
            width: 1600,
            height: 1000,
            pixels_per_point: 1.0,
            sample_count: 1,
        }
    }
}

type ErrorLog = Arc<Mutex<Vec<String>>>;

/// A device, an egui context and one egui-wgpu renderer per sample count.
pub struct HeadlessRenderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter: wgpu::Adapter,
    info: wgpu::AdapterInfo,
    ctx: egui::Context,
    renderers: Vec<(u32, egui_wgpu::Renderer)>,
    errors: ErrorLog,
    lost: Arc<Mutex<Vec<(String, String)>>>,
}

impl HeadlessRenderer {
    /// Opens a device on an adapter chosen by `pref` and `WGPU_BACKEND` /
    /// `WGPU_ADAPTER_NAME`, and installs wgpu's uncaptured-error and device-lost
    /// handlers so that errors become [`RenderError`]s.
    ///
    /// # Errors
    /// [`RenderError::NoAdapter`] (with installation help) when there is no
    /// adapter; [`RenderError::RequestDevice`] when the adapter refuses a device.
    pub fn new(pref: AdapterPreference) -> Result<Self, RenderError> {
        Self::with_backends(None, pref)
    }

    /// As [`Self::new`], with the backends given explicitly (`None`: from
    /// `WGPU_BACKEND`, default all).
    pub fn with_backends(
        backends: Option<wgpu::Backends>,
        pref: AdapterPreference,
    ) -> Result<Self, RenderError> {
        // Without an explicit choice, try the primary backends (Vulkan, Metal,
        // DX12) first and OpenGL only if they offer no adapter of the preferred
        // kind: initialising EGL is slow and prints Wayland warnings on headless
        // machines.
        let explicit = backends.or_else(wgpu::Backends::from_env);
        let rounds = match explicit {
            Some(b) => vec![b],
            None => vec![wgpu::Backends::PRIMARY, wgpu::Backends::SECONDARY],
        };
        let rank = |a: &wgpu::Adapter| {
            let i = a.get_info();
            let cpu = i.device_type == wgpu::DeviceType::Cpu;
            let hw = matches!(
                i.device_type,
                wgpu::DeviceType::DiscreteGpu | wgpu::DeviceType::IntegratedGpu
            );
            let kind = match pref {
                AdapterPreference::Software => u8::from(!cpu),
                AdapterPreference::Hardware => u8::from(!hw),
            };
            // Vulkan before GL: fuller feature set, same rasterizer on Mesa.
            (kind, u8::from(i.backend != wgpu::Backend::Vulkan))
        };
        let name_filter = std::env::var("WGPU_ADAPTER_NAME")
            .ok()
            .map(|n| n.to_lowercase());
        let mut best: Option<wgpu::Adapter> = None;
        let mut tried = wgpu::Backends::empty();
        for round in rounds {
            tried |= round;
            let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
            desc.backends = round;
            let instance = wgpu::Instance::new(desc);
            let mut adapters = pollster::block_on(instance.enumerate_adapters(round));
            if let Some(name) = &name_filter {
                adapters.retain(|a| a.get_info().name.to_lowercase().contains(name));
            }
            adapters.extend(best.take());
            adapters.sort_by_key(rank);
            best = adapters.into_iter().next();
            if best.as_ref().is_some_and(|a| rank(a).0 == 0) {
                break;
            }
        }
        let adapter = best.ok_or_else(|| RenderError::NoAdapter {
            backends: format!("{tried:?}"),
            help: ADAPTER_HELP,
        })?;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("vtol headless"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|source| RenderError::RequestDevice {
            adapter: format!("{} ({:?})", info.name, info.backend),
            source,
        })?;
        let errors: ErrorLog = Arc::default();
        let lost: Arc<Mutex<Vec<(String, String)>>> = Arc::default();
        {
            let errors = errors.clone();
            device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
                if let Ok(mut v) = errors.lock() {
                    v.push(e.to_string());
                }
            }));
            let lost = lost.clone();
            device.set_device_lost_callback(move |reason, message| {
                if let Ok(mut v) = lost.lock() {
                    v.push((format!("{reason:?}"), message));
                }
            });
        }
        let ctx = egui::Context::default();
        ctx.set_visuals(egui::Visuals::light());
        Ok(Self {
            device,
            queue,
            adapter,
            info,
            ctx,
            renderers: Vec::new(),
            errors,
            lost,
        })
    }

    /// The adapter in use (name, backend, device type).
    pub fn adapter_info(&self) -> &wgpu::AdapterInfo {
        &self.info
    }

    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    fn check(&self, stage: &'static str) -> Result<(), RenderError> {
        if let Some((reason, message)) = self.lost.lock().ok().and_then(|v| v.first().cloned()) {
            return Err(RenderError::DeviceLost { reason, message });
        }
        let errs = self
            .errors
            .lock()
            .map(|mut v| std::mem::take(&mut *v))
            .unwrap_or_default();
        if errs.is_empty() {
            Ok(())
        } else {
            Err(RenderError::Gpu {
                stage,
                message: errs.join("; "),
            })
        }
    }

    /// Renders `figure` with default view state.
    pub fn render(
        &mut self,
        figure: &Figure,
        opts: &ImageOptions,
    ) -> Result<RgbaImage, RenderError> {
        self.render_with_view(figure, &mut FigureView::default(), opts)
    }

    /// Renders `figure` with the given view state (pan/zoom/orbit).
    ///
    /// # Errors
    /// Bad size, scale or sample count; any wgpu validation error or device loss
    /// during the frame; failed readback.
    pub fn render_with_view(
        &mut self,
        figure: &Figure,
        view: &mut FigureView,
        opts: &ImageOptions,
    ) -> Result<RgbaImage, RenderError> {
        let max = self.device.limits().max_texture_dimension_2d;
        let (w, h) = (opts.width, opts.height);
        if w == 0 || h == 0 || w > max || h > max {
            return Err(RenderError::InvalidSize {
                width: w,
                height: h,
                max,
            });
        }
        let ppp = opts.pixels_per_point;
        if !(ppp.is_finite() && (0.25..=8.0).contains(&ppp)) {
            return Err(RenderError::InvalidScale(ppp));
        }
        let samples = opts.sample_count.max(1);
        let flags = self.adapter.get_texture_format_features(COLOR_FORMAT).flags;
        let dflags = self.adapter.get_texture_format_features(DEPTH_FORMAT).flags;
        if samples > 1
            && !(flags.sample_count_supported(samples) && dflags.sample_count_supported(samples))
        {
            return Err(RenderError::UnsupportedSampleCount {
                requested: samples,
                format: COLOR_FORMAT,
            });
        }
        self.check("before rendering")?;

        // egui pass.
        let size_pt = egui::vec2(w as f32 / ppp, h as f32 / ppp);
        let mut input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, size_pt)),
            max_texture_side: Some(max as usize),
            ..Default::default()
        };
        if let Some(vp) = input.viewports.get_mut(&egui::ViewportId::ROOT) {
            vp.native_pixels_per_point = Some(ppp);
        }
        let mut output = self.ctx.run_ui(input, |ui| {
            let rect = egui::Rect::from_min_size(egui::Pos2::ZERO, size_pt);
            paint_figure(ui, rect, figure, view);
        });
        // Take the texture deltas out at once: egui panics if a `TexturesDelta`
        // with unapplied deltas is dropped, which an early `?` below would do.
        let texture_set: Vec<_> = output.textures_delta.set.drain().collect();
        let texture_free: Vec<_> = output.textures_delta.free.drain().collect();
        let prims = self.ctx.tessellate(output.shapes, output.pixels_per_point);

        // Renderer for this sample count (pipelines are built once).
        let idx = match self.renderers.iter().position(|(s, _)| *s == samples) {
            Some(i) => i,
            None => {
                let mut r = egui_wgpu::Renderer::new(
                    &self.device,
                    COLOR_FORMAT,
                    egui_wgpu::RendererOptions {
                        msaa_samples: samples,
                        depth_stencil_format: Some(DEPTH_FORMAT),
                        dithering: false,
                        predictable_texture_filtering: true,
                    },
                );
                install(
                    &mut r,
                    &self.device,
                    TargetFormat {
                        color: COLOR_FORMAT,
                        depth: Some(DEPTH_FORMAT),
                        sample_count: samples,
                    },
                );
                self.renderers.push((samples, r));
                self.renderers.len() - 1
            }
        };
        let device = &self.device;
        let queue = &self.queue;
        let renderer = &mut self.renderers[idx].1;
        for (id, deltas) in &texture_set {
            for delta in deltas {
                renderer.update_texture(device, queue, *id, delta);
            }
        }
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [w, h],
            pixels_per_point: output.pixels_per_point,
        };

        let tex_desc = |label, format, samples, usage| wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: samples,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        };
        let target = device.create_texture(&tex_desc(
            "headless color",
            COLOR_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        ));
        let target_view = target.create_view(&wgpu::TextureViewDescriptor::default());
        let msaa = (samples > 1).then(|| {
            device.create_texture(&tex_desc(
                "headless msaa",
                COLOR_FORMAT,
                samples,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            ))
        });
        let msaa_view = msaa
            .as_ref()
            .map(|t| t.create_view(&wgpu::TextureViewDescriptor::default()));
        let depth = device.create_texture(&tex_desc(
            "headless depth",
            DEPTH_FORMAT,
            samples,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        ));
        let depth_view = depth.create_view(&wgpu::TextureViewDescriptor::default());

        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("headless"),
        });
        let user_cmds = renderer.update_buffers(device, queue, &mut encoder, &prims, &screen);
        {
            let (view, resolve) = match &msaa_view {
                Some(m) => (m, Some(&target_view)),
                None => (&target_view, None),
            };
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("headless figure"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: resolve,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            let mut pass = pass.forget_lifetime();
            renderer.render(&mut pass, &prims, &screen);
        }

        // Readback: rows padded to COPY_BYTES_PER_ROW_ALIGNMENT (256 bytes).
        let unpadded = w * 4;
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded = unpadded.div_ceil(align) * align;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("headless readback"),
            size: u64::from(padded) * u64::from(h),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &target,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        queue.submit(
            user_cmds
                .into_iter()
                .chain(std::iter::once(encoder.finish())),
        );
        for id in &texture_free {
            renderer.free_texture(id);
        }
        let (tx, rx) = std::sync::mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        self.check("rendering")?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mapped = buffer
            .get_mapped_range(..)
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mut data = Vec::with_capacity((unpadded * h) as usize);
        for row in mapped.chunks(padded as usize).take(h as usize) {
            data.extend_from_slice(&row[..unpadded as usize]);
        }
        drop(mapped);
        buffer.unmap();
        Ok(RgbaImage {
            width: w,
            height: h,
            data,
        })
    }
}

/// Renders `figure` on a software adapter and writes it to `path` as PNG.
pub fn render_to_png(figure: &Figure, opts: &ImageOptions, path: &Path) -> Result<(), RenderError> {
    let mut r = HeadlessRenderer::new(AdapterPreference::Software)?;
    r.render(figure, opts)?.save_png(path)
}
