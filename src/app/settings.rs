//! What the explorer remembers between runs: window size, last scenario, view layout.
//!
//! A small JSON file, `$XDG_CONFIG_HOME/vtol-transition/settings.json` (or
//! `~/.config/…`; `VTOL_CONFIG_DIR` overrides the folder). A missing file gives the
//! defaults; an unreadable or corrupt one is ignored with a log line.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Which views are shown, and how the window is split.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Layout {
    pub show_locus: bool,
    pub show_response: bool,
    pub show_velocity: bool,
    pub show_aircraft: bool,
    pub show_locus_3d: bool,
    pub show_surface: bool,
    pub show_impulse: bool,
    /// Response traces besides the exact one.
    pub show_frozen: bool,
    pub show_fast: bool,
    pub show_composite: bool,
    pub show_composite_gamma1: bool,
    /// Width of the editor panel in points.
    pub editor_width: f32,
}

impl Default for Layout {
    fn default() -> Self {
        Self {
            show_locus: true,
            show_response: true,
            show_velocity: true,
            show_aircraft: true,
            show_locus_3d: false,
            show_surface: true,
            show_impulse: false,
            show_frozen: true,
            show_fast: false,
            show_composite: true,
            show_composite_gamma1: false,
            editor_width: 340.0,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// Inner window size in logical points.
    pub window_size: [f32; 2],
    /// The scenario file last open (a path, or `shipped:NAME`).
    pub last_scenario: Option<String>,
    pub layout: Layout,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            window_size: [1400.0, 900.0],
            last_scenario: None,
            layout: Layout::default(),
        }
    }
}

/// The settings file's path, if a config folder can be found.
pub fn default_path() -> Option<PathBuf> {
    let dir = if let Some(d) = std::env::var_os("VTOL_CONFIG_DIR") {
        PathBuf::from(d)
    } else if let Some(d) = std::env::var_os("XDG_CONFIG_HOME").filter(|d| !d.is_empty()) {
        PathBuf::from(d).join("vtol-transition")
    } else {
        PathBuf::from(std::env::var_os("HOME")?)
            .join(".config")
            .join("vtol-transition")
    };
    Some(dir.join("settings.json"))
}

impl Settings {
    /// Reads settings; the defaults when the file is missing, corrupt or unreadable.
    pub fn load(path: &Path) -> Self {
        match std::fs::read_to_string(path) {
            Ok(text) => match serde_json::from_str::<Settings>(&text) {
                Ok(s) => s.sanitised(),
                Err(e) => {
                    log::warn!("ignoring corrupt settings {}: {e}", path.display());
                    Self::default()
                }
            },
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Self::default(),
            Err(e) => {
                log::warn!("ignoring unreadable settings {}: {e}", path.display());
                Self::default()
            }
        }
    }

    /// Writes settings (atomically); failures are logged, never fatal.
    pub fn save(&self, path: &Path) {
        let result = (|| -> std::io::Result<()> {
            if let Some(dir) = path.parent() {
                std::fs::create_dir_all(dir)?;
            }
            let text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
            super::files::write_atomic(path, text.as_bytes())
        })();
        if let Err(e) = result {
            log::warn!("cannot save settings {}: {e}", path.display());
        }
    }

    /// Clamps values a hand-edited file could make absurd.
    fn sanitised(mut self) -> Self {
        let [w, h] = &mut self.window_size;
        for (v, lo, hi, d) in [
            (w, 320.0, 16384.0, 1400.0),
            (h, 240.0, 16384.0, 900.0),
            (&mut self.layout.editor_width, 200.0, 1200.0, 340.0),
        ] {
            *v = if v.is_finite() { v.clamp(lo, hi) } else { d };
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        std::env::temp_dir()
            .join(format!("vtol-app-settings-{}-{name}", std::process::id()))
            .join("settings.json")
    }

    #[test]
    fn round_trip() {
        let p = temp("rt");
        let mut s = Settings {
            window_size: [1000.0, 700.0],
            last_scenario: Some("/tmp/x.toml".into()),
            ..Default::default()
        };
        s.layout.show_locus_3d = false;
        s.layout.editor_width = 400.0;
        s.save(&p);
        assert_eq!(Settings::load(&p), s);
        std::fs::remove_dir_all(p.parent().unwrap()).unwrap();
    }

    #[test]
    fn missing_or_corrupt_gives_defaults() {
        let p = temp("corrupt");
        assert_eq!(Settings::load(&p), Settings::default());
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, "{ not json").unwrap();
        assert_eq!(Settings::load(&p), Settings::default());
        // Wrong types are corrupt too; unknown keys and missing keys are fine.
        std::fs::write(&p, r#"{"window_size": "big"}"#).unwrap();
        assert_eq!(Settings::load(&p), Settings::default());
        std::fs::write(&p, r#"{"future": 1, "window_size": [1e9, -5]}"#).unwrap();
        let s = Settings::load(&p);
        assert_eq!(s.window_size, [16384.0, 240.0]);
        std::fs::remove_dir_all(p.parent().unwrap()).unwrap();
    }
}
