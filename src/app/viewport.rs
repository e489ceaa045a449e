//! The main 3-D viewport: the figures laid out side by side (or overlaid), framed by the orbit
//! camera, drawn through the renderer's paint callback each frame.

use eframe::egui;
use glam::DVec3;

use super::camera::OrbitCamera;
use super::renderer::{self, Globals, Segment, ViewportCallback};
use super::scene::{self, Figure};
use super::HstmmApp;

impl HstmmApp {
    /// Spans the clock over the longest figure (stepping at the first prototype's rate).
    pub(super) fn fit_clock(&mut self) {
        let duration = self
            .all_figures()
            .map(|f| f.motion.duration_s())
            .fold(0.0, f64::max);
        let fps = self
            .session
            .figures
            .first()
            .map_or(120.0, |f| f.motion.fps());
        self.playback.set_duration(duration, fps);
    }

    /// Places the figures side by side (or overlaid) and resets the clock and the camera.
    pub fn layout(&mut self) {
        let side = self.editor.project.view.side_by_side;
        let mut z = 0.0;
        for f in self
            .session
            .figures
            .iter_mut()
            .chain(self.session.morph.result.iter_mut())
            .chain(self.session.morph.robot.iter_mut())
            .chain(self.session.analysis.iter_mut().map(|a| &mut a.figure))
        {
            f.offset = DVec3::ZERO;
            if side {
                if let Some((lo, hi)) = f.bounds() {
                    f.offset = DVec3::new(0.0, 0.0, z - lo.z);
                    // A gap in proportion to the figure: 0.8 m between people, a few
                    // centimetres between written words.
                    let size = (hi - lo).max_element();
                    z += (hi.z - lo.z) + (0.5 * size).clamp(0.02, 0.8);
                }
            }
        }
        self.fit_clock();
        self.playback.sync = self.editor.project.view.sync;
        if std::mem::take(&mut self.session.keep_camera_once) {
            return;
        }
        self.frame_all();
    }

    /// The prototypes, then the result and the robot where there are.
    pub fn all_figures(&self) -> impl Iterator<Item = &Figure> {
        self.session
            .figures
            .iter()
            .chain(self.session.morph.result.iter())
            .chain(self.session.morph.robot.iter())
            .chain(self.session.analysis.iter().map(|a| &a.figure))
    }

    /// What the main viewport shows: all figures, the arm only while it has no panel of its own.
    pub(super) fn viewport_figures(&self) -> impl Iterator<Item = &Figure> {
        let arm_elsewhere = self.state.show_robot;
        self.session
            .figures
            .iter()
            .chain(self.session.morph.result.iter())
            .chain(
                self.session
                    .morph
                    .robot
                    .iter()
                    .filter(move |_| !arm_elsewhere),
            )
            .chain(self.session.analysis.iter().map(|a| &a.figure))
    }

    pub fn frame_all(&mut self) {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for (a, b) in self.viewport_figures().filter_map(|f| f.bounds()) {
            lo = lo.min(a);
            hi = hi.max(b);
        }
        self.camera.frame(lo, hi);
    }

    /// The frame figure `index` of [`Self::all_figures`] shows now.
    pub fn current_frame(&self, index: usize) -> usize {
        self.all_figures()
            .nth(index)
            .map_or(0, |f| self.frame_of(f))
    }

    pub(super) fn frame_of(&self, f: &Figure) -> usize {
        self.playback
            .frame_of(f.motion.frame_count(), f.motion.fps())
    }

    /// The segments of the current frame (figures, result, grid).
    pub fn frame_segments(&self) -> Vec<Segment> {
        let mut out = Vec::new();
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for (a, b) in self.viewport_figures().filter_map(|f| f.bounds()) {
            lo = lo.min(a);
            hi = hi.max(b);
        }
        // The ground first (it is behind everything), then the figures far to near.
        if lo.is_finite() {
            scene::grid(
                lo,
                hi,
                scene::grid_step_m(lo, hi),
                self.grid_color(),
                &mut out,
            );
        }
        let grid = out.len();
        for f in self.viewport_figures() {
            f.segments(self.frame_of(f), &mut out);
        }
        renderer::sort_back_to_front(&mut out[grid..], self.camera.eye().as_vec3());
        out
    }

    /// The ground grid's colour.
    pub(super) fn grid_color(&self) -> [f32; 4] {
        if self.state.dark {
            [0.35, 0.35, 0.4, 1.0]
        } else {
            [0.7, 0.7, 0.75, 1.0]
        }
    }

    pub(super) fn viewport(&mut self, ui: &mut egui::Ui) {
        let rect = ui.available_rect_before_wrap();
        self.viewport_rect = Some(rect);
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        let delta = response.drag_delta();
        if response.dragged_by(egui::PointerButton::Primary) {
            self.camera.orbit(delta.x as f64, delta.y as f64);
        } else if response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
        {
            self.camera
                .pan(delta.x as f64, delta.y as f64, rect.height() as f64);
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.camera.zoom(scroll as f64);
            }
        }
        let segments = if self.gpu.has_gpu {
            self.frame_segments()
        } else {
            Vec::new()
        };
        self.paint_view(ui, rect, &self.camera, 0, segments);
    }

    /// Paints a 3-D view of `segments` (back to front) into `rect` as `camera` sees it, through
    /// the renderer's paint callback; without a GPU it says so instead.
    pub(super) fn paint_view(
        &self,
        ui: &egui::Ui,
        rect: egui::Rect,
        camera: &OrbitCamera,
        view_id: usize,
        segments: Vec<Segment>,
    ) {
        if !self.gpu.has_gpu {
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "no GPU: the 3-D view is off",
                egui::FontId::default(),
                egui::Color32::GRAY,
            );
            return;
        }
        let ppp = ui.ctx().pixels_per_point();
        let size_px = [
            (rect.width() * ppp).round().max(1.0),
            (rect.height() * ppp).round().max(1.0),
        ];
        let clip = camera
            .clip_from_world(rect.width() as f64 / rect.height().max(1.0) as f64)
            .as_mat4();
        let callback = ViewportCallback {
            view_id,
            segments,
            globals: Globals {
                view_proj: clip.to_cols_array_2d(),
                viewport: [size_px[0], size_px[1], 0.0, 0.0],
            },
        };
        ui.painter()
            .add(eframe::egui_wgpu::Callback::new_paint_callback(
                rect, callback,
            ));
    }
}
