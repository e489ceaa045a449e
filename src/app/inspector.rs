//! Automatic segmentation in the editor and its inspector (section 2.2): choose a template
//! prototype (its cuts are the templates) and the characteristic points, segment the other
//! prototypes in the background with progress, accept or reject the proposed boundaries, and
//! inspect the δ curve of eq. 4 over window positions with the best match's key features and the
//! template/sequence feature alignment (Fig. 8).

use eframe::egui;

use super::panel::{Action, PanelView};
use super::sources::PrototypeKey;
use super::ui_state::SegmentationChoices;
use crate::editor::command::Command;
use crate::segmentation::learn::{LearnParams, MAX_LEARNED_SETS};

/// What the key features of the timeline's snapping depend on.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyFeaturesKey {
    pub sources: Vec<PrototypeKey>,
    pub points: Vec<String>,
    pub params: crate::segmentation::SegmentationParams,
}

/// The segmentation panel's choices for this session's prototypes: the template prototype and
/// the prototype the inspector shows (how boundaries are judged and whether the prototypes
/// learn from each other are kept across sessions: [`super::ui_state::SegmentationChoices`]).
#[derive(Default)]
pub struct SegmentationState {
    pub template: usize,
    pub inspected: usize,
    /// The characteristic points being typed, and whether the field has focus.
    pub(super) points_buffer: (String, bool),
}

pub use super::track_paint::DOUBTFUL_COLOR;

impl SegmentationState {
    /// δ over window positions for the chosen primitive in the inspected prototype, the best
    /// match and its key features, and the template/sequence feature alignment (Fig. 8).
    pub fn delta_ui(&mut self, ui: &mut egui::Ui, view: &PanelView) -> Option<Action> {
        let mut selected = view.selected;
        if view.proposals.list.is_empty() {
            ui.label(
                "Run \"Segment automatically\" (side panel) to see the δ curves of eq. 4 here.",
            );
            return None;
        }
        let names: Vec<String> = view.figures.iter().map(|f| f.motion.name.clone()).collect();
        let primitive_names = view.project.primitive_names.clone();
        let choices: Vec<usize> = view.proposals.list.iter().map(|p| p.prototype).collect();
        if !choices.contains(&self.inspected) {
            self.inspected = choices[0];
        }
        ui.horizontal(|ui| {
            egui::ComboBox::from_label("sequence")
                .selected_text(names.get(self.inspected).map_or("?", String::as_str))
                .show_ui(ui, |ui| {
                    for &c in &choices {
                        ui.selectable_value(
                            &mut self.inspected,
                            c,
                            names.get(c).map_or("?", String::as_str),
                        );
                    }
                });
            let l = selected.min(primitive_names.len().saturating_sub(1));
            egui::ComboBox::from_label("primitive")
                .selected_text(primitive_names.get(l).map_or("?", String::as_str))
                .show_ui(ui, |ui| {
                    for (k, n) in primitive_names.iter().enumerate() {
                        ui.selectable_value(&mut selected, k, n);
                    }
                });
        });
        // Choosing a primitive here chooses it everywhere (the timeline, the weights pad).
        let action = (selected != view.selected).then_some(Action::Select(selected));
        let Some(proposal) = view
            .proposals
            .list
            .iter()
            .find(|p| p.prototype == self.inspected)
        else {
            return action;
        };
        let l = selected;
        let Some(curve) = proposal.curves.get(l) else {
            return action;
        };
        let fps = view
            .figures
            .get(self.inspected)
            .map_or(1.0, |f| f.motion.fps());
        let delta: Vec<[f64; 2]> = curve
            .iter()
            .map(|m| [m.start_frame as f64 / fps, m.delta])
            .collect();
        let chosen = proposal.cuts.get(l).copied();
        let best = curve
            .iter()
            .filter(|m| Some((m.start_frame, m.end_frame)) == chosen)
            .min_by(|a, b| a.delta.total_cmp(&b.delta))
            .or_else(|| curve.iter().min_by(|a, b| a.delta.total_cmp(&b.delta)));
        let features: Vec<f64> = best
            .map(|m| {
                m.matched
                    .iter()
                    .flatten()
                    .filter_map(|&k| proposal.sequence_features.get(k))
                    .map(|&f| f as f64 / fps)
                    .collect()
            })
            .unwrap_or_default();
        let template_fps = view
            .figures
            .get(self.template)
            .map_or(1.0, |f| f.motion.fps());
        let alignment: Vec<([f64; 2], [f64; 2])> = best
            .zip(proposal.template_features.get(l))
            .map(|(m, tf)| {
                let t0 = tf.first().copied().unwrap_or(0) as f64 / template_fps;
                let s0 = m.start_frame as f64 / fps;
                m.matched
                    .iter()
                    .zip(tf)
                    .filter_map(|(seq, &t)| {
                        let s = *proposal.sequence_features.get((*seq)?)? as f64 / fps;
                        // The template's features drawn from the match's start.
                        Some(([s0 + t as f64 / template_fps - t0, 1.0], [s, 0.0]))
                    })
                    .collect()
            })
            .unwrap_or_default();
        let half = (ui.available_height() * 0.62).max(60.0);
        let best_point = best.map(|m| [m.start_frame as f64 / fps, m.delta]);
        let link = egui::Id::unique("delta x");
        egui_plot::Plot::new("delta")
            .height(half)
            .link_axis(link, [true, false])
            .x_axis_label("window start (s)")
            .y_axis_label("δ (eq. 4)")
            .legend(egui_plot::Legend::default())
            .show(ui, |plot| {
                plot.line(
                    egui_plot::Line::new(
                        format!(
                            "δ of {}",
                            primitive_names.get(l).map_or("?", String::as_str)
                        ),
                        delta,
                    )
                    .stroke((1.5, egui::Color32::from_rgb(120, 180, 255))),
                );
                if let Some(b) = best_point {
                    plot.points(
                        egui_plot::Points::new("best match", vec![b])
                            .radius(5.0)
                            .color(egui::Color32::from_rgb(255, 170, 40)),
                    );
                }
                for &x in &features {
                    plot.vline(
                        egui_plot::VLine::new("matched key features", x)
                            .stroke((1.0, egui::Color32::from_rgb(255, 170, 40))),
                    );
                }
            });
        egui_plot::Plot::new("alignment")
            .height((ui.available_height()).max(40.0))
            .link_axis(link, [true, false])
            .show_y(false)
            .x_axis_label("time (s): template features (top) matched to the sequence's (bottom)")
            .show(ui, |plot| {
                for (k, (a, b)) in alignment.into_iter().enumerate() {
                    plot.line(
                        egui_plot::Line::new(format!("pair {k}"), vec![a, b])
                            .stroke((1.0, egui::Color32::from_gray(160))),
                    );
                    plot.points(
                        egui_plot::Points::new("features", vec![a, b])
                            .radius(3.0)
                            .color(egui::Color32::from_rgb(255, 170, 40)),
                    );
                }
            });
        action
    }

