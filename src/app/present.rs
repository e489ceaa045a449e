//! Presentation mode (F11, View > Presentation, `hstmm --present ...`): the whole window for the
//! result, framed large and followed, the prototypes as small synced insets beside it, and one
//! big slider along an axis of prototypes (the kata's karatekas in the order of skill), with
//! extrapolation beyond its ends shown as such. ←/→ move the slider, 1-6 apply presets
//! ([`crate::editor::presentation::PRESETS`]), Space plays (looping), Esc leaves. Labels are
//! large enough to read from the back of a room.

use eframe::egui;

use super::camera::OrbitCamera;
use super::renderer::MAX_VIEWS;
use super::scene::Shapes;
use super::HstmmApp;
use crate::editor::presentation::{Axis, PRESETS};

/// Views 2.. are the insets (0: the result, 1: the PA-10 of the editor).
const FIRST_INSET_VIEW: usize = 2;
/// Text sizes (points).
const TITLE_PT: f32 = 30.0;
const LABEL_PT: f32 = 24.0;
const HINT_PT: f32 = 17.0;
/// Height of the strip of insets and of the slider's panel (points).
const INSETS_PT: f32 = 170.0;
const SLIDER_PT: f32 = 150.0;

/// The state of presentation mode.
pub struct Presenter {
    pub axis: Axis,
    /// The insets' cameras, one per prototype, framed on first use.
    insets: Vec<Option<OrbitCamera>>,
    /// The result's camera is framed on the first frame.
    framed: bool,
    /// The axis is chosen again when the number of prototypes changes.
    prototypes: usize,
    /// What the weights are when they are not the axis's at its position: presentation mode
    /// entered with other weights, or a preset that is no point on the axis.
    off_axis: Option<String>,
}

impl Presenter {
    fn new(prototypes: usize, position: f64) -> Self {
        Self {
            axis: Axis::all(prototypes, position),
            insets: vec![None; prototypes],
            framed: false,
            prototypes,
            off_axis: None,
        }
    }
}

impl HstmmApp {
    /// Enters presentation mode (full screen): the axis runs along every prototype in order,
    /// starting where the current weights lie nearest to it.
    pub fn enter_presentation(&mut self, ctx: Option<&egui::Context>) {
        let n = self.session.figures.len();
        let mut presenter = Presenter::new(n, 0.5);
        let (position, on_axis) = self.nearest_axis_position(&presenter.axis);
        presenter.axis.position = position;
        presenter.off_axis = (!on_axis).then(|| {
            "the weights as they were (not on the axis): move the slider to set them".to_string()
        });
        self.presentation = Some(presenter);
        self.playback.looping = true;
        if let Some(ctx) = ctx {
            ctx.send_viewport_cmd(egui::ViewportCommand::Fullscreen(true));
        }
    }

    /// Leaves presentation mode.
    pub fn leave_presentation(&mut self, ctx: Option<&egui::Context>) {
        self.presentation = None;
        if let Some(ctx) = ctx {
            ctx.send_viewport_cmd(egui::ViewportCommand::Fullscreen(false));
        }
        self.frame_focus();
    }

    /// The axis position whose weights are nearest the first primitive's (entering keeps the
    /// weights as they are), and whether every primitive's weights are the axis's there.
    fn nearest_axis_position(&self, axis: &Axis) -> (f64, bool) {
        let weights = &self.editor.project.weights;
        let Some(row) = weights.first() else {
            return (0.5, false);
        };
        let distance = |x: f64| {
            axis.weights_at(row.len(), x)
                .iter()
                .zip(row)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
        };
        let best = (0..=200)
            .map(|k| -0.5 + 2.0 * k as f64 / 200.0)
            .min_by(|a, b| distance(*a).total_cmp(&distance(*b)))
            .unwrap_or(0.5);
        let there = axis.weights_at(row.len(), best);
        let on_axis = weights
            .iter()
            .all(|r| r.iter().zip(&there).all(|(a, b)| (a - b).abs() < 1e-9));
        (best, on_axis)
    }

    /// Keys of presentation mode; true when it was left.
    fn presentation_keys(&mut self, ctx: &egui::Context) -> bool {
        let (left, right, space, escape, f11, digit) = ctx.input(|i| {
            let digits = [
                egui::Key::Num1,
                egui::Key::Num2,
                egui::Key::Num3,
                egui::Key::Num4,
                egui::Key::Num5,
                egui::Key::Num6,
            ];
            (
                i.key_pressed(egui::Key::ArrowLeft),
                i.key_pressed(egui::Key::ArrowRight),
                i.key_pressed(egui::Key::Space),
                i.key_pressed(egui::Key::Escape),
                i.key_pressed(egui::Key::F11),
                digits.iter().position(|k| i.key_pressed(*k)),
            )
        });
        if escape || f11 {
            self.leave_presentation(Some(ctx));
            return true;
        }
        if space {
            self.playback.looping = true;
            self.playback.toggle();
        }
        let steps = i32::from(right) - i32::from(left);
        if steps != 0 {
            self.move_along_axis(steps);
        }
        if let Some(k) = digit {
            self.apply_presentation_preset(k);
        }
        false
    }

