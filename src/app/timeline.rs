//! The timeline: one track per prototype with its primitives as coloured blocks (drag a
//! boundary to move it, snapping to key features unless Shift is held), the result's track in
//! synthesis order (drag a block to reorder: reassembly), the proposals of automatic
//! segmentation, and the playback cursor. Every change is a [`Command`].

use eframe::egui;

use super::panel::{Action, PanelView};
use crate::editor::auto_segment::snap;
use crate::editor::command::{applied, Command};
use crate::editor::playback::Sync;
use crate::editor::timeline::{boundary_range, handles, moved, parse_order, BoundaryDrag};

pub use super::track_paint::primitive_color;
use super::track_paint::{
    paint_block, ticks, track_painter, Scale, GRAB_PX, LABEL_W, SNAP_PX, TRACK_H,
};
use super::track_paint::{CONTACT_COLORS, DOUBTFUL_COLOR};

/// The timeline of primitives: selection, drags and text fields being edited.
pub struct TimelineState {
    /// The primitive chosen on the timeline (weights pad, inspector, rename, delete).
    pub selected: usize,
    pub boundary_drag: Option<BoundaryDrag>,
    /// A result block being dragged to a new place in the order: its position and the
    /// pointer's last x.
    pub(super) order_drag: Option<(usize, f32)>,
    /// The name being edited: (primitive, text), and whether its field has focus.
    pub(super) rename_buffer: (usize, String),
    pub(super) rename_focus: bool,
    /// The order being typed, and whether its field has focus.
    pub(super) order_buffer: (String, bool),
}

impl Default for TimelineState {
    fn default() -> Self {
        Self {
            selected: 0,
            boundary_drag: None,
            order_drag: None,
            rename_buffer: (usize::MAX, String::new()),
            rename_focus: false,
            order_buffer: (String::new(), false),
        }
    }
}

impl TimelineState {
    /// The key-feature frames of prototype `p` that its boundaries snap to.
    fn snap_frames(view: &PanelView, p: usize) -> Vec<usize> {
        view.key_features.get(p).cloned().unwrap_or_default()
    }

    /// The timeline panel: the toolbar, one track per prototype, the result's track.
    pub fn ui(&mut self, ui: &mut egui::Ui, view: &PanelView) -> Option<Action> {
        let mut action = self.toolbar(ui, view);
        for p in 0..view.figures.len() {
            if let Some(a) = self.prototype_track(ui, view, p) {
                action = Some(a);
            }
        }
        if let Some(a) = self.result_track(ui, view) {
            action = Some(a);
        }
        action
    }

