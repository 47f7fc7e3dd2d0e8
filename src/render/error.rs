//! Errors of the rendering layer. wgpu reports validation errors and device loss
//! through callbacks; the headless renderer collects them and returns them as
//! [`RenderError`] values instead of letting wgpu panic.

use std::path::PathBuf;

/// What to install when no adapter is found (Debian/Ubuntu package names).
pub const ADAPTER_HELP: &str = "no GPU or software adapter found. On Debian/Ubuntu install \
Mesa's software rasterizers: `apt-get install -y mesa-vulkan-drivers libvulkan1` (lavapipe, \
Vulkan) or `apt-get install -y libegl1 libgl1-mesa-dri` (llvmpipe, OpenGL ES via EGL); \
choose a backend with WGPU_BACKEND=vulkan|gl";

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("{help} (backends tried: {backends})")]
    NoAdapter {
        backends: String,
        help: &'static str,
    },
    #[error("could not open a device on adapter {adapter}: {source}")]
    RequestDevice {
        adapter: String,
        #[source]
        source: wgpu::RequestDeviceError,
    },
    #[error("image size {width}×{height} is not renderable (1 ..= {max} pixels per side)")]
    InvalidSize { width: u32, height: u32, max: u32 },
    #[error("pixels per point must be finite and in 0.25..=8, got {0}")]
    InvalidScale(f32),
    #[error("MSAA sample count {requested} is not supported for {format:?} on this adapter")]
    UnsupportedSampleCount {
        requested: u32,
        format: wgpu::TextureFormat,
    },
    #[error("GPU error during {stage}: {message}")]
    Gpu {
        stage: &'static str,
        message: String,
    },
    #[error("GPU device lost ({reason}): {message}")]
    DeviceLost { reason: String, message: String },
    #[error("reading the rendered image back failed: {0}")]
    Readback(String),
    #[error("PNG {path}: {message}")]
    Png { path: PathBuf, message: String },
    #[error("file {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}
