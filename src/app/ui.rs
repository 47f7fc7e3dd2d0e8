//! The explorer's egui UI: editor panel, time bar, views, help, shortcuts. It runs
//! on any [`egui::Context`] (the window in [`super::window`], or a bare context in
//! tests), owns the document and talks to the solver thread.

use super::files::{self, DialogPurpose, Dialogs, SHIPPED};
use super::settings::Settings;
use super::solver::{SolverHandle, WakeFn};
use super::state::{Cursor, Document, Results, index_at};
use super::views_panel::{self, Frame, Views};
use crate::analysis::Solution;
use crate::model::{Derivative, Dof, Output, Rational, VelocityLaw};
use crate::render::{Figure, FigureView};
use crate::scenario::{InitialCondition, Scenario};
use crate::views::{self, View, ViewOptions};
use egui::{Color32, Key, KeyboardShortcut, Modifiers, RichText, Slider, SliderClamping, Ui};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, Sender};
use std::time::{Duration, Instant};

/// The shortcuts, as listed in the help panel.
pub const SHORTCUTS: [(&str, &str); 12] = [
    ("Space", "play / pause the time cursor"),
    ("← / →", "step the time cursor (1 % of the window)"),
    ("Home / End", "cursor to the start / end"),
    ("D", "transition-point demo"),
    ("P", "pin the current result (again: unpin)"),
    ("R", "reset all views (pan, zoom, orbit)"),
    (
        "I",
        "show / hide the summary (events, roots, errors: vtol summary)",
    ),
    ("Ctrl+O", "open a scenario file"),
    ("Ctrl+S", "save (a shipped case: save as)"),
    ("Ctrl+Shift+S", "save as"),
    ("Ctrl+Z", "reset every edit to the scenario as loaded"),
    ("F1", "show / hide this help"),
];

const OPEN: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::O);
const SAVE: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::S);
const SAVE_AS: KeyboardShortcut =
    KeyboardShortcut::new(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::S);
const RESET_ALL: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Z);

/// A message for the top bar, and whether it reports an error.
type Note = (String, bool);

/// The whole explorer.
pub struct Explorer {
    pub doc: Document,
    pub cursor: Cursor,
    pub results: Results,
    pub solver: SolverHandle,
    pub settings: Settings,
    pub views: Views,
    /// Pan/zoom/orbit of the wgpu-rendered views.
    pub figures: FigureViews,
    pub help_open: bool,
    /// The summary window (`vtol summary`'s text of the current result).
    pub summary_open: bool,
    /// That text, with the result it was made from.
    summary: Option<(Arc<Solution>, String)>,
    /// The extended-space and impulse figures of the result on screen
    /// ([`Still`]).
    still: Option<Still>,
    /// The branch the extended-space surface shows; `None`: the mode that carries
    /// most of the response ([`views::dominant_mode`]).
    pub surface_mode: Option<usize>,
    dialogs: Dialogs,
    /// The scenario last handed to the solver (edits are detected against it).
    sent: Option<Scenario>,
    /// Why the edited scenario was not sent (it fails `Scenario::validate`).
    invalid: Option<String>,
    /// A transient note (saved, exported, could not open …) and when it was set.
    note: Option<(String, bool, Instant)>,
    /// A document waiting for "discard unsaved changes?".
    pending: Option<Document>,
    path_text: String,
    /// The PNG exports' outcomes, from their threads.
    png_done: (Sender<Note>, Receiver<Note>),
    wake: Arc<WakeFn>,
}

impl Explorer {
    pub fn new(doc: Document, settings: Settings, wake: Arc<WakeFn>) -> Self {
        let mut e = Self {
            cursor: Cursor {
                t: doc.scenario.time.start,
                ..Default::default()
            },
            doc,
            results: Results::default(),
            solver: SolverHandle::spawn(wake.clone()),
            png_done: mpsc::channel(),
            wake: wake.clone(),
            settings,
            views: Views::default(),
            figures: FigureViews::default(),
            help_open: false,
            summary_open: false,
            summary: None,
            still: None,
            surface_mode: None,
            dialogs: Dialogs::new(wake),
            sent: None,
            invalid: None,
            note: None,
            pending: None,
            path_text: String::new(),
        };
        e.settings.last_scenario = Some(e.doc.settings_key());
        e.sync_solver();
        e
    }

    pub fn title(&self) -> String {
        self.doc.title()
    }

    /// Whether frames must keep coming (play, a demo, a solve in flight).
    pub fn animating(&self) -> bool {
        self.cursor.playing
    }

    /// Sends the edited scenario to the solver if it changed and is valid.
    fn sync_solver(&mut self) {
        if self.sent.as_ref() == Some(&self.doc.scenario) {
            return;
        }
        self.sent = Some(self.doc.scenario.clone());
        match self.doc.scenario.validate() {
            Ok(()) => {
                self.invalid = None;
                self.solver.submit(self.doc.scenario.clone());
            }
            Err(e) => self.invalid = Some(format!("{}: {}", e.key, e.message)),
        }
    }

    /// Takes in finished solves and dialogs.
    pub fn poll(&mut self) {
        if let Some(r) = self.solver.poll() {
            self.results.apply(r);
        }
        while let Some(d) = self.dialogs.poll() {
            if let Some(path) = d.path {
                self.on_path_chosen(d.purpose, path);
            }
        }
        while let Ok((text, error)) = self.png_done.1.try_recv() {
            self.set_note(text, error);
        }
    }

    fn set_note(&mut self, text: impl Into<String>, error: bool) {
        let text = text.into();
        if error {
            log::warn!("{text}");
        }
        self.note = Some((text, error, Instant::now()));
    }

    fn replace_document(&mut self, doc: Document) {
        if self.doc.dirty() {
            self.pending = Some(doc);
        } else {
            self.install_document(doc);
        }
    }

    fn install_document(&mut self, doc: Document) {
        self.doc = doc;
        self.cursor = Cursor {
            t: self.doc.scenario.time.start,
            speed: self.cursor.speed,
            ..Default::default()
        };
        self.views.reset();
        self.surface_mode = None;
        self.settings.last_scenario = Some(self.doc.settings_key());
        self.sync_solver();
    }

    fn start_dir(&self) -> Option<PathBuf> {
        self.doc
            .save_path()
            .and_then(|p| p.parent())
            .filter(|d| !d.as_os_str().is_empty())
            .map(|d| d.to_path_buf())
            .or_else(|| std::env::current_dir().ok())
    }

    pub fn open_dialog(&mut self) {
        let dir = self.start_dir();
        self.dialogs.show(DialogPurpose::Open, dir, "");
    }

    pub fn save(&mut self) {
        match self.doc.save_path().map(|p| p.to_path_buf()) {
            Some(p) => self.save_to(p),
            None => self.save_as_dialog(),
        }
    }

    pub fn save_as_dialog(&mut self) {
        let dir = self.start_dir();
        let name = self.doc.file_name();
        self.dialogs.show(DialogPurpose::SaveAs, dir, &name);
    }

    fn save_to(&mut self, p: PathBuf) {
        match self.doc.save_to(&p) {
            Ok(()) => {
                self.settings.last_scenario = Some(self.doc.settings_key());
                self.set_note(format!("saved {}", p.display()), false);
            }
            Err(e) => self.set_note(format!("cannot save {}: {e}", p.display()), true),
        }
    }

    fn export_dialog(&mut self, purpose: DialogPurpose) {
        let stem = self.doc.file_name().trim_end_matches(".toml").to_string();
        let ext = match purpose {
            DialogPurpose::ExportCsv => "csv",
            DialogPurpose::ExportPng => "png",
            _ => "json",
        };
        let dir = self.start_dir();
        self.dialogs.show(purpose, dir, &format!("{stem}.{ext}"));
    }