    fn toolbar(&mut self, ui: &mut egui::Ui, view: &PanelView) -> Option<Action> {
        let names = view.project.primitive_names.clone();
        if names.is_empty() {
            ui.label("No primitives: open two or more prototypes to cut and blend them.");
            return None;
        }
        self.selected = self.selected.min(names.len() - 1);
        let l = self.selected;
        let mut command = None;
        let mut problem = None;
        let mut cycles = None;
        ui.horizontal(|ui| {
            let label = ui
                .label("Primitive")
                .on_hover_text("Click a block to choose a primitive");
            if self.rename_buffer.0 != l || !self.rename_focus {
                self.rename_buffer = (l, names[l].clone());
            }
            let edit = ui
                .add(
                    egui::TextEdit::singleline(&mut self.rename_buffer.1)
                        .desired_width(90.0)
                        .id_salt("rename primitive"),
                )
                .labelled_by(label.id);
            let edit = edit.on_hover_text("Rename the chosen primitive (Enter)");
            self.rename_focus = edit.has_focus();
            if edit.lost_focus() && self.rename_buffer.1.trim() != names[l] {
                let name = self.rename_buffer.1.trim().to_string();
                if !name.is_empty() {
                    command = Some(Command::RenamePrimitive { index: l, name });
                }
            }
            let by_hand = !crate::editor::cycle_layout::is_cycle_layout(view.project);
            let cycles_note = "Walks are cut into cycles: choose Cycles: off to cut by hand";
            if ui
                .add_enabled(by_hand, egui::Button::new("Split at cursor"))
                .on_hover_text("Cut the primitive under the playback cursor in two (S)")
                .on_disabled_hover_text(cycles_note)
                .clicked()
            {
                command = view.split_command();
            }
            if ui
                .add_enabled(by_hand && names.len() > 1, egui::Button::new("Delete"))
                .on_hover_text("Join the chosen primitive with its neighbour (Delete)")
                .on_disabled_hover_text(cycles_note)
                .clicked()
            {
                command = Some(Command::DeletePrimitive { index: l });
            }
            ui.separator();
            let label = ui.label("Order").on_hover_text(
                "The result's primitives in order: drag blocks on the result track, or type \
                 names (ICAR, IACR, walk wave walk) and press Enter",
            );
            let effective = crate::editor::cycle_layout::effective_order(view.project);
            let current: Vec<&str> = effective
                .iter()
                .filter_map(|&o| names.get(o).map(String::as_str))
                .collect();
            let spaced = names.iter().any(|n| n.contains(' '));
            let shown = current.join(if spaced { ", " } else { " " });
            if !self.order_buffer.1 || self.order_buffer.0.is_empty() {
                self.order_buffer.0 = shown.clone();
            }
            if !by_hand {
                // Cycles play in their order: the field shows it.
                self.order_buffer = (shown.clone(), false);
            }
            let order_edit = ui
                .add_enabled(
                    by_hand,
                    egui::TextEdit::singleline(&mut self.order_buffer.0)
                        .desired_width(160.0)
                        .id_salt("order"),
                )
                .labelled_by(label.id);
            self.order_buffer.1 = order_edit.has_focus();
            if order_edit.lost_focus() {
                match parse_order(&self.order_buffer.0, &names) {
                    Some(order) => command = Some(Command::SetOrder(order)),
                    None => {
                        problem = Some(format!(
                            "order {:?}: use the primitive names ({})",
                            self.order_buffer.0,
                            names.join(", ")
                        ))
                    }
                }
                self.order_buffer = (shown, false);
            }
            ui.separator();
            cycles = self.cycles_control(ui, view);
            ui.separator();
            if crate::editor::cycle_layout::is_cycle_layout(view.project) {
                ui.label("Cut at the left foot's touchdowns; choose Cycles: off to cut by hand.");
            } else {
                ui.label(
                    "Drag a boundary to move it; it snaps to key features (hold Shift for free).",
                )
                .on_hover_text("Ticks under a track mark its key features");
            }
        });
        cycles.or_else(|| {
            command
                .map(Action::edit)
                .or_else(|| problem.map(Action::Problem))
        })
    }

