//! The timeline: one track per prototype with its primitives as coloured blocks (drag a
//! boundary to move it, snapping to key features unless Shift is held), the result's track in
//! synthesis order (drag a block to reorder: reassembly), the proposals of automatic
//! segmentation, and the playback cursor. Every change is a [`Command`].

use eframe::egui;

use super::HstmmApp;
use crate::editor::auto_segment::snap;
use crate::editor::command::{applied, Command, Edge};
use crate::editor::playback::Sync;

/// A boundary being dragged (shown where it would go; applied on release as one edit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryDrag {
    pub prototype: usize,
    pub primitive: usize,
    pub edge: Edge,
    pub frame: usize,
}

/// Height of one track (points).
const TRACK_H: f32 = 22.0;
/// Width of the track labels (points).
const LABEL_W: f32 = 120.0;
/// How near (points) a press must be to grab a boundary; snapping reach.
const GRAB_PX: f32 = 6.0;
const SNAP_PX: f32 = 10.0;

/// The colour of primitive `l` (hues around the circle).
pub fn primitive_color(l: usize, dark: bool) -> egui::Color32 {
    let hue = (l as f32 * 0.618_034) % 1.0;
    let hsva = egui::ecolor::Hsva::new(hue, 0.45, if dark { 0.55 } else { 0.85 }, 1.0);
    egui::Color32::from(hsva)
}

/// Frame ↔ x of one track.
#[derive(Debug, Clone, Copy)]
struct Scale {
    left: f32,
    width: f32,
    /// Frames the track's full width stands for.
    span_frames: f64,
}

impl Scale {
    fn x(&self, frame: f64) -> f32 {
        self.left + (frame / self.span_frames.max(1.0)) as f32 * self.width
    }
    fn frame(&self, x: f32) -> f64 {
        ((x - self.left) / self.width.max(1.0)) as f64 * self.span_frames
    }
}

/// The boundaries of one prototype's cuts one can grab: (frame, primitive, edge), a boundary
/// shared by neighbours once (as the earlier one's end).
fn handles(cuts: &[(usize, usize)]) -> Vec<(usize, usize, Edge)> {
    let mut out = Vec::new();
    for (l, &(s, e)) in cuts.iter().enumerate() {
        let shared_start = l > 0 && cuts[l - 1].1 == s;
        if !shared_start {
            out.push((s, l, Edge::Start));
        }
        out.push((e, l, Edge::End));
    }
    out
}

/// Where a boundary may go: strictly inside its neighbours.
fn boundary_range(cuts: &[(usize, usize)], l: usize, edge: Edge, frames: usize) -> (usize, usize) {
    let (s, e) = cuts[l];
    match edge {
        Edge::Start => {
            let lo = if l > 0 && cuts[l - 1].1 == s {
                cuts[l - 1].0 + 1
            } else {
                0
            };
            (lo, e.saturating_sub(1).max(lo))
        }
        Edge::End => {
            let hi = if l + 1 < cuts.len() && cuts[l + 1].0 == e {
                cuts[l + 1].1.saturating_sub(1)
            } else {
                frames.saturating_sub(1)
            };
            ((s + 1).min(hi), hi)
        }
    }
}

/// `cuts` of a recording of `from_frames` frames stretched onto one of `to_frames` frames,
/// every primitive at least one frame long; `None` when `to_frames` is too short.
pub fn scaled_cuts(
    cuts: &[(usize, usize)],
    from_frames: usize,
    to_frames: usize,
) -> Option<Vec<(usize, usize)>> {
    if to_frames < cuts.len() + 1 || to_frames < 2 {
        return None;
    }
    let ratio = (to_frames - 1) as f64 / from_frames.saturating_sub(1).max(1) as f64;
    let last = to_frames - 1;
    let mut out: Vec<(usize, usize)> = Vec::with_capacity(cuts.len());
    for &(s, e) in cuts {
        let mut s = ((s as f64 * ratio).round() as usize).min(last - 1);
        if let Some(&(_, prev_end)) = out.last() {
            s = s.max(prev_end.min(last - 1));
        }
        let e = ((e as f64 * ratio).round() as usize).clamp(s + 1, last);
        out.push((s, e));
    }
    Some(out)
}

