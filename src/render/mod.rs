//! The wgpu renderers (see the renderer issue).
