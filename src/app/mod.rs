//! The desktop editor (feature `gui`): eframe + egui, the viewport drawn by our own wgpu
//! pipeline ([`renderer`]), an orbit [`camera`], figures ([`scene`]), the [`timeline`] of
//! primitives, weights, plots, the segmentation inspector and the PA-10 preview, background
//! [`jobs`], and the UI-free editor state of [`crate::editor`] (playback, projects, commands).

pub mod analysis;
pub mod camera;
mod chrome;
mod files;
mod inspector;
pub mod jobs;
mod measure;
mod pipeline;
mod plots;
pub mod png;
pub mod renderer;
mod result;
mod robot_view;
pub mod scene;
pub mod soft_paint;
pub mod timeline;
mod weights;

use std::path::PathBuf;

use eframe::egui;
use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::demo::{handwriting, kata, walking, Built};
use crate::editor::auto_segment::Proposal;
use crate::editor::command::Command;
use crate::editor::command::Editor;
use crate::editor::playback::Playback;
use crate::editor::project::{self, Project, PrototypeEntry};
use crate::hierarchy::{HierarchicalModel, SegmentCache, SegmentGuard};
use crate::robot::Retargeting;
use camera::OrbitCamera;
use jobs::Job;
pub use plots::PlotTab;
use renderer::{Globals, Segment, ViewportCallback, ViewportResources};
use scene::Figure;
use timeline::BoundaryDrag;

/// UI state that persists between runs (eframe storage).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct UiState {
    pub recent_files: Vec<PathBuf>,
    pub dark: bool,
    pub last_project: Option<PathBuf>,
    pub show_panel: bool,
    /// The plot panel under the viewport (off by default: on a software renderer it costs
    /// more than the 3-D view).
    #[serde(default)]
    pub show_plot: bool,
    #[serde(default = "default_plot_tab")]
    pub plot_tab: PlotTab,
    /// The timeline of primitives.
    #[serde(default = "yes")]
    pub show_timeline: bool,
    /// The PA-10 panel (for writing).
    #[serde(default = "yes")]
    pub show_robot: bool,
}

fn yes() -> bool {
    true
}

fn default_plot_tab() -> PlotTab {
    PlotTab::Trajectory
}

impl Default for UiState {
    fn default() -> Self {
        Self {
            recent_files: Vec::new(),
            dark: true,
            last_project: None,
            show_panel: true,
            show_plot: false,
            plot_tab: PlotTab::Trajectory,
            show_timeline: true,
            show_robot: true,
        }
    }
}

/// The editor's keyboard shortcuts (shown in the Help menu).
pub const SHORTCUTS: &[(&str, &str)] = &[
    ("Space", "play or pause"),
    ("Left / Right", "previous or next frame"),
    ("F", "frame all figures"),
    ("S", "split the primitive under the cursor"),
    ("Delete", "join the chosen primitive with its neighbour"),
    ("Ctrl+Z", "undo"),
    ("Ctrl+Shift+Z", "redo"),
    (
        "Shift while dragging a boundary",
        "no snapping to key features",
    ),
    (
        "Drag / right-drag / scroll",
        "orbit / pan / zoom a 3-D view",
    ),
];

/// The built-in demos.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Demo {
    Walking,
    Kata,
    Handwriting,
    /// The 7 × 20 × 41-point workload of the speed targets.
    Large,
}

impl Demo {
    /// `walking`, `kata`, `handwriting` or `large` (also as `demo:NAME` on the command line).
    pub fn from_name(name: &str) -> Option<Self> {
        match name.trim_start_matches("demo:") {
            "walking" => Some(Self::Walking),
            "kata" => Some(Self::Kata),
            "handwriting" | "icar" => Some(Self::Handwriting),
            "large" => Some(Self::Large),
            _ => None,
        }
    }
}

