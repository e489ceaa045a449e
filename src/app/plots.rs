//! Plots sharing the playback cursor (egui_plot): a chosen coordinate of the prototypes and the
//! result over time with the result's primitive boundaries and the key features (Figs. 4, 5), and
//! the correspondence fields τ(t) and ξ(t) of every prototype against the reference (Fig. 3).

use eframe::egui;

use super::panel::{Action, PanelView};
use super::scene::display;
use super::track_paint::CONTACT_COLORS;
use crate::editor::playback::Sync;

/// The plot panel's choices: which point and axis the trajectory plot shows.
pub struct PlotState {
    pub point: String,
    pub axis: usize,
}

impl Default for PlotState {
    fn default() -> Self {
        Self {
            point: String::new(),
            axis: 1,
        }
    }
}

/// Which plot the plot panel shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum PlotTab {
    Trajectory,
    Fields,
    Segmentation,
}

/// One figure's line: name, colour, width, points, key-feature marks.
type Series = (String, egui::Color32, f32, Vec<[f64; 2]>, Vec<[f64; 2]>);

/// The file axis (and its sign) shown as display axis `axis` (the display is Y up).
fn file_axis(motion: &crate::Motion, axis: usize) -> (usize, f64) {
    match (motion.up_axis, axis) {
        (crate::motion::UpAxis::Z, 1) => (2, 1.0),
        (crate::motion::UpAxis::Z, 2) => (1, -1.0),
        _ => (axis, 1.0),
    }
}

impl PlotState {
    /// The plot panel's tabs and point chooser, and the trajectory or field plots (the δ
    /// inspector of the third tab is the segmentation panel's).
    pub fn ui(&mut self, ui: &mut egui::Ui, view: &PanelView, tab: &mut PlotTab) -> Option<Action> {
        ui.horizontal(|ui| {
            for (this, label, tip) in [
                (
                    PlotTab::Trajectory,
                    "Trajectory",
                    "A coordinate over time (Figs. 4, 5)",
                ),
                (
                    PlotTab::Fields,
                    "τ and ξ",
                    "Correspondence fields against the reference (Fig. 3)",
                ),
                (
                    PlotTab::Segmentation,
                    "δ inspector",
                    "Segmentation distance over window positions (Fig. 8)",
                ),
            ] {
                ui.selectable_value(&mut *tab, this, label)
                    .on_hover_text(tip);
            }
            ui.separator();
            self.point_chooser(ui, view);
        });
        match *tab {
            PlotTab::Trajectory => self.trajectory_plot(ui, view),
            PlotTab::Fields => self.fields_plot(ui, view),
            PlotTab::Segmentation => {}
        }
        None
    }

    fn point_chooser(&mut self, ui: &mut egui::Ui, view: &PanelView) {
        let Some(first) = view.figures.first() else {
            return;
        };
        let names = first.motion.point_names().to_vec();
        if names.is_empty() {
            return;
        }
        if !names.contains(&self.point) {
            self.point = names
                .iter()
                .find(|n| n.contains("FIN") || n.contains("Hand") || *n == "pen")
                .cloned()
                .unwrap_or_else(|| names[0].clone());
        }
        egui::ComboBox::from_label("point")
            .selected_text(&self.point)
            .show_ui(ui, |ui| {
                for n in &names {
                    ui.selectable_value(&mut self.point, n.clone(), n);
                }
            });
        for (axis, label) in ["x", "y", "z"].iter().enumerate() {
            ui.radio_value(&mut self.axis, axis, *label)
                .on_hover_text("Display axis (y is up)");
        }
    }

    /// Cursor x in the trajectory plot's units.
    fn cursor_x(view: &PanelView) -> f64 {
        match view.playback.sync {
            Sync::Normalized => view.playback.fraction(),
            Sync::Absolute => view.playback.time_s(),
        }
    }

