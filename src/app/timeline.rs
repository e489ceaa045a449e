//! The timeline: one track per prototype with its primitives as coloured blocks (drag a
//! boundary to move it, snapping to key features unless Shift is held), the result's track in
//! synthesis order (drag a block to reorder: reassembly), the proposals of automatic
//! segmentation, and the playback cursor. Every change is a [`Command`].

use eframe::egui;

use super::session::KeyFeaturesKey;
use super::HstmmApp;
use crate::editor::auto_segment::snap;
use crate::editor::command::{applied, Command};
use crate::editor::playback::Sync;
use crate::editor::timeline::{
    boundary_range, handles, moved, parse_order, split_command, BoundaryDrag,
};

pub use super::track_paint::primitive_color;
use super::track_paint::{
    paint_block, ticks, track_painter, Scale, GRAB_PX, LABEL_W, SNAP_PX, TRACK_H,
};

impl HstmmApp {
    /// Brings the frames that boundaries snap to (key features of each prototype's
    /// characteristic points) up to date; they are recomputed only when the points, the
    /// settings or the prototypes change. Called once a frame, before the tracks read them.
    pub(super) fn update_snap_features(&mut self) {
        let points = self.characteristic_points();
        let key = KeyFeaturesKey {
            sources: self.session.sources.clone(),
            points,
            params: self.editor.project.segmentation,
        };
        if self.session.timeline.key_features.as_ref().map(|(k, _)| k) != Some(&key) {
            let all = self
                .session
                .figures
                .iter()
                .map(|f| {
                    crate::editor::auto_segment::key_feature_frames(
                        &f.motion,
                        &key.points,
                        &key.params,
                    )
                    .unwrap_or_default()
                })
                .collect();
            self.session.timeline.key_features = Some((key, all));
        }
    }

    /// Splits the chosen primitive where the cursor is (see [`split_command`]).
    pub(super) fn split_command(&self) -> Option<Command> {
        let frame = self.frame_of(self.session.figures.first()?);
        split_command(&self.editor.project, frame, self.session.timeline.selected)
    }

    /// The key-feature frames of prototype `p` that its boundaries snap to.
    pub(super) fn snap_frames(&self, p: usize) -> Vec<usize> {
        self.session
            .timeline
            .key_features
            .as_ref()
            .and_then(|(_, all)| all.get(p).cloned())
            .unwrap_or_default()
    }

    /// The project's characteristic points, or those guessed from the template's names.
    pub fn characteristic_points(&self) -> Vec<String> {
        let chosen = &self.editor.project.characteristic_points;
        if !chosen.is_empty() {
            return chosen.clone();
        }
        self.session
            .figures
            .get(
                self.session
                    .segmentation
                    .template
                    .min(self.session.figures.len().saturating_sub(1)),
            )
            .map(|f| crate::editor::auto_segment::default_points(&f.motion))
            .unwrap_or_default()
    }

    fn track_scale(&self, rect: egui::Rect, frames: usize, fps: f64) -> Scale {
        let span_frames = match self.playback.sync {
            Sync::Normalized => frames.saturating_sub(1).max(1) as f64,
            Sync::Absolute => self.playback.duration_s().max(1e-6) * fps,
        };
        Scale {
            left: rect.left(),
            width: rect.width(),
            span_frames,
        }
    }

    /// The timeline panel.
    pub(super) fn timeline(&mut self, ui: &mut egui::Ui) {
        self.update_snap_features();
        self.timeline_toolbar(ui);
        let dark = self.state.dark;
        let mut command = None;
        for p in 0..self.session.figures.len() {
            if let Some(c) = self.prototype_track(ui, p, dark) {
                command = Some(c);
            }
        }
        if let Some(c) = self.result_track(ui, dark) {
            command = Some(c);
        }
        if let Some(c) = command {
            self.edit(c);
        }
    }

