//! "Analyse performance" (analysis by synthesis, `crate::estimate`): a file opened as a
//! performance rather than a prototype is cut into the model's primitives in the background
//! (with the prototypes' templates, the segmentation the model explains best, its boundaries
//! then refined by synthesis), its weights are
//! estimated primitive by primitive and shown as bars with the residual, its figure plays in
//! sync with the others, and "Use these weights" makes the result reproduce it as far as the
//! model can (one command, with undo), to push further from there.

use std::path::Path;

use eframe::egui;

use super::jobs::Job;
use super::loading::{Purpose, Request};
use super::occurrences::Occurrences;
use super::panel::{Action, PanelView};
use super::result::ModelKey;
use super::scene::Figure;
use super::HstmmApp;
use crate::editor::command::Command;
use crate::estimate::{most_weighted, segment_and_estimate, Estimate, EstimateParams};
use crate::hierarchy::HierarchyParams;

/// Width of a weight bar at weight 1 (points).
const BAR_PX: f32 = 120.0;

/// What the background analysis gives: the estimate (or why there is none), how the
/// performance was cut, and for walks analysed cycle by cycle the prototype nearest in eq. 6's
/// energy (the label shown).
type Outcome = (Result<Estimate, String>, String, Option<usize>);

/// A performance under analysis.
pub struct Analysis {
    /// The performance, drawn and played with the prototypes.
    pub figure: Figure,
    /// Where it came from (shown in the panel).
    pub source: String,
    /// The estimate, or why there is none yet.
    pub outcome: Result<Estimate, String>,
    /// How the performance was cut.
    pub how: String,
    /// Cycle by cycle: the prototype nearest in eq. 6's energy, the label shown.
    pub nearest: Option<usize>,
    /// The model key and weight kind the estimate belongs to (estimated again when either
    /// changes).
    estimated_for: Option<AnalysisKey>,
    /// The estimate being made, keyed by its model.
    job: Option<Job<Outcome, AnalysisKey>>,
    /// The occurrences of the model's primitives in the recording as opened (a long session
    /// holds several), one of which may be the performance analysed.
    pub occurrences: Occurrences,
}

/// What an estimate depends on: the model and whether the weights are convex.
#[derive(Debug, Clone, PartialEq)]
struct AnalysisKey {
    model: ModelKey,
    convex: bool,
}

impl Analysis {
    /// The analysis section of the side panel: the estimate's bars, overall and per primitive,
    /// and "Use these weights".
    pub fn ui(&self, ui: &mut egui::Ui, view: &PanelView) -> Option<Action> {
        let analysis = self;
        ui.separator();
        ui.heading("Analysis");
        ui.label(format!("performance: {}", analysis.figure.motion.name))
            .on_hover_text(analysis.source.clone());
        let mut command = analysis
            .occurrences
            .ui(ui, view.project.primitive_names.len());
        let names: Vec<(String, egui::Color32)> = view
            .figures
            .iter()
            .map(|f| (f.motion.name.clone(), f.color32()))
            .collect();
        let primitive_names = view.project.primitive_names.clone();
        let extrapolated = analysis.outcome.as_ref().is_ok_and(|e| {
            e.primitives
                .iter()
                .flat_map(|p| &p.weights)
                .any(|w| !(0.0..=1.0).contains(w))
        });
        match &analysis.outcome {
            Err(message) if analysis.job.is_some() => {
                ui.horizontal(|ui| {
                    ui.spinner();
                    ui.label(message);
                });
                ui.ctx()
                    .request_repaint_after(std::time::Duration::from_millis(100));
            }
            Err(message) => {
                ui.colored_label(egui::Color32::from_rgb(255, 200, 0), message);
            }
            Ok(e) => {
                if let Some(best) = analysis.nearest.or_else(|| most_weighted(&e.weights)) {
                    let name = names.get(best).map_or("?", |n| n.0.as_str());
                    // A residual of 1 or more is not "explained 0 %": the performance lies
                    // outside what any blend of the prototypes reaches, which is worth saying.
                    let fit = if e.residual < 1.0 {
                        format!(
                            "explained {:.0} % (residual {:.3})",
                            100.0 * e.explained,
                            e.residual
                        )
                    } else if analysis.nearest.is_some() {
                        // Cycle by cycle: over the prototypes' cycles' variation.
                        format!(
                            "outside every blend (residual {:.3}: further from the best one \
                             than the prototypes' cycles are from their mean)",
                            e.residual
                        )
                    } else {
                        format!(
                            "outside every blend (residual {:.3}: the best one leaves more \
                             than the performance's own variation)",
                            e.residual
                        )
                    };
                    ui.label(format!("most like {name}; {fit}; {}", analysis.how))
                        .on_hover_text(
                            "Residual: the energy no weights explain, over the prototypes' own \
                             variation (of their cycles about their mean for walks and runs; \
                             the performance's own spatial variation, eq. 6, otherwise)",
                        );
                }
                weight_bars(ui, &e.weights, &names);
                // The actions before the per-primitive rows, which may be many.
                ui.horizontal(|ui| {
                    if ui
                        .button("Use these weights")
                        .on_hover_text(
                            "The result reproduces the performance as far as the model can; \
                             push the sliders further for a caricature (one undo step)",
                        )
                        .clicked()
                    {
                        command = Some(Action::UseEstimatedWeights {
                            free_sliders: extrapolated,
                        });
                    }
                    if ui.button("Close").clicked() {
                        command = Some(Action::CloseAnalysis);
                    }
                });
                ui.label(if analysis.nearest.is_some() {
                    "per cycle (bar: the weights stacked in the prototypes' colours)"
                } else {
                    "per primitive (bar: the weights stacked in the prototypes' colours)"
                });
                for p in &e.primitives {
                    let title = primitive_names
                        .get(p.primitive)
                        .cloned()
                        .unwrap_or_else(|| format!("{}", p.primitive + 1));
                    stacked_bar(ui, &title, p.residual, &p.weights, &names);
                }
            }
        }
        command
    }

