//! What the editor reports: the error list, screenshots of the viewport (`HSTMM_SCREENSHOT`),
//! and frame-time measurements of scripted runs.

use std::path::PathBuf;
use std::sync::mpsc::{channel, Receiver, Sender};

use eframe::egui;

use super::measure::{LoadPhase, Measure};
use super::png;
use super::switches::Switches;
use super::HstmmApp;

/// Errors, screenshots and measurements.
pub struct Diagnostics {
    pub errors: Vec<String>,
    /// With `HSTMM_MEASURE_FRAMES=N`: play and report the frame times of N frames on stderr.
    pub(super) measure: Option<Measure>,
    pub(super) screenshot_taken: bool,
    /// Results of screenshots written from eframe's callback.
    screenshots: (Sender<String>, Receiver<String>),
    /// With `HSTMM_MEASURE_OPEN`: the file to load halfway through the measurement.
    measure_open: Option<PathBuf>,
}

impl Default for Diagnostics {
    fn default() -> Self {
        Self {
            errors: Vec::new(),
            measure: Measure::from_switches(Switches::get()),
            screenshot_taken: false,
            screenshots: channel(),
            measure_open: Switches::get().measure_open.clone(),
        }
    }
}

impl HstmmApp {
    /// Asks eframe for the next frame's pixels and writes the viewport's part of them as PNG.
    pub fn screenshot(&mut self, ctx: &egui::Context, path: PathBuf) {
        let rect = match self.viewport_rect {
            Some(r) if !Switches::get().screenshot_window => r,
            _ => ctx.content_rect(),
        };
        let ppp = ctx.pixels_per_point();
        let sender = self.diagnostics.screenshots.0.clone();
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

    /// Once a frame: the scripted screenshot, two seconds in, and the messages of finished
    /// screenshots.
    pub(super) fn screenshots(&mut self, ctx: &egui::Context, now_s: f64) {
        if let Some(path) = Switches::get()
            .screenshot
            .clone()
            .filter(|_| !self.diagnostics.screenshot_taken)
        {
            if now_s > 2.0 && self.viewport_rect.is_some() {
                self.diagnostics.screenshot_taken = true;
                self.screenshot(ctx, path);
            }
            ctx.request_repaint();
        } else if Switches::get().screenshot.is_some() {
            // Until the scripted screenshot's message is in.
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
        while let Ok(message) = self.diagnostics.screenshots.1.try_recv() {
            eprintln!("{message}");
            if !message.starts_with("saved ") {
                self.diagnostics.errors.push(message);
            }
            if Switches::get().screenshot.is_some() && self.diagnostics.screenshot_taken {
                // A scripted screenshot: done.
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
        }
    }

    /// Begins a measured frame: with `HSTMM_MEASURE_DRAG`, one weight of one primitive moves
    /// every frame (a slider dragged back and forth); with `HSTMM_MEASURE_OPEN`, that file
    /// starts loading in the background halfway through.
    pub(super) fn measure_begin(&mut self, ctx: &egui::Context) {
        let Some(m) = self.diagnostics.measure.as_mut() else {
            return;
        };
        m.begin();
        ctx.request_repaint();
        let (k, drag, halfway, compare) = (m.frame_index(), m.drag, m.halfway(), m.compare);
        if compare {
            // Blocks of 20 frames in turn, so that drift in the machine's speed falls on both.
            self.state.figure_style = if (k / 20) % 2 == 1 {
                super::scene::FigureStyle::Shaded
            } else {
                super::scene::FigureStyle::Lines
            };
        }
        if drag {
            let value = 0.5 + 0.4 * (k as f64 * 0.15).sin();
            self.edit_in_gesture(
                crate::editor::command::Command::SetWeight {
                    primitive: Some(k % self.editor.project.primitive_names.len().max(1)),
                    prototype: 0,
                    value,
                    convex: true,
                },
                Some(1),
            );
        }
        if halfway && !compare {
            if let Some(path) = self.diagnostics.measure_open.take() {
                eprintln!("loading {} in the background", path.display());
                self.open_paths(&[path]);
            }
        }
    }

    /// Ends a measured frame; the report goes to stderr and the window closes when all frames
    /// are in.
    pub(super) fn measure_end(&mut self, ctx: &egui::Context, wall_dt_s: f64) {
        let compare = self.diagnostics.measure.as_ref().is_some_and(|m| m.compare);
        let loading = if compare {
            match self.state.figure_style {
                super::scene::FigureStyle::Lines => LoadPhase::Before,
                super::scene::FigureStyle::Shaded => LoadPhase::Loading,
            }
        } else if !self.loading.is_empty() {
            LoadPhase::Loading
        } else if self.diagnostics.measure_open.is_none() && Switches::get().measure_open.is_some()
        {
            LoadPhase::After
        } else {
            LoadPhase::Before
        };
        if let Some(report) = self
            .diagnostics
            .measure
            .as_mut()
            .and_then(|m| m.end(wall_dt_s, loading))
        {
            eprintln!("{report}");
            // A scripted run: done.
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }
}
