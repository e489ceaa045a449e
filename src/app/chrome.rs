//! The editor's frame around the views: the menu bar, the transport bar (play, step, loop,
//! speed, scrub) and the side panel (prototypes, weights, segmentation, recovery, problems).

use eframe::egui;

use super::loading::{Purpose, Request};
use super::panel::panel_view;
use super::{Demo, HstmmApp, SHORTCUTS};
use crate::editor::command::Command;
use crate::editor::playback::Sync;

impl HstmmApp {
    pub(super) fn menu(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open files…").clicked() {
                    if let Some(paths) = rfd::FileDialog::new()
                        .add_filter("motion", &["bvh", "c3d", "trc", "csv", "dat", "json"])
                        .pick_files()
                    {
                        self.open_paths(&paths);
                    }
                }
                if ui
                    .button("Analyse performance…")
                    .on_hover_text(
                        "Open a file as a performance: where it lies between the prototypes, \
                         primitive by primitive",
                    )
                    .clicked()
                {
                    if let Some(path) = rfd::FileDialog::new()
                        .add_filter("motion", &["bvh", "c3d", "trc", "csv", "dat"])
                        .pick_file()
                    {
                        self.analyse_performance(&path);
                    }
                }
                ui.menu_button("BVH units", |ui| {
                    use crate::formats::LengthUnit;
                    let choices = [
                        (None, "guess from the figure's size"),
                        (Some(LengthUnit::Millimetre), "millimetres"),
                        (Some(LengthUnit::Centimetre), "centimetres"),
                        (Some(LengthUnit::Inch), "inches"),
                        (Some(LengthUnit::CmuUnit), "CMU units (1/0.45 inch)"),
                        (Some(LengthUnit::Metre), "metres"),
                    ];
                    for (unit, label) in choices {
                        ui.radio_value(&mut self.bvh_units, unit, label).on_hover_text(
                            "The length unit of BVH files opened from now on (BVH does not \
                             name one); kept with each prototype in the project",
                        );
                    }
                });
                ui.menu_button("Open demo", |ui| {
                    for demo in Demo::ALL {
                        if ui.button(demo.title()).clicked() {
                            self.load_demo(demo);
                        }
                    }
                });
                ui.menu_button("Recent", |ui| {
                    for path in self.state.recent_files.clone() {
                        if ui.button(path.display().to_string()).clicked() {
                            self.open_paths(&[path]);
                        }
                    }
                });
                ui.separator();
                if ui.button("Save project").clicked() {
                    self.save_project_asking();
                }
                if ui.button("Save project as…").clicked() {
                    if let Some(path) = rfd::FileDialog::new()
                        .add_filter("project", &["json"])
                        .save_file()
                    {
                        self.save_project(&path);
                    }
                }
                let offers = self.recovery.offers.len();
                if ui
                    .add_enabled(
                        offers > 0,
                        egui::Button::new(format!("Recover unsaved work ({offers})…")),
                    )
                    .on_hover_text("Earlier sessions' work that was never saved")
                    .clicked()
                {
                    self.recovery.dialog_open = true;
                }
                if ui.button("Save viewport screenshot (PNG)…").clicked() {
                    if let Some(path) = rfd::FileDialog::new()
                        .add_filter("PNG", &["png"])
                        .save_file()
                    {
                        self.screenshot(ui.ctx(), path);
                    }
                }
                if ui.button("Export result…").clicked() {
                    if let Some(path) = rfd::FileDialog::new()
                        .add_filter("motion", &crate::formats::OutputFormat::EXTENSIONS)
                        .add_filter("glTF 2.0 (Blender, Godot, Unity, three.js)", &["glb", "gltf"])
                        .save_file()
                    {
                        self.export(&path);
                    }
                }
            });
            ui.menu_button("View", |ui| {
                if ui.button("Frame all (F)").clicked() {
                    self.frame_all();
                }
                if ui
                    .button("Presentation (F11)")
                    .on_hover_text("The result full screen with a big slider, for live demos")
                    .clicked()
                {
                    let ctx = ui.ctx().clone();
                    self.enter_presentation(Some(&ctx));
                }
                let mut side = self.editor.project.view.side_by_side;
                if ui.checkbox(&mut side, "Side by side").changed() {
                    self.editor.project.view.side_by_side = side;
                    self.layout();
                }
                let mut in_place = self.editor.project.view.in_place;
                if ui
                    .checkbox(&mut in_place, "Walk in place")
                    .on_hover_text(
                        "Figures that travel walk on the spot (their root's travel over a \
                         second taken out), so every prototype and the result stay in view; the \
                         camera frames them all",
                    )
                    .changed()
                {
                    self.editor.project.view.in_place = in_place;
                    self.layout();
                }
                ui.horizontal(|ui| {
                    ui.label("Sync:");
                    ui.radio_value(&mut self.playback.sync, Sync::Normalized, "normalised time");
                    ui.radio_value(&mut self.playback.sync, Sync::Absolute, "absolute time");
                });
                ui.checkbox(&mut self.state.follow, "Follow the figures")
                    .on_hover_text("The camera moves with the figures as they play (panning stops it)");
                ui.checkbox(&mut self.state.trail, "Trail of the result")
                    .on_hover_text("The last 1.5 s of the result's path");
                ui.horizontal(|ui| {
                    use super::scene::FigureStyle;
                    ui.label("Figures:");
                    ui.radio_value(&mut self.state.figure_style, FigureStyle::Shaded, "shaded")
                        .on_hover_text("Shaded capsules with round joints and shadows");
                    ui.radio_value(&mut self.state.figure_style, FigureStyle::Lines, "thin lines")
                        .on_hover_text("The old drawing: cheaper on a slow software renderer");
                });
                ui.checkbox(&mut self.state.show_panel, "Side panel");
                ui.checkbox(&mut self.state.show_timeline, "Timeline");
                ui.checkbox(&mut self.state.show_plot, "Plots (trajectory, τ/ξ, δ)");
                ui.checkbox(&mut self.state.show_robot, "PA-10 preview");
                let mut smooth = ui.ctx().tessellation_options(|o| o.feathering);
                if ui
                    .checkbox(&mut smooth, "Anti-aliased shapes")
                    .on_hover_text(
                        "Off by default on software renderers, where the feathered edges cost rasteriser time",
                    )
                    .changed()
                {
                    ui.ctx().tessellation_options_mut(|o| o.feathering = smooth);
                }
                if ui.checkbox(&mut self.state.dark, "Dark theme").changed() {
                    ui.ctx().set_visuals(if self.state.dark {
                        egui::Visuals::dark()
                    } else {
                        egui::Visuals::light()
                    });
                }
            });
            ui.menu_button("Help", |ui| {
                ui.label("Keyboard");
                egui::Grid::new("shortcuts").show(ui, |ui| {
                    for (key, what) in SHORTCUTS {
                        ui.strong(*key);
                        ui.label(*what);
                        ui.end_row();
                    }
                });
            });
            self.newest_problem(ui);
        });
    }

    /// The newest problem in the menu bar, where it is seen whatever the panels show (a failed
    /// save or autosave must not hide at the bottom of the side panel); all of them on hover.
    fn newest_problem(&self, ui: &mut egui::Ui) {
        let errors = &self.diagnostics.errors;
        let Some(last) = errors.last() else {
            return;
        };
        let mut text: String = last.chars().take(150).collect();
        if text.len() < last.len() {
            text.push('…');
        }
        if errors.len() > 1 {
            text = format!("{text}  (+{} more, in the side panel)", errors.len() - 1);
        }
        ui.separator();
        ui.colored_label(
            egui::Color32::from_rgb(255, 110, 100),
            format!("Problem: {text}"),
        )
        .on_hover_text(errors.join("\n"));
    }

    pub(super) fn transport(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let label = if self.playback.playing {
                "Pause"
            } else {
                "Play"
            };
            if ui
                .button(label)
                .on_hover_text("Play or pause (Space)")
                .clicked()
            {
                self.playback.toggle();
            }
            if ui
                .button("<")
                .on_hover_text("Previous frame (Left arrow)")
                .clicked()
            {
                self.playback.step(-1);
            }
            if ui
                .button(">")
                .on_hover_text("Next frame (Right arrow)")
                .clicked()
            {
                self.playback.step(1);
            }
            ui.checkbox(&mut self.playback.looping, "Loop");
            ui.add(egui::Slider::new(&mut self.playback.speed, 0.1..=3.0).text("speed"));
            let mut t = self.playback.time_s();
            let duration = self.playback.duration_s();
            let slider =
                ui.add(egui::Slider::new(&mut t, 0.0..=duration.max(1e-3)).text("time (s)"));
            if slider.changed() {
                self.playback.seek(t);
            }
            ui.label(format!("frame {}", self.current_frame(0)));
            self.loading_bar(ui);
        });
    }

    /// The bar of the file being read in the background (reading, then parsing).
    fn loading_bar(&self, ui: &mut egui::Ui) {
        let Some(load) = self.loads().first() else {
            return;
        };
        let (fraction, read) = load.progress();
        let text = if read {
            format!("{}: parsing…", load.label)
        } else {
            format!("reading {}: {:.0} %", load.label, 100.0 * fraction)
        };
        ui.add(
            egui::ProgressBar::new(fraction)
                .desired_width(260.0)
                .text(text)
                .animate(read),
        );
    }

    pub(super) fn side_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("Prototypes");
        let mut command = None;
        let mut replace = None;
        let removable = self.session.figures.len() > 1;
        for (i, f) in self.session.figures.iter_mut().enumerate() {
            ui.horizontal(|ui| {
                let (swatch, _) =
                    ui.allocate_exact_size(egui::vec2(12.0, 12.0), egui::Sense::hover());
                ui.painter().rect_filled(swatch, 2.0, f.color32());
                ui.checkbox(&mut f.visible, &f.motion.name);
                ui.label(format!(
                    "{} frames, {:.1} s",
                    f.motion.frame_count(),
                    f.motion.duration_s()
                ));
                ui.menu_button("…", |ui| {
                    if ui
                        .button("Replace with another file…")
                        .on_hover_text("Its cuts are scaled onto the new file; undo brings it back")
                        .clicked()
                    {
                        replace = Some(i);
                    }
                    if ui
                        .add_enabled(removable, egui::Button::new("Remove"))
                        .on_hover_text("Remove this prototype (undo brings it back)")
                        .clicked()
                    {
                        command = Some(Command::RemovePrototype { index: i });
                    }
                });
            });
        }
        if let Some(c) = command {
            self.edit(c);
        }
        if let Some(index) = replace {
            if let Some(path) = rfd::FileDialog::new()
                .add_filter("motion", &["bvh", "c3d", "trc", "csv", "dat"])
                .pick_file()
            {
                let request = Request {
                    path,
                    units: self.bvh_units,
                    columns: None,
                };
                self.load(Purpose::Replace(index), request);
            }
        }
        if let Some(r) = self.session.morph.result.as_mut() {
            ui.separator();
            ui.checkbox(
                &mut r.visible,
                format!("result ({:.1} s)", r.motion.duration_s()),
            );
        }
        if let Some(note) = self
            .session
            .morph
            .model
            .as_ref()
            .and_then(|(_, built)| built.left_out_note.as_ref())
        {
            ui.weak(note);
        }
        let names = self.editor.project.primitive_names.join(" · ");
        if !names.is_empty() {
            ui.separator();
            ui.label(format!("Primitives: {names}"));
        }
        let action = self
            .session
            .analysis
            .as_ref()
            .and_then(|a| a.ui(ui, &panel_view!(self)));
        self.apply(action);
        let action = self.weights.ui(ui, &panel_view!(self));
        self.apply(action);
        let mut choices = self.state.segmentation;
        let action = self
            .session
            .segmentation
            .ui(ui, &panel_view!(self), &mut choices);
        self.state.segmentation = choices;
        self.apply(action);
        if !self.diagnostics.errors.is_empty() {
            ui.separator();
            ui.heading("Problems");
            let mut dismiss = None;
            for (i, e) in self.diagnostics.errors.iter().enumerate() {
                ui.horizontal_wrapped(|ui| {
                    ui.colored_label(egui::Color32::from_rgb(255, 110, 100), e);
                    if ui.small_button("x").on_hover_text("Dismiss").clicked() {
                        dismiss = Some(i);
                    }
                });
            }
            if let Some(i) = dismiss {
                self.diagnostics.errors.remove(i);
            }
        }
    }
}