    fn timeline_toolbar(&mut self, ui: &mut egui::Ui) {
        let names = self.editor.project.primitive_names.clone();
        if names.is_empty() {
            ui.label("No primitives: open two or more prototypes to cut and blend them.");
            return;
        }
        self.session.timeline.selected = self.session.timeline.selected.min(names.len() - 1);
        let l = self.session.timeline.selected;
        let mut command = None;
        ui.horizontal(|ui| {
            let label = ui
                .label("Primitive")
                .on_hover_text("Click a block to choose a primitive");
            if self.session.timeline.rename_buffer.0 != l || !self.session.timeline.rename_focus {
                self.session.timeline.rename_buffer = (l, names[l].clone());
            }
            let edit = ui
                .add(
                    egui::TextEdit::singleline(&mut self.session.timeline.rename_buffer.1)
                        .desired_width(90.0)
                        .id_salt("rename primitive"),
                )
                .labelled_by(label.id);
            let edit = edit.on_hover_text("Rename the chosen primitive (Enter)");
            self.session.timeline.rename_focus = edit.has_focus();
            if edit.lost_focus() && self.session.timeline.rename_buffer.1.trim() != names[l] {
                let name = self.session.timeline.rename_buffer.1.trim().to_string();
                if !name.is_empty() {
                    command = Some(Command::RenamePrimitive { index: l, name });
                }
            }
            if ui
                .button("Split at cursor")
                .on_hover_text("Cut the primitive under the playback cursor in two (S)")
                .clicked()
            {
                command = self.split_command();
            }
            if ui
                .add_enabled(names.len() > 1, egui::Button::new("Delete"))
                .on_hover_text("Join the chosen primitive with its neighbour (Delete)")
                .clicked()
            {
                command = Some(Command::DeletePrimitive { index: l });
            }
            ui.separator();
            let label = ui.label("Order").on_hover_text(
                "The result's primitives in order: drag blocks on the result track, or type \
                 names (ICAR, IACR, walk wave walk) and press Enter",
            );
            let current: Vec<&str> = self
                .editor
                .project
                .order
                .iter()
                .filter_map(|&o| names.get(o).map(String::as_str))
                .collect();
            let spaced = names.iter().any(|n| n.contains(' '));
            let shown = current.join(if spaced { ", " } else { " " });
            if !self.session.timeline.order_buffer.1
                || self.session.timeline.order_buffer.0.is_empty()
            {
                self.session.timeline.order_buffer.0 = shown.clone();
            }
            let order_edit = ui
                .add(
                    egui::TextEdit::singleline(&mut self.session.timeline.order_buffer.0)
                        .desired_width(160.0)
                        .id_salt("order"),
                )
                .labelled_by(label.id);
            self.session.timeline.order_buffer.1 = order_edit.has_focus();
            if order_edit.lost_focus() {
                match parse_order(&self.session.timeline.order_buffer.0, &names) {
                    Some(order) => command = Some(Command::SetOrder(order)),
                    None => self.diagnostics.errors.push(format!(
                        "order {:?}: use the primitive names ({})",
                        self.session.timeline.order_buffer.0,
                        names.join(", ")
                    )),
                }
                self.session.timeline.order_buffer = (shown, false);
            }
            ui.separator();
            ui.label("Drag a boundary to move it; it snaps to key features (hold Shift for free).")
                .on_hover_text("Ticks under a track mark its key features");
        });
        if let Some(c) = command {
            self.edit(c);
        }
    }

    /// Splits the chosen primitive at the cursor: at the same fraction of the primitive in every
    /// prototype as the cursor is in the first.
    fn track_label(ui: &mut egui::Ui, text: &str, color: egui::Color32) -> egui::Rect {
        let (rect, _) = ui.allocate_exact_size(egui::vec2(LABEL_W, TRACK_H), egui::Sense::hover());
        ui.painter().text(
            rect.left_center() + egui::vec2(4.0, 0.0),
            egui::Align2::LEFT_CENTER,
            text,
            egui::FontId::proportional(12.0),
            color,
        );
        rect
    }