/// The editor application.
pub struct HstmmApp {
    pub state: UiState,
    pub figures: Vec<Figure>,
    pub result: Option<Figure>,
    /// The PA-10 writing the result (handwriting).
    pub robot: Option<Figure>,
    /// A performance being analysed (File > Analyse performance…).
    pub analysis: Option<analysis::Analysis>,
    /// The length unit BVH files are opened in (File > BVH units); `None` guesses it.
    pub bvh_units: Option<crate::formats::LengthUnit>,
    /// The hierarchical model of the prototypes and cuts with its key (rebuilt in the
    /// background only when they change; a weight change only synthesises).
    model: Option<(String, HierarchicalModel)>,
    /// Recently used models (undo of a cut edit is instant).
    model_cache: Vec<(String, HierarchicalModel)>,
    /// The last synthesis's output segments and the key of the model that made them (a weight
    /// change recomputes only the segments it touches).
    segment_cache: (String, SegmentCache),
    model_job: Option<Job<result::ModelOutcome>>,
    /// The key whose model failed (not retried until the cuts change).
    model_failed: Option<String>,
    /// Where the last synthesis held time back.
    pub guards: Vec<SegmentGuard>,
    /// The PA-10's retargeting of the result (Fig. 16 series).
    pub retargeting: Option<Retargeting>,
    pub robot_camera: OrbitCamera,
    robot_framed: bool,
    /// The primitive chosen on the timeline (weights pad, inspector, rename, delete).
    pub selected_primitive: usize,
    pub boundary_drag: Option<BoundaryDrag>,
    /// A result block being dragged to a new place in the order: its position and the
    /// pointer's last x.
    order_drag: Option<(usize, f32)>,
    /// Text fields being edited: (primitive, name), (order, has focus), (points, has focus).
    rename_buffer: (usize, String),
    rename_focus: bool,
    order_buffer: (String, bool),
    points_buffer: (String, bool),
    /// Key-feature frames per prototype for snapping, with their key.
    key_features: (String, Vec<Vec<usize>>),
    /// Automatic segmentation: the template prototype, the running job, its proposals, whether
    /// they await accept/reject, and the prototype the inspector shows.
    pub segment_template: usize,
    segment_job: Option<Job<inspector::SegmentOutcome>>,
    pub proposals: Vec<Proposal>,
    pub proposals_pending: bool,
    pub inspected: usize,
    /// Weight gradient preset: from and to prototype.
    gradient: (usize, usize),
    /// An opened project's camera is kept when its result arrives.
    keep_camera_once: bool,
    /// First frame of each of the result's primitives, then its last frame.
    pub result_boundaries: Vec<usize>,
    /// The trajectory plot: which point and axis.
    pub plot_point: String,
    pub plot_axis: usize,
    /// Weight sliders: convex rows (sum 1) or free (exaggeration).
    pub convex_weights: bool,
    /// Weight sliders move every primitive's weights together.
    pub same_for_all: bool,
    pub playback: Playback,
    pub camera: OrbitCamera,
    pub errors: Vec<String>,
    pub editor: Editor,
    pub project_path: Option<PathBuf>,
    /// Offered back after a crash: the autosave of `project_path`.
    pub recovery: Option<Project>,
    has_gpu: bool,
    /// egui's shapes painted by a cheaper shader, on a software adapter (see [`soft_paint`]).
    soft_painter: Option<soft_paint::SoftPainter>,
    /// eframe clears the frame to the panel colour: panels and views draw no background.
    frame_cleared: bool,
    last_autosave_s: f64,
    /// The viewport's last rectangle (points), for screenshots.
    viewport_rect: Option<egui::Rect>,
    screenshot_taken: bool,
    /// Results of screenshots written from eframe's callback.
    screenshots: (
        std::sync::mpsc::Sender<String>,
        std::sync::mpsc::Receiver<String>,
    ),
    /// With `HSTMM_MEASURE_FRAMES=N`: play and report the frame times of N frames on stderr.
    measure: Option<measure::Measure>,
}

