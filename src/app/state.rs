//! The explorer's state without any window: the edited document (dirty flag, resets,
//! save), the time cursor (play, demo) and the results on screen (last good result,
//! error, timing, pin). Everything here is tested without egui.

use super::files;
use super::solver::{Outcome, SolveResult};
use crate::analysis::{Solution, TransitionPoint};
use crate::model::{Derivative, Dof, Output};
use crate::scenario::{InitialCondition, Scenario};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

/// Where the document came from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// One of [`files::SHIPPED`], by file name.
    Shipped(String),
    File(PathBuf),
}

/// The scenario being edited and the one it started from (for reset and the dirty mark).
#[derive(Clone, Debug)]
pub struct Document {
    pub scenario: Scenario,
    pub baseline: Scenario,
    pub source: Source,
}

impl Document {
    pub fn new(scenario: Scenario, source: Source) -> Self {
        Self {
            baseline: scenario.clone(),
            scenario,
            source,
        }
    }

    pub fn shipped(name: &str) -> Option<Self> {
        files::shipped(name).map(|s| Self::new(s, Source::Shipped(name.to_string())))
    }

    pub fn open(path: &Path) -> Result<Self, String> {
        Scenario::from_file(path)
            .map(|s| Self::new(s, Source::File(path.to_path_buf())))
            .map_err(|e| e.to_string())
    }

    /// Opens what [`Self::settings_key`] wrote.
    pub fn from_settings_key(key: &str) -> Result<Self, String> {
        match key.strip_prefix("shipped:") {
            Some(name) => Self::shipped(name).ok_or_else(|| format!("no shipped scenario {name}")),
            None => Self::open(Path::new(key)),
        }
    }

    pub fn settings_key(&self) -> String {
        match &self.source {
            Source::Shipped(n) => format!("shipped:{n}"),
            Source::File(p) => p.display().to_string(),
        }
    }

    pub fn dirty(&self) -> bool {
        self.scenario != self.baseline
    }

    /// The file name shown in the title and the save dialog.
    pub fn file_name(&self) -> String {
        match &self.source {
            Source::Shipped(n) => n.clone(),
            Source::File(p) => p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| p.display().to_string()),
        }
    }

    /// Window title: file, unsaved mark, program.
    pub fn title(&self) -> String {
        let mark = if self.dirty() { " ●" } else { "" };
        let origin = match &self.source {
            Source::Shipped(_) => " (shipped)".to_string(),
            Source::File(p) => match p.parent() {
                Some(d) if !d.as_os_str().is_empty() => format!(" ({})", d.display()),
                _ => String::new(),
            },
        };
        format!("{}{mark}{origin} — vtol explorer", self.file_name())
    }

    /// The file path a plain save writes to (`None` for a shipped scenario).
    pub fn save_path(&self) -> Option<&Path> {
        match &self.source {
            Source::File(p) => Some(p),
            Source::Shipped(_) => None,
        }
    }

    /// Writes the scenario (temp file + rename) and makes it the new baseline.
    pub fn save_to(&mut self, path: &Path) -> std::io::Result<()> {
        files::write_atomic(path, self.scenario.to_toml().as_bytes())?;
        self.baseline = self.scenario.clone();
        self.source = Source::File(path.to_path_buf());
        Ok(())
    }

    pub fn reset_derivative(&mut self, d: Derivative) {
        let b = self.baseline.model.derivatives.get(d).clone();
        self.scenario.model.derivatives.set(d, b);
    }

    pub fn reset_law(&mut self) {
        self.scenario.model.law = self.baseline.model.law.clone();
    }

    pub fn reset_time(&mut self) {
        self.scenario.time = self.baseline.time;
    }

    pub fn reset_initial(&mut self) {
        self.scenario.initial = self.baseline.initial.clone();
        self.fit_initial();
    }

    pub fn reset_all(&mut self) {
        self.scenario = self.baseline.clone();
    }

    pub fn set_dof(&mut self, dof: Dof) {
        self.scenario.model.dof = dof;
        self.fit_initial();
    }

    pub fn set_output(&mut self, output: Output) {
        self.scenario.output = output;
        self.fit_initial();
    }

    /// Keeps an output initial condition as long as the equation's order
    /// (y, y', …, y^(n−1)), padding with zeros or cutting.
    pub fn fit_initial(&mut self) {
        let n = self.scenario.order();
        if let InitialCondition::Output(v) = &mut self.scenario.initial {
            v.resize(n, 0.0);
        }
    }
}

/// A slow pass through a transition point.
#[derive(Clone, Debug, PartialEq)]
pub struct Demo {
    pub point: TransitionPoint,
    /// The time window played, around the point.
    pub window: (f64, f64),
}

