//! The PA-10 preview (section 5): a second viewport with the arm, drawn from its DH kinematics,
//! following the retargeted pen path of the current result in sync with playback, its pen trace
//! on the drawing plane, an α slider (eq. 19) and the two Fig. 16 plots (joint velocity and
//! elbow error over time).

use eframe::egui;

use super::HstmmApp;
use crate::editor::command::Command;

/// The PA-10 view's id in the renderer.
pub const ROBOT_VIEW: usize = 1;

impl HstmmApp {
    pub(super) fn robot_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("PA-10");
        let Some((frame, fps)) = self
            .session
            .morph
            .robot
            .as_ref()
            .map(|r| (self.frame_of(r), r.motion.fps()))
        else {
            ui.label("The arm writes the result of writing prototypes (finger marker RFIN).");
            return;
        };
        let height = (ui.available_height() * 0.5).max(120.0);
        let (rect, response) = ui.allocate_exact_size(
            egui::vec2(ui.available_width(), height),
            egui::Sense::click_and_drag(),
        );
        let response = response.on_hover_text("Drag to orbit, right-drag to pan, scroll to zoom");
        self.robot_camera_input(&response, rect);
        self.draw_robot(ui, rect, frame);
        let mut alpha = self.editor.project.alpha;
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
            let gesture = slider.dragged().then(|| slider.id.value());
            self.edit_in_gesture(Command::SetAlpha(alpha), gesture);
        }
        let Some(r) = self.session.morph.retargeting.as_ref() else {
            return;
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
    }

    fn robot_camera_input(&mut self, response: &egui::Response, rect: egui::Rect) {
        let delta = response.drag_delta();
        if response.dragged_by(egui::PointerButton::Primary) {
            self.robot_camera.orbit(delta.x as f64, delta.y as f64);
        } else if response.dragged_by(egui::PointerButton::Secondary) {
            self.robot_camera
                .pan(delta.x as f64, delta.y as f64, rect.height() as f64);
        }
        if response.hovered() {
            let scroll = response.ctx.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.robot_camera.zoom(scroll as f64);
            }
        }
    }

    fn draw_robot(&mut self, ui: &mut egui::Ui, rect: egui::Rect, frame: usize) {
        let Some(robot) = self.session.morph.robot.as_ref() else {
            return;
        };
        // The arm at its own place (not where it stands beside the figures).
        let mut arm = robot.clone();
        arm.offset = glam::DVec3::ZERO;
        arm.visible = true;
        if !self.session.morph.robot_framed {
            if let Some((lo, hi)) = arm.bounds() {
                self.robot_camera.frame(lo, hi);
                self.session.morph.robot_framed = true;
            }
        }
        let mut shapes = super::scene::Shapes::default();
        if let Some((lo, hi)) = arm.bounds() {
            super::scene::grid(
                lo,
                hi,
                super::scene::grid_step_m(lo, hi),
                self.grid_color(),
                &mut shapes.lines,
            );
        }
        let grid = shapes.lines.len();
        arm.shapes(frame, self.state.figure_style, &mut shapes);
        let eye = self.robot_camera.eye().as_vec3();
        super::renderer::sort_back_to_front(&mut shapes.lines[grid..], eye);
        super::renderer::sort_capsules_back_to_front(&mut shapes.capsules, eye);
        let camera = self.robot_camera;
        self.paint_view(ui, rect, &camera, ROBOT_VIEW, shapes);
    }
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}