    /// Moves the slider `steps` arrow presses and sets every primitive's weights there.
    pub fn move_along_axis(&mut self, steps: i32) {
        let n = self.session.figures.len();
        let Some(p) = self.presentation.as_mut() else {
            return;
        };
        p.axis.step(steps);
        p.off_axis = None;
        let command = p.axis.command(n);
        self.edit(command);
    }

    /// Applies preset `k` (0-based: number key k + 1).
    pub fn apply_presentation_preset(&mut self, k: usize) {
        let n = self.session.figures.len();
        let primitives = self.editor.project.primitive_names.len();
        let (Some(p), Some((preset, _))) = (self.presentation.as_mut(), PRESETS.get(k)) else {
            return;
        };
        let command = p.axis.apply_preset(*preset, n, primitives);
        p.off_axis = match preset {
            crate::editor::presentation::Preset::At(_) => None,
            _ => PRESETS.get(k).map(|(_, name)| name.to_string()),
        };
        self.edit(command);
    }

    /// Draws presentation mode over the whole window; `keys`: its keys are read (not in the
    /// frame it was entered, whose keys were the editor's).
    pub(super) fn presentation_ui(&mut self, ui: &mut egui::Ui, keys: bool) {
        let ctx = ui.ctx().clone();
        if keys && self.presentation_keys(&ctx) {
            return;
        }
        let n = self.session.figures.len();
        if let Some(p) = self.presentation.as_mut() {
            if p.prototypes != n {
                let position = p.axis.position;
                *p = Presenter::new(n, position);
            }
        }
        egui::Panel::top("present title").show(ui, |ui| self.presentation_title(ui));
        egui::Panel::bottom("present slider")
            .exact_size(SLIDER_PT)
            .show(ui, |ui| self.presentation_slider(ui));
        egui::Panel::bottom("present insets")
            .exact_size(INSETS_PT)
            .show(ui, |ui| self.presentation_insets(ui));
        egui::CentralPanel::default().show(ui, |ui| self.presentation_stage(ui));
    }