    /// The segmentation section of the side panel, with the `choices` kept across sessions.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        view: &PanelView,
        choices: &mut SegmentationChoices,
    ) -> Option<Action> {
        if view.figures.len() < 2 || view.project.primitive_names.is_empty() {
            return None;
        }
        let mut action = None;
        ui.separator();
        ui.heading("Segmentation");
        let names: Vec<String> = view.figures.iter().map(|f| f.motion.name.clone()).collect();
        self.template = self.template.min(names.len() - 1);
        egui::ComboBox::from_label("template")
            .selected_text(&names[self.template])
            .show_ui(ui, |ui| {
                for (k, n) in names.iter().enumerate() {
                    ui.selectable_value(&mut self.template, k, n);
                }
            })
            .response
            .on_hover_text("The prototype whose cuts are the templates");
        let points = view.characteristic_points();
        if !self.points_buffer.1 {
            self.points_buffer.0 = points.join(", ");
        }
        let label = ui.label("Characteristic points");
        let edit = ui
            .add(
                egui::TextEdit::singleline(&mut self.points_buffer.0)
                    .hint_text("RFIN-RSHO, LFIN-LSHO, LASI")
                    .id_salt("characteristic points"),
            )
            .labelled_by(label.id)
            .on_hover_text(
                "Characteristic points for κ (comma separated; A-B is A relative to B). Enter \
                 to use them.",
            );
        self.points_buffer.1 = edit.has_focus();
        frame_note(ui, &view.figures[self.template].motion, &points);
        if edit.lost_focus() {
            let chosen: Vec<String> = self
                .points_buffer
                .0
                .split(',')
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty())
                .collect();
            if chosen != points {
                action = Some(Action::edit(Command::SetCharacteristicPoints(chosen)));
            }
        }
        if let Some(a) = settings(ui, view) {
            action = Some(a);
        }
        match view.proposals.job.as_ref() {
            Some(job) => {
                ui.add(
                    egui::ProgressBar::new(job.fraction())
                        .text(format!("segmenting from {}…", job.key))
                        .show_percentage(),
                );
            }
            None => {
                ui.checkbox(&mut choices.learn, "learn from each other")
                    .on_hover_text(
                        "Segment every prototype, then again with the primitives the others \
                         got surely as more templates; where the boundaries are placed, the \
                         template's own cuts are preferred (Settings: learned surcharge). \
                         Needs two prototypes besides the template",
                    );
                if choices.learn {
                    learning_settings(ui, &mut choices.learn_params);
                }
                if ui
                    .button("Segment automatically")
                    .on_hover_text(
                        "Find the template's primitives in every other prototype (their whole \
                         trajectories aligned, with a confidence per boundary); the result is \
                         proposed (orange on the timeline) to accept or reject",
                    )
                    .clicked()
                {
                    action = Some(Action::StartSegmentation);
                }
            }
        }
        if view.proposals.pending {
            ui.horizontal(|ui| {
                if ui
                    .button("Accept")
                    .on_hover_text("Use the proposed boundaries (one undo step)")
                    .clicked()
                {
                    action = Some(Action::AcceptProposals);
                }
                if ui
                    .button("Reject")
                    .on_hover_text("Keep the current boundaries")
                    .clicked()
                {
                    action = Some(Action::RejectProposals);
                }
            });
        }
        for proposal in &view.proposals.list {
            let name = names.get(proposal.prototype).map_or("?", String::as_str);
            let worst = proposal.deltas.iter().cloned().fold(0.0, f64::max);
            let delta = if proposal.deltas.is_empty() {
                "eqs. 1-4 could not place them".to_string()
            } else {
                format!("largest δ {worst:.3}")
            };
            let learned = match &proposal.learned_from {
                None => String::new(),
                Some(from) if from.is_empty() => {
                    ", nothing found surely enough to learn from".to_string()
                }
                Some(from) => {
                    let from: Vec<&str> = from
                        .iter()
                        .map(|&i| names.get(i).map_or("?", String::as_str))
                        .collect();
                    format!(", learned from {}", from.join(", "))
                }
            };
            ui.label(format!(
                "{name}: {} primitives, {delta}{learned}",
                proposal.cuts.len()
            ));
        }
        if !view.proposals.list.is_empty() {
            action = doubtful_list(ui, view, &names, &mut choices.doubtful_below).or(action);
        }
        action
    }
}

