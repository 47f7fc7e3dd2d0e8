//! Image snapshot testing: compare a rendered [`RgbaImage`] with a reference PNG
//! under `tests/snapshots/`, in the manner of egui_kittest's `snapshot.rs`.
//!
//! - Reference: `tests/snapshots/NAME.png`.
//! - On mismatch `NAME.new.png` (what was rendered) and `NAME.diff.png` (differing
//!   pixels in red over a faded copy of the reference) are written beside it
//!   (gitignored) and the check fails with the counts.
//! - `UPDATE_SNAPSHOTS=1` writes the rendered image as the new reference instead.
//!
//! Tolerances live here, in [`Tolerance::STRICT`] and [`Tolerance::MSAA`], and
//! nowhere else.

use std::path::{Path, PathBuf};

use crate::render::headless::{AdapterPreference, HeadlessRenderer, RgbaImage};

/// How different two images may be and still match.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tolerance {
    /// A pixel differs when any channel differs by more than this (0..=255).
    pub channel_threshold: u8,
    /// The check fails when more pixels than this differ.
    pub max_differing_pixels: usize,
}

impl Tolerance {
    /// Single-sample rendering on a software rasterizer.
    ///
    /// Measured on Mesa 22.3 / LLVM 15 (Debian 12): the demo figure rendered
    /// through Vulkan (lavapipe) and through GL/EGL (llvmpipe) differs in 439 of
    /// 1.6 M pixels, none by more than 1 step.
    ///
    /// - `channel_threshold: 2`: that 1 step plus one for other Mesa/LLVM builds.
    /// - `max_differing_pixels: 300`: room for a few glyph or curve edges whose
    ///   coverage rounds differently on another rasterizer build; a missing
    ///   marker (~100 px) plus a shifted label would still exceed it together,
    ///   a missing curve (thousands of px) always does.
    pub const STRICT: Self = Self {
        channel_threshold: 2,
        max_differing_pixels: 300,
    };
    /// MSAA (4×) rendering. Software rasterizers may place and resolve samples
    /// differently (the reason the main snapshots use one sample).
    ///
    /// Measured as for [`Self::STRICT`]: 4× MSAA through Vulkan and GL differs in
    /// 319 pixels by at most 1 step; 4× against 1× (MSAA silently off) differs in
    /// 2 863 pixels by more than 8 steps (the surface's triangle edges).
    ///
    /// - `channel_threshold: 8`, `max_differing_pixels: 1000`: loose enough for a
    ///   different sample pattern on another rasterizer, tight enough that the
    ///   test fails when multisampling is lost.
    pub const MSAA: Self = Self {
        channel_threshold: 8,
        max_differing_pixels: 1000,
    };
}

#[derive(Debug, thiserror::Error)]
pub enum SnapshotError {
    #[error(
        "snapshot {name}: {differing} pixels differ by more than {threshold} (allowed {allowed}); see {new} and {diff}; rerun with UPDATE_SNAPSHOTS=1 to accept"
    )]
    Mismatch {
        name: String,
        differing: usize,
        threshold: u8,
        allowed: usize,
        new: PathBuf,
        diff: PathBuf,
    },
    #[error(
        "snapshot {name}: size {got:?} differs from reference {want:?}; see {new}; rerun with UPDATE_SNAPSHOTS=1 to accept"
    )]
    SizeMismatch {
        name: String,
        got: (u32, u32),
        want: (u32, u32),
        new: PathBuf,
    },
    #[error(
        "snapshot {name}: no reference at {path}; wrote {new}; rerun with UPDATE_SNAPSHOTS=1 to create it"
    )]
    Missing {
        name: String,
        path: PathBuf,
        new: PathBuf,
    },
    #[error(transparent)]
    Render(#[from] crate::render::RenderError),
}

/// `tests/snapshots` of this crate.
pub fn snapshot_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("snapshots")
}

