//! The interactive explorer: `vtol [SCENARIO.toml]`.
//!
//! - [`state`]: the document (edits, dirty mark, resets, save), the time cursor and
//!   the results on screen; no UI, tested alone.
//! - [`solver`]: the named solver thread (latest request wins, stale results dropped,
//!   panics caught and the thread restarted).
//! - [`settings`]: window size, last scenario and layout between runs.
//! - [`files`]: shipped scenarios, atomic saves, CSV, non-blocking file dialogs.
//! - [`ui`]: the egui UI over all of these (runs on a bare `egui::Context` in tests).
//! - [`views_panel`]: the views, drawn with egui's painter until the wgpu renderer lands.
//! - [`window`]: winit + wgpu + egui-wgpu, surface robustness, `--screenshot`.

pub mod files;
pub mod settings;
pub mod solver;
pub mod state;
pub mod ui;
pub mod views_panel;
pub mod window;

pub use window::{Options, WindowError};

use settings::Settings;
use state::Document;
use std::path::Path;

/// Why the explorer did not run.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// The scenario named on the command line is bad (exit 2).
    #[error("{0}")]
    BadScenario(String),
    #[error(transparent)]
    Window(#[from] WindowError),
}

/// Opens the explorer on `scenario`, or the last one used, or the default case.
pub fn run(scenario: Option<&Path>, opts: Options) -> Result<(), AppError> {
    init_logging();
    let settings_path = settings::default_path();
    let settings = settings_path
        .as_deref()
        .map(Settings::load)
        .unwrap_or_default();
    let doc = match scenario {
        Some(p) => Document::open(p).map_err(AppError::BadScenario)?,
        None => settings
            .last_scenario
            .as_deref()
            .and_then(|k| match Document::from_settings_key(k) {
                Ok(d) => Some(d),
                Err(e) => {
                    log::warn!("cannot reopen the last scenario: {e}");
                    None
                }
            })
            .unwrap_or_else(|| {
                Document::shipped(files::SHIPPED[0].0).expect("the shipped default parses")
            }),
    };
    for w in doc.scenario.warnings() {
        log::warn!("{w}");
    }
    window::run(doc, settings, settings_path, opts)?;
    Ok(())
}

/// Warnings and errors of every crate, and our own info lines, to stderr.
struct StderrLog;

impl log::Log for StderrLog {
    fn enabled(&self, m: &log::Metadata) -> bool {
        m.level() <= log::Level::Warn
            || (m.level() <= log::Level::Info && m.target().starts_with("vtol"))
    }

    fn log(&self, r: &log::Record) {
        if self.enabled(r.metadata()) {
            eprintln!("[{} {}] {}", r.level(), r.target(), r.args());
        }
    }

    fn flush(&self) {}
}

fn init_logging() {
    static LOGGER: StderrLog = StderrLog;
    if log::set_logger(&LOGGER).is_ok() {
        log::set_max_level(log::LevelFilter::Info);
    }
}