    fn on_path_chosen(&mut self, purpose: DialogPurpose, path: PathBuf) {
        match purpose {
            DialogPurpose::Open => match Document::open(&path) {
                Ok(d) => self.replace_document(d),
                Err(e) => self.set_note(e, true),
            },
            DialogPurpose::SaveAs => self.save_to(path),
            DialogPurpose::ExportJson | DialogPurpose::ExportCsv => self.export_to(purpose, &path),
            DialogPurpose::ExportPng => self.export_png(&path),
        }
    }

    /// The figure of one view of `sol` with the explorer's cursor, the pinned result
    /// overlaid dimmed.
    fn figure_of(&self, sol: &Solution, pinned: Option<&Solution>, view: View) -> Figure {
        let opts = ViewOptions {
            cursor_t: Some(self.cursor.t),
            impulse_grid: 100,
            surface_mode: self.surface_mode,
            ..Default::default()
        };
        // Compact forms for the window's panels: no figure title (the window title
        // names the scenario), output and error strips only (V(t) has its own panel),
        // the mode surface without the literal Fig. 1 beside it.
        let mut fig = match view {
            View::Response => Figure {
                panels: views::response_panels(sol, &opts, [0.0, 0.0, 1.0, 1.0], false),
                title: None,
            },
            View::Surface => Figure {
                panels: vec![crate::render::Panel {
                    rect: [0.0, 0.0, 1.0, 1.0],
                    content: crate::render::PanelContent::Surface3D(Box::new(views::mode_surface(
                        sol, &opts,
                    ))),
                }],
                title: None,
            },
            View::All => views::figure(sol, view, &opts),
            _ => Figure {
                title: None,
                ..views::figure(sol, view, &opts)
            },
        };
        if let Some(p) = pinned {
            views::overlay_pinned(&mut fig, p, view);
        }
        fig
    }

    /// [`Self::still`] built for `sol` and the surface's current mode where it holds
    /// another result's or mode's figures.
    fn refresh_still(&mut self, sol: &Arc<Solution>) {
        let fresh = matches!(&self.still,
            Some(s) if Arc::ptr_eq(&s.of, sol) && s.mode == self.surface_mode);
        if !fresh {
            self.still = Some(Still {
                of: sol.clone(),
                mode: self.surface_mode,
                surface: self.figure_of(sol, None, View::Surface),
                impulse: self.figure_of(sol, None, View::Impulse),
            });
        }
    }

    /// Renders the four views (`vtol render --view all`) of the current result to a
    /// PNG on a thread of its own, with its own headless device.
    fn export_png(&mut self, path: &std::path::Path) {
        let Some(sol) = self.results.current.clone() else {
            self.set_note("nothing to export yet", true);
            return;
        };
        let fig = self.figure_of(&sol, None, View::All);
        let path = path.to_path_buf();
        let (done, wake) = (self.png_done.0.clone(), self.wake.clone());
        let spawned = std::thread::Builder::new()
            .name("vtol-png-export".into())
            .spawn(move || {
                let opts = crate::render::ImageOptions {
                    sample_count: 4,
                    ..Default::default()
                };
                let outcome = match crate::render::render_to_png(&fig, &opts, &path) {
                    Ok(()) => (format!("wrote {}", path.display()), false),
                    Err(e) => (
                        format!("PNG export to {} failed: {e}", path.display()),
                        true,
                    ),
                };
                log::info!("{}", outcome.0);
                // (the explorer may have closed meanwhile: nobody to tell)
                let _ = done.send(outcome);
                wake();
            });
        match spawned {
            Ok(_) => self.set_note("exporting PNG in the background…", false),
            Err(e) => self.set_note(format!("cannot start the PNG export: {e}"), true),
        }
    }

    /// Writes the current solution as JSON (export.md) or CSV.
    pub fn export_to(&mut self, purpose: DialogPurpose, path: &std::path::Path) {
        let Some(sol) = self.results.current.clone() else {
            self.set_note("nothing to export yet", true);
            return;
        };
        let text = match purpose {
            DialogPurpose::ExportCsv => files::to_csv(&sol),
            _ => match serde_json::to_string_pretty(&crate::export::to_json(&sol)) {
                Ok(t) => t,
                Err(e) => {
                    self.set_note(format!("cannot serialise: {e}"), true);
                    return;
                }
            },
        };
        match files::write_atomic(path, text.as_bytes()) {
            Ok(()) => self.set_note(format!("exported {}", path.display()), false),
            Err(e) => self.set_note(format!("cannot write {}: {e}", path.display()), true),
        }
    }

    pub fn start_demo(&mut self) {
        match self.results.current.clone() {
            Some(sol) if self.cursor.start_demo(&sol) => {}
            _ => self.set_note("this result has no transition point", true),
        }
    }

    fn time_range(&self) -> (f64, f64) {
        match &self.results.current {
            Some(s) if !s.t.is_empty() => (s.t[0], s.t[s.t.len() - 1]),
            _ => (self.doc.scenario.time.start, self.doc.scenario.time.end),
        }
    }

    fn shortcuts(&mut self, ui: &mut Ui) {
        let ctx = ui.ctx().clone();
        // A discarded pass is run again with the same input: act on keys once.
        if ctx.current_pass_index() > 0 {
            return;
        }
        let (open, save_as, save, reset_all) = ctx.input_mut(|i| {
            (
                i.consume_shortcut(&OPEN),
                i.consume_shortcut(&SAVE_AS),
                i.consume_shortcut(&SAVE),
                i.consume_shortcut(&RESET_ALL),
            )
        });
        if open {
            self.open_dialog();
        }
        if save_as {
            self.save_as_dialog();
        } else if save {
            self.save();
        }
        if reset_all {
            self.doc.reset_all();
        }
        if ctx.text_edit_focused() {
            return;
        }
        let (start, end) = self.time_range();
        let step = (end - start) * 0.01;
        let keys = ctx.input_mut(|i| {
            [
                Key::Space,
                Key::ArrowLeft,
                Key::ArrowRight,
                Key::Home,
                Key::End,
                Key::D,
                Key::P,
                Key::R,
                Key::F1,
                Key::I,
            ]
            .map(|k| i.consume_key(Modifiers::NONE, k))
        });
        let [
            space,
            left,
            right,
            home,
            end_k,
            demo,
            pin,
            reset,
            help,
            info,
        ] = keys;
        if space {
            self.cursor.toggle_play(start, end);
        }
        if left {
            self.cursor.scrub((self.cursor.t - step).max(start));
        }
        if right {
            self.cursor.scrub((self.cursor.t + step).min(end));
        }
        if home {
            self.cursor.scrub(start);
        }
        if end_k {
            self.cursor.scrub(end);
        }
        if demo {
            self.start_demo();
        }
        if pin {
            self.results.toggle_pin();
        }
        if reset {
            self.views.reset();
        }
        if help {
            self.help_open = !self.help_open;
        }
        if info {
            self.summary_open = !self.summary_open;
        }
    }