/// Number of pixels where any channel differs by more than `threshold`, and a
/// diff image (differing pixels red, others a faded reference).
pub fn diff_images(a: &RgbaImage, b: &RgbaImage, threshold: u8) -> (usize, RgbaImage) {
    let mut count = 0;
    let mut data = Vec::with_capacity(a.data.len());
    for (pa, pb) in a.data.chunks_exact(4).zip(b.data.chunks_exact(4)) {
        let differs = pa.iter().zip(pb).any(|(x, y)| x.abs_diff(*y) > threshold);
        if differs {
            count += 1;
            data.extend_from_slice(&[255, 0, 0, 255]);
        } else {
            let fade = |c: u8| 255 - (255 - c) / 4;
            data.extend_from_slice(&[fade(pb[0]), fade(pb[1]), fade(pb[2]), 255]);
        }
    }
    (
        count,
        RgbaImage {
            width: a.width,
            height: a.height,
            data,
        },
    )
}

/// Compares `image` with `tests/snapshots/{name}.png` (see the module docs).
pub fn check_snapshot(name: &str, image: &RgbaImage, tol: Tolerance) -> Result<(), SnapshotError> {
    let dir = snapshot_dir();
    let path = dir.join(format!("{name}.png"));
    let new = dir.join(format!("{name}.new.png"));
    let diff = dir.join(format!("{name}.diff.png"));
    if std::env::var("UPDATE_SNAPSHOTS").is_ok_and(|v| v != "0") {
        image.save_png(&path)?;
        let _ = std::fs::remove_file(&new);
        let _ = std::fs::remove_file(&diff);
        return Ok(());
    }
    if !path.exists() {
        image.save_png(&new)?;
        return Err(SnapshotError::Missing {
            name: name.into(),
            path,
            new,
        });
    }
    let reference = RgbaImage::load_png(&path)?;
    if (reference.width, reference.height) != (image.width, image.height) {
        image.save_png(&new)?;
        return Err(SnapshotError::SizeMismatch {
            name: name.into(),
            got: (image.width, image.height),
            want: (reference.width, reference.height),
            new,
        });
    }
    let (differing, diff_img) = diff_images(image, &reference, tol.channel_threshold);
    if differing > tol.max_differing_pixels {
        image.save_png(&new)?;
        diff_img.save_png(&diff)?;
        return Err(SnapshotError::Mismatch {
            name: name.into(),
            differing,
            threshold: tol.channel_threshold,
            allowed: tol.max_differing_pixels,
            new,
            diff,
        });
    }
    let _ = std::fs::remove_file(&new);
    let _ = std::fs::remove_file(&diff);
    Ok(())
}

/// Fails when `image` is blank or nearly uniform: fewer than `min_fraction` of
/// its pixels differ (by more than 16 in a channel) from the most common colour.
/// Guards against a pipeline that silently draws nothing.
pub fn check_not_blank(image: &RgbaImage, min_fraction: f64) -> Result<(), String> {
    let mut counts = std::collections::HashMap::<[u8; 4], usize>::new();
    for p in image.data.chunks_exact(4) {
        if let Ok(px) = <[u8; 4]>::try_from(p) {
            *counts.entry(px).or_default() += 1;
        }
    }
    let Some((&mode, _)) = counts.iter().max_by_key(|(_, c)| **c) else {
        return Err("image has no pixels".into());
    };
    let differing = image
        .data
        .chunks_exact(4)
        .filter(|p| p.iter().zip(mode).any(|(a, b)| a.abs_diff(b) > 16))
        .count();
    let total = (image.width as usize * image.height as usize).max(1);
    let frac = differing as f64 / total as f64;
    if frac < min_fraction {
        Err(format!(
            "image is (nearly) blank: only {:.4} % of pixels differ from the background {mode:?} (need {:.4} %)",
            frac * 100.0,
            min_fraction * 100.0
        ))
    } else {
        Ok(())
    }
}

/// A software-adapter renderer for tests.
///
/// No adapter: **panics** when the `CI` environment variable is set (CI must
/// never skip GPU tests silently); otherwise prints a loud skip message and
/// returns `None`.
pub fn test_renderer() -> Option<HeadlessRenderer> {
    match HeadlessRenderer::new(AdapterPreference::Software) {
        Ok(r) => Some(r),
        Err(e) if std::env::var_os("CI").is_some() => {
            panic!("CI is set and no adapter is available: {e}")
        }
        Err(e) => {
            // Written to the real stderr, not through `eprintln!`, which the test
            // harness captures and hides for passing tests.
            use std::io::Write as _;
            let _ = writeln!(
                std::io::stderr(),
                "\n!!!!!!!! SKIPPING GPU TEST (set CI=1 to make this a failure): {e} !!!!!!!!\n"
            );
            None
        }
    }
}
