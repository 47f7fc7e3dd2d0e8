//! The window: winit event loop, wgpu surface and egui painting through
//! `egui_wgpu::winit::Painter`, which follows eframe's surface handling (reconfigure
//! on Outdated, recreate on Lost, skip Occluded). Here: 0×0 sizes (minimised) and
//! occluded windows skip frames; wgpu errors are logged instead of panicking; a lost
//! device rebuilds the painter; `--frames N --screenshot FILE` captures a frame.

use super::settings::Settings;
use super::state::Document;
use super::ui::Explorer;
use egui::ViewportId;
use egui_wgpu::winit::Painter;
use egui_wgpu::{RendererOptions, WgpuConfiguration, WgpuSetup, WgpuSetupCreateNew};
use std::num::NonZeroU32;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop, EventLoopProxy};
use winit::window::{Window, WindowId};

/// What the command line asks of the window.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Close after this many frames (with a result on screen).
    pub frames: Option<u64>,
    /// Write the last frame to this PNG, then close.
    pub screenshot: Option<PathBuf>,
}

/// Why the window could not run.
#[derive(Debug, thiserror::Error)]
pub enum WindowError {
    #[error("cannot open a window: {0}")]
    EventLoop(String),
    #[error(
        "no usable GPU adapter ({0}).\n\
         Install a Vulkan or OpenGL driver; on Debian/Ubuntu: \
         apt-get install mesa-vulkan-drivers libegl1 libgl1-mesa-dri \
         (software rendering with llvmpipe works)"
    )]
    NoAdapter(String),
    #[error("screenshot: {0}")]
    Screenshot(String),
}

enum UserEvent {
    Repaint(Duration),
    ScreenshotDone(Result<PathBuf, String>),
}

struct Gpu {
    painter: Painter,
    state: egui_winit::State,
}

struct App {
    opts: Options,
    ctx: egui::Context,
    explorer: Explorer,
    settings_path: Option<PathBuf>,
    proxy: EventLoopProxy<UserEvent>,
    window: Option<Arc<Window>>,
    gpu: Option<Gpu>,
    device_lost: Arc<AtomicBool>,
    title: String,
    frames: u64,
    repaint_at: Option<Instant>,
    minimised: bool,
    occluded: bool,
    screenshot_requested: bool,
    started: Instant,
    error: Option<WindowError>,
}