    fn presentation_title(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let title = self
                .project_path
                .as_ref()
                .and_then(|p| p.file_stem())
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "hstmm".into());
            ui.label(egui::RichText::new(title).size(TITLE_PT).strong());
            ui.separator();
            ui.label(
                egui::RichText::new("Left/Right move   1-6 presets   Space play   Esc leave")
                    .size(HINT_PT)
                    .weak(),
            );
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                if ui
                    .button(egui::RichText::new("Leave").size(HINT_PT))
                    .clicked()
                {
                    let ctx = ui.ctx().clone();
                    self.leave_presentation(Some(&ctx));
                }
                ui.menu_button(egui::RichText::new("Axis").size(HINT_PT), |ui| {
                    self.axis_menu(ui)
                });
                ui.menu_button(egui::RichText::new("Presets").size(HINT_PT), |ui| {
                    for (k, (_, name)) in PRESETS.iter().enumerate() {
                        if ui.button(format!("{}: {name}", k + 1)).clicked() {
                            self.apply_presentation_preset(k);
                        }
                    }
                });
            });
        });
    }

    /// The prototypes' names, in order.
    fn prototype_names(&self) -> Vec<String> {
        let figures = &self.session.figures;
        figures.iter().map(|f| f.motion.name.clone()).collect()
    }

    /// Which prototypes the axis runs along, in order.
    fn axis_menu(&mut self, ui: &mut egui::Ui) {
        let names = self.prototype_names();
        let Some(p) = self.presentation.as_mut() else {
            return;
        };
        ui.label("The slider runs along these prototypes, in this order:");
        for (k, name) in names.iter().enumerate() {
            let mut on = p.axis.prototypes.contains(&k);
            if ui.checkbox(&mut on, name).changed() {
                if on {
                    p.axis.prototypes.push(k);
                    p.axis.prototypes.sort_unstable();
                } else if p.axis.prototypes.len() > 2 {
                    p.axis.prototypes.retain(|&q| q != k);
                }
            }
        }
        if ui.button("Reverse").clicked() {
            p.axis.prototypes.reverse();
        }
    }

    /// The big slider and its labels.
    fn presentation_slider(&mut self, ui: &mut egui::Ui) {
        let names = self.prototype_names();
        let Some(p) = self.presentation.as_ref() else {
            return;
        };
        let axis = p.axis.clone();
        let first = axis.prototypes.first().and_then(|&k| names.get(k));
        let last = axis.prototypes.last().and_then(|&k| names.get(k));
        let here = p
            .off_axis
            .clone()
            .unwrap_or_else(|| axis_label(&axis, &names));
        ui.add_space(8.0);
        ui.vertical_centered(|ui| {
            let text = egui::RichText::new(here).size(LABEL_PT).strong();
            if axis.extrapolated() {
                ui.label(text.color(egui::Color32::from_rgb(255, 170, 40)));
            } else {
                ui.label(text);
            }
        });
        let mut position = axis.position;
        let beyond = crate::editor::presentation::BEYOND;
        ui.spacing_mut().slider_width = (ui.available_width() - 60.0).max(200.0);
        ui.spacing_mut().interact_size.y = 40.0;
        let slider = ui
            .vertical_centered(|ui| {
                ui.add(
                    egui::Slider::new(&mut position, -beyond..=1.0 + beyond)
                        .show_value(false)
                        .text(""),
                )
            })
            .inner;
        slider.widget_info(|| egui::WidgetInfo::slider(true, position, "presentation axis"));
        // The prototypes' places on the track, the ends named, the regions beyond tinted.
        let r = slider.rect;
        let x = |t: f64| r.left() + ((t + beyond) / (1.0 + 2.0 * beyond)) as f32 * r.width();
        let painter = ui.painter();
        let tint = egui::Color32::from_rgba_unmultiplied(255, 170, 40, 40);
        for (a, b) in [(-beyond, 0.0), (1.0, 1.0 + beyond)] {
            painter.rect_filled(
                egui::Rect::from_x_y_ranges(x(a)..=x(b), r.y_range()),
                4.0,
                tint,
            );
        }
        let chain = axis.prototypes.len();
        let text = ui.visuals().text_color();
        for k in 0..chain {
            let t = k as f64 / chain.saturating_sub(1).max(1) as f64;
            let at = egui::pos2(x(t), r.bottom());
            painter.line_segment(
                [at - egui::vec2(0.0, 10.0), at + egui::vec2(0.0, 4.0)],
                egui::Stroke::new(2.0, text),
            );
            let label = if k == 0 {
                first.cloned().unwrap_or_default()
            } else if k + 1 == chain {
                last.cloned().unwrap_or_default()
            } else {
                (k + 1).to_string()
            };
            painter.text(
                at + egui::vec2(0.0, 6.0),
                egui::Align2::CENTER_TOP,
                label,
                egui::FontId::proportional(if k == 0 || k + 1 == chain {
                    LABEL_PT
                } else {
                    HINT_PT
                }),
                text,
            );
        }
        for (t, side) in [
            (-beyond * 0.5, "extrapolated"),
            (1.0 + beyond * 0.5, "extrapolated"),
        ] {
            painter.text(
                egui::pos2(x(t), r.center().y),
                egui::Align2::CENTER_CENTER,
                side,
                egui::FontId::proportional(HINT_PT),
                egui::Color32::from_rgb(255, 170, 40),
            );
        }
        let changed = slider.changed();
        if changed {
            let n = names.len();
            if let Some(p) = self.presentation.as_mut() {
                p.axis.position = position;
                p.off_axis = None;
                let command = p.axis.command(n);
                self.edit_in_gesture(command, Some(PRESENT_GESTURE));
            }
        }
    }

    /// The prototypes, small and in sync, each framed on itself.
    fn presentation_insets(&mut self, ui: &mut egui::Ui) {
        let n = self.session.figures.len().min(MAX_VIEWS - FIRST_INSET_VIEW);
        if n == 0 {
            return;
        }
        let full = ui.available_rect_before_wrap();
        let width = full.width() / n as f32;
        for k in 0..n {
            let rect = egui::Rect::from_min_size(
                full.min + egui::vec2(width * k as f32, 0.0),
                egui::vec2(width - 6.0, full.height()),
            );
            let figure = &self.session.figures[k];
            let frame = self.frame_of(figure);
            let aspect = rect.width() as f64 / rect.height().max(1.0) as f64;
            let bounds = figure.pose_bounds(frame);
            let mut shapes = Shapes::default();
            let mut shown = figure.clone();
            shown.visible = true;
            shown.shapes(frame, self.state.figure_style, &mut shapes);
            let name = figure.motion.name.clone();
            let color = figure.color32();
            let Some(p) = self.presentation.as_mut() else {
                return;
            };
            let camera = p.insets.get_mut(k).and_then(|c| {
                if c.is_none() {
                    let mut cam = self.camera;
                    if let Some((lo, hi)) = bounds {
                        cam.frame_tight(lo, hi, aspect, 0.75);
                    }
                    *c = Some(cam);
                }
                c.as_mut()
            });
            let Some(camera) = camera else {
                continue;
            };
            if let Some((lo, hi)) = bounds {
                camera.follow((lo + hi) * 0.5, 1.0, 1e3);
            }
            let camera = *camera;
            let eye = camera.eye().as_vec3();
            super::renderer::sort_capsules_back_to_front(&mut shapes.capsules, eye);
            super::viewport::paint_view(
                self.gpu.has_gpu,
                ui,
                rect,
                &camera,
                FIRST_INSET_VIEW + k,
                shapes,
            );
            ui.painter().text(
                rect.center_bottom() - egui::vec2(0.0, 2.0),
                egui::Align2::CENTER_BOTTOM,
                name,
                egui::FontId::proportional(HINT_PT),
                color,
            );
        }
    }

    /// The result, large, framed on itself and followed.
    fn presentation_stage(&mut self, ui: &mut egui::Ui) {
        let rect = ui.available_rect_before_wrap();
        let aspect = rect.width() as f64 / rect.height().max(1.0) as f64;
        let Some(result) = self.session.morph.result.as_ref() else {
            ui.centered_and_justified(|ui| {
                ui.label(egui::RichText::new("building the morph…").size(LABEL_PT));
            });
            return;
        };
        let frame = self.frame_of(result);
        let bounds = result.pose_bounds(frame);
        let mut shapes = Shapes::default();
        let mut shown = result.clone();
        shown.visible = true;
        shown.shapes(frame, self.state.figure_style, &mut shapes);
        if self.state.trail {
            shown.trail(frame, 1.5, &mut shapes.lines);
        }
        let grid_color = super::viewport::grid_color(self.state.dark);
        if let Some((lo, hi)) = bounds {
            let (glo, ghi) = (lo - glam::DVec3::splat(1.5), hi + glam::DVec3::splat(1.5));
            let mut grid = Vec::new();
            super::scene::grid(glo, ghi, 0.5, grid_color, &mut grid);
            grid.append(&mut shapes.lines);
            shapes.lines = grid;
        }
        let dt = ui.input(|i| i.stable_dt as f64);
        let mut camera = self.camera;
        if let (Some(p), Some((lo, hi))) = (self.presentation.as_mut(), bounds) {
            if !p.framed {
                camera.frame_tight(lo, hi, aspect, 0.8);
                p.framed = true;
            } else {
                camera.follow((lo + hi) * 0.5, dt, 3.0);
            }
        }
        self.camera = camera;
        let eye = camera.eye().as_vec3();
        super::renderer::sort_capsules_back_to_front(&mut shapes.capsules, eye);
        self.viewport_rect = Some(rect);
        super::viewport::paint_view(self.gpu.has_gpu, ui, rect, &camera, 0, shapes);
        ui.painter().text(
            rect.left_top() + egui::vec2(12.0, 8.0),
            egui::Align2::LEFT_TOP,
            "result",
            egui::FontId::proportional(TITLE_PT),
            ui.visuals().strong_text_color(),
        );
    }
}