/// A painter clipped to a track, with the track's outline drawn. No background: the blocks
/// cover the track and the panel colour shows in gaps (every shaded pixel counts on a software
/// renderer).
fn track_painter(ui: &egui::Ui, rect: egui::Rect) -> egui::Painter {
    let painter = ui.painter_at(rect);
    painter.rect_stroke(
        rect,
        2.0,
        egui::Stroke::new(1.0, ui.visuals().widgets.noninteractive.bg_stroke.color),
        egui::StrokeKind::Inside,
    );
    painter
}

/// Height of a primitive's coloured bar at the bottom of its block (points): the name sits
/// above it on the panel's colour. A thin bar rather than a filled block, because every shaded
/// pixel counts on a software renderer and a timeline of 8 tracks × 20 blocks is a fifth of the
/// window.
const BAR_H: f32 = 6.0;

/// One primitive's block: its bar, its start edge, its name (when it fits) and, when chosen, an
/// outline.
fn paint_block(
    ui: &egui::Ui,
    painter: &egui::Painter,
    block: egui::Rect,
    name: &str,
    fill: egui::Color32,
    selected: bool,
) {
    let block = block.shrink2(egui::vec2(0.5, 1.0));
    let bar = egui::Rect::from_x_y_ranges(block.x_range(), block.bottom() - BAR_H..=block.bottom());
    painter.rect_filled(bar, 1.0, fill);
    painter.rect_filled(
        egui::Rect::from_x_y_ranges(block.left()..=block.left() + 1.5, block.y_range()),
        0.0,
        fill,
    );
    if selected {
        painter.rect_stroke(
            block,
            2.0,
            egui::Stroke::new(1.5, ui.visuals().strong_text_color()),
            egui::StrokeKind::Inside,
        );
    }
    if block.width() > 14.0 {
        painter.text(
            egui::pos2(block.center().x, (block.top() + bar.top()) / 2.0),
            egui::Align2::CENTER_CENTER,
            name,
            egui::FontId::proportional(11.0),
            ui.visuals().strong_text_color(),
        );
    }
}

/// Thin vertical marks at `xs` as one mesh: one quad per pixel column, no anti-aliasing
/// (hundreds of key features cost a few triangles each, not a feathered line each).
fn ticks(
    xs: impl Iterator<Item = f32>,
    y: std::ops::RangeInclusive<f32>,
    color: egui::Color32,
) -> egui::Shape {
    let mut columns: Vec<i32> = xs.map(|x| x.round() as i32).collect();
    columns.sort_unstable();
    columns.dedup();
    let mut mesh = egui::Mesh::default();
    for x in columns {
        let r = egui::Rect::from_x_y_ranges(x as f32 - 0.5..=x as f32 + 0.5, y.clone());
        mesh.add_colored_rect(r, color);
    }
    egui::Shape::mesh(mesh)
}

/// The order after moving the block at `from` to `to` (positions in the order).
pub fn moved(order: &[usize], from: usize, to: usize) -> Vec<usize> {
    let mut out = order.to_vec();
    if from < out.len() {
        let item = out.remove(from);
        out.insert(to.min(out.len()), item);
    }
    out
}

/// Primitive names typed as an order: `I C A R`, `walk, wave, walk back` (commas when names
/// have spaces), or `ICAR` when every name is one letter. `None` when a name is unknown.
pub fn parse_order(text: &str, names: &[String]) -> Option<Vec<usize>> {
    let tokens: Vec<String> = if text.contains(',') {
        text.split(',')
            .map(|t| t.trim().to_string())
            .filter(|t| !t.is_empty())
            .collect()
    } else {
        text.split_whitespace().map(String::from).collect()
    };
    let single_letters = names.iter().all(|n| n.chars().count() == 1);
    let tokens = if tokens.len() == 1 && single_letters {
        tokens[0].chars().map(String::from).collect()
    } else {
        tokens
    };
    if tokens.is_empty() {
        return None;
    }
    // A name several primitives share stands for them in turn (the k-th "down block" typed is
    // the k-th primitive of that name, cycling), so that the shown order parses back to itself.
    let mut seen: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
    tokens
        .iter()
        .map(|t| {
            let candidates: Vec<usize> = (0..names.len()).filter(|&i| names[i] == *t).collect();
            let k = seen.entry(t.as_str()).or_insert(0);
            let pick = candidates.get(*k % candidates.len().max(1)).copied();
            *k += 1;
            pick
        })
        .collect()
}