/// Opens the explorer window on `doc` and runs until it is closed.
pub fn run(
    doc: Document,
    settings: Settings,
    settings_path: Option<PathBuf>,
    opts: Options,
) -> Result<(), WindowError> {
    let event_loop = EventLoop::<UserEvent>::with_user_event()
        .build()
        .map_err(|e| WindowError::EventLoop(e.to_string()))?;
    event_loop.set_control_flow(ControlFlow::Wait);
    let proxy = event_loop.create_proxy();
    let ctx = egui::Context::default();
    {
        let proxy = proxy.clone();
        ctx.set_request_repaint_callback(move |info| {
            let _ = proxy.send_event(UserEvent::Repaint(info.delay));
        });
    }
    let wake_ctx = ctx.clone();
    let explorer = Explorer::new(doc, settings, Arc::new(move || wake_ctx.request_repaint()));
    let mut app = App {
        opts,
        ctx,
        explorer,
        settings_path,
        proxy,
        window: None,
        gpu: None,
        device_lost: Arc::new(AtomicBool::new(false)),
        title: String::new(),
        frames: 0,
        repaint_at: None,
        minimised: false,
        occluded: false,
        screenshot_requested: false,
        started: Instant::now(),
        error: None,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| WindowError::EventLoop(e.to_string()))?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

impl App {
    fn create_gpu(
        &mut self,
        event_loop: &ActiveEventLoop,
        window: &Arc<Window>,
    ) -> Result<Gpu, WindowError> {
        let setup = WgpuSetupCreateNew::from_display_handle(event_loop.owned_display_handle());
        let config = WgpuConfiguration {
            wgpu_setup: WgpuSetup::CreateNew(setup),
            ..Default::default()
        };
        let mut painter = pollster::block_on(Painter::new(
            self.ctx.clone(),
            config,
            false,
            // the surface pipeline of the extended-space view needs a depth buffer
            RendererOptions {
                depth_stencil_format: Some(crate::render::DEPTH_FORMAT),
                ..RendererOptions::default()
            },
        ));
        pollster::block_on(painter.set_window(ViewportId::ROOT, Some(window.clone())))
            .map_err(|e| WindowError::NoAdapter(e.to_string()))?;
        if let Some(rs) = painter.render_state() {
            // the wgpu renderers of the views, once, into egui-wgpu's callback resources
            crate::render::install(
                &mut rs.renderer.write(),
                &rs.device,
                crate::render::TargetFormat {
                    color: rs.target_format,
                    depth: Some(crate::render::DEPTH_FORMAT),
                    sample_count: 1,
                },
            );
            let info = rs.adapter.get_info();
            log::info!("GPU adapter: {} ({:?})", info.name, info.backend);
            // wgpu panics on uncaptured errors by default; log them instead.
            rs.device
                .on_uncaptured_error(Arc::new(|e| log::error!("wgpu error: {e}")));
            let lost = self.device_lost.clone();
            let proxy = self.proxy.clone();
            rs.device.set_device_lost_callback(move |reason, msg| {
                log::error!("GPU device lost ({reason:?}): {msg}");
                lost.store(true, Ordering::SeqCst);
                let _ = proxy.send_event(UserEvent::Repaint(Duration::ZERO));
            });
        }
        let state = egui_winit::State::new(
            self.ctx.clone(),
            ViewportId::ROOT,
            event_loop,
            Some(window.scale_factor() as f32),
            window.theme(),
            painter.max_texture_side(),
        );
        Ok(Gpu { painter, state })
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: WindowError) {
        self.error = Some(e);
        event_loop.exit();
    }

    fn save_settings(&mut self) {
        if let (Some(p), Some(w)) = (&self.settings_path, &self.window) {
            let size = w.inner_size().to_logical::<f32>(w.scale_factor());
            if size.width > 0.0 && size.height > 0.0 {
                self.explorer.settings.window_size = [size.width, size.height];
            }
            self.explorer.settings.save(p);
        }
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        let Some(window) = self.window.clone() else {
            return;
        };
        if self.device_lost.swap(false, Ordering::SeqCst) {
            log::warn!("rebuilding the GPU state after a lost device");
            self.gpu = None;
            match self.create_gpu(event_loop, &window) {
                Ok(g) => self.gpu = Some(g),
                Err(e) => return self.fail(event_loop, e),
            }
        }
        if self.minimised || self.occluded {
            return;
        }
        let Some(gpu) = self.gpu.as_mut() else { return };
        let input = gpu.state.take_egui_input(&window);
        let explorer = &mut self.explorer;
        let mut out = self.ctx.run_ui(input, |ui| explorer.ui(ui));
        gpu.state
            .handle_platform_output(&window, std::mem::take(&mut out.platform_output));
        let title = self.explorer.title();
        if title != self.title {
            window.set_title(&title);
            self.title = title;
        }
        let clipped = self
            .ctx
            .tessellate(std::mem::take(&mut out.shapes), out.pixels_per_point);
        let mut captures = Vec::new();
        if let Some(n) = self.opts.frames {
            let ready = self.explorer.results.current.is_some() && !self.explorer.solver.busy();
            let timed_out = self.started.elapsed() > Duration::from_secs(60);
            if self.frames >= n && (ready || timed_out) && !self.screenshot_requested {
                self.screenshot_requested = true;
                match self.opts.screenshot.clone() {
                    Some(path) => {
                        let proxy = self.proxy.clone();
                        captures.push(egui::ScreenshotCallback::new(move |img| {
                            let r = write_png(&path, &img).map(|()| path.clone());
                            let _ = proxy.send_event(UserEvent::ScreenshotDone(r));
                        }));
                    }
                    None => event_loop.exit(),
                }
            }
        }
        let clear = self
            .ctx
            .global_style()
            .visuals
            .panel_fill
            .to_normalized_gamma_f32();
        gpu.painter.paint_and_update_textures(
            ViewportId::ROOT,
            out.pixels_per_point,
            clear,
            &clipped,
            &mut out.textures_delta,
            captures,
            &window,
        );
        self.frames += 1;
        if self.frames == 1 {
            log::info!(
                "first frame after {:.0} ms",
                self.started.elapsed().as_secs_f64() * 1e3
            );
        }
        let delay = out
            .viewport_output
            .get(&ViewportId::ROOT)
            .map(|v| v.repaint_delay)
            .unwrap_or(Duration::MAX);
        if self.opts.frames.is_some() || delay.is_zero() {
            window.request_redraw();
        } else {
            self.schedule(delay);
        }
    }

    fn schedule(&mut self, delay: Duration) {
        if delay.is_zero() {
            if let Some(w) = &self.window {
                w.request_redraw();
            }
        } else if let Some(at) = Instant::now().checked_add(delay) {
            self.repaint_at = Some(self.repaint_at.map_or(at, |r| r.min(at)));
        }
    }
}

fn write_png(path: &std::path::Path, img: &egui::ColorImage) -> Result<(), String> {
    let [w, h] = img.size;
    let bytes: Vec<u8> = img.pixels.iter().flat_map(|c| c.to_array()).collect();
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w as u32, h as u32);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(&bytes).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())
}

