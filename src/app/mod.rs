//! The desktop editor (feature `gui`): eframe + egui, the viewport drawn by our own wgpu
//! pipeline ([`renderer`]), an orbit [`camera`], figures ([`scene`]), the [`timeline`] of
//! primitives, weights, plots, the segmentation inspector and the PA-10 preview, files read in
//! the background ([`loading`], [`jobs`]), and the UI-free editor state of [`crate::editor`]
//! (playback, projects, commands).
//!
//! The state is split by what it belongs to ([`session`]): the persisted [`UiState`], the
//! [`session::Session`] derived from the prototypes (a new one is its `Default`), the editor's
//! project with its history, and the panels' own choices. Every change of the project goes
//! through [`HstmmApp::edit`], which keeps the figures in step with the project's prototypes.

pub mod analysis;
mod auto_segmentation;
pub mod camera;
mod chrome;
pub mod closing;
mod cycles;
mod diagnostics;
mod edits;
mod files;
pub mod icon;
mod input;
mod inspector;
pub mod jobs;
pub mod loading;
mod mapping_dialog;
mod measure;
pub mod occurrences;
mod panel;
mod pipeline;
mod plots;
pub mod png;
pub mod present;
mod proposals;
pub mod recovery;
pub mod renderer;
mod result;
pub mod robot_view;
pub mod scene;
pub mod session;
pub mod soft_paint;
mod sources;
pub mod switches;
pub mod timeline;
mod timeline_cycles;
mod track_paint;
mod ui_state;
mod viewport;
mod weights;

use std::path::PathBuf;

use eframe::egui;

pub use crate::demo::Demo;
use crate::editor::command::Editor;
use crate::editor::playback::Playback;
use crate::editor::project::{self, Project};
use camera::OrbitCamera;
use diagnostics::Diagnostics;
pub use input::SHORTCUTS;
pub use plots::PlotTab;
use renderer::ViewportResources;
use session::{MotionStore, PlotState, Session, WeightsState};
use switches::Switches;
pub use ui_state::{SegmentationChoices, UiState};

/// What the GPU gives the app: whether there is one, and the cheaper painting of a software
/// adapter.
#[derive(Default)]
struct GpuState {
    has_gpu: bool,
    /// egui's shapes painted by a cheaper shader, on a software adapter (see [`soft_paint`]).
    soft_painter: Option<soft_paint::SoftPainter>,
    /// eframe clears the frame to the panel colour: panels and views draw no background.
    frame_cleared: bool,
}