    /// One prototype's track; the edit its drag or click makes.
    fn prototype_track(&mut self, ui: &mut egui::Ui, p: usize, dark: bool) -> Option<Command> {
        let entry = self.editor.project.prototypes.get(p)?.clone();
        let (name, frames, fps, color, frame_now) = {
            let f = &self.session.figures[p];
            (
                f.motion.name.clone(),
                f.motion.frame_count(),
                f.motion.fps(),
                f.color32(),
                self.frame_of(f),
            )
        };
        let features = self.snap_frames(p);
        let mut command = None;
        ui.horizontal(|ui| {
            Self::track_label(ui, &name, color);
            let width = ui.available_width().max(50.0);
            let (rect, response) =
                ui.allocate_exact_size(egui::vec2(width, TRACK_H), egui::Sense::click_and_drag());
            let track_name = format!("track {name}");
            response
                .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Group, true, &track_name));
            let response = response.on_hover_text(format!(
                "{name}: drag a boundary to move it (Shift: no snapping), click to choose a \
                 primitive and move the cursor"
            ));
            let scale = self.track_scale(rect, frames, fps);
            let drag = self
                .session
                .timeline
                .boundary_drag
                .filter(|d| d.prototype == p);
            let mut cuts = entry.cuts.clone();
            if let Some(d) = drag {
                let moved = applied(
                    &self.editor.project,
                    Command::MoveBoundary {
                        prototype: p,
                        primitive: d.primitive,
                        edge: d.edge,
                        frame: d.frame,
                    },
                );
                if let Ok(next) = moved {
                    cuts = next.prototypes[p].cuts.clone();
                }
            }
            let painter = track_painter(ui, rect);
            for (l, &(s, e)) in cuts.iter().enumerate() {
                let block = egui::Rect::from_x_y_ranges(
                    scale.x(s as f64)..=scale.x(e as f64),
                    rect.y_range(),
                );
                paint_block(
                    ui,
                    &painter,
                    block,
                    &self.editor.project.primitive_names[l],
                    primitive_color(l, dark),
                    l == self.session.timeline.selected,
                );
            }
            painter.add(ticks(
                features.iter().map(|&f| scale.x(f as f64)),
                rect.top() + 1.0..=rect.top() + 4.0,
                ui.visuals().text_color(),
            ));
            if let Some(proposal) = self
                .session
                .segmentation
                .proposals
                .iter()
                .find(|q| q.prototype == p)
            {
                for &(s, e) in &proposal.cuts {
                    for f in [s, e] {
                        let x = scale.x(f as f64);
                        painter.line_segment(
                            [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
                            egui::Stroke::new(2.0, egui::Color32::from_rgb(255, 170, 40)),
                        );
                    }
                }
            }
            let x_now = scale.x(frame_now as f64);
            painter.line_segment(
                [
                    egui::pos2(x_now, rect.top()),
                    egui::pos2(x_now, rect.bottom()),
                ],
                egui::Stroke::new(1.5, egui::Color32::from_rgb(255, 80, 80)),
            );
            command = self.track_input(&response, p, &cuts, frames, &features, scale, fps);
        });
        command
    }

    /// Press, drag and release on a prototype track.
    #[allow(clippy::too_many_arguments)]
    fn track_input(
        &mut self,
        response: &egui::Response,
        p: usize,
        cuts: &[(usize, usize)],
        frames: usize,
        features: &[usize],
        scale: Scale,
        fps: f64,
    ) -> Option<Command> {
        let pointer = response.interact_pointer_pos();
        // A drag starts once the pointer has moved a little: grab where it was pressed.
        let pressed_at = response.ctx.input(|i| i.pointer.press_origin());
        if response.drag_started() {
            if let Some(pos) = pressed_at {
                let grabbed = handles(cuts)
                    .into_iter()
                    .map(|(f, l, edge)| ((scale.x(f as f64) - pos.x).abs(), f, l, edge))
                    .filter(|(d, ..)| *d <= GRAB_PX)
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                if let Some((_, frame, primitive, edge)) = grabbed {
                    self.session.timeline.boundary_drag = Some(BoundaryDrag {
                        prototype: p,
                        primitive,
                        edge,
                        frame,
                    });
                }
            }
        }
        if let (Some(pos), Some(drag)) = (pointer, self.session.timeline.boundary_drag.as_mut()) {
            if drag.prototype == p && response.dragged() {
                let base = &self.editor.project.prototypes[p].cuts;
                let (lo, hi) = boundary_range(base, drag.primitive, drag.edge, frames);
                let raw = scale.frame(pos.x).round().max(0.0) as usize;
                let free = response.ctx.input(|i| i.modifiers.shift);
                let reach = (SNAP_PX / scale.width.max(1.0)) as f64 * scale.span_frames;
                let snapped = if free {
                    None
                } else {
                    snap(raw, features, reach.round() as usize)
                };
                drag.frame = snapped.unwrap_or(raw).clamp(lo, hi);
            }
        }
        if response.drag_stopped() {
            if let Some(d) = self
                .session
                .timeline
                .boundary_drag
                .take()
                .filter(|d| d.prototype == p)
            {
                return Some(Command::MoveBoundary {
                    prototype: d.prototype,
                    primitive: d.primitive,
                    edge: d.edge,
                    frame: d.frame,
                });
            }
        }
        if response.clicked() {
            if let Some(pos) = pointer {
                let frame = scale.frame(pos.x).round().max(0.0) as usize;
                if let Some(l) = cuts.iter().position(|&(s, e)| frame >= s && frame <= e) {
                    self.session.timeline.selected = l;
                }
                self.seek_to_frame(p, frame.min(frames.saturating_sub(1)), frames, fps);
            }
        }
        None
    }

    /// Moves the playback cursor to `frame` of figure `p`.
    fn seek_to_frame(&mut self, p: usize, frame: usize, frames: usize, fps: f64) {
        let _ = p;
        let t = match self.playback.sync {
            Sync::Normalized => {
                frame as f64 / frames.saturating_sub(1).max(1) as f64 * self.playback.duration_s()
            }
            Sync::Absolute => frame as f64 / fps.max(1e-9),
        };
        self.playback.seek(t);
    }

    /// The result's track: its primitives in synthesis order; drag a block to reorder.
    fn result_track(&mut self, ui: &mut egui::Ui, dark: bool) -> Option<Command> {
        let (frames, fps, frame_now) = {
            let r = self.session.morph.result.as_ref()?;
            (r.motion.frame_count(), r.motion.fps(), self.frame_of(r))
        };
        let order = self.editor.project.order.clone();
        let boundaries = self.session.morph.boundaries.clone();
        if boundaries.len() != order.len() + 1 {
            return None;
        }
        let names = self.editor.project.primitive_names.clone();
        let mut command = None;
        ui.horizontal(|ui| {
            let status = if self.session.morph.job.is_some() {
                "result (updating…)"
            } else {
                "result"
            };
            Self::track_label(ui, status, ui.visuals().strong_text_color());
            let width = ui.available_width().max(50.0);
            let (rect, response) =
                ui.allocate_exact_size(egui::vec2(width, TRACK_H), egui::Sense::click_and_drag());
            response
                .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Group, true, "track result"));
            let response = response.on_hover_text(
                "The morph in synthesis order: drag a block to reorder (reassembly)",
            );
            let scale = self.track_scale(rect, frames, fps);
            let painter = track_painter(ui, rect);
            let block_of = |i: usize| {
                egui::Rect::from_x_y_ranges(
                    scale.x(boundaries[i] as f64)..=scale.x(boundaries[i + 1] as f64),
                    rect.y_range(),
                )
            };
            for (i, &l) in order.iter().enumerate() {
                let dragged = self
                    .session
                    .timeline
                    .order_drag
                    .is_some_and(|(from, _)| from == i);
                let fill = primitive_color(l, dark);
                paint_block(
                    ui,
                    &painter,
                    block_of(i),
                    names.get(l).map_or("", String::as_str),
                    if dragged {
                        fill.gamma_multiply(0.4)
                    } else {
                        fill
                    },
                    false,
                );
            }
            for guard in &self.session.morph.guards {
                let span = egui::Rect::from_x_y_ranges(
                    scale.x(guard.start_frame as f64)
                        ..=scale
                            .x(guard.end_frame as f64)
                            .max(scale.x(guard.start_frame as f64) + 2.0),
                    rect.bottom() - 4.0..=rect.bottom(),
                );
                painter.rect_filled(span, 0.0, egui::Color32::from_rgb(255, 200, 0));
            }
            let x_now = scale.x(frame_now as f64);
            painter.line_segment(
                [
                    egui::pos2(x_now, rect.top()),
                    egui::pos2(x_now, rect.bottom()),
                ],
                egui::Stroke::new(1.5, egui::Color32::from_rgb(255, 80, 80)),
            );
            let pointer = response.interact_pointer_pos();
            let block_at = |x: f32| (0..order.len()).find(|&i| block_of(i).x_range().contains(x));
            if response.drag_started() {
                let pressed_at = response.ctx.input(|i| i.pointer.press_origin());
                self.session.timeline.order_drag =
                    pressed_at.and_then(|p| Some((block_at(p.x)?, p.x)));
            }
            if let (Some(drag), Some(pos)) = (self.session.timeline.order_drag.as_mut(), pointer) {
                drag.1 = pos.x;
            }
            if let Some((from, x)) = self.session.timeline.order_drag {
                // Where the block would go: before the first block whose middle is right of it.
                let to = (0..order.len())
                    .filter(|&i| i != from)
                    .filter(|&i| block_of(i).center().x < x)
                    .count();
                if response.dragged() {
                    let x = if to < order.len() {
                        let i = (0..order.len())
                            .filter(|&i| i != from)
                            .nth(to)
                            .unwrap_or(from);
                        block_of(i).left()
                    } else {
                        rect.right() - 1.0
                    };
                    painter.line_segment(
                        [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
                        egui::Stroke::new(3.0, ui.visuals().strong_text_color()),
                    );
                }
                if response.drag_stopped() {
                    self.session.timeline.order_drag = None;
                    let next = moved(&order, from, to);
                    if next != order {
                        command = Some(Command::SetOrder(next));
                    }
                }
            }
            if response.clicked() {
                if let Some(i) = pointer.and_then(|p| block_at(p.x)) {
                    self.session.timeline.selected = order[i];
                }
            }
        });
        command
    }
}