/// The proposed boundaries to inspect (marked red on the timeline): those whose confidence is
/// below `doubtful_below`, which the slider above them sets. Clicking one moves the playback
/// cursor to it, "show" to its alternative.
fn doubtful_list(
    ui: &mut egui::Ui,
    view: &PanelView,
    names: &[String],
    doubtful_below: &mut f64,
) -> Option<Action> {
    ui.horizontal(|ui| {
        ui.label("doubtful below");
        ui.add(
            egui::Slider::new(doubtful_below, 0.0..=1.0)
                .fixed_decimals(2)
                .text("confidence"),
        )
        .on_hover_text(
            "A boundary's confidence: how much more the best segmentation with this \
                 boundary clearly elsewhere costs, relative to its two primitives' cost",
        );
    });
    let mut any = false;
    let mut action = None;
    for proposal in &view.proposals.list {
        let name = names.get(proposal.prototype).map_or("?", String::as_str);
        let Some(figure) = view.figures.get(proposal.prototype) else {
            continue;
        };
        let (frames, fps) = (figure.motion.frame_count(), figure.motion.fps());
        let seek = |frame: usize| Action::Seek {
            time_s: view.time_of_frame(frame.min(frames.saturating_sub(1)), frames, fps),
        };
        for b in proposal.doubtful_boundaries(*doubtful_below) {
            any = true;
            ui.horizontal_wrapped(|ui| {
                let text = egui::RichText::new(b.describe(name, &view.project.primitive_names))
                    .color(DOUBTFUL_COLOR);
                if ui
                    .add(egui::Label::new(text).sense(egui::Sense::click()))
                    .on_hover_text("Show this boundary (moves the playback cursor to it)")
                    .clicked()
                {
                    action = Some(seek(b.frame));
                }
                if let Some(other) = b.alternative {
                    if ui
                        .small_button("show")
                        .on_hover_text(
                            "Show where the best segmentation that puts this boundary \
                                 elsewhere has it (marked thin on the timeline)",
                        )
                        .clicked()
                    {
                        action = Some(seek(other));
                    }
                    // Before accepting: the proposal's boundary moves there (and back).
                    if view.proposals.pending {
                        let fits = proposal.alternative_fits(b.after);
                        let use_it = ui
                            .add_enabled(fits.is_ok(), egui::Button::new("use").small())
                            .on_hover_text(
                                "Move the proposed boundary there; its place now becomes \
                                     the alternative, so a second click moves it back. \
                                     Accept makes it the project's",
                            )
                            .on_disabled_hover_text(fits.err().unwrap_or_default());
                        if use_it.clicked() {
                            action = Some(Action::SwapAlternative {
                                prototype: proposal.prototype,
                                after: b.after,
                            });
                        }
                    }
                }
            });
        }
    }
    if !any {
        ui.label("no doubtful boundaries");
    }
    action
}

