//! The PA-10 preview (section 5): a second viewport with the arm, drawn from its DH kinematics,
//! following the retargeted pen path of the current result in sync with playback, its pen trace
//! on the drawing plane, an α slider (eq. 19) and the two Fig. 16 plots (joint velocity and
//! elbow error over time).

use eframe::egui;

use super::camera::OrbitCamera;
use super::panel::{Action, PanelView};
use crate::editor::command::Command;
use crate::editor::project;

/// The PA-10 view's id in the renderer.
pub const ROBOT_VIEW: usize = 1;

/// The PA-10 panel's own state: its camera, framed on the arm the first time it is drawn.
pub struct RobotPanel {
    pub camera: OrbitCamera,
    framed: bool,
}

impl Default for RobotPanel {
    fn default() -> Self {
        Self {
            camera: OrbitCamera::from_view(&project::View::default()),
            framed: false,
        }
    }
}

impl RobotPanel {
    /// The PA-10 panel: the arm, α, and the Fig. 16 plots.
    pub fn ui(&mut self, ui: &mut egui::Ui, view: &PanelView) -> Option<Action> {
        ui.heading("PA-10");
        let Some((frame, fps)) = view
            .morph
            .robot
            .as_ref()
            .map(|r| (view.frame_of(r), r.motion.fps()))
        else {
            ui.label("The arm writes the result of writing prototypes (finger marker RFIN).");
            return None;
        };
        let height = (ui.available_height() * 0.5).max(120.0);
        let (rect, response) = ui.allocate_exact_size(
            egui::vec2(ui.available_width(), height),
            egui::Sense::click_and_drag(),
        );
        let response = response.on_hover_text("Drag to orbit, right-drag to pan, scroll to zoom");
        self.camera_input(&response, rect);
        self.draw_robot(ui, view, rect, frame);
        let mut alpha = view.project.alpha;
        let mut action = None;
        let slider = ui
            .add(
                egui::Slider::new(&mut alpha, 0.001..=10.0)
                    .logarithmic(true)
                    .text("α"),
            )
            .on_hover_text(
                "Weight of the joint-velocity term against the elbow posture (eq. 19): larger α \
                 moves the joints less and follows the writer's elbow less",
            );
        if slider.changed() {
            action = Some(Action::Edit {
                command: Command::SetAlpha(alpha),
                gesture: slider.dragged().then(|| slider.id.value()),
            });
        }
        let Some(r) = view.morph.retargeting.as_ref() else {
            return action;
        };
        let now = frame as f64 / fps;
        ui.label(format!(
            "mean joint step {:.4} rad, mean elbow error {:.4}, {} unreachable, limits {}",
            mean(&r.joint_velocity),
            mean(&r.elbow_error),
            r.unreachable.len(),
            if r.limits_ok { "held" } else { "VIOLATED" }
        ))
        .on_hover_text(format!("The start posture settled on eq. 18: {}", r.start));
        let series = |v: &[f64]| -> Vec<[f64; 2]> {
            v.iter()
                .enumerate()
                .map(|(i, &x)| [i as f64 / fps, x])
                .collect()
        };
        let plot_h = ((ui.available_height() - 48.0) / 2.0).max(50.0);
        let link = egui::Id::unique("fig16 x");
        for (title, values, unit) in [
            (
                "joint velocity",
                series(&r.joint_velocity),
                "|Δq| (rad/sample)",
            ),
            ("elbow error", series(&r.elbow_error), "|e_d − e_r|"),
        ] {
            ui.label(title);
            egui_plot::Plot::new(title)
                .height(plot_h)
                .link_axis(link, [true, false])
                .x_axis_label("time (s)")
                .y_axis_label(unit)
                .show(ui, |plot| {
                    plot.line(
                        egui_plot::Line::new(title, values)
                            .stroke((1.5, egui::Color32::from_rgb(230, 210, 80))),
                    );
                    plot.vline(
                        egui_plot::VLine::new("now", now)
                            .stroke((1.5, egui::Color32::from_rgb(255, 80, 80))),
                    );
                });
        }
        action
    }

    fn camera_input(&mut self, response: &egui::Response, rect: egui::Rect) {
        let delta = response.drag_delta();
        if response.dragged_by(egui::PointerButton::Primary) {
            self.camera.orbit(delta.x as f64, delta.y as f64);
        } else if response.dragged_by(egui::PointerButton::Secondary) {
            self.camera
                .pan(delta.x as f64, delta.y as f64, rect.height() as f64);
        }
        if response.hovered() {
            let scroll = response.ctx.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.camera.zoom(scroll as f64);
            }
        }
    }

    fn draw_robot(&mut self, ui: &mut egui::Ui, view: &PanelView, rect: egui::Rect, frame: usize) {
        let Some(robot) = view.morph.robot.as_ref() else {
            return;
        };
        // The arm at its own place (not where it stands beside the figures).
        let mut arm = robot.clone();
        arm.offset = glam::DVec3::ZERO;
        arm.visible = true;
        if !self.framed {
            if let Some((lo, hi)) = arm.bounds() {
                self.camera.frame(lo, hi);
                self.framed = true;
            }
        }
        let mut shapes = super::scene::Shapes::default();
        if let Some((lo, hi)) = arm.bounds() {
            super::scene::grid(
                lo,
                hi,
                super::scene::grid_step_m(lo, hi),
                super::viewport::grid_color(view.dark),
                &mut shapes.lines,
            );
        }
        let grid = shapes.lines.len();
        arm.shapes(frame, view.figure_style, &mut shapes);
        let eye = self.camera.eye().as_vec3();
        super::renderer::sort_back_to_front(&mut shapes.lines[grid..], eye);
        super::renderer::sort_capsules_back_to_front(&mut shapes.capsules, eye);
        super::viewport::paint_view(view.has_gpu, ui, rect, &self.camera, ROBOT_VIEW, shapes);
    }
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}