    fn trajectory_plot(&mut self, ui: &mut egui::Ui, view: &PanelView) {
        let normalized = view.playback.sync == Sync::Normalized;
        let x_of = |frame: f64, frames: usize, fps: f64| {
            if normalized {
                frame / frames.saturating_sub(1).max(1) as f64
            } else {
                frame / fps
            }
        };
        let features = view.key_features;
        let series: Vec<Series> = view
            .all_figures()
            .enumerate()
            .filter(|(_, f)| f.visible)
            .filter_map(|(i, f)| {
                let p = f.motion.point_index(&self.point)?;
                let m = &f.motion;
                let value = |k: usize| {
                    m.position(k, p).map(|x| {
                        [
                            x_of(k as f64, m.frame_count(), m.fps()),
                            display(m, x)[self.axis],
                        ]
                    })
                };
                // At most ~500 points a series: the plot is a few hundred pixels wide.
                let step = (m.frame_count() / 500).max(1);
                let points = (0..m.frame_count())
                    .step_by(step)
                    .filter_map(value)
                    .collect();
                let marks = features
                    .get(i)
                    .filter(|_| i < view.figures.len())
                    .map(|fs| fs.iter().filter_map(|&k| value(k)).collect())
                    .unwrap_or_default();
                let width = if f.highlighted { 2.5 } else { 1.5 };
                Some((m.name.clone(), f.color32(), width, points, marks))
            })
            .collect();
        let result = view
            .morph
            .result
            .as_ref()
            .map(|r| (r.motion.frame_count(), r.motion.fps()));
        let boundaries = view.morph.boundaries.clone();
        // The result's foot contacts, drawn over its curve: one stretch per contact.
        let contacts: Vec<(usize, String, Vec<[f64; 2]>)> =
            match (&view.morph.result, &view.morph.contacts) {
                (Some(r), Some(report)) => {
                    let m = &r.motion;
                    let p = m.point_index(&self.point);
                    let axis = self.axis;
                    report
                        .legs
                        .iter()
                        .enumerate()
                        .flat_map(|(l, leg)| {
                            leg.intervals.iter().map(move |&(a, b)| {
                                let points = (a..=b.min(m.frame_count().saturating_sub(1)))
                                    .filter_map(|k| {
                                        let x = m.position(k, p?)?;
                                        Some([
                                            x_of(k as f64, m.frame_count(), m.fps()),
                                            display(m, x)[axis],
                                        ])
                                    })
                                    .collect();
                                (l, format!("result: {} planted", leg.leg), points)
                            })
                        })
                        .collect()
                }
                _ => Vec::new(),
            };
        let cursor = Self::cursor_x(view);
        egui_plot::Plot::new("trajectory")
            .height(ui.available_height().max(60.0))
            .x_axis_label(if normalized {
                "normalised time"
            } else {
                "time (s)"
            })
            .y_axis_label(format!("{} {} (m)", self.point, ["x", "y", "z"][self.axis]))
            .legend(egui_plot::Legend::default())
            .show(ui, |plot| {
                for (name, color, width, points, marks) in series {
                    plot.line(egui_plot::Line::new(name.clone(), points).stroke((width, color)));
                    if !marks.is_empty() {
                        plot.points(
                            egui_plot::Points::new(format!("{name} key features"), marks)
                                .radius(3.0)
                                .color(color),
                        );
                    }
                }
                for (l, name, points) in contacts {
                    let color = CONTACT_COLORS[l % 2].gamma_multiply(0.7);
                    plot.line(egui_plot::Line::new(name, points).stroke((6.0, color)));
                }
                if let Some((frames, fps)) = result {
                    for &b in &boundaries {
                        plot.vline(
                            egui_plot::VLine::new("result boundaries", x_of(b as f64, frames, fps))
                                .stroke((1.0, egui::Color32::from_gray(120))),
                        );
                    }
                }
                plot.vline(
                    egui_plot::VLine::new("now", cursor)
                        .stroke((1.5, egui::Color32::from_rgb(255, 80, 80))),
                );
            });
    }