/// Under the points' field: which axes the template's κ of `points` is compared in
/// ([`KappaFrame::natural`]: a look at the names and the first frames, cheap enough for every
/// UI frame), or why it cannot be made.
fn frame_note(ui: &mut egui::Ui, template: &crate::Motion, points: &[String]) {
    use crate::features::{parse_point_specs, KappaFrame};
    let refs: Vec<&str> = points.iter().map(String::as_str).collect();
    let specs = match parse_point_specs(template, &refs) {
        Ok(specs) => specs,
        Err(e) => {
            ui.colored_label(
                ui.visuals().error_fg_color,
                format!("{}: {e}", template.name),
            );
            return;
        }
    };
    let (text, why) = match KappaFrame::natural(template, &specs) {
        KappaFrame::Body => (
            "in the body's frame",
            "Every point is relative to another: κ is turned with the body's heading, so \
             takes facing or travelling other ways match",
        ),
        KappaFrame::Page => (
            "in the page's axes",
            "Writing: κ is across the line, up the page and off it, so words match on a \
             tablet, a board or a turned page",
        ),
        KappaFrame::World => (
            "as recorded",
            "A point is absolute (or the figure has no left/right hips or shoulders): κ is \
             in the recording's axes, where the body goes in the room counts",
        ),
    };
    ui.weak(format!("compared {text}")).on_hover_text(why);
}

/// How the prototypes learn from each other: how many examples of each primitive, and how
/// sure a found primitive must be to be one.
fn learning_settings(ui: &mut egui::Ui, params: &mut LearnParams) {
    egui::Grid::new("learning settings grid").show(ui, |ui| {
        let tip = "Each primitive's this many most confident examples in the other prototypes \
            help find it, beside the template";
        let l = ui.label("examples per primitive").on_hover_text(tip);
        ui.add(egui::DragValue::new(&mut params.sets).range(1..=MAX_LEARNED_SETS))
            .labelled_by(l.id)
            .on_hover_text(tip);
        ui.end_row();
        let tip = "A primitive found with at least this confidence (the lesser of its \
            boundaries') is an example for the others";
        let l = ui.label("examples sure from").on_hover_text(tip);
        ui.add(
            egui::DragValue::new(&mut params.min_confidence)
                .range(0.0..=1.0)
                .speed(0.01),
        )
        .labelled_by(l.id)
        .on_hover_text(tip);
        ui.end_row();
    });
}