    /// A track's name at the left of its row, in its colour; the label's rect.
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
    fn prototype_track(&mut self, ui: &mut egui::Ui, view: &PanelView, p: usize) -> Option<Action> {
        let dark = view.dark;
        let entry = view.project.prototypes.get(p)?.clone();
        let (name, frames, fps, color, frame_now) = {
            let f = &view.figures[p];
            (
                f.motion.name.clone(),
                f.motion.frame_count(),
                f.motion.fps(),
                f.color32(),
                view.frame_of(f),
            )
        };
        let features = Self::snap_frames(view, p);
        let mut action = None;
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
            let scale = track_scale(view, rect, frames, fps);
            let drag = self.boundary_drag.filter(|d| d.prototype == p);
            let mut cuts = entry.cuts.clone();
            if let Some(d) = drag {
                let moved = applied(
                    view.project,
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
            // A cycle that fills several slots (a prototype of fewer cycles) is one block.
            let mut l = 0;
            while l < cuts.len() {
                let (s, e) = cuts[l];
                let mut last = l;
                while last + 1 < cuts.len() && cuts[last + 1] == (s, e) {
                    last += 1;
                }
                let block = egui::Rect::from_x_y_ranges(
                    scale.x(s as f64)..=scale.x(e as f64),
                    rect.y_range(),
                );
                let names = &view.project.primitive_names;
                let label = if last > l {
                    format!("{}-{}", names[l], names[last].trim_start_matches("cycle "))
                } else {
                    names[l].clone()
                };
                paint_block(
                    ui,
                    &painter,
                    block,
                    &label,
                    primitive_color(l, dark),
                    (l..=last).contains(&self.selected),
                );
                l = last + 1;
            }
            painter.add(ticks(
                features.iter().map(|&f| scale.x(f as f64)),
                rect.top() + 1.0..=rect.top() + 4.0,
                ui.visuals().text_color(),
            ));
            if let Some(proposal) = view.proposals.list.iter().find(|q| q.prototype == p) {
                for &(s, e) in &proposal.cuts {
                    for f in [s, e] {
                        let x = scale.x(f as f64);
                        painter.line_segment(
                            [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
                            egui::Stroke::new(2.0, egui::Color32::from_rgb(255, 170, 40)),
                        );
                    }
                }
                // Doubtful boundaries, to inspect: thicker, red, with a question mark.
                for b in proposal.doubtful_boundaries(view.doubtful_below) {
                    let x = scale.x(b.frame as f64);
                    painter.line_segment(
                        [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
                        egui::Stroke::new(3.5, DOUBTFUL_COLOR),
                    );
                    painter.text(
                        egui::pos2(x + 3.0, rect.top()),
                        egui::Align2::LEFT_TOP,
                        "?",
                        egui::FontId::proportional(11.0),
                        DOUBTFUL_COLOR,
                    );
                    // Where the best segmentation that puts it elsewhere has it: thin, over
                    // the track's lower half.
                    if let Some(f) = b.alternative {
                        let x = scale.x(f as f64);
                        painter.line_segment(
                            [egui::pos2(x, rect.center().y), egui::pos2(x, rect.bottom())],
                            egui::Stroke::new(1.5, DOUBTFUL_COLOR),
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
            action = self.track_input(view, &response, p, &cuts, frames, &features, scale, fps);
        });
        action
    }

    /// Press, drag and release on a prototype track.
    #[allow(clippy::too_many_arguments)]
    fn track_input(
        &mut self,
        view: &PanelView,
        response: &egui::Response,
        p: usize,
        cuts: &[(usize, usize)],
        frames: usize,
        features: &[usize],
        scale: Scale,
        fps: f64,
    ) -> Option<Action> {
        let pointer = response.interact_pointer_pos();
        // A drag starts once the pointer has moved a little: grab where it was pressed.
        let pressed_at = response.ctx.input(|i| i.pointer.press_origin());
        // Cycles are cut at the left foot's touchdowns: their boundaries are not dragged.
        let locked = crate::editor::cycle_layout::is_cycle_layout(view.project);
        if response.drag_started() && !locked {
            if let Some(pos) = pressed_at {
                let grabbed = handles(cuts)
                    .into_iter()
                    .map(|(f, l, edge)| ((scale.x(f as f64) - pos.x).abs(), f, l, edge))
                    .filter(|(d, ..)| *d <= GRAB_PX)
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                if let Some((_, frame, primitive, edge)) = grabbed {
                    self.boundary_drag = Some(BoundaryDrag {
                        prototype: p,
                        primitive,
                        edge,
                        frame,
                    });
                }
            }
        }
        if let (Some(pos), Some(drag)) = (pointer, self.boundary_drag.as_mut()) {
            if drag.prototype == p && response.dragged() {
                let base = &view.project.prototypes[p].cuts;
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
            if let Some(d) = self.boundary_drag.take().filter(|d| d.prototype == p) {
                return Some(Action::edit(Command::MoveBoundary {
                    prototype: d.prototype,
                    primitive: d.primitive,
                    edge: d.edge,
                    frame: d.frame,
                }));
            }
        }
        if response.clicked() {
            if let Some(pos) = pointer {
                let frame = scale.frame(pos.x).round().max(0.0) as usize;
                if let Some(l) = cuts.iter().position(|&(s, e)| frame >= s && frame <= e) {
                    self.selected = l;
                }
                let frame = frame.min(frames.saturating_sub(1));
                return Some(Action::Seek {
                    time_s: view.time_of_frame(frame, frames, fps),
                });
            }
        }
        None
    }

    /// The result's track: its primitives in synthesis order; drag a block to reorder.
    fn result_track(&mut self, ui: &mut egui::Ui, view: &PanelView) -> Option<Action> {
        let dark = view.dark;
        let (frames, fps, frame_now) = {
            let r = view.morph.result.as_ref()?;
            (r.motion.frame_count(), r.motion.fps(), view.frame_of(r))
        };
        let order = crate::editor::cycle_layout::effective_order(view.project);
        let cyclic = crate::editor::cycle_layout::is_cycle_layout(view.project);
        let boundaries = view.morph.boundaries.clone();
        if boundaries.len() != order.len() + 1 {
            return None;
        }
        let names = view.project.primitive_names.clone();
        let mut command = None;
        ui.horizontal(|ui| {
            let status = if view.morph.job.is_some() {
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
            let feet = view
                .morph
                .contacts
                .as_ref()
                .map_or(String::new(), |report| {
                    let legs: Vec<String> = report
                        .legs
                        .iter()
                        .map(|l| format!("{} {}", l.leg, l.intervals.len()))
                        .collect();
                    format!(
                        "\nStrips along the top: the feet planted (contacts per foot: {})",
                        legs.join(", ")
                    )
                });
            let response = response.on_hover_text(if cyclic {
                format!(
                    "The morph's cycles: lead-in, as many cycles as the weights give (or the \
                     number chosen under Cycles), lead-out{feet}"
                )
            } else {
                format!("The morph in synthesis order: drag a block to reorder (reassembly){feet}")
            });
            let scale = track_scale(view, rect, frames, fps);
            let painter = track_painter(ui, rect);
            let block_of = |i: usize| {
                egui::Rect::from_x_y_ranges(
                    scale.x(boundaries[i] as f64)..=scale.x(boundaries[i + 1] as f64),
                    rect.y_range(),
                )
            };
            for (i, &l) in order.iter().enumerate() {
                let dragged = self.order_drag.is_some_and(|(from, _)| from == i);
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
            for guard in &view.morph.guards {
                let span = egui::Rect::from_x_y_ranges(
                    scale.x(guard.start_frame as f64)
                        ..=scale
                            .x(guard.end_frame as f64)
                            .max(scale.x(guard.start_frame as f64) + 2.0),
                    rect.bottom() - 4.0..=rect.bottom(),
                );
                painter.rect_filled(span, 0.0, egui::Color32::from_rgb(255, 200, 0));
            }
            // Where the result's feet are planted: a strip per leg along the top.
            if let Some(report) = &view.morph.contacts {
                for (l, leg) in report.legs.iter().enumerate() {
                    let top = rect.top() + 1.0 + 4.0 * l as f32;
                    for &(a, b) in &leg.intervals {
                        let span = egui::Rect::from_x_y_ranges(
                            scale.x(a as f64)..=scale.x(b as f64).max(scale.x(a as f64) + 2.0),
                            top..=top + 3.0,
                        );
                        painter.rect_filled(span, 0.0, CONTACT_COLORS[l % 2]);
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
            let pointer = response.interact_pointer_pos();
            let block_at = |x: f32| (0..order.len()).find(|&i| block_of(i).x_range().contains(x));
            // Cycles play in their order: no reassembly.
            if response.drag_started() && !cyclic {
                let pressed_at = response.ctx.input(|i| i.pointer.press_origin());
                self.order_drag = pressed_at.and_then(|p| Some((block_at(p.x)?, p.x)));
            }
            if let (Some(drag), Some(pos)) = (self.order_drag.as_mut(), pointer) {
                drag.1 = pos.x;
            }
            if let Some((from, x)) = self.order_drag {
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
                    self.order_drag = None;
                    let next = moved(&order, from, to);
                    if next != order {
                        command = Some(Action::edit(Command::SetOrder(next)));
                    }
                }
            }
            if response.clicked() {
                if let Some(i) = pointer.and_then(|p| block_at(p.x)) {
                    self.selected = order[i];
                }
            }
        });
        command
    }
}

/// Frame ↔ x of a track of a motion of `frames` frames at `fps`, as the playback syncs them.
fn track_scale(view: &PanelView, rect: egui::Rect, frames: usize, fps: f64) -> Scale {
    let span_frames = match view.playback.sync {
        Sync::Normalized => frames.saturating_sub(1).max(1) as f64,
        Sync::Absolute => view.playback.duration_s().max(1e-6) * fps,
    };
    Scale {
        left: rect.left(),
        width: rect.width(),
        span_frames,
    }
}