impl HstmmApp {
    /// The app on the built-in walking demo, its pipelines installed when a GPU is there, for
    /// any eframe host (tests, embedding): panels paint their own backgrounds and the 3-D views
    /// assume no depth buffer in egui's pass.
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        Self::with_window_setup(cc, None)
    }

    /// The app in its own window ([`run`]): eframe clears each frame to the panel colour (panels
    /// then need no fill of their own) and gives egui's pass a `depth` buffer.
    fn for_window(cc: &eframe::CreationContext<'_>) -> Self {
        let mut app = Self::with_window_setup(cc, Some(renderer::DEPTH_FORMAT));
        app.frame_cleared = true;
        app
    }

    fn with_window_setup(
        cc: &eframe::CreationContext<'_>,
        depth: Option<eframe::egui_wgpu::wgpu::TextureFormat>,
    ) -> Self {
        let has_gpu = match cc.wgpu_render_state.as_ref() {
            Some(rs) => {
                ViewportResources::install(rs, depth);
                true
            }
            None => false,
        };
        let state: UiState = cc
            .storage
            .and_then(|s| eframe::get_value(s, eframe::APP_KEY))
            .unwrap_or_default();
        cc.egui_ctx.set_visuals(if state.dark {
            egui::Visuals::dark()
        } else {
            egui::Visuals::light()
        });
        // On a software renderer (lavapipe, llvmpipe) the feathering of shapes costs a fifth of
        // the frame; text keeps its anti-aliasing (it is in the font texture).
        let software = cc
            .wgpu_render_state
            .as_ref()
            .is_some_and(|rs| pipeline::is_software(&rs.adapter));
        // Set either way: egui's persisted options would carry one machine's choice to another.
        cc.egui_ctx
            .tessellation_options_mut(|o| o.feathering = !software);
        let mut app = Self::headless(state);
        app.has_gpu = has_gpu;
        // HSTMM_SOFT_PAINT=0 leaves all painting to egui (to compare).
        let soft_paint = std::env::var("HSTMM_SOFT_PAINT").map_or(true, |v| v != "0");
        app.soft_painter = cc
            .wgpu_render_state
            .as_ref()
            .filter(|_| soft_paint)
            .and_then(|rs| soft_paint::SoftPainter::for_software_adapter(rs, depth));
        app
    }

    /// Whether egui's shapes go through [`soft_paint`] (a software adapter).
    pub fn soft_painting(&self) -> bool {
        self.soft_painter.is_some()
    }

    /// Leaves all painting to egui from now on (to compare the two).
    pub fn stop_soft_painting(&mut self) {
        self.soft_painter = None;
    }

    /// The app without a window (tests): the walking demo loaded.
    pub fn headless(state: UiState) -> Self {
        let mut app = Self {
            state,
            figures: Vec::new(),
            result: None,
            robot: None,
            analysis: None,
            bvh_units: None,
            model: None,
            model_cache: Vec::new(),
            segment_cache: (String::new(), SegmentCache::default()),
            model_job: None,
            model_failed: None,
            guards: Vec::new(),
            retargeting: None,
            robot_camera: OrbitCamera::from_view(&project::View::default()),
            robot_framed: false,
            selected_primitive: 0,
            boundary_drag: None,
            order_drag: None,
            rename_buffer: (usize::MAX, String::new()),
            rename_focus: false,
            order_buffer: (String::new(), false),
            points_buffer: (String::new(), false),
            key_features: (String::new(), Vec::new()),
            segment_template: 0,
            segment_job: None,
            proposals: Vec::new(),
            proposals_pending: false,
            inspected: 0,
            gradient: (0, 1),
            keep_camera_once: false,
            result_boundaries: Vec::new(),
            plot_point: String::new(),
            plot_axis: 1,
            convex_weights: true,
            same_for_all: false,
            playback: Playback::new(0.0, 120.0),
            camera: OrbitCamera::from_view(&project::View::default()),
            errors: Vec::new(),
            editor: Editor::new(Project::new(Vec::new(), Vec::new())),
            project_path: None,
            recovery: None,
            has_gpu: false,
            soft_painter: None,
            frame_cleared: false,
            last_autosave_s: 0.0,
            viewport_rect: None,
            screenshot_taken: false,
            screenshots: std::sync::mpsc::channel(),
            measure: measure::Measure::from_env(),
        };
        match app.measure.as_ref().map(|m| m.drag) {
            Some(true) => {
                app.load_demo(Demo::Large);
                app.wait_for_background();
            }
            Some(false) => {
                app.playback.playing = true;
                app.load_demo(Demo::Walking);
            }
            None => app.load_demo(Demo::Walking),
        }
        app
    }

    /// Replaces the scene with a built-in demo: its prototypes side by side and their morph
    /// with equal weights, highlighted.
    pub fn load_demo(&mut self, demo: Demo) {
        let built: Result<Vec<Built>, _> = match demo {
            Demo::Walking => [walking::SAD, walking::NEUTRAL, walking::HAPPY]
                .iter()
                .map(|s| walking::walking_sequence(*s))
                .collect(),
            Demo::Kata => [kata::BEGINNER, kata::INTERMEDIATE, kata::EXPERT]
                .iter()
                .map(|s| kata::kata_sequence(*s))
                .collect(),
            Demo::Handwriting => [handwriting::WRITER_A, handwriting::WRITER_B]
                .iter()
                .map(|w| handwriting::icar(*w))
                .collect(),
            Demo::Large => crate::demo::large::large_morph(),
        };
        let built = match built {
            Ok(b) => b,
            Err(e) => {
                self.errors.push(format!("demo: {e}"));
                return;
            }
        };
        let entries = built
            .iter()
            .map(|b| PrototypeEntry {
                path: format!("demo:{}", b.motion.name),
                cuts: b.cuts.clone(),
                frames: b.motion.frame_count(),
                units: None,
            })
            .collect();
        let names = built
            .first()
            .map(|b| b.names.iter().map(|s| s.to_string()).collect())
            .unwrap_or_default();
        self.reset_session();
        self.editor = Editor::new(Project::new(entries, names));
        self.project_path = None;
        self.figures = built
            .into_iter()
            .enumerate()
            .map(|(i, b)| Figure::new(b.motion, i))
            .collect();
        self.recompute_result();
        self.layout();
    }

    /// Forgets everything derived from the previous session's prototypes.
    fn reset_session(&mut self) {
        self.analysis = None;
        self.result = None;
        self.robot = None;
        self.retargeting = None;
        self.model = None;
        self.model_cache.clear();
        self.model_job = None;
        self.model_failed = None;
        self.guards.clear();
        self.result_boundaries.clear();
        self.proposals.clear();
        self.proposals_pending = false;
        self.segment_job = None;
        self.segment_template = 0;
        self.selected_primitive = 0;
        self.boundary_drag = None;
        self.order_drag = None;
        self.robot_framed = false;
        self.keep_camera_once = false;
    }

    /// Applies an edit through the editor (one path, with undo) and updates the result in place:
    /// the figures keep their places and the camera stays.
    pub fn edit(&mut self, command: Command) {
        self.edit_in_gesture(command, None);
    }

    /// An edit that belongs to a continuous gesture (a drag): the gesture is one undo step.
    pub fn edit_in_gesture(&mut self, command: Command, gesture: Option<u64>) {
        match self.editor.apply_in_gesture(command, gesture) {
            Ok(()) => self.refresh_result(),
            Err(e) => self.errors.push(e.to_string()),
        }
    }

    /// Undo (`true`) or redo (`false`) one edit.
    pub fn undo_redo(&mut self, undo: bool) {
        let changed = if undo {
            self.editor.undo()
        } else {
            self.editor.redo()
        };
        if changed {
            self.refresh_result();
        }
    }

    /// Spans the clock over the longest figure (stepping at the first prototype's rate).
    fn fit_clock(&mut self) {
        let duration = self
            .all_figures()
            .map(|f| f.motion.duration_s())
            .fold(0.0, f64::max);
        let fps = self.figures.first().map_or(120.0, |f| f.motion.fps());
        self.playback.set_duration(duration, fps);
    }

    /// Places the figures side by side (or overlaid) and resets the clock and the camera.
    pub fn layout(&mut self) {
        let side = self.editor.project.view.side_by_side;
        let mut z = 0.0;
        for f in self
            .figures
            .iter_mut()
            .chain(self.result.iter_mut())
            .chain(self.robot.iter_mut())
            .chain(self.analysis.iter_mut().map(|a| &mut a.figure))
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
        if std::mem::take(&mut self.keep_camera_once) {
            return;
        }
        self.frame_all();
    }

    /// The prototypes, then the result and the robot where there are.
    pub fn all_figures(&self) -> impl Iterator<Item = &Figure> {
        self.figures
            .iter()
            .chain(self.result.iter())
            .chain(self.robot.iter())
            .chain(self.analysis.iter().map(|a| &a.figure))
    }

    /// What the main viewport shows: all figures, the arm only while it has no panel of its own.
    fn viewport_figures(&self) -> impl Iterator<Item = &Figure> {
        let arm_elsewhere = self.state.show_robot;
        self.figures
            .iter()
            .chain(self.result.iter())
            .chain(self.robot.iter().filter(move |_| !arm_elsewhere))
            .chain(self.analysis.iter().map(|a| &a.figure))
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

    /// Keyboard shortcuts and dropped files.
    fn handle_input(&mut self, ctx: &egui::Context) {
        let (space, right, left, f_key, dropped) = ctx.input(|i| {
            (
                i.key_pressed(egui::Key::Space),
                i.key_pressed(egui::Key::ArrowRight),
                i.key_pressed(egui::Key::ArrowLeft),
                i.key_pressed(egui::Key::F),
                i.raw
                    .dropped_files
                    .iter()
                    .map(|f| f.path().to_path_buf())
                    .filter(|p| !p.as_os_str().is_empty())
                    .collect::<Vec<_>>(),
            )
        });
        let (undo, redo) = ctx.input(|i| {
            let z = i.key_pressed(egui::Key::Z) && i.modifiers.command;
            (z && !i.modifiers.shift, z && i.modifiers.shift)
        });
        if undo || redo {
            self.undo_redo(undo);
        }
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        if space {
            self.playback.toggle();
        }
        if right {
            self.playback.step(1);
        }
        if left {
            self.playback.step(-1);
        }
        if f_key {
            self.frame_all();
        }
        let (split, delete) = ctx.input(|i| {
            (
                i.key_pressed(egui::Key::S) && i.modifiers.is_none(),
                i.key_pressed(egui::Key::Delete),
            )
        });
        if split {
            if let Some(c) = self.split_command() {
                self.edit(c);
            }
        }
        if delete && self.editor.project.primitive_names.len() > 1 {
            self.edit(Command::DeletePrimitive {
                index: self.selected_primitive,
            });
        }
        if !dropped.is_empty() {
            self.open_paths(&dropped);
        }
    }

    /// The frame figure `index` of [`Self::all_figures`] shows now.
    pub fn current_frame(&self, index: usize) -> usize {
        self.all_figures()
            .nth(index)
            .map_or(0, |f| self.frame_of(f))
    }

    fn frame_of(&self, f: &Figure) -> usize {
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
    fn grid_color(&self) -> [f32; 4] {
        if self.state.dark {
            [0.35, 0.35, 0.4, 1.0]
        } else {
            [0.7, 0.7, 0.75, 1.0]
        }
    }

    fn viewport(&mut self, ui: &mut egui::Ui) {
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
        let segments = if self.has_gpu {
            self.frame_segments()
        } else {
            Vec::new()
        };
        self.paint_view(ui, rect, &self.camera, 0, segments);
    }

    /// Paints a 3-D view of `segments` (back to front) into `rect` as `camera` sees it, through
    /// the renderer's paint callback; without a GPU it says so instead.
    fn paint_view(
        &self,
        ui: &egui::Ui,
        rect: egui::Rect,
        camera: &OrbitCamera,
        view_id: usize,
        segments: Vec<Segment>,
    ) {
        if !self.has_gpu {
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

    /// Asks eframe for the next frame's pixels and writes the viewport's part of them as PNG.
    pub fn screenshot(&mut self, ctx: &egui::Context, path: PathBuf) {
        let rect = self.viewport_rect.unwrap_or(ctx.content_rect());
        let ppp = ctx.pixels_per_point();
        let sender = self.screenshots.0.clone();
        let callback = egui::ScreenshotCallback::new(move |image| {
            let crop = image.region(&rect, Some(ppp));
            let rgba: Vec<u8> = crop.pixels.iter().flat_map(|c| c.to_array()).collect();
            let message = match png::encode_rgba(crop.size[0] as u32, crop.size[1] as u32, &rgba) {
                Some(bytes) => match crate::atomic_write::write_atomically(&path, &bytes) {
                    Ok(()) => format!("saved {}", path.display()),
                    Err(e) => format!("{}: {e}", path.display()),
                },
                None => format!("{}: the screenshot was empty", path.display()),
            };
            let _ = sender.send(message);
        });
        ctx.send_viewport_cmd(egui::ViewportCommand::Screenshot(callback));
    }

    fn autosave(&mut self, now_s: f64) {
        if !self.editor.dirty || now_s - self.last_autosave_s < 10.0 {
            return;
        }
        self.last_autosave_s = now_s;
        if let Some(path) = &self.project_path {
            if let Err(e) = project::write_autosave(&self.editor.project, path) {
                self.errors.push(format!("autosave: {e}"));
            }
        }
    }
}

impl eframe::App for HstmmApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.handle_input(&ctx);
        let (dt, now, wall_dt) = ctx.input(|i| (i.stable_dt as f64, i.time, i.unstable_dt as f64));
        if let Some(m) = self.measure.as_mut() {
            m.begin();
            ctx.request_repaint();
        }
        if let Some(k) = self
            .measure
            .as_ref()
            .filter(|m| m.drag)
            .map(|m| m.frame_index())
        {
            // A slider dragged back and forth: one weight of one primitive per frame.
            let value = 0.5 + 0.4 * (k as f64 * 0.15).sin();
            self.edit_in_gesture(
                Command::SetWeight {
                    primitive: Some(k % self.editor.project.primitive_names.len().max(1)),
                    prototype: 0,
                    value,
                    convex: true,
                },
                Some(1),
            );
        }
        self.update_analysis();
        self.playback.update(dt);
        if self.playback.playing {
            ctx.request_repaint();
        }
        if !ctx.input(|i| i.pointer.any_down()) {
            self.editor.end_gesture();
        }
        let building = self.poll_model();
        let segmenting = self.poll_segmentation();
        if building || segmenting {
            ctx.request_repaint_after(std::time::Duration::from_millis(30));
        }
        self.autosave(now);
        // HSTMM_SCREENSHOT=path.png: save the viewport once, two seconds in (for scripted runs).
        if let Some(path) = std::env::var_os("HSTMM_SCREENSHOT").filter(|_| !self.screenshot_taken)
        {
            if now > 2.0 && self.viewport_rect.is_some() {
                self.screenshot_taken = true;
                self.screenshot(&ctx, PathBuf::from(path));
            }
            ctx.request_repaint();
        }
        while let Ok(message) = self.screenshots.1.try_recv() {
            eprintln!("{message}");
            if !message.starts_with("saved ") {
                self.errors.push(message);
            }
        }
        // In a window the frame is cleared to the panel colour: panels without a fill of their
        // own spare a software renderer shading every pixel twice.
        let mut panel = egui::Frame::side_top_panel(ui.style());
        let mut central = egui::Frame::central_panel(ui.style());
        if self.frame_cleared {
            panel = panel.fill(egui::Color32::TRANSPARENT);
            central = central.fill(egui::Color32::TRANSPARENT);
        }
        egui::Panel::top("menu")
            .frame(panel)
            .show(ui, |ui| self.menu(ui));
        egui::Panel::bottom("transport")
            .frame(panel)
            .show(ui, |ui| self.transport(ui));
        if self.state.show_timeline {
            egui::Panel::bottom("timeline")
                .frame(panel)
                .show(ui, |ui| self.timeline(ui));
        }
        if self.state.show_plot {
            egui::Panel::bottom("plot")
                .frame(panel)
                .resizable(true)
                .default_size(220.0)
                .show(ui, |ui| self.plot_panel(ui));
        }
        if self.state.show_robot && self.robot.is_some() {
            egui::Panel::right("pa10")
                .frame(panel)
                .resizable(true)
                .default_size(340.0)
                .show(ui, |ui| self.robot_panel(ui));
        }
        if self.state.show_panel {
            egui::Panel::left("figures")
                .frame(panel)
                .default_size(280.0)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| self.side_panel(ui));
                });
        }
        egui::CentralPanel::default()
            .frame(central)
            .show(ui, |ui| self.viewport(ui));
        if let Some(painter) = &self.soft_painter {
            painter.take_over(&ctx);
        }
        if let Some(report) = self.measure.as_mut().and_then(|m| m.end(wall_dt)) {
            eprintln!("{report}");
            // A scripted run: done.
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }

    /// The panels' colour (they draw no background of their own).
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.state);
    }
}