    /// Analyses `performance` instead (an occurrence of the recording), from the start.
    pub fn restart(&mut self, performance: crate::Motion) {
        let color = self.figure.color;
        self.figure = Figure::new(performance, 5);
        self.figure.color = color;
        self.outcome = Err("waiting for the model".into());
        self.how.clear();
        self.nearest = None;
        self.estimated_for = None;
        self.job = None;
    }

    /// Takes the background job's outcome for `key` (`None`: the job died).
    fn take(&mut self, key: AnalysisKey, outcome: Option<Outcome>) {
        let (estimate, how, nearest) =
            outcome.unwrap_or_else(|| (Err("the analysis stopped".into()), String::new(), None));
        self.outcome = estimate;
        self.how = how;
        self.nearest = nearest;
        self.estimated_for = Some(key);
    }
}

impl HstmmApp {
    /// Opens `path` as a performance to analyse (File > Analyse performance…); it is read in
    /// the background.
    pub fn analyse_performance(&mut self, path: &Path) {
        self.load(
            Purpose::Performance,
            Request {
                path: path.to_path_buf(),
                units: self.bvh_units,
                columns: None,
            },
        );
    }

    /// The performance read from `path` joins the scene and its analysis starts.
    pub(super) fn start_analysis(&mut self, path: &Path, motion: crate::Motion) {
        let occurrences = Occurrences::new(path.to_path_buf(), std::sync::Arc::new(motion.clone()));
        let mut figure = Figure::new(motion, 5);
        figure.color = [0.85, 0.85, 0.85, 1.0];
        self.session.analysis = Some(Analysis {
            figure,
            source: path.display().to_string(),
            outcome: Err("waiting for the model".into()),
            how: String::new(),
            nearest: None,
            estimated_for: None,
            job: None,
            occurrences,
        });
        self.update_analysis();
        self.layout();
    }

