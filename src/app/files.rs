//! Files: the shipped paper scenarios, atomic saves, the CSV and JSON exports, and
//! native file dialogs run on their own thread so the frame loop never waits.

use crate::analysis::Solution;
use crate::scenario::Scenario;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};

/// The paper's cases, embedded so the binary works from anywhere.
pub const SHIPPED: [(&str, &str); 7] = [
    (
        "table1-2dof-u.toml",
        include_str!("../../assets/scenarios/table1-2dof-u.toml"),
    ),
    (
        "table1-2dof-w.toml",
        include_str!("../../assets/scenarios/table1-2dof-w.toml"),
    ),
    (
        "table1-2dof-theta.toml",
        include_str!("../../assets/scenarios/table1-2dof-theta.toml"),
    ),
    (
        "table1-3dof-u-mw1.toml",
        include_str!("../../assets/scenarios/table1-3dof-u-mw1.toml"),
    ),
    (
        "table1-3dof-u-mw2.toml",
        include_str!("../../assets/scenarios/table1-3dof-u-mw2.toml"),
    ),
    (
        "table1-3dof-theta-mw1.toml",
        include_str!("../../assets/scenarios/table1-3dof-theta-mw1.toml"),
    ),
    (
        "table1-3dof-u-mw1-caption20.toml",
        include_str!("../../assets/scenarios/table1-3dof-u-mw1-caption20.toml"),
    ),
];

/// A shipped scenario by file name.
pub fn shipped(name: &str) -> Option<Scenario> {
    let (file, text) = SHIPPED.iter().find(|(f, _)| *f == name)?;
    Scenario::from_toml_str(text, file).ok()
}

/// The default scenario (Table 1, 2-DOF, output u).
pub fn default_scenario() -> Scenario {
    shipped(SHIPPED[0].0).expect("the shipped default scenario parses")
}

/// Writes `bytes` to a temporary file beside `path`, flushes it and renames it over
/// `path`, so a crash never leaves a half-written file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn opt(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x}"),
        _ => String::new(),
    }
}

/// The solution as CSV: one row per sample; empty cells where a value does not exist.
pub fn to_csv(sol: &Solution) -> String {
    let n = sol.order;
    let mut out =
        String::from("t,velocity,exact,frozen,fast,composite,composite_gamma1,u,w,theta,q");
    for i in 0..n {
        out.push_str(&format!(",root{i}_re,root{i}_im"));
    }
    out.push('\n');
    let r = &sol.responses;
    for j in 0..sol.len() {
        let cell = |v: &Vec<Option<f64>>| opt(v.get(j).copied().flatten());
        let plain = |v: &Vec<f64>| opt(v.get(j).copied());
        let mut row = vec![
            plain(&sol.t),
            plain(&sol.velocity),
            cell(&r.exact),
            cell(&r.frozen),
            cell(&r.fast),
            cell(&r.composite),
            cell(&r.composite_gamma1),
        ];
        for s in &sol.state {
            row.push(cell(s));
        }
        let roots = sol.roots.get(j).and_then(|r| r.as_ref());
        for i in 0..n {
            let k = roots.and_then(|r| r.get(i));
            row.push(opt(k.map(|k| k.re)));
            row.push(opt(k.map(|k| k.im)));
        }
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// What a dialog was opened for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DialogPurpose {
    Open,
    SaveAs,
    ExportJson,
    ExportCsv,
    ExportPng,
}

/// A finished dialog: the chosen path, or `None` when cancelled or unavailable.
pub struct DialogResult {
    pub purpose: DialogPurpose,
    pub path: Option<PathBuf>,
}

/// Runs native dialogs (XDG desktop portal on Linux) on a helper thread.
pub struct Dialogs {
    tx: Sender<DialogResult>,
    rx: Receiver<DialogResult>,
    open: Option<DialogPurpose>,
    wake: Arc<dyn Fn() + Send + Sync>,
}

impl Dialogs {
    pub fn new(wake: Arc<dyn Fn() + Send + Sync>) -> Self {
        let (tx, rx) = channel();
        Self {
            tx,
            rx,
            open: None,
            wake,
        }
    }

    /// Whether a dialog is showing.
    pub fn is_open(&self) -> bool {
        self.open.is_some()
    }

    /// Shows a dialog unless one is already showing.
    pub fn show(&mut self, purpose: DialogPurpose, start_dir: Option<PathBuf>, file_name: &str) {
        if self.open.is_some() {
            return;
        }
        self.open = Some(purpose);
        let tx = self.tx.clone();
        let wake = self.wake.clone();
        let file_name = file_name.to_string();
        let spawned = std::thread::Builder::new()
            .name("vtol-file-dialog".into())
            .spawn(move || {
                let mut d = rfd::FileDialog::new();
                if let Some(dir) = start_dir {
                    d = d.set_directory(dir);
                }
                let (label, ext): (&str, &[&str]) = match purpose {
                    DialogPurpose::Open | DialogPurpose::SaveAs => ("Scenario", &["toml"]),
                    DialogPurpose::ExportJson => ("JSON", &["json"]),
                    DialogPurpose::ExportCsv => ("CSV", &["csv"]),
                    DialogPurpose::ExportPng => ("PNG image", &["png"]),
                };
                d = d.add_filter(label, ext);
                let path = match purpose {
                    DialogPurpose::Open => d.pick_file(),
                    _ => d.set_file_name(file_name).save_file(),
                };
                let _ = tx.send(DialogResult { purpose, path });
                wake();
            });
        if let Err(e) = spawned {
            log::error!("cannot start the file dialog thread: {e}");
            self.open = None;
        }
    }

    /// A dialog that has closed since the last call.
    pub fn poll(&mut self) -> Option<DialogResult> {
        let r = self.rx.try_recv().ok()?;
        self.open = None;
        Some(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_scenario_parses() {
        for (name, _) in SHIPPED {
            assert!(shipped(name).is_some(), "{name}");
        }
    }

    #[test]
    fn atomic_write_replaces_the_file_and_leaves_no_temp() {
        let dir = std::env::temp_dir().join(format!("vtol-app-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("s.toml");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "two");
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().collect();
        assert_eq!(names.len(), 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn csv_has_a_row_per_sample_and_root_columns() {
        let s = default_scenario();
        let sol = crate::analysis::solve(&s).unwrap();
        let csv = to_csv(&sol);
        let lines: Vec<_> = csv.lines().collect();
        assert_eq!(lines.len(), sol.len() + 1);
        let cols = lines[0].split(',').count();
        assert_eq!(cols, 11 + 2 * sol.order);
        assert!(lines.iter().all(|l| l.split(',').count() == cols));
        assert!(!csv.contains("NaN"));
    }
}