/// The time cursor: scrubbed by hand, or played.
#[derive(Clone, Debug, PartialEq)]
pub struct Cursor {
    pub t: f64,
    pub playing: bool,
    /// Scenario seconds per wall-clock second.
    pub speed: f64,
    pub demo: Option<Demo>,
}

impl Default for Cursor {
    fn default() -> Self {
        Self {
            t: 0.0,
            playing: false,
            speed: 5.0,
            demo: None,
        }
    }
}

impl Cursor {
    /// Moves the cursor by `dt` wall-clock seconds of play, inside `[start, end]`.
    pub fn advance(&mut self, dt: f64, start: f64, end: f64) {
        self.t = self.t.clamp(start, end);
        if !self.playing {
            return;
        }
        let (speed, stop) = match &self.demo {
            Some(d) => ((d.window.1 - d.window.0) / 8.0, d.window.1.min(end)),
            None => (self.speed, end),
        };
        self.t += speed * dt;
        if self.t >= stop {
            self.t = stop;
            self.playing = false;
        }
    }

    /// Space: play or pause; playing from the end starts over.
    pub fn toggle_play(&mut self, start: f64, end: f64) {
        self.demo = None;
        if self.playing {
            self.playing = false;
        } else {
            if self.t >= end {
                self.t = start;
            }
            self.playing = true;
        }
    }

    /// Scrubbing by hand ends play and the demo.
    pub fn scrub(&mut self, t: f64) {
        self.t = t;
        self.playing = false;
        self.demo = None;
    }

    /// Jumps before the first real → complex transition point (or any) and plays
    /// slowly through it. Returns false when the solution has none.
    pub fn start_demo(&mut self, sol: &Solution) -> bool {
        let Some(tp) = sol
            .transition_points
            .iter()
            .find(|p| p.real_to_complex)
            .or_else(|| sol.transition_points.first())
        else {
            return false;
        };
        let (start, end) = match (sol.t.first(), sol.t.last()) {
            (Some(a), Some(b)) => (*a, *b),
            _ => return false,
        };
        let half = ((end - start) * 0.08).max(1e-3);
        let window = ((tp.t - half).max(start), (tp.t + half).min(end));
        self.t = window.0;
        self.playing = true;
        self.demo = Some(Demo {
            point: tp.clone(),
            window,
        });
        true
    }
}

/// The sample nearest to `t`.
pub fn index_at(t_grid: &[f64], t: f64) -> usize {
    if t_grid.is_empty() {
        return 0;
    }
    let i = t_grid.partition_point(|&x| x < t);
    if i == 0 {
        0
    } else if i >= t_grid.len() {
        t_grid.len() - 1
    } else if (t_grid[i] - t).abs() < (t - t_grid[i - 1]).abs() {
        i
    } else {
        i - 1
    }
}

/// What the views show: the last good solution, the current error, timings, the pin.
#[derive(Clone, Debug, Default)]
pub struct Results {
    pub current: Option<Arc<Solution>>,
    /// Why the latest edit has no result (bad value, analysis error, solver crash).
    pub error: Option<String>,
    pub last_elapsed: Option<Duration>,
    pub pinned: Option<Arc<Solution>>,
}

impl Results {
    pub fn apply(&mut self, r: SolveResult) {
        self.last_elapsed = Some(r.elapsed);
        match r.outcome {
            Outcome::Solved(s) => {
                self.current = Some(s);
                self.error = None;
            }
            Outcome::Failed(m) => self.error = Some(m),
            Outcome::Panicked(m) => {
                self.error = Some(format!(
                    "the solver crashed ({m}); it was restarted — the last good result stays"
                ))
            }
        }
    }