impl ApplicationHandler<UserEvent> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        let [w, h] = self.explorer.settings.window_size;
        let attrs = Window::default_attributes()
            .with_title(self.explorer.title())
            .with_inner_size(winit::dpi::LogicalSize::new(w, h))
            .with_min_inner_size(winit::dpi::LogicalSize::new(480.0, 320.0));
        let window = match event_loop.create_window(attrs) {
            Ok(w) => Arc::new(w),
            Err(e) => return self.fail(event_loop, WindowError::EventLoop(e.to_string())),
        };
        match self.create_gpu(event_loop, &window) {
            Ok(g) => self.gpu = Some(g),
            Err(e) => return self.fail(event_loop, e),
        }
        window.request_redraw();
        self.window = Some(window);
    }

    fn user_event(&mut self, event_loop: &ActiveEventLoop, event: UserEvent) {
        match event {
            UserEvent::Repaint(delay) => self.schedule(delay),
            UserEvent::ScreenshotDone(r) => {
                match r {
                    Ok(p) => log::info!("screenshot written to {}", p.display()),
                    Err(e) => self.error = Some(WindowError::Screenshot(e)),
                }
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(window) = self.window.clone() else {
            return;
        };
        if let Some(gpu) = self.gpu.as_mut() {
            let r = gpu.state.on_window_event(&window, &event);
            if r.repaint {
                window.request_redraw();
            }
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                match (NonZeroU32::new(size.width), NonZeroU32::new(size.height)) {
                    (Some(w), Some(h)) => {
                        self.minimised = false;
                        if let Some(gpu) = self.gpu.as_mut() {
                            gpu.painter.on_window_resized(ViewportId::ROOT, w, h);
                        }
                        window.request_redraw();
                    }
                    // Minimised: no surface of size 0; skip frames until it comes back.
                    _ => self.minimised = true,
                }
            }
            WindowEvent::Occluded(occluded) => {
                self.occluded = occluded;
                if !occluded {
                    window.request_redraw();
                }
            }
            WindowEvent::ScaleFactorChanged { .. } => window.request_redraw(),
            WindowEvent::RedrawRequested => self.redraw(event_loop),
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        if let Some(at) = self.repaint_at {
            if Instant::now() >= at {
                self.repaint_at = None;
                if let Some(w) = &self.window {
                    w.request_redraw();
                }
            } else {
                event_loop.set_control_flow(ControlFlow::WaitUntil(at));
                return;
            }
        }
        event_loop.set_control_flow(ControlFlow::Wait);
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        if self.error.is_none() && self.opts.frames.is_none() {
            self.save_settings();
        }
        // Drop the surface before the window goes.
        self.gpu = None;
    }
}