/// The gesture id of the big slider's drags (one undo step per drag).
const PRESENT_GESTURE: u64 = 0x5052_4553;

/// What the position on `axis` stands for: a prototype's name, or between two, or beyond an end.
fn axis_label(axis: &Axis, names: &[String]) -> String {
    let chain = &axis.prototypes;
    let name = |k: usize| {
        chain
            .get(k)
            .and_then(|&p| names.get(p))
            .map_or("?", String::as_str)
    };
    if chain.len() < 2 {
        return name(0).to_string();
    }
    let segments = (chain.len() - 1) as f64;
    let x = axis.position * segments;
    if axis.position > 1.0 {
        return format!(
            "beyond {} (extrapolated, {:+.0} %)",
            name(chain.len() - 1),
            100.0 * (axis.position - 1.0)
        );
    }
    if axis.position < 0.0 {
        return format!(
            "beyond {} (extrapolated, {:+.0} %)",
            name(0),
            100.0 * axis.position
        );
    }
    let k = (x.round() as usize).min(chain.len() - 1);
    if (x - k as f64).abs() < 0.05 {
        return name(k).to_string();
    }
    let lower = x.floor() as usize;
    let t = x - lower as f64;
    format!(
        "{:.0} % {} · {:.0} % {}",
        100.0 * (1.0 - t),
        name(lower),
        100.0 * t,
        name(lower + 1)
    )
}
