//! The bridge to egui: pipelines live once in egui-wgpu's `callback_resources`
//! ([`install`]); every frame each panel pushes one [`PanelCallback`] whose
//! `prepare` uploads that panel's draw data and whose `paint` draws it into egui's
//! render pass, in egui's paint order (so text painted afterwards lies on top).

use std::sync::Mutex;

use crate::render::gpu::TargetFormat;
use crate::render::heatmap::{HeatmapDrawData, HeatmapRenderer, PreparedHeatmap};
use crate::render::lines::{LineDrawData, LineRenderer, PreparedLines};
use crate::render::markers::{MarkerDrawData, MarkerRenderer, PreparedMarkers};
use crate::render::surface::{PreparedSurface, SurfaceDrawData, SurfaceRenderer};

/// All long-lived renderers for one [`TargetFormat`].
pub struct RenderResources {
    pub target: TargetFormat,
    pub lines: LineRenderer,
    pub markers: MarkerRenderer,
    pub heatmap: HeatmapRenderer,
    pub surface: SurfaceRenderer,
}

impl RenderResources {
    pub fn new(device: &wgpu::Device, target: TargetFormat) -> Self {
        Self {
            target,
            lines: LineRenderer::new(device, &target),
            markers: MarkerRenderer::new(device, &target),
            heatmap: HeatmapRenderer::new(device, &target),
            surface: SurfaceRenderer::new(device, &target),
        }
    }
}

/// Creates the pipelines and stores them in `renderer.callback_resources`.
///
/// Call once after creating the `egui_wgpu::Renderer` (and again if the target
/// format changes). `target` must describe the render pass that
/// `egui_wgpu::Renderer::render` draws into: same colour format, same depth format
/// (egui-wgpu's `RendererOptions::depth_stencil_format`) and same sample count
/// (`RendererOptions::msaa_samples`).
pub fn install(renderer: &mut egui_wgpu::Renderer, device: &wgpu::Device, target: TargetFormat) {
    renderer
        .callback_resources
        .insert(RenderResources::new(device, target));
}

/// Everything one panel draws with the GPU, in physical pixels relative to the
/// callback rect, in draw order: surface, heatmap, lines, markers.
#[derive(Default)]
pub struct PanelDrawData {
    pub surface: Option<SurfaceDrawData>,
    pub heatmap: Option<HeatmapDrawData>,
    pub lines: LineDrawData,
    pub markers: MarkerDrawData,
}

struct Prepared {
    surface: Option<PreparedSurface>,
    heatmap: Option<PreparedHeatmap>,
    lines: PreparedLines,
    markers: PreparedMarkers,
}

/// The egui paint callback of one panel.
pub struct PanelCallback {
    data: PanelDrawData,
    /// Viewport in physical pixels: `[x, y, w, h]` (fractional).
    viewport_px: [f32; 4],
    prepared: Mutex<Option<Prepared>>,
}

impl PanelCallback {
    pub fn new(data: PanelDrawData, viewport_px: [f32; 4]) -> Self {
        Self {
            data,
            viewport_px,
            prepared: Mutex::new(None),
        }
    }
}

impl egui_wgpu::CallbackTrait for PanelCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(res) = resources.get::<RenderResources>() else {
            log::error!("vtol render: RenderResources not installed; call render::install first");
            return Vec::new();
        };
        let size = [self.viewport_px[2], self.viewport_px[3]];
        let prepared = Prepared {
            surface: self
                .data
                .surface
                .as_ref()
                .and_then(|s| res.surface.prepare(device, queue, s)),
            heatmap: self
                .data
                .heatmap
                .as_ref()
                .and_then(|h| res.heatmap.prepare(device, queue, h, size)),
            lines: res.lines.prepare(device, &self.data.lines, size),
            markers: res.markers.prepare(device, &self.data.markers, size),
        };
        if let Ok(mut slot) = self.prepared.lock() {
            *slot = Some(prepared);
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(res) = resources.get::<RenderResources>() else {
            return;
        };
        let Ok(slot) = self.prepared.lock() else {
            return;
        };
        let Some(p) = slot.as_ref() else {
            return;
        };
        let [x, y, w, h] = self.viewport_px;
        if w < 1.0 || h < 1.0 {
            return;
        }
        // Exact (fractional) viewport, so CPU-side pixel positions line up with
        // egui's text; egui has already set the scissor to the clip rect.
        pass.set_viewport(x, y, w, h, 0.0, 1.0);
        if let Some(s) = &p.surface {
            res.surface.draw(pass, s);
        }
        if let Some(hm) = &p.heatmap {
            res.heatmap.draw(pass, hm);
        }
        res.lines.draw(pass, &p.lines);
        res.markers.draw(pass, &p.markers);
    }
}