    /// One frame of UI.
    pub fn ui(&mut self, ui: &mut Ui) {
        self.poll();
        self.shortcuts(ui);
        let dt = ui.input(|i| i.stable_dt).min(0.1) as f64;
        let (start, end) = self.time_range();
        self.cursor.advance(dt, start, end);

        egui::Panel::top("menu").show(ui, |ui| self.top_bar(ui));
        egui::Panel::bottom("time").show(ui, |ui| self.time_bar(ui));
        let panel = egui::Panel::left("editor")
            .resizable(true)
            .default_size(self.settings.layout.editor_width)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.editor(ui));
            });
        self.settings.layout.editor_width = panel.response.rect.width();
        egui::CentralPanel::default().show(ui, |ui| self.views_ui(ui));
        self.help_window(ui);
        self.summary_window(ui);
        self.discard_window(ui);

        self.sync_solver();
        if self.cursor.playing {
            ui.ctx().request_repaint();
        }
    }

    fn top_bar(&mut self, ui: &mut Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open…  (Ctrl+O)").clicked() {
                    self.open_dialog();
                    ui.close();
                }
                if ui.button("Save  (Ctrl+S)").clicked() {
                    self.save();
                    ui.close();
                }
                if ui.button("Save as…  (Ctrl+Shift+S)").clicked() {
                    self.save_as_dialog();
                    ui.close();
                }
                ui.separator();
                let has = self.results.current.is_some();
                if ui
                    .add_enabled(has, egui::Button::new("Export JSON…"))
                    .clicked()
                {
                    self.export_dialog(DialogPurpose::ExportJson);
                    ui.close();
                }
                if ui
                    .add_enabled(has, egui::Button::new("Export CSV…"))
                    .clicked()
                {
                    self.export_dialog(DialogPurpose::ExportCsv);
                    ui.close();
                }
                if ui
                    .add_enabled(has, egui::Button::new("Export PNG…"))
                    .on_hover_text("the four views of the current result (vtol render --view all)")
                    .clicked()
                {
                    self.export_dialog(DialogPurpose::ExportPng);
                    ui.close();
                }
            });
            ui.menu_button("View", |ui| {
                let l = &mut self.settings.layout;
                ui.checkbox(&mut l.show_locus, "Root locus");
                ui.checkbox(&mut l.show_response, "Response");
                ui.checkbox(&mut l.show_velocity, "Velocity V(t)");
                ui.checkbox(&mut l.show_surface, "Extended space (Fig. 1)");
                ui.checkbox(&mut l.show_impulse, "Variable impulse response (Fig. 11)");
                ui.checkbox(&mut l.show_locus_3d, "Locus in (σ, ω, t)");
                ui.checkbox(&mut l.show_aircraft, "Aircraft");
                ui.separator();
                ui.label("Response traces");
                ui.checkbox(&mut l.show_frozen, "frozen");
                ui.checkbox(&mut l.show_fast, "fast");
                ui.checkbox(&mut l.show_composite, "composite");
                ui.checkbox(&mut l.show_composite_gamma1, "composite, γ = 1");
                ui.separator();
                if ui.button("Reset views  (R)").clicked() {
                    self.views.reset();
                }
            });
            if ui
                .button("Summary (I)")
                .on_hover_text("events, roots at both ends, each approximation's error, warnings")
                .clicked()
            {
                self.summary_open = !self.summary_open;
            }
            if ui.button("Help (F1)").clicked() {
                self.help_open = !self.help_open;
            }
            ui.separator();
            if self.solver.busy() {
                ui.add(egui::Spinner::new());
                ui.label("computing…");
            } else if let Some(d) = self.results.last_elapsed {
                ui.label(format!("solved in {:.1} ms", d.as_secs_f64() * 1e3));
            }
            if self.dialogs.is_open() {
                ui.label("(file dialog open)");
            }
            if let Some((text, error, at)) = &self.note
                && at.elapsed() < Duration::from_secs(6)
            {
                let c = if *error {
                    Color32::from_rgb(255, 120, 80)
                } else {
                    Color32::LIGHT_GREEN
                };
                ui.colored_label(c, text);
            }
        });
        if let Some(e) = self.invalid.as_ref().or(self.results.error.as_ref()) {
            ui.colored_label(
                Color32::from_rgb(255, 110, 90),
                format!("⚠ {e} — showing the last good result"),
            );
        }
        let mut warnings = self.doc.scenario.warnings();
        if let Some(s) = &self.results.current {
            warnings.extend(s.warnings.iter().cloned());
        }
        for w in warnings {
            ui.colored_label(Color32::from_rgb(230, 200, 80), format!("note: {w}"));
        }
    }

    fn time_bar(&mut self, ui: &mut Ui) {
        let (start, end) = self.time_range();
        ui.horizontal(|ui| {
            let label = if self.cursor.playing { "Pause" } else { "Play" };
            if ui.button(label).on_hover_text("Space").clicked() {
                self.cursor.toggle_play(start, end);
            }
            let mut t = self.cursor.t;
            let w = (ui.available_width() - 520.0).max(120.0);
            ui.spacing_mut().slider_width = w;
            let r = ui.add(
                Slider::new(&mut t, start..=end)
                    .text("t (s)")
                    .max_decimals(3),
            );
            // The slider may round the value it shows (a "change" while playing):
            // only a real move of the handle scrubs.
            if r.changed() && (r.dragged() || (t - self.cursor.t).abs() > (end - start) * 1e-4) {
                self.cursor.scrub(t);
            }
            ui.add(
                egui::DragValue::new(&mut self.cursor.speed)
                    .range(0.1..=100.0)
                    .speed(0.1)
                    .suffix(" s/s"),
            )
            .on_hover_text("play speed: scenario seconds per second");
            if ui
                .button("Transition-point demo")
                .on_hover_text("D: jump before a transition point and play slowly through it")
                .clicked()
            {
                self.start_demo();
            }
            let pin = if self.results.pinned.is_some() {
                "Unpin"
            } else {
                "Pin"
            };
            if ui
                .button(pin)
                .on_hover_text("P: overlay this result, dimmed")
                .clicked()
            {
                self.results.toggle_pin();
            }
        });
        // V(t) and the frozen roots at the cursor.
        if let Some(sol) = &self.results.current {
            let j = index_at(&sol.t, self.cursor.t);
            let v = sol.velocity.get(j).copied().unwrap_or(f64::NAN);
            let roots = match sol.roots.get(j) {
                Some(Some(r)) => r
                    .iter()
                    .map(|k| format!("{:.4}{:+.4}i", k.re, k.im))
                    .collect::<Vec<_>>()
                    .join(",  "),
                _ => "— (singular)".into(),
            };
            ui.label(
                RichText::new(format!(
                    "t = {:.3} s   V(t) = {v:.2} ft/s   frozen roots: {roots}",
                    self.cursor.t
                ))
                .monospace(),
            );
            if let Some(d) = &self.cursor.demo {
                ui.label(format!(
                    "demo: roots meet at t = {:.3} s (k = {:.4}) and split into a {} — the composite blows up there",
                    d.point.t,
                    d.point.root.re,
                    if d.point.real_to_complex { "complex pair" } else { "real pair" }
                ));
            }
        }
    }

    fn editor(&mut self, ui: &mut Ui) {
        ui.heading("Scenario");
        let current = match &self.doc.source {
            super::state::Source::Shipped(n) => n.clone(),
            super::state::Source::File(_) => "(file)".into(),
        };
        let mut chosen = None;
        egui::ComboBox::from_id_salt("shipped")
            .selected_text(current)
            .width(260.0)
            .show_ui(ui, |ui| {
                for (name, _) in SHIPPED {
                    if ui.selectable_label(false, name).clicked() {
                        chosen = Some(name);
                    }
                }
            });
        if let Some(d) = chosen.and_then(Document::shipped) {
            self.replace_document(d);
        }
        ui.horizontal(|ui| {
            if ui.button("Open…").on_hover_text("Ctrl+O").clicked() {
                self.open_dialog();
            }
            if ui.button("Save").on_hover_text("Ctrl+S").clicked() {
                self.save();
            }
            if ui
                .button("Save as…")
                .on_hover_text("Ctrl+Shift+S")
                .clicked()
            {
                self.save_as_dialog();
            }
            if ui
                .add_enabled(self.doc.dirty(), egui::Button::new("Reset all"))
                .on_hover_text("Ctrl+Z: back to the scenario as loaded")
                .clicked()
            {
                self.doc.reset_all();
            }
        });
        ui.horizontal(|ui| {
            ui.add(
                egui::TextEdit::singleline(&mut self.path_text)
                    .hint_text("path/to/scenario.toml")
                    .desired_width(170.0),
            );
            let p = PathBuf::from(self.path_text.trim());
            let ok = !self.path_text.trim().is_empty();
            if ui.add_enabled(ok, egui::Button::new("Open path")).clicked() {
                match Document::open(&p) {
                    Ok(d) => self.replace_document(d),
                    Err(e) => self.set_note(e, true),
                }
            }
            if ui.add_enabled(ok, egui::Button::new("Save to")).clicked() {
                self.save_to(p);
            }
        })
        .response
        .on_hover_text("without a desktop file-dialog portal, type a path here");
        ui.horizontal(|ui| {
            ui.label("name");
            ui.text_edit_singleline(&mut self.doc.scenario.name);
        });
        ui.separator();
        self.model_editor(ui);
        ui.separator();
        self.law_editor(ui);
        ui.separator();
        self.time_editor(ui);
        ui.separator();
        self.initial_editor(ui);
        ui.separator();
        self.derivatives_editor(ui);
    }

    fn model_editor(&mut self, ui: &mut Ui) {
        ui.heading("Model");
        let mut dof = self.doc.scenario.model.dof;
        let mut output = self.doc.scenario.output;
        ui.horizontal(|ui| {
            ui.label("degrees of freedom");
            ui.radio_value(&mut dof, Dof::Two, "2 (Eq. 4.15)");
            ui.radio_value(&mut dof, Dof::Three, "3 (Eq. 3.2)");
        });
        ui.horizontal(|ui| {
            ui.label("output");
            ui.radio_value(&mut output, Output::U, "u");
            ui.radio_value(&mut output, Output::W, "w");
            ui.radio_value(&mut output, Output::Theta, "θ");
        });
        if dof != self.doc.scenario.model.dof {
            self.doc.set_dof(dof);
        }
        if output != self.doc.scenario.output {
            self.doc.set_output(output);
        }
        ui.horizontal(|ui| {
            ui.label("g");
            ui.add(
                egui::DragValue::new(&mut self.doc.scenario.model.g)
                    .speed(0.1)
                    .suffix(" ft/s²"),
            );
            if ui.small_button("reset").on_hover_text("reset g").clicked() {
                self.doc.scenario.model.g = self.doc.baseline.model.g;
            }
            ui.label(format!("order n = {}", self.doc.scenario.order()));
        });
    }

    fn law_editor(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            ui.heading("Velocity schedule");
            if ui
                .small_button("reset")
                .on_hover_text("reset the schedule")
                .clicked()
            {
                self.doc.reset_law();
            }
        });
        let law = &mut self.doc.scenario.model.law;
        let base = self.doc.baseline.model.law.clone();
        let v0 = match law {
            VelocityLaw::Hyperbolic { v0, .. }
            | VelocityLaw::Linear { v0, .. }
            | VelocityLaw::Tanh { v0, .. } => *v0,
        };
        let v1 = match law {
            VelocityLaw::Hyperbolic { v1, .. } | VelocityLaw::Tanh { v1, .. } => *v1,
            VelocityLaw::Linear { .. } => 150.0,
        };
        let mut name = law.name();
        egui::ComboBox::from_id_salt("law")
            .selected_text(name)
            .show_ui(ui, |ui| {
                ui.selectable_value(
                    &mut name,
                    "hyperbolic",
                    "hyperbolic: v0 + (v1 − v0) t/(t½ + t)",
                );
                ui.selectable_value(&mut name, "linear", "linear: v0 + a t");
                ui.selectable_value(&mut name, "tanh", "tanh: v0 + (v1 − v0) tanh(t/τ)");
            });
        if name != law.name() {
            *law = match name {
                "linear" => VelocityLaw::Linear { v0, accel: 2.5 },
                "tanh" => VelocityLaw::Tanh {
                    v0,
                    v1,
                    t_scale: 15.0,
                },
                _ => VelocityLaw::Hyperbolic {
                    v0,
                    v1,
                    t_half: 10.0,
                },
            };
        }
        let b = |f: fn(&VelocityLaw) -> Option<f64>, fallback: f64| f(&base).unwrap_or(fallback);
        match law {
            VelocityLaw::Hyperbolic { v0, v1, t_half } => {
                param(ui, "v0", v0, "ft/s", 0.0..=300.0, b(law_v0, 0.0));
                param(ui, "v1", v1, "ft/s", 0.0..=400.0, b(law_v1, 150.0));
                param(
                    ui,
                    "t½",
                    t_half,
                    "s",
                    0.1..=60.0,
                    b(
                        |l| match l {
                            VelocityLaw::Hyperbolic { t_half, .. } => Some(*t_half),
                            _ => None,
                        },
                        10.0,
                    ),
                );
            }
            VelocityLaw::Linear { v0, accel } => {
                param(ui, "v0", v0, "ft/s", 0.0..=300.0, b(law_v0, 0.0));
                param(
                    ui,
                    "a",
                    accel,
                    "ft/s²",
                    -10.0..=20.0,
                    b(
                        |l| match l {
                            VelocityLaw::Linear { accel, .. } => Some(*accel),
                            _ => None,
                        },
                        2.5,
                    ),
                );
            }
            VelocityLaw::Tanh { v0, v1, t_scale } => {
                param(ui, "v0", v0, "ft/s", 0.0..=300.0, b(law_v0, 0.0));
                param(ui, "v1", v1, "ft/s", 0.0..=400.0, b(law_v1, 150.0));
                param(
                    ui,
                    "τ",
                    t_scale,
                    "s",
                    0.1..=60.0,
                    b(
                        |l| match l {
                            VelocityLaw::Tanh { t_scale, .. } => Some(*t_scale),
                            _ => None,
                        },
                        15.0,
                    ),
                );
            }
        }
    }

    fn time_editor(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            ui.heading("Time window");
            if ui
                .small_button("reset")
                .on_hover_text("reset the time window")
                .clicked()
            {
                self.doc.reset_time();
            }
        });
        let tg = &mut self.doc.scenario.time;
        ui.horizontal(|ui| {
            ui.label("start");
            ui.add(egui::DragValue::new(&mut tg.start).speed(0.1).suffix(" s"));
            ui.label("end");
            ui.add(egui::DragValue::new(&mut tg.end).speed(0.1).suffix(" s"));
        });
        ui.horizontal(|ui| {
            ui.label("samples");
            ui.add(
                egui::DragValue::new(&mut tg.samples)
                    .range(2..=200_000)
                    .speed(10),
            );
        });
    }

    fn initial_editor(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            ui.heading("Initial condition");
            if ui
                .small_button("reset")
                .on_hover_text("reset the initial condition")
                .clicked()
            {
                self.doc.reset_initial();
            }
        });
        let n = self.doc.scenario.order();
        let out = self.doc.scenario.output.name();
        let mut is_state = matches!(self.doc.scenario.initial, InitialCondition::State(_));
        ui.horizontal(|ui| {
            ui.radio_value(
                &mut is_state,
                false,
                format!("output {out}, its derivatives"),
            );
            ui.radio_value(&mut is_state, true, "state u, w, θ, q");
        });
        match (&self.doc.scenario.initial, is_state) {
            (InitialCondition::Output(_), true) => {
                self.doc.scenario.initial = InitialCondition::State([0.0, 0.0, 0.0, 0.0]);
            }
            (InitialCondition::State(_), false) => {
                let mut v = vec![0.0; n];
                if let Some(last) = v.last_mut() {
                    *last = 1.0;
                }
                self.doc.scenario.initial = InitialCondition::Output(v);
            }
            _ => {}
        }
        ui.horizontal_wrapped(|ui| match &mut self.doc.scenario.initial {
            InitialCondition::Output(v) => {
                for (i, x) in v.iter_mut().enumerate() {
                    ui.label(format!("{out}{}", "'".repeat(i)));
                    ui.add(egui::DragValue::new(x).speed(0.01));
                }
            }
            InitialCondition::State(s) => {
                for (name, x) in ["u", "w", "θ", "q"].iter().zip(s.iter_mut()) {
                    ui.label(*name);
                    ui.add(egui::DragValue::new(x).speed(0.01));
                }
            }
        });
    }

    fn derivatives_editor(&mut self, ui: &mut Ui) {
        ui.heading("Stability derivatives");
        ui.label(RichText::new("each is (Σ num[i] V^i) / (Σ den[i] V^i), V in ft/s").weak());
        let v_now = self.results.current.as_ref().map(|s| {
            s.velocity
                .get(index_at(&s.t, self.cursor.t))
                .copied()
                .unwrap_or(0.0)
        });
        let two = self.doc.scenario.model.dof == Dof::Two;
        for d in Derivative::ALL {
            let unused = two && !d.used_in_two_dof();
            let value = self.doc.scenario.model.derivatives.get(d).clone();
            let mut title = format!("{}  [{}]", d.key(), d.unit());
            if let Some(v) = v_now {
                title.push_str(&format!("   = {:.5} at V(t)", value.eval_f64(v)));
            }
            if unused {
                title.push_str("   (unused with 2 DOF)");
            }
            let changed = value != *self.doc.baseline.model.derivatives.get(d);
            let title = if changed {
                RichText::new(title).strong()
            } else {
                RichText::new(title)
            };
            egui::CollapsingHeader::new(title)
                .id_salt(d.key())
                .default_open(!value.is_zero() && !unused)
                .show(ui, |ui| {
                    let base = self.doc.baseline.model.derivatives.get(d).clone();
                    let r = self.doc.scenario.model.derivatives.get_mut(d);
                    rational_editor(ui, d, r, &base);
                    if ui
                        .add_enabled(changed, egui::Button::new("reset"))
                        .clicked()
                    {
                        self.doc.reset_derivative(d);
                    }
                });
        }
    }

    fn views_ui(&mut self, ui: &mut Ui) {
        let Some(sol) = self.results.current.clone() else {
            ui.centered_and_justified(|ui| {
                if self.solver.busy() {
                    ui.spinner();
                } else {
                    ui.label("no result yet");
                }
            });
            return;
        };
        let pinned = self.results.pinned.clone();
        if self.settings.layout.show_surface || self.settings.layout.show_impulse {
            self.refresh_still(&sol);
        }
        let idx = index_at(&sol.t, self.cursor.t);
        let mut layout = self.settings.layout.clone();
        if self.cursor.demo.is_some() {
            layout.show_composite = true;
        }
        let frame = Frame {
            sol: &sol,
            pinned: pinned.as_deref(),
            t: self.cursor.t,
            idx,
            demo: self.cursor.demo.as_ref(),
            layout: &layout,
        };
        #[derive(Clone, Copy)]
        enum V {
            Locus,
            Response,
            Surface,
            Impulse,
            Velocity,
            Locus3d,
            Aircraft,
        }
        let l = &self.settings.layout;
        let shown: Vec<(V, &str)> = [
            (
                l.show_locus,
                V::Locus,
                "Root locus k(t) — hover for t, σ, ω, ζ, |k|",
            ),
            (
                l.show_response,
                V::Response,
                "Response — exact and approximations",
            ),
            (l.show_surface, V::Surface, "Extended space (Fig. 1)"),
            (
                l.show_impulse,
                V::Impulse,
                "Variable impulse response (Fig. 11)",
            ),
            (l.show_locus_3d, V::Locus3d, "Locus in (σ, ω, t)"),
            (l.show_aircraft, V::Aircraft, "Aircraft (side view)"),
            (l.show_velocity, V::Velocity, "Velocity schedule V(t)"),
        ]
        .into_iter()
        .filter(|(on, _, _)| *on)
        .map(|(_, v, t)| (v, t))
        .collect();
        if shown.is_empty() {
            ui.label("all views hidden (View menu)");
            return;
        }
        let full = ui.available_rect_before_wrap();
        let strip_last = matches!(shown.last(), Some((V::Velocity, _)));
        let cells = view_cells(full, shown.len(), strip_last);
        for (n, ((v, title), rect)) in shown.into_iter().zip(cells).enumerate() {
            let rect = rect.shrink(3.0);
            let mut child =
                ui.new_child(egui::UiBuilder::new().max_rect(rect).id_salt(("view", n)));
            child.label(RichText::new(title).small().strong());
            match v {
                V::Locus => {
                    let fig = self.figure_of(&sol, pinned.as_deref(), View::Locus);
                    figure_widget(&mut child, &fig, &mut self.figures.locus, &sol, true);
                }
                V::Response => {
                    let fig = self.figure_of(&sol, pinned.as_deref(), View::Response);
                    figure_widget(&mut child, &fig, &mut self.figures.response, &sol, false);
                }
                V::Surface => {
                    let before = self.surface_mode;
                    surface_mode_picker(&mut child, &sol, &mut self.surface_mode);
                    if self.surface_mode != before {
                        // the figures were built before the menu: the next frame's
                        // show the mode picked
                        child.ctx().request_repaint();
                    }
                    if let Some(still) = &self.still {
                        let view = &mut self.figures.surface;
                        figure_widget(&mut child, &still.surface, view, &sol, false);
                    }
                }
                V::Impulse => {
                    if let Some(still) = &self.still {
                        let view = &mut self.figures.impulse;
                        figure_widget(&mut child, &still.impulse, view, &sol, false);
                    }
                }
                V::Velocity => {
                    views_panel::velocity_view(&mut child, &mut self.views.velocity, &frame)
                }
                V::Locus3d => views_panel::locus_3d_view(&mut child, &mut self.views.orbit, &frame),
                V::Aircraft => views_panel::aircraft_view(&mut child, &frame),
            }
        }
        ui.allocate_rect(full, egui::Sense::hover());
    }

    fn help_window(&mut self, ui: &mut Ui) {
        let mut open = self.help_open;
        egui::Window::new("Help").open(&mut open).resizable(false).show(ui.ctx(), |ui| {
            egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
                for (k, what) in SHORTCUTS {
                    ui.label(RichText::new(k).monospace().strong());
                    ui.label(what);
                    ui.end_row();
                }
            });
            ui.separator();
            ui.label("Views: drag to pan, scroll or pinch to zoom, double-click to reset (the error strip pans and zooms in time with the response above it); drag the 3-D locus to orbit. Hover a branch or trace for its values; a legend that lies over the data in a small panel fades while the pointer is on it.");
            ui.label("Past a singular point the γ = 1 sum is continued along t + i0 (export.md's convention), which turns all its terms the same way: its real part, the value drawn, is then ≈ 0 (the legend says \"≈ 0 past t_s\").");
            ui.label("Edits recompute on a background thread; a bad value shows a message and the last good result stays.");
        });
        self.help_open = open;
    }

    /// The text of `vtol summary` for the current result, in a window; built once
    /// per result (kept with the result it was made from).
    fn summary_window(&mut self, ui: &mut Ui) {
        if !self.summary_open {
            return;
        }
        let Some(sol) = self.results.current.clone() else {
            return;
        };
        let stale = !matches!(&self.summary, Some((made_from, _)) if Arc::ptr_eq(made_from, &sol));
        if stale {
            let text = crate::summary::text(&sol, &self.doc.file_name());
            self.summary = Some((sol.clone(), text));
        }
        let Some((_, text)) = &self.summary else {
            return;
        };
        let mut open = self.summary_open;
        egui::Window::new("Summary")
            .open(&mut open)
            .default_width(760.0)
            .show(ui.ctx(), |ui| {
                if ui.button("Copy").clicked() {
                    ui.ctx().copy_text(text.clone());
                }
                egui::ScrollArea::both().max_height(480.0).show(ui, |ui| {
                    ui.label(RichText::new(text.as_str()).monospace().size(12.0));
                });
            });
        self.summary_open = open;
    }

    fn discard_window(&mut self, ui: &mut Ui) {
        if self.pending.is_none() {
            return;
        }
        let mut choice = None;
        egui::Window::new("Unsaved changes")
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
            .show(ui.ctx(), |ui| {
                ui.label(format!(
                    "Discard the unsaved edits to {}?",
                    self.doc.file_name()
                ));
                ui.horizontal(|ui| {
                    if ui.button("Discard").clicked() {
                        choice = Some(true);
                    }
                    if ui.button("Cancel").clicked() {
                        choice = Some(false);
                    }
                });
            });
        match choice {
            Some(true) => {
                if let Some(d) = self.pending.take() {
                    self.install_document(d);
                }
            }
            Some(false) => self.pending = None,
            None => {}
        }
    }
}

