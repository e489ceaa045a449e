//! The main 3-D viewport: the figures laid out side by side (or overlaid), framed by the orbit
//! camera, drawn through the renderer's paint callback each frame.

use eframe::egui;
use glam::DVec3;

use super::camera::OrbitCamera;
use super::renderer::{self, Globals, ViewportCallback};
use super::scene::{self, Figure, Shapes};

/// How much of the result's past its trail shows.
const TRAIL_S: f64 = 1.5;
/// How much of the view framed figures fill (1: to its edges): the figure in focus large, its
/// neighbours in sight at the sides.
const FILL: f64 = 0.8;
/// How fast the camera follows the figures (per second).
const FOLLOW_PER_S: f64 = 3.0;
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
        let in_place = self.editor.project.view.in_place;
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
            f.set_in_place(in_place);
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
        // On the stage for walks every figure stays in view: the camera frames them all.
        if in_place {
            self.frame_all();
        } else {
            self.frame_focus();
        }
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

    /// Frames the figures as they stand now (F, and when a scene opens): as close as keeps them
    /// all in view, so that they fill it.
    pub fn frame_all(&mut self) {
        if let Some((lo, hi)) = self.pose_bounds() {
            self.camera
                .frame_tight(lo, hi, self.viewport_aspect(), FILL);
        }
    }

    /// Frames the figure in focus as it stands now (when a scene opens): the result, else every
    /// figure, filling the view; the prototypes stand beside it. F frames them all.
    pub fn frame_focus(&mut self) {
        if let Some((lo, hi)) = self.focus_bounds() {
            self.camera
                .frame_tight(lo, hi, self.viewport_aspect(), FILL);
        }
    }

    /// The box of the result as it stands at the playback cursor, else of every figure.
    fn focus_bounds(&self) -> Option<(DVec3, DVec3)> {
        self.session
            .morph
            .result
            .as_ref()
            .filter(|r| r.visible)
            .and_then(|r| r.pose_bounds(self.frame_of(r)))
            .or_else(|| self.pose_bounds())
    }

    /// The box of the viewport's visible figures as they stand at the playback cursor.
    fn pose_bounds(&self) -> Option<(DVec3, DVec3)> {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for f in self.viewport_figures().filter(|f| f.visible) {
            if let Some((a, b)) = f.pose_bounds(self.frame_of(f)) {
                lo = lo.min(a);
                hi = hi.max(b);
            }
        }
        lo.is_finite().then_some((lo, hi))
    }

    /// The main viewport's width over its height (its last rectangle; 1.6 before the first).
    fn viewport_aspect(&self) -> f64 {
        self.viewport_rect
            .map_or(1.6, |r| r.width() as f64 / r.height().max(1.0) as f64)
    }

    /// With View > Follow, the camera's target moves with the figure in focus (called once a
    /// frame while playing).
    pub(super) fn follow_figures(&mut self, dt_s: f64) {
        if !self.state.follow {
            return;
        }
        if let Some((lo, hi)) = self.focus_bounds() {
            self.camera.follow((lo + hi) * 0.5, dt_s, FOLLOW_PER_S);
        }
    }

    /// How much of the main viewport's height each visible figure fills now (prototypes, then
    /// the result), and the figures together (projected from the camera: tests, the framing's
    /// measure).
    pub fn figure_heights_on_screen(&self) -> (Vec<f64>, f64) {
        let clip = self.camera.clip_from_world(self.viewport_aspect());
        let vertical = |lo: DVec3, hi: DVec3| -> Option<(f64, f64)> {
            let mut range = (f64::INFINITY, f64::NEG_INFINITY);
            for i in 0..8 {
                let c = DVec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                );
                let p = clip * c.extend(1.0);
                if p.w <= 0.0 {
                    return None;
                }
                let y = (p.y / p.w).clamp(-1.0, 1.0);
                range = (range.0.min(y), range.1.max(y));
            }
            Some(range)
        };
        let mut each = Vec::new();
        let mut all = (f64::INFINITY, f64::NEG_INFINITY);
        for f in self.viewport_figures().filter(|f| f.visible) {
            if let Some((y0, y1)) = f
                .pose_bounds(self.frame_of(f))
                .and_then(|(lo, hi)| vertical(lo, hi))
            {
                each.push((y1 - y0) / 2.0);
                all = (all.0.min(y0), all.1.max(y1));
            }
        }
        let together = if all.0.is_finite() {
            (all.1 - all.0) / 2.0
        } else {
            0.0
        };
        (each, together)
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

    /// The shapes of the current frame: the grid, the figures (and the result's trail).
    pub fn frame_shapes(&self) -> Shapes {
        let mut out = Shapes::default();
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
                grid_color(self.state.dark),
                &mut out.lines,
            );
        }
        let grid = out.lines.len();
        for f in self.viewport_figures() {
            f.shapes(self.frame_of(f), self.state.figure_style, &mut out);
        }
        if self.state.trail {
            if let Some(r) = self.session.morph.result.as_ref() {
                r.trail(self.frame_of(r), TRAIL_S, &mut out.lines);
            }
        }
        let eye = self.camera.eye().as_vec3();
        renderer::sort_back_to_front(&mut out.lines[grid..], eye);
        renderer::sort_capsules_back_to_front(&mut out.capsules, eye);
        out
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
            // Panned by hand: the camera stays where it was put.
            self.state.follow = false;
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.camera.zoom(scroll as f64);
            }
        }
        let shapes = if self.gpu.has_gpu {
            self.frame_shapes()
        } else {
            Shapes::default()
        };
        paint_view(self.gpu.has_gpu, ui, rect, &self.camera, 0, shapes);
    }
}

/// The ground grid's colour.
pub(super) fn grid_color(dark: bool) -> [f32; 4] {
    if dark {
        [0.35, 0.35, 0.4, 1.0]
    } else {
        [0.7, 0.7, 0.75, 1.0]
    }
}

/// Paints a 3-D view of `shapes` (back to front) into `rect` as `camera` sees it, through
/// the renderer's paint callback; without a GPU it says so instead.
pub(super) fn paint_view(
    has_gpu: bool,
    ui: &egui::Ui,
    rect: egui::Rect,
    camera: &OrbitCamera,
    view_id: usize,
    shapes: Shapes,
) {
    if !has_gpu {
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
        segments: shapes.lines,
        capsules: shapes.capsules,
        globals: Globals {
            view_proj: clip.to_cols_array_2d(),
            // Capsules stay at least 1.5 pixels wide however far they are.
            viewport: [size_px[0], size_px[1], 1.5 * ppp, 0.0],
        },
    };
    ui.painter()
        .add(eframe::egui_wgpu::Callback::new_paint_callback(
            rect, callback,
        ));
}