impl HstmmApp {
    /// Brings the frames that boundaries snap to (key features of each prototype's
    /// characteristic points) up to date; they are recomputed only when the points, the
    /// settings or the prototypes change. Called once a frame, before the tracks read them.
    pub(super) fn update_snap_features(&mut self) {
        let points = self.characteristic_points();
        let key = format!(
            "{points:?}|{:?}|{:?}",
            self.editor.project.segmentation,
            self.figures
                .iter()
                .map(|f| (&f.motion.name, f.motion.frame_count()))
                .collect::<Vec<_>>()
        );
        if self.key_features.0 != key {
            let params = self.editor.project.segmentation;
            let all = self
                .figures
                .iter()
                .map(|f| {
                    crate::editor::auto_segment::key_feature_frames(&f.motion, &points, &params)
                        .unwrap_or_default()
                })
                .collect();
            self.key_features = (key, all);
        }
    }

    /// The project's characteristic points, or those guessed from the template's names.
    pub fn characteristic_points(&self) -> Vec<String> {
        let chosen = &self.editor.project.characteristic_points;
        if !chosen.is_empty() {
            return chosen.clone();
        }
        self.figures
            .get(
                self.segment_template
                    .min(self.figures.len().saturating_sub(1)),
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
        for p in 0..self.figures.len() {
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
        self.selected_primitive = self.selected_primitive.min(names.len() - 1);
        let l = self.selected_primitive;
        let mut command = None;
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
            if !self.order_buffer.1 || self.order_buffer.0.is_empty() {
                self.order_buffer.0 = shown.clone();
            }
            let order_edit = ui
                .add(
                    egui::TextEdit::singleline(&mut self.order_buffer.0)
                        .desired_width(160.0)
                        .id_salt("order"),
                )
                .labelled_by(label.id);
            self.order_buffer.1 = order_edit.has_focus();
            if order_edit.lost_focus() {
                match parse_order(&self.order_buffer.0, &names) {
                    Some(order) => command = Some(Command::SetOrder(order)),
                    None => self.errors.push(format!(
                        "order {:?}: use the primitive names ({})",
                        self.order_buffer.0,
                        names.join(", ")
                    )),
                }
                self.order_buffer = (shown, false);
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
    pub(super) fn split_command(&self) -> Option<Command> {
        let p = &self.editor.project;
        let first = self.figures.first()?;
        let frame = self.frame_of(first);
        let cuts0 = &p.prototypes.first()?.cuts;
        let l = cuts0
            .iter()
            .position(|&(s, e)| frame > s && frame < e)
            .unwrap_or(self.selected_primitive);
        let (s, e) = *cuts0.get(l)?;
        let r = if frame > s && frame < e {
            (frame - s) as f64 / (e - s) as f64
        } else {
            0.5
        };
        let frames: Option<Vec<usize>> = p
            .prototypes
            .iter()
            .map(|entry| {
                let (s, e) = *entry.cuts.get(l)?;
                (e > s + 1).then(|| (s + (r * (e - s) as f64).round() as usize).clamp(s + 1, e - 1))
            })
            .collect();
        let name = {
            let base = &p.primitive_names[l];
            let mut k = 2;
            let mut name = format!("{base} {k}");
            while p.primitive_names.contains(&name) {
                k += 1;
                name = format!("{base} {k}");
            }
            name
        };
        Some(Command::SplitPrimitive {
            index: l,
            frames: frames?,
            name,
        })
    }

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
            let f = &self.figures[p];
            (
                f.motion.name.clone(),
                f.motion.frame_count(),
                f.motion.fps(),
                f.color32(),
                self.frame_of(f),
            )
        };
        let features = self.key_features.1.get(p).cloned().unwrap_or_default();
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
            let drag = self.boundary_drag.filter(|d| d.prototype == p);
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
                    l == self.selected_primitive,
                );
            }
            painter.add(ticks(
                features.iter().map(|&f| scale.x(f as f64)),
                rect.top() + 1.0..=rect.top() + 4.0,
                ui.visuals().text_color(),
            ));
            if let Some(proposal) = self.proposals.iter().find(|q| q.prototype == p) {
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
            if let Some(d) = self.boundary_drag.take().filter(|d| d.prototype == p) {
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
                    self.selected_primitive = l;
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
            let r = self.result.as_ref()?;
            (r.motion.frame_count(), r.motion.fps(), self.frame_of(r))
        };
        let order = self.editor.project.order.clone();
        let boundaries = self.result_boundaries.clone();
        if boundaries.len() != order.len() + 1 {
            return None;
        }
        let names = self.editor.project.primitive_names.clone();
        let mut command = None;
        ui.horizontal(|ui| {
            let status = if self.model_job.is_some() {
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
            for guard in &self.guards {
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
                        command = Some(Command::SetOrder(next));
                    }
                }
            }
            if response.clicked() {
                if let Some(i) = pointer.and_then(|p| block_at(p.x)) {
                    self.selected_primitive = order[i];
                }
            }
        });
        command
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shared_boundaries_are_one_handle_and_stay_inside_their_neighbours() {
        let cuts = [(0, 10), (10, 20), (25, 40)];
        let h = handles(&cuts);
        assert_eq!(
            h,
            vec![
                (0, 0, Edge::Start),
                (10, 0, Edge::End),
                (20, 1, Edge::End),
                (25, 2, Edge::Start),
                (40, 2, Edge::End)
            ]
        );
        assert_eq!(boundary_range(&cuts, 0, Edge::End, 50), (1, 19));
        assert_eq!(boundary_range(&cuts, 2, Edge::Start, 50), (0, 39));
        assert_eq!(boundary_range(&cuts, 2, Edge::End, 50), (26, 49));
    }

    #[test]
    fn cuts_scale_onto_other_lengths() {
        let cuts = [(0, 50), (50, 99)];
        assert_eq!(
            scaled_cuts(&cuts, 100, 199),
            Some(vec![(0, 100), (100, 198)])
        );
        assert_eq!(scaled_cuts(&cuts, 100, 3), Some(vec![(0, 1), (1, 2)]));
        assert_eq!(scaled_cuts(&cuts, 100, 2), None);
    }

    #[test]
    fn orders_move_and_parse() {
        assert_eq!(moved(&[0, 1, 2, 3], 2, 1), vec![0, 2, 1, 3]);
        assert_eq!(moved(&[0, 1, 2, 3], 0, 3), vec![1, 2, 3, 0]);
        let names: Vec<String> = ["I", "C", "A", "R"].map(String::from).to_vec();
        assert_eq!(parse_order("IACR", &names), Some(vec![0, 2, 1, 3]));
        assert_eq!(parse_order("I A C R", &names), Some(vec![0, 2, 1, 3]));
        assert_eq!(parse_order("I, A, C, R", &names), Some(vec![0, 2, 1, 3]));
        assert_eq!(parse_order("IAXR", &names), None);
        let words: Vec<String> = ["walk", "wave", "walk back"].map(String::from).to_vec();
        assert_eq!(parse_order("walk wave walk", &words), Some(vec![0, 1, 0]));
        assert_eq!(
            parse_order("wave, walk back , walk", &words),
            Some(vec![1, 2, 0])
        );
        let kata: Vec<String> = ["block", "punch", "block"].map(String::from).to_vec();
        assert_eq!(parse_order("block punch block", &kata), Some(vec![0, 1, 2]));
        assert_eq!(parse_order("block block punch", &kata), Some(vec![0, 2, 1]));
    }
}