fn law_v0(l: &VelocityLaw) -> Option<f64> {
    match l {
        VelocityLaw::Hyperbolic { v0, .. }
        | VelocityLaw::Linear { v0, .. }
        | VelocityLaw::Tanh { v0, .. } => Some(*v0),
    }
}

fn law_v1(l: &VelocityLaw) -> Option<f64> {
    match l {
        VelocityLaw::Hyperbolic { v1, .. } | VelocityLaw::Tanh { v1, .. } => Some(*v1),
        VelocityLaw::Linear { .. } => None,
    }
}

/// A labelled slider (typed values beyond the range are allowed) with its unit and a reset.
fn param(
    ui: &mut Ui,
    label: &str,
    v: &mut f64,
    unit: &str,
    range: std::ops::RangeInclusive<f64>,
    base: f64,
) {
    ui.horizontal(|ui| {
        ui.label(label);
        ui.add(
            Slider::new(v, range)
                .clamping(SliderClamping::Never)
                .suffix(format!(" {unit}"))
                .max_decimals(4),
        );
        if ui
            .add_enabled(*v != base, egui::Button::new("reset").small())
            .on_hover_text(format!("reset to {base}"))
            .clicked()
        {
            *v = base;
        }
    });
}

/// Sliders for the numerator and denominator coefficients of one derivative.
fn rational_editor(ui: &mut Ui, d: Derivative, r: &mut Rational, base: &Rational) {
    for (part, coeffs, base_coeffs) in [
        ("num", &mut r.num, &base.num),
        ("den", &mut r.den, &base.den),
    ] {
        if part == "den" && coeffs.is_empty() {
            ui.horizontal(|ui| {
                ui.label(RichText::new("den = 1").weak());
                if ui.small_button("+ denominator").clicked() {
                    coeffs.push(1.0);
                }
            });
            continue;
        }
        let mut remove = None;
        for (i, c) in coeffs.iter_mut().enumerate() {
            let b = base_coeffs
                .get(i)
                .copied()
                .unwrap_or(if part == "den" && i == 0 { 1.0 } else { 0.0 });
            // A range that suits the coefficient of Vⁱ (V up to ~150 ft/s).
            let half =
                (2.0 * b.abs()).max(if part == "num" { 0.05 } else { 1.0 } / 100f64.powi(i as i32));
            let unit = match (part, i) {
                ("num", 0) => d.unit().to_string(),
                ("num", _) => format!("{}·(s/ft){}", d.unit(), superscript(i)),
                (_, 0) => String::new(),
                _ => format!("(s/ft){}", superscript(i)),
            };
            ui.horizontal(|ui| {
                ui.label(RichText::new(format!("{part}[{i}]")).monospace());
                ui.add(
                    Slider::new(c, (b - half)..=(b + half))
                        .clamping(SliderClamping::Never)
                        .max_decimals(6)
                        .suffix(if unit.is_empty() {
                            String::new()
                        } else {
                            format!(" {unit}")
                        }),
                );
                if ui
                    .add_enabled(*c != b, egui::Button::new("reset").small())
                    .on_hover_text(format!("reset to {b}"))
                    .clicked()
                {
                    *c = b;
                }
                if ui
                    .small_button("−")
                    .on_hover_text("remove this term")
                    .clicked()
                {
                    remove = Some(i);
                }
            });
        }
        if let Some(i) = remove {
            coeffs.remove(i);
        }
        if ui
            .small_button(format!("+ {part} term V{}", superscript(coeffs.len())))
            .clicked()
        {
            coeffs.push(0.0);
        }
    }
}