    /// P: pins the current result, or unpins.
    pub fn toggle_pin(&mut self) {
        self.pinned = match self.pinned {
            Some(_) => None,
            None => self.current.clone(),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::VelocityLaw;

    fn doc() -> Document {
        Document::shipped("table1-2dof-u.toml").unwrap()
    }

    #[test]
    fn edits_set_the_dirty_flag_and_resets_clear_it() {
        let mut d = doc();
        assert!(!d.dirty());
        assert!(!d.title().contains('●'));
        d.scenario.model.derivatives.get_mut(Derivative::Xu).num[0] = -0.5;
        assert!(d.dirty());
        assert!(d.title().contains('●'), "{}", d.title());
        d.reset_derivative(Derivative::Xu);
        assert!(!d.dirty());

        if let VelocityLaw::Hyperbolic { t_half, .. } = &mut d.scenario.model.law {
            *t_half = 20.0;
        }
        d.scenario.time.end = 30.0;
        assert!(d.dirty());
        d.reset_law();
        assert!(d.dirty());
        d.reset_time();
        assert!(!d.dirty());

        d.set_dof(Dof::Three);
        assert!(d.dirty());
        d.reset_all();
        assert!(!d.dirty());
    }

    #[test]
    fn switching_output_keeps_the_initial_condition_the_right_length() {
        let mut d = doc();
        d.set_output(Output::W);
        assert_eq!(d.scenario.initial, InitialCondition::Output(vec![0.0]));
        assert!(d.scenario.validate().is_ok());
        d.set_dof(Dof::Three);
        let InitialCondition::Output(v) = &d.scenario.initial else {
            panic!()
        };
        assert_eq!(v.len(), 4);
        assert!(d.scenario.validate().is_ok());
    }

    #[test]
    fn save_writes_toml_that_reads_back_and_clears_dirty() {
        let mut d = doc();
        d.scenario.model.derivatives.get_mut(Derivative::Mq).num[0] = -0.3;
        let dir = std::env::temp_dir().join(format!("vtol-app-save-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("edited.toml");
        d.save_to(&p).unwrap();
        assert!(!d.dirty());
        assert_eq!(d.save_path(), Some(p.as_path()));
        assert!(d.title().starts_with("edited.toml"));
        let back = Document::open(&p).unwrap();
        assert_eq!(back.scenario, d.scenario);
        assert_eq!(
            Document::from_settings_key(&d.settings_key())
                .unwrap()
                .scenario,
            d.scenario
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn open_reports_file_line_and_key() {
        let dir = std::env::temp_dir().join(format!("vtol-app-bad-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("bad.toml");
        let text = files::SHIPPED[0]
            .1
            .replace("samples = 2001", "samples = -3");
        std::fs::write(&p, text).unwrap();
        let e = Document::open(&p).unwrap_err();
        assert!(e.contains("bad.toml:") && e.contains("samples"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn cursor_plays_stops_at_the_end_and_restarts() {
        let mut c = Cursor::default();
        c.toggle_play(0.0, 10.0);
        assert!(c.playing);
        c.advance(1.0, 0.0, 10.0);
        assert_eq!(c.t, 5.0);
        c.advance(10.0, 0.0, 10.0);
        assert_eq!(c.t, 10.0);
        assert!(!c.playing);
        c.toggle_play(0.0, 10.0);
        assert_eq!(c.t, 0.0);
        c.scrub(3.0);
        assert!(!c.playing && c.t == 3.0);
    }

    #[test]
    fn demo_plays_through_a_transition_point() {
        let s = files::shipped("table1-3dof-u-mw1.toml").unwrap();
        let sol = crate::analysis::solve(&s).unwrap();
        assert!(!sol.transition_points.is_empty());
        let (t0, t1) = (sol.t[0], *sol.t.last().unwrap());
        let mut c = Cursor::default();
        assert!(c.start_demo(&sol));
        let d = c.demo.clone().unwrap();
        assert!(d.window.0 < d.point.t && d.point.t < d.window.1);
        assert_eq!(c.t, d.window.0);
        let mut passed = false;
        for _ in 0..1000 {
            c.advance(1.0 / 60.0, t0, t1);
            passed |= c.t > d.point.t;
        }
        assert!(passed && !c.playing);
        assert_eq!(c.t, d.window.1);
        // No transition point, no demo.
        assert!(!Cursor::default().start_demo(&Solution::default()));
    }

    #[test]
    fn index_at_picks_the_nearest_sample() {
        let t = [0.0, 1.0, 2.0, 3.0];
        assert_eq!(index_at(&t, -1.0), 0);
        assert_eq!(index_at(&t, 1.4), 1);
        assert_eq!(index_at(&t, 1.6), 2);
        assert_eq!(index_at(&t, 9.0), 3);
        assert_eq!(index_at(&[], 1.0), 0);
    }

    #[test]
    fn errors_keep_the_last_good_result_and_pin_toggles() {
        let mut r = Results::default();
        let good = Arc::new(Solution {
            name: "good".into(),
            ..Default::default()
        });
        r.apply(SolveResult {
            generation: 1,
            outcome: Outcome::Solved(good.clone()),
            elapsed: Duration::from_millis(4),
        });
        r.toggle_pin();
        assert!(Arc::ptr_eq(r.pinned.as_ref().unwrap(), &good));
        r.apply(SolveResult {
            generation: 2,
            outcome: Outcome::Failed("bad value".into()),
            elapsed: Duration::from_millis(1),
        });
        assert_eq!(r.error.as_deref(), Some("bad value"));
        assert!(Arc::ptr_eq(r.current.as_ref().unwrap(), &good));
        r.apply(SolveResult {
            generation: 3,
            outcome: Outcome::Panicked("boom".into()),
            elapsed: Duration::ZERO,
        });
        assert!(r.error.as_ref().unwrap().contains("restarted"));
        assert!(r.current.is_some());
        r.toggle_pin();
        assert!(r.pinned.is_none());
    }
}