/// Smoothing and thresholds of the key features (section 2.1), the skip penalty and the
/// alignment's settings.
fn settings(ui: &mut egui::Ui, view: &PanelView) -> Option<Action> {
    let mut params = view.project.segmentation;
    let mut gesture = None;
    egui::CollapsingHeader::new("Settings")
        .id_salt("segmentation settings")
        .show(ui, |ui| {
            let f = &mut params.features;
            let rows: [(&str, &mut f64, std::ops::RangeInclusive<f64>, f64, &str); 7] = [
                ("smoothing (s)", &mut f.savgol.window_s, 0.02..=2.0, 0.005, "Savitzky-Golay window for the velocity"),
                ("still below (m/s)", &mut f.min_speed, 0.0..=1.0, 0.0005, "A coordinate slower than this everywhere gives no features (small for writing)"),
                ("quiet below", &mut f.low_fraction, 0.01..=0.5, 0.005, "Fraction of the peak speed that starts a zero-velocity interval"),
                ("moving above", &mut f.high_fraction, 0.02..=0.9, 0.005, "Fraction of the peak speed that ends it (hysteresis)"),
                ("rest after (s)", &mut f.rest_s, 0.02..=5.0, 0.01, "A longer quiet interval is a rest: two features"),
                ("merge within (s)", &mut f.merge_s, 0.0..=1.0, 0.005, "Features closer than this are one"),
                ("skip penalty", &mut params.skip_penalty, 0.0..=10.0, 0.01, "Cost of a skipped key feature in eq. 1 (0 as in the paper)"),
            ];
            let mut row = |ui: &mut egui::Ui, label: &str, value: egui::DragValue, tip: &str| {
                let l = ui.label(label).on_hover_text(tip);
                let r = ui.add(value).labelled_by(l.id).on_hover_text(tip);
                if r.changed() {
                    gesture = Some(r.dragged().then(|| r.id.value()));
                }
                ui.end_row();
            };
            egui::Grid::new("segmentation settings grid").show(ui, |ui| {
                for (label, value, range, speed, tip) in rows {
                    row(ui, label, egui::DragValue::new(value).range(range).speed(speed), tip);
                }
            });
            // The alignment of whole trajectories (what "Segment automatically" proposes).
            ui.label("Alignment");
            let a = &mut params.refine;
            let rows: [(&str, &mut f64, std::ops::RangeInclusive<f64>, f64, &str); 10] = [
                ("rate (Hz)", &mut a.rate_hz, 1.0..=240.0, 0.5, "Samples per second the trajectories are aligned at"),
                ("coarse rate (Hz)", &mut a.coarse_rate_hz, 1.0..=240.0, 0.1, "Samples per second of the first pass over the whole sequence"),
                ("search band", &mut a.band, 0.0..=10.0, 0.01, "The fine pass searches this many template durations around the coarse placement"),
                ("velocity weight", &mut a.velocity_weight, 0.0..=10.0, 0.01, "Weight of the normalised velocity against the position"),
                ("position saturation", &mut a.position_saturation, 0.0..=10.0, 0.01, "A position further than about this many spreads from the mean counts as this far (0: linear)"),
                ("velocity saturation", &mut a.velocity_saturation, 0.0..=10.0, 0.01, "A velocity above about this many RMS speeds counts as this fast (0: linear)"),
                ("warp penalty", &mut a.warp_penalty, 0.0..=10.0, 0.001, "Extra cost of a step that runs a template faster or holds it: higher is stiffer"),
                ("unexplained cost", &mut a.unexplained_cost, 0.0..=100.0, 0.01, "Cost of a sequence sample before the first or after the last primitive"),
                ("rest below", &mut a.rest_speed, 0.0..=10.0, 0.005, "Normalised speed under which a sample is at rest (for the confidences)"),
                ("learned surcharge", &mut a.learned_surcharge, 0.0..=10.0, 0.005, "With \"learn from each other\": extra cost per sample of a template learned from the other prototypes, where the boundaries are placed"),
            ];
            let mut adapt_toggled = false;
            egui::Grid::new("alignment settings grid").show(ui, |ui| {
                for (label, value, range, speed, tip) in rows {
                    row(ui, label, egui::DragValue::new(value).range(range).speed(speed), tip);
                }
                row(
                    ui,
                    "max speed-up",
                    egui::DragValue::new(&mut a.max_speedup).range(1..=100),
                    "A template may run up to this many times as fast as performed",
                );
                let tip = "Map each template onto the pose and amplitude its primitive was \
                    first found with, then align again; the same from other placements (by \
                    positions alone, doubtful boundaries moved), keeping the cheapest";
                let l = ui.label("adapt templates").on_hover_text(tip);
                let r = ui
                    .checkbox(&mut a.adapt, "")
                    .labelled_by(l.id)
                    .on_hover_text(tip);
                adapt_toggled = r.changed();
                ui.end_row();
            });
            if adapt_toggled {
                gesture = Some(None);
            }
        });
    let gesture = gesture?;
    (params != view.project.segmentation).then_some(Action::Edit {
        command: Command::SetSegmentation(params),
        gesture,
    })
}