/// Runs the editor; `files` are opened at start (motion files or a project).
pub fn run(files: Vec<PathBuf>) -> Result<(), String> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1280.0, 800.0])
            .with_title("hstmm")
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        depth_buffer: 32,
        // No gradients to band; dithering costs per pixel on software renderers.
        dithering: false,
        ..Default::default()
    };
    let mut options = options;
    if std::env::var("HSTMM_VSYNC").is_ok_and(|v| v == "0") {
        // For measuring frame times: do not wait for the display.
        options.wgpu_options.surface.present_mode =
            eframe::egui_wgpu::wgpu::PresentMode::AutoNoVsync;
    }
    eframe::run_native(
        "hstmm",
        options,
        Box::new(move |cc| {
            let mut app = HstmmApp::for_window(cc);
            // `demo:handwriting` and the like open a built-in demo; the rest are files.
            let (demos, files): (Vec<PathBuf>, Vec<PathBuf>) = files.into_iter().partition(|f| {
                f.to_str()
                    .is_some_and(|s| s.starts_with("demo:") && Demo::from_name(s).is_some())
            });
            if let Some(demo) = demos
                .first()
                .and_then(|d| d.to_str())
                .and_then(Demo::from_name)
            {
                app.load_demo(demo);
            }
            if !files.is_empty() {
                app.open_paths(&files);
            }
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| e.to_string())
}