/// The editor application.
pub struct HstmmApp {
    pub state: UiState,
    /// Everything derived from the current prototypes.
    pub session: Session,
    pub editor: Editor,
    pub playback: Playback,
    pub camera: OrbitCamera,
    pub weights: WeightsState,
    pub plot: PlotState,
    pub diagnostics: Diagnostics,
    pub project_path: Option<PathBuf>,
    /// This session's autosave and earlier sessions' unsaved work offered back.
    pub recovery: recovery::Recovery,
    /// Whether the window is being closed with unsaved changes.
    pub closing: closing::Closing,
    /// The length unit BVH files are opened in (File > BVH units); `None` guesses it.
    pub bvh_units: Option<crate::formats::LengthUnit>,
    /// Motions read in this run, for undo and redo of prototype changes.
    motions: MotionStore,
    /// Files being read in the background.
    loading: Vec<loading::Loading>,
    /// A CSV waiting for its column mapping.
    mapping: Option<mapping_dialog::MappingDialog>,
    /// Presentation mode, while it is on.
    pub presentation: Option<present::Presenter>,
    gpu: GpuState,
    /// The viewport's last rectangle (points), for screenshots.
    viewport_rect: Option<egui::Rect>,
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
        app.gpu.frame_cleared = true;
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
        app.gpu.has_gpu = has_gpu;
        app.gpu.soft_painter = cc
            .wgpu_render_state
            .as_ref()
            .filter(|_| Switches::get().soft_paint)
            .and_then(|rs| soft_paint::SoftPainter::for_software_adapter(rs, depth));
        app
    }

    /// Whether the 3-D views have a GPU to draw with.
    pub fn has_gpu(&self) -> bool {
        self.gpu.has_gpu
    }

    /// Whether egui's shapes go through [`soft_paint`] (a software adapter).
    pub fn soft_painting(&self) -> bool {
        self.gpu.soft_painter.is_some()
    }

    /// Leaves all painting to egui from now on (to compare the two).
    pub fn stop_soft_painting(&mut self) {
        self.gpu.soft_painter = None;
    }

    /// The app without a window (tests): the walking demo loaded.
    pub fn headless(state: UiState) -> Self {
        let state = UiState {
            segmentation: state.segmentation.validated(),
            ..state
        };
        let mut app = Self {
            state,
            session: Session::default(),
            editor: Editor::new(Project::new(Vec::new(), Vec::new())),
            playback: Playback::new(0.0, 120.0),
            camera: OrbitCamera::from_view(&project::View::default()),
            weights: WeightsState::default(),
            plot: PlotState::default(),
            diagnostics: Diagnostics::default(),
            project_path: None,
            recovery: recovery::Recovery::default(),
            closing: closing::Closing::default(),
            bvh_units: None,
            motions: MotionStore::default(),
            loading: Vec::new(),
            mapping: None,
            presentation: None,
            gpu: GpuState::default(),
            viewport_rect: None,
        };
        match app.diagnostics.measure.as_ref().map(|m| m.drag) {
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
}

impl eframe::App for HstmmApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let presenting = self.presentation.is_some();
        if !presenting {
            self.handle_input(&ctx);
        }
        let (dt, now, wall_dt) = ctx.input(|i| (i.stable_dt as f64, i.time, i.unstable_dt as f64));
        self.measure_begin(&ctx);
        self.update_analysis();
        self.update_key_features();
        self.playback.update(dt);
        if self.playback.playing {
            self.follow_figures(dt);
            ctx.request_repaint();
        }
        if !ctx.input(|i| i.pointer.any_down()) {
            self.editor.end_gesture();
        }
        let building = self.poll_model();
        let segmenting = self.poll_segmentation();
        let loading = self.poll_loading();
        if building || segmenting || loading {
            ctx.request_repaint_after(std::time::Duration::from_millis(30));
        }
        self.autosave(&ctx, now);
        self.recovery_dialog(&ctx);
        self.handle_close(&ctx);
        self.screenshots(&ctx, now);
        if self.presentation.is_some() {
            self.presentation_ui(ui, presenting);
            if let Some(painter) = &self.gpu.soft_painter {
                painter.take_over(&ctx);
            }
            self.measure_end(&ctx, wall_dt);
            return;
        }
        // In a window the frame is cleared to the panel colour: panels without a fill of their
        // own spare a software renderer shading every pixel twice.
        let mut panel = egui::Frame::side_top_panel(ui.style());
        let mut central = egui::Frame::central_panel(ui.style());
        if self.gpu.frame_cleared {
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
            egui::Panel::bottom("timeline").frame(panel).show(ui, |ui| {
                let action = self.session.timeline.ui(ui, &panel::panel_view!(self));
                self.apply(action);
            });
        }
        if self.state.show_plot {
            egui::Panel::bottom("plot")
                .frame(panel)
                .resizable(true)
                .default_size(220.0)
                .show(ui, |ui| {
                    let mut tab = self.state.plot_tab;
                    let action = self.plot.ui(ui, &panel::panel_view!(self), &mut tab);
                    self.state.plot_tab = tab;
                    self.apply(action);
                    if tab == PlotTab::Segmentation {
                        let view = panel::panel_view!(self);
                        let action = self.session.segmentation.delta_ui(ui, &view);
                        self.apply(action);
                    }
                });
        }
        if self.state.show_robot && self.session.morph.robot.is_some() {
            egui::Panel::right("pa10")
                .frame(panel)
                .resizable(true)
                .default_size(340.0)
                .show(ui, |ui| {
                    let action = self.session.robot.ui(ui, &panel::panel_view!(self));
                    self.apply(action);
                });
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
        self.mapping_window(&ctx);
        if let Some(painter) = &self.gpu.soft_painter {
            painter.take_over(&ctx);
        }
        self.measure_end(&ctx, wall_dt);
    }

    /// The panels' colour (they draw no background of their own).
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.state);
    }

    fn on_exit(&mut self) {
        self.exit_cleanly();
    }
}

/// Runs the editor; `files` are opened at start (motion files, a project, or `demo:NAME`), in
/// presentation mode with `present`.
pub fn run(files: Vec<PathBuf>, present: bool) -> Result<(), eframe::Error> {
    let mut viewport = egui::ViewportBuilder::default()
        .with_inner_size([1280.0, 800.0])
        .with_title("hstmm")
        .with_app_id("hstmm")
        .with_drag_and_drop(true);
    if let Some(icon) = icon::window_icon() {
        viewport = viewport.with_icon(std::sync::Arc::new(icon));
    }
    let mut options = eframe::NativeOptions {
        viewport,
        renderer: eframe::Renderer::Wgpu,
        depth_buffer: 32,
        // No gradients to band; dithering costs per pixel on software renderers.
        dithering: false,
        ..Default::default()
    };
    if !Switches::get().vsync {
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
            // Earlier sessions' unsaved work is offered before anything else (scripted runs,
            // which measure or take screenshots, only keep their own).
            if let Some(dir) = recovery::default_dir() {
                let dir = crate::editor::recovery::RecoveryDir::new(dir);
                let switches = Switches::get();
                if switches.measure.is_some() || switches.screenshot.is_some() {
                    app.recovery.dir = Some(dir);
                } else {
                    app.use_recovery_dir(dir);
                }
            }
            if present {
                app.wait_for_background();
                app.enter_presentation(Some(&cc.egui_ctx));
            }
            if let Some(t) = Switches::get().start_at_s {
                app.wait_for_background();
                app.playback.seek(t);
                app.frame_focus();
            }
            Ok(Box::new(app))
        }),
    )
}