fn superscript(i: usize) -> String {
    const S: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    i.to_string()
        .chars()
        .map(|c| S[c.to_digit(10).unwrap_or(0) as usize])
        .collect()
}

/// The screen cells of `count` views inside `full`: two columns (one for a single
/// view), the last of an odd count spanning its row. With `strip_last` the last view
/// is a time history of one scalar (V(t)) and gets a full-width strip at the bottom,
/// 18 % of the height within 80–160 points, so that the views with legends and
/// labels (the locus and the response) get the room: at the default 1400 × 900
/// window an equal grid gave V(t) a third of the height and left the response plot
/// so short that its legend covered the data.
pub fn view_cells(full: egui::Rect, count: usize, strip_last: bool) -> Vec<egui::Rect> {
    let mut out = Vec::with_capacity(count);
    if count == 0 {
        return out;
    }
    let mut grid = full;
    let strip = (strip_last && count > 1).then(|| {
        let h = (0.18 * full.height())
            .clamp(80.0, 160.0)
            .min(0.5 * full.height());
        grid.max.y -= h;
        egui::Rect::from_min_max(egui::pos2(full.min.x, full.max.y - h), full.max)
    });
    let n = count - usize::from(strip.is_some());
    let cols = if n == 1 { 1 } else { 2 };
    let rows = n.div_ceil(cols);
    let cell = egui::vec2(grid.width() / cols as f32, grid.height() / rows as f32);
    for k in 0..n {
        let (r, c) = (k / cols, k % cols);
        // the last view of an odd count spans its row
        let w = if cols == 2 && k + 1 == n && n % 2 == 1 {
            grid.width()
        } else {
            cell.x
        };
        let min = grid.min + egui::vec2(c as f32 * cell.x, r as f32 * cell.y);
        out.push(egui::Rect::from_min_size(min, egui::vec2(w, cell.y)));
    }
    out.extend(strip);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_velocity_strip_is_short_and_the_views_tile_the_rest() {
        let full = egui::Rect::from_min_size(egui::pos2(10.0, 20.0), egui::vec2(960.0, 800.0));
        for count in 1..=7 {
            for strip_last in [false, true] {
                let cells = view_cells(full, count, strip_last);
                assert_eq!(cells.len(), count);
                // the cells tile the area: no overlaps, and their areas add up
                let area: f32 = cells.iter().map(|c| c.area()).sum();
                assert!(
                    (area - full.area()).abs() < 1e-2 * full.area(),
                    "{count}: {area}"
                );
                for (i, a) in cells.iter().enumerate() {
                    assert!(full.expand(1e-3).contains_rect(*a), "{count}: {a:?}");
                    for b in &cells[i + 1..] {
                        assert!(a.intersect(*b).area() < 1e-3, "{count}: {a:?} ∩ {b:?}");
                    }
                }
                let last = cells[count - 1];
                if strip_last && count > 1 {
                    assert_eq!(last.width(), full.width());
                    assert_eq!(last.max.y, full.max.y);
                    assert!((80.0..=160.0).contains(&last.height()), "{last:?}");
                    assert!(
                        cells[..count - 1]
                            .iter()
                            .all(|c| c.height() > last.height())
                    );
                }
            }
        }
        // a window too short for the strip's minimum gives it half
        let low = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(600.0, 120.0));
        assert_eq!(view_cells(low, 3, true)[2].height(), 60.0);
    }

    fn explorer() -> Explorer {
        explorer_on("table1-2dof-u.toml")
    }

    fn explorer_on(name: &str) -> Explorer {
        Explorer::new(
            Document::shipped(name).unwrap(),
            Settings::default(),
            Arc::new(|| {}),
        )
    }

    /// Runs frames on a bare context (no window, no GPU) until the solver is idle.
    fn run_frames(e: &mut Explorer, ctx: &egui::Context, n: usize) {
        for _ in 0..n {
            let input = egui::RawInput {
                screen_rect: Some(egui::Rect::from_min_size(
                    egui::Pos2::ZERO,
                    egui::vec2(1280.0, 800.0),
                )),
                ..Default::default()
            };
            ctx.run_ui(input, |ui| e.ui(ui))
                .drop_without_applying_deltas();
            if !e.solver.busy() {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    #[test]
    fn frames_show_a_result_and_edits_resubmit() {
        let ctx = egui::Context::default();
        let mut e = explorer();
        run_frames(&mut e, &ctx, 2000);
        assert!(e.results.current.is_some());
        let g = e.solver.submitted();
        e.doc.scenario.model.derivatives.get_mut(Derivative::Xu).num[0] = -0.3;
        run_frames(&mut e, &ctx, 1);
        assert_eq!(e.solver.submitted(), g + 1, "an edit is sent once");
        run_frames(&mut e, &ctx, 2000);
        assert_eq!(e.solver.submitted(), g + 1, "no edit, no new request");
        assert!(e.title().contains('●'));
    }

    #[test]
    fn an_absurd_value_shows_a_message_and_keeps_the_last_result() {
        let ctx = egui::Context::default();
        let mut e = explorer();
        run_frames(&mut e, &ctx, 2000);
        let good = e.results.current.clone().unwrap();
        let g = e.solver.submitted();
        e.doc.scenario.time.end = f64::NAN;
        run_frames(&mut e, &ctx, 3);
        assert_eq!(e.solver.submitted(), g, "an invalid scenario is not sent");
        assert!(
            e.invalid.as_deref().is_some_and(|m| m.contains("time")),
            "{:?}",
            e.invalid
        );
        assert!(Arc::ptr_eq(e.results.current.as_ref().unwrap(), &good));
        // Back to a good value clears the message.
        e.doc.reset_time();
        run_frames(&mut e, &ctx, 2000);
        assert!(e.invalid.is_none());
    }

    #[test]
    fn shortcuts_play_pin_and_demo() {
        let ctx = egui::Context::default();
        let mut e = explorer_on("table1-3dof-u-mw1.toml");
        run_frames(&mut e, &ctx, 2000);
        let press = |e: &mut Explorer, key: Key| {
            let input = egui::RawInput {
                events: vec![egui::Event::Key {
                    key,
                    physical_key: None,
                    pressed: true,
                    repeat: false,
                    modifiers: Modifiers::NONE,
                }],
                focused: true,
                ..Default::default()
            };
            ctx.run_ui(input, |ui| e.ui(ui))
                .drop_without_applying_deltas();
        };
        press(&mut e, Key::Space);
        assert!(e.cursor.playing);
        press(&mut e, Key::Space);
        assert!(!e.cursor.playing);
        press(&mut e, Key::P);
        assert!(e.results.pinned.is_some());
        press(&mut e, Key::D);
        assert!(e.cursor.demo.is_some() && e.cursor.playing);
        press(&mut e, Key::F1);
        assert!(e.help_open);
        // the summary of the result on screen, built once and kept with it
        press(&mut e, Key::I);
        assert!(e.summary_open);
        let (made_from, text) = e.summary.clone().expect("the summary was built");
        assert!(Arc::ptr_eq(&made_from, e.results.current.as_ref().unwrap()));
        assert!(text.contains("singular    t = 11.4286 s"), "{text}");
        press(&mut e, Key::I);
        assert!(!e.summary_open);
    }

    #[test]
    fn switching_to_a_shipped_case_with_unsaved_edits_asks_first() {
        let mut e = explorer();
        e.doc.scenario.model.g = 30.0;
        e.replace_document(Document::shipped("table1-3dof-u-mw1.toml").unwrap());
        assert!(e.pending.is_some());
        assert_eq!(e.doc.file_name(), "table1-2dof-u.toml");
        let d = e.pending.take().unwrap();
        e.install_document(d);
        assert_eq!(e.doc.file_name(), "table1-3dof-u-mw1.toml");
        assert_eq!(
            e.settings.last_scenario.as_deref(),
            Some("shipped:table1-3dof-u-mw1.toml")
        );
    }

    /// The surface shows the picked mode, "auto" the one that carries most of the
    /// response; another scenario starts from "auto" again.
    #[test]
    fn the_surface_shows_the_picked_mode() {
        let ctx = egui::Context::default();
        let mut e = explorer_on("table1-3dof-u-mw1.toml");
        e.settings.layout.show_surface = true;
        run_frames(&mut e, &ctx, 2000);
        let sol = e.results.current.clone().unwrap();
        let title = |e: &Explorer| match &e.figure_of(&sol, None, View::Surface).panels[0].content {
            crate::render::PanelContent::Surface3D(s) => s.title.clone(),
            _ => panic!("not a surface"),
        };
        assert!(title(&e).contains("oscillatory mode 1"), "{}", title(&e));
        e.surface_mode = Some(0);
        run_frames(&mut e, &ctx, 1);
        assert!(title(&e).contains("real mode 0"), "{}", title(&e));
        e.install_document(Document::shipped("table1-2dof-u.toml").unwrap());
        assert_eq!(e.surface_mode, None);
    }

    /// The surface and impulse figures on screen are those of the current result
    /// and mode, built once: frames that change neither draw the same figures (the
    /// same allocation), a mode picked or a new result rebuilds them.
    #[test]
    fn the_still_figures_are_built_once_per_result_and_mode() {
        use crate::render::PanelContent;
        let ctx = egui::Context::default();
        let mut e = explorer_on("table1-3dof-u-mw1.toml");
        e.settings.layout.show_surface = true;
        e.settings.layout.show_impulse = true;
        run_frames(&mut e, &ctx, 2000);
        let sol = e.results.current.clone().unwrap();
        let held = |e: &Explorer| {
            let s = e.still.as_ref().expect("built");
            let PanelContent::Surface3D(surf) = &s.surface.panels[0].content else {
                panic!("not a surface");
            };
            let PanelContent::Plot2D(map) = &s.impulse.panels[0].content else {
                panic!("not a plot");
            };
            let cells = map.heatmap.as_ref().expect("a map").values.as_ptr();
            (
                s.of.clone(),
                s.mode,
                surf.title.clone(),
                surf.heights.as_ptr(),
                cells,
            )
        };
        let (of, mode, title, heights, cells) = held(&e);
        assert!(Arc::ptr_eq(&of, &sol) && mode.is_none());
        let PanelContent::Surface3D(want) =
            &e.figure_of(&sol, None, View::Surface).panels[0].content
        else {
            panic!("not a surface");
        };
        assert_eq!(title, want.title);
        run_frames(&mut e, &ctx, 3);
        let again = held(&e);
        assert!(
            again.3 == heights && again.4 == cells,
            "rebuilt without a change"
        );
        e.surface_mode = Some(0);
        run_frames(&mut e, &ctx, 1);
        let picked = held(&e);
        assert_eq!(picked.1, Some(0));
        assert!(picked.2.contains("real mode 0"), "{}", picked.2);
        e.install_document(Document::shipped("table1-2dof-u.toml").unwrap());
        run_frames(&mut e, &ctx, 2000);
        let next = e.results.current.clone().unwrap();
        assert!(!Arc::ptr_eq(&next, &sol));
        assert!(Arc::ptr_eq(&held(&e).0, &next));
    }

    /// A PNG export runs on its own thread; its outcome comes back as the note (it
    /// had gone to the log only, and the menu entry had not started one at all).
    #[test]
    fn a_failed_png_export_says_so() {
        let ctx = egui::Context::default();
        let mut e = explorer();
        run_frames(&mut e, &ctx, 2000);
        // under a file, which no directory can be made of
        let file = std::env::temp_dir().join(format!("vtol-a-file-{}", std::process::id()));
        std::fs::write(&file, b"not a directory").unwrap();
        let path = file.join("views.png");
        e.export_png(&path);
        assert!(
            e.note
                .as_ref()
                .is_some_and(|(t, err, _)| t.contains("background") && !err)
        );
        let deadline = Instant::now() + Duration::from_secs(120);
        while e
            .note
            .as_ref()
            .is_some_and(|(t, _, _)| t.contains("background"))
        {
            assert!(
                Instant::now() < deadline,
                "no outcome from the export thread"
            );
            std::thread::sleep(Duration::from_millis(20));
            e.poll();
        }
        std::fs::remove_file(&file).ok();
        let (text, error, _) = e.note.clone().unwrap();
        assert!(error, "{text}");
        assert!(text.contains("views.png"), "{text}");
    }

    #[test]
    fn export_writes_json_and_csv() {
        let ctx = egui::Context::default();
        let mut e = explorer();
        run_frames(&mut e, &ctx, 2000);
        let dir = std::env::temp_dir().join(format!("vtol-app-export-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        e.export_to(DialogPurpose::ExportJson, &dir.join("a.json"));
        e.export_to(DialogPurpose::ExportCsv, &dir.join("a.csv"));
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("a.json")).unwrap()).unwrap();
        assert_eq!(v["order"], 3);
        assert!(
            std::fs::read_to_string(dir.join("a.csv"))
                .unwrap()
                .starts_with("t,velocity")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// The extended-space and impulse figures of one result, built once per result (and
/// surface mode): neither reads the cursor or the pinned result, and rebuilding both
/// every frame took about 1.7 ms of each frame while the cursor played (the 100 × 100
/// impulse map 0.87 ms, the 160 × 120 surface most of the rest; 3-DOF u case).
struct Still {
    of: Arc<Solution>,
    mode: Option<usize>,
    surface: Figure,
    impulse: Figure,
}

/// View state of each wgpu-rendered figure.
#[derive(Clone, Debug, Default)]
pub struct FigureViews {
    pub locus: FigureView,
    pub response: FigureView,
    pub surface: FigureView,
    pub impulse: FigureView,
}

/// Which mode the extended-space surface shows: each with its root at
/// time.start and its mean contribution, and "auto", the largest of them.
fn surface_mode_picker(ui: &mut Ui, sol: &Solution, surface_mode: &mut Option<usize>) {
    let modes = views::modes(sol);
    if modes.len() < 2 {
        return;
    }
    let unit = sol.output.map(|o| o.unit()).unwrap_or("");
    let name = |m: &views::Mode| {
        let k = if m.oscillatory {
            format!("{:.3} ± {:.3}i", m.k0.re, m.k0.im.abs())
        } else {
            format!("{:.3}", m.k0.re)
        };
        format!(
            "mode {}: k = {k} at start, mean |contribution| {} {unit}",
            m.branch,
            views::label_number(m.share)
        )
    };
    let chosen = surface_mode.and_then(|b| modes.iter().find(|m| m.branch == b));
    let dominant = views::dominant(&modes).and_then(|b| modes.iter().find(|m| m.branch == b));
    let shown = match (chosen, dominant) {
        (Some(m), _) => name(m),
        (None, Some(d)) => format!("auto — {}", name(d)),
        (None, None) => "auto".to_string(),
    };
    egui::ComboBox::from_id_salt("surface mode")
        .selected_text(RichText::new(shown).small())
        .width(ui.available_width().min(420.0))
        .show_ui(ui, |ui| {
            ui.selectable_value(
                surface_mode,
                None,
                "auto: the mode that carries most of the response",
            );
            for m in &modes {
                ui.selectable_value(surface_mode, Some(m.branch), name(m));
            }
        });
}

/// Paints a figure with the renderer's widget (the same code path as
/// `vtol render`), and for the locus a hover read-out of the nearest root:
/// t, σ, ω, ζ and ωn = |k|.
fn figure_widget(ui: &mut Ui, fig: &Figure, view: &mut FigureView, sol: &Solution, locus: bool) {
    let rect = ui.available_rect_before_wrap();
    let response = crate::render::paint_figure(ui, rect, fig, view);
    if !locus {
        return;
    }
    let Some(pos) = response.hover_pos() else {
        return;
    };
    let Some(lay) = crate::render::figure::panel_layout(rect, fig, 0, view) else {
        return;
    };
    let tr = &lay.transform;
    let mut best: Option<(f64, usize, usize)> = None;
    for (j, r) in sol.roots.iter().enumerate() {
        let Some(r) = r else { continue };
        for (i, k) in r.iter().enumerate() {
            let s = tr.to_screen([k.re, k.im]);
            let d = (s[0] - f64::from(pos.x)).powi(2) + (s[1] - f64::from(pos.y)).powi(2);
            if best.is_none_or(|b| d < b.0) {
                best = Some((d, j, i));
            }
        }
    }
    if let Some((d, j, i)) = best
        && d < 64.0
        && let Some(r) = &sol.roots[j]
    {
        let k = r[i];
        let wn = k.norm();
        let zeta = if wn > 0.0 { -k.re / wn } else { 0.0 };
        let text = format!(
            "branch {i}, t = {:.3} s\nσ = {:.4} 1/s, ω = {:.4} rad/s\nζ = {:.3}, ωn = {:.4} rad/s",
            sol.t[j], k.re, k.im, zeta, wn
        );
        egui::Tooltip::always_open(
            ui.ctx().clone(),
            ui.layer_id(),
            ui.scope_id().with("locus-hover"),
            egui::PopupAnchor::Pointer,
        )
        .show(|ui| ui.label(text));
    }
}
