//! Keyboard shortcuts and dropped files.

use eframe::egui;

use super::HstmmApp;
use crate::editor::command::Command;

/// The editor's keyboard shortcuts (shown in the Help menu).
pub const SHORTCUTS: &[(&str, &str)] = &[
    ("Space", "play or pause"),
    ("Left / Right", "previous or next frame"),
    ("F", "frame all figures"),
    (
        "F11",
        "presentation mode (Esc leaves; arrows, 1-6, Space inside)",
    ),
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

impl HstmmApp {
    /// Keyboard shortcuts and dropped files.
    pub(super) fn handle_input(&mut self, ctx: &egui::Context) {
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
        if ctx.input(|i| i.key_pressed(egui::Key::F11)) {
            self.enter_presentation(Some(ctx));
            return;
        }
        let (split, delete) = ctx.input(|i| {
            (
                i.key_pressed(egui::Key::S) && i.modifiers.is_none(),
                i.key_pressed(egui::Key::Delete),
            )
        });
        if split {
            if let Some(c) = super::panel::panel_view!(self).split_command() {
                self.edit(c);
            }
        }
        if delete && self.editor.project.primitive_names.len() > 1 {
            self.edit(Command::DeletePrimitive {
                index: self.session.timeline.selected,
            });
        }
        if !dropped.is_empty() {
            self.open_paths(&dropped);
        }
    }
}