    /// τ_p(u) = s_p(u) − u and ξ_p(u) = ζ_p(s_p(u)) − ζ_0(u) of the chosen coordinate, primitive
    /// after primitive in the result's order (x: output segment + reference time u in [0, 1]).
    fn fields_plot(&mut self, ui: &mut egui::Ui, view: &PanelView) {
        let Some(model) = view.morph.model.as_ref().map(|(_, b)| &b.model) else {
            ui.label("The correspondence fields appear when the model is built.");
            return;
        };
        let Some(first) = view.figures.first() else {
            return;
        };
        let (axis, sign) = file_axis(&first.motion, self.axis);
        let Some(point) = model.point_names.iter().position(|n| *n == self.point) else {
            return;
        };
        let dim = point * 3 + axis;
        let order = &crate::editor::cycle_layout::effective_order(view.project);
        let mut tau: Vec<Vec<[f64; 2]>> = vec![Vec::new(); model.prototype_count];
        let mut xi: Vec<Vec<[f64; 2]>> = vec![Vec::new(); model.prototype_count];
        for (i, &q) in order.iter().enumerate() {
            let Some(prim) = model.primitives.get(q) else {
                continue;
            };
            let a = &prim.aligned;
            let n = a.samples;
            let dims = a.dims;
            if dim >= dims {
                continue;
            }
            for p in 0..model.prototype_count {
                for k in 0..n {
                    let u = k as f64 / (n.max(2) - 1) as f64;
                    let s = a.time_maps[p * n + k];
                    tau[p].push([i as f64 + u, s - u]);
                    let warped = a.warped[(p * n + k) * dims + dim];
                    let reference = a.reference[k * dims + dim];
                    xi[p].push([i as f64 + u, sign * (warped - reference)]);
                }
                // A break between segments.
                tau[p].push([f64::NAN, f64::NAN]);
                xi[p].push([f64::NAN, f64::NAN]);
            }
        }
        let colors: Vec<(String, egui::Color32)> = view
            .figures
            .iter()
            .map(|f| (f.motion.name.clone(), f.color32()))
            .collect();
        let names = view.project.primitive_names.clone();
        let segment_x = Self::cursor_segment_x(view);
        let half = (ui.available_height() / 2.0 - 4.0).max(50.0);
        let link = egui::Id::unique("fields x");
        for (title, data, unit) in [
            ("τ(t): temporal shift", tau, "normalised time"),
            (
                "ξ(t): spatial shift of the trend-free segments (eq. 8)",
                xi,
                "m",
            ),
        ] {
            egui_plot::Plot::new(title)
                .height(half)
                .link_axis(link, [true, false])
                .y_axis_label(format!("{title} ({unit})"))
                .x_axis_label("output segment + reference time u")
                .legend(egui_plot::Legend::default())
                .show(ui, |plot| {
                    for (p, points) in data.into_iter().enumerate() {
                        let (name, color) = colors.get(p).cloned().unwrap_or_default();
                        plot.line(egui_plot::Line::new(name, points).stroke((1.5, color)));
                    }
                    for i in 0..=order.len() {
                        plot.vline(
                            egui_plot::VLine::new("segments", i as f64)
                                .stroke((1.0, egui::Color32::from_gray(120))),
                        );
                    }
                    for (i, &q) in order.iter().enumerate() {
                        if let Some(name) = names.get(q) {
                            plot.text(egui_plot::Text::new(
                                "names",
                                egui_plot::PlotPoint::new(i as f64 + 0.5, 0.0),
                                name,
                            ));
                        }
                    }
                    if let Some(x) = segment_x {
                        plot.vline(
                            egui_plot::VLine::new("now", x)
                                .stroke((1.5, egui::Color32::from_rgb(255, 80, 80))),
                        );
                    }
                });
        }
    }

    /// The playback cursor as output segment + fraction of it (the fields' x).
    fn cursor_segment_x(view: &PanelView) -> Option<f64> {
        let r = view.morph.result.as_ref()?;
        let frame = view.frame_of(r);
        let b = &view.morph.boundaries;
        let i = b.windows(2).position(|w| frame >= w[0] && frame <= w[1])?;
        let span = (b[i + 1] - b[i]).max(1) as f64;
        Some(i as f64 + (frame - b[i]) as f64 / span)
    }
}