    /// Takes a finished estimate, and starts one in the background when the model has changed
    /// since the last (cutting the performance and refining its cuts takes seconds).
    pub(super) fn update_analysis(&mut self) {
        self.refresh_occurrences();
        let Some(analysis) = self.session.analysis.as_mut() else {
            return;
        };
        analysis.occurrences.update(false);
        if let Some(k) = analysis.occurrences.take_reslice() {
            // The occurrence analysed, found again at other frames by a new search.
            self.analyse_occurrence(k);
            return;
        }
        if let Some((key, outcome)) = Job::take_finished(&mut analysis.job) {
            analysis.take(key, outcome);
        }
        let Some((model_key, model, alignment, plan)) = self
            .session
            .morph
            .model
            .as_ref()
            .map(|(k, b)| (k, &b.model, &b.finishing.alignment, b.plan.clone()))
        else {
            return;
        };
        // The model and the kind of weights (convex sliders: convex estimate).
        let key = AnalysisKey {
            model: model_key.clone(),
            convex: self.weights.convex,
        };
        let pending = analysis.job.as_ref().is_some_and(|j| j.key == key);
        if analysis.estimated_for.as_ref() == Some(&key) || pending {
            return;
        }
        let p = &self.editor.project;
        let mut params = HierarchyParams::default();
        params.correspondence.lambda = p.lambda;
        let model = model.clone();
        // In the frame the model's prototypes were brought to, and as recorded.
        let recorded = analysis.figure.motion.clone();
        let performance = match self.session.figures.first() {
            Some(first) => alignment.performance(&first.motion, &recorded),
            None => recorded.clone(),
        };
        // The roots' travel, with the bodies aligned frame by frame.
        let performance_track = self
            .session
            .figures
            .first()
            .and_then(|first| alignment.performance_track(&first.motion, &recorded));
        let prototype_tracks = alignment.prototype_tracks().map(<[_]>::to_vec);
        let (motions, cuts) = super::result::prototypes_and_cuts(&self.session.figures, p);
        let names: Vec<String> = motions.iter().map(|m| m.name.clone()).collect();
        let points = match (p.characteristic_points.is_empty(), motions.first()) {
            (true, Some(first)) => crate::editor::auto_segment::default_points(first),
            _ => p.characteristic_points.clone(),
        };
        let segmentation = p.segmentation;
        // Convex sliders, convex estimate; free sliders allow extrapolated weights.
        let options = EstimateParams {
            convex: self.weights.convex,
            ..EstimateParams::default()
        };
        analysis.outcome = Err("analysing…".into());
        analysis.job = Some(Job::spawn(key, 1, move |progress| {
            let outcome = match &plan {
                // Walks laid out in cycles: the performance cycle by cycle.
                Some(plan) => cycle_outcome(
                    crate::estimate::analyse_cycles(
                        &model,
                        &params,
                        plan,
                        &recorded,
                        &performance,
                        crate::estimate::Travel::of(
                            prototype_tracks.as_deref(),
                            performance_track.as_deref(),
                        ),
                        &options,
                    ),
                    &names,
                ),
                None => match segment_and_estimate(
                    &model,
                    &params,
                    &motions,
                    &cuts,
                    &points,
                    crate::estimate::Performance {
                        as_recorded: &recorded,
                        in_model_frame: &performance,
                    },
                    &segmentation,
                    &options,
                ) {
                    Ok(a) => {
                        let how = a.how(&names);
                        (Ok(a.estimate), how, None)
                    }
                    Err(e) => (Err(e), String::new(), None),
                },
            };
            progress.store(1, std::sync::atomic::Ordering::Relaxed);
            outcome
        }));
    }

    /// Blocks until the analysis is done (tests, scripted runs).
    pub fn wait_for_analysis(&mut self) {
        self.wait_for_loading();
        self.update_analysis();
        if let Some(analysis) = self.session.analysis.as_mut() {
            analysis.occurrences.update(true);
        }
        // A search superseded while it ran gives way to one with the prototypes as they are.
        self.refresh_occurrences();
        if let Some(analysis) = self.session.analysis.as_mut() {
            analysis.occurrences.update(true);
        }
        // The occurrence analysed, found again at other frames: sliced again.
        self.update_analysis();
        if let Some(analysis) = self.session.analysis.as_mut() {
            if let Some(job) = analysis.job.take() {
                let outcome = job.wait();
                analysis.take(job.key, outcome);
            }
        }
    }

    /// The command that gives every primitive the performance's estimated weights.
    pub fn use_estimated_weights(&self) -> Option<Command> {
        let e = self.session.analysis.as_ref()?.outcome.as_ref().ok()?;
        // Cycles: every cycle of the result gets the weights summed over the performance's.
        if crate::editor::cycle_layout::is_cycle_layout(&self.editor.project) {
            return Some(Command::SetWeights {
                primitive: None,
                weights: e.weights.clone(),
            });
        }
        Some(Command::Batch(
            e.primitives
                .iter()
                .map(|p| Command::SetWeights {
                    primitive: Some(p.primitive),
                    weights: p.weights.clone(),
                })
                .collect(),
        ))
    }
}

/// A cycle-by-cycle analysis as the panel shows estimates: one row per cycle (its slot's
/// primitive, its frames, weights and residual), the weights summed over the cycles, and how it
/// was labelled: by the prototype nearest in eq. 6's energy, beside the most weighted.
fn cycle_outcome(
    analysed: Result<crate::estimate::CycleAnalysis, crate::estimate::EstimateError>,
    names: &[String],
) -> Outcome {
    let a = match analysed {
        Ok(a) => a,
        Err(e) => return (Err(e.to_string()), String::new(), None),
    };
    let name = |k: Option<usize>| k.and_then(|k| names.get(k)).map_or("?", String::as_str);
    let primitives = a
        .cycles
        .iter()
        .map(|c| crate::estimate::PrimitiveEstimate {
            primitive: c.primitive.unwrap_or(0),
            start: c.start,
            end: c.end,
            weights: c.weights.clone(),
            residual: c.residual,
            explained: (1.0 - c.residual).max(0.0),
            unexplained_energy: c.residual,
            variation: 1.0,
        })
        .collect();
    let how = format!(
        "{} cycles; nearest in eq. 6 energy: {} (the label), most weighted: {}{}{}{}",
        a.cycles.len(),
        name(a.nearest()),
        name(most_weighted(&a.weights)),
        if a.travel {
            "; the root's travel compared"
        } else {
            ""
        },
        if a.support {
            "; the feet's support compared"
        } else {
            ""
        },
        a.whole
            .as_ref()
            .map(|w| format!("; fitted as one clip ({w})"))
            .unwrap_or_default()
    );
    let estimate = Estimate {
        primitives,
        weights: a.weights.clone(),
        residual: a.residual,
        explained: (1.0 - a.residual).max(0.0),
    };
    (Ok(estimate), how, a.nearest())
}

/// A bar per prototype in its colour, with the weight and the name.
fn weight_bars(ui: &mut egui::Ui, weights: &[f64], names: &[(String, egui::Color32)]) {
    for (w, (name, color)) in weights.iter().zip(names) {
        ui.horizontal(|ui| {
            let (rect, _) = ui.allocate_exact_size(egui::vec2(BAR_PX, 10.0), egui::Sense::hover());
            let painter = ui.painter();
            painter.rect_filled(rect, 0.0, egui::Color32::from_gray(45));
            let width = (w.clamp(0.0, 1.0) as f32) * BAR_PX;
            let bar = egui::Rect::from_min_size(rect.min, egui::vec2(width, rect.height()));
            painter.rect_filled(bar, 0.0, *color);
            ui.label(format!("{w:.2} {name}"));
        });
    }
}

/// One primitive: its name, the weights as one stacked bar (negative weights count as 0 in
/// the bar; the tooltip has the numbers) and the residual.
fn stacked_bar(
    ui: &mut egui::Ui,
    title: &str,
    residual: f64,
    weights: &[f64],
    names: &[(String, egui::Color32)],
) {
    ui.horizontal(|ui| {
        let (rect, response) =
            ui.allocate_exact_size(egui::vec2(BAR_PX, 10.0), egui::Sense::hover());
        let painter = ui.painter();
        painter.rect_filled(rect, 0.0, egui::Color32::from_gray(45));
        let total: f64 = weights.iter().map(|w| w.max(0.0)).sum::<f64>().max(1e-12);
        let mut x = rect.left();
        for (w, (_, color)) in weights.iter().zip(names) {
            let width = (w.max(0.0) / total) as f32 * BAR_PX;
            let piece = egui::Rect::from_min_size(
                egui::pos2(x, rect.top()),
                egui::vec2(width, rect.height()),
            );
            painter.rect_filled(piece, 0.0, *color);
            x += width;
        }
        let numbers: Vec<String> = weights
            .iter()
            .zip(names)
            .map(|(w, (n, _))| format!("{n} {w:.3}"))
            .collect();
        response.on_hover_text(numbers.join("\n"));
        let most = most_weighted(weights)
            .and_then(|k| names.get(k))
            .map_or("?", |n| n.0.as_str());
        ui.label(format!("{title}: like {most} · residual {residual:.3}"));
    });
}
