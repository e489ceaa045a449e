//! The weights of eq. 9: per primitive a row of sliders, one per prototype (convex rows sum to
//! 1; free weights exaggerate), a "same for all primitives" lock, presets (all equal, a gradient
//! from prototype A to B across the primitives as LC 2 of Fig. 4), a 2-D barycentric pad for
//! three prototypes, and where the time-monotonicity guard held time back.

use eframe::egui;

use super::panel::{Action, PanelView};
use crate::editor::command::Command;
use crate::editor::presets;

/// The weights panel's choices (kept across sessions).
pub struct WeightsState {
    /// Weight gradient preset: from and to prototype.
    pub gradient: (usize, usize),
    /// Weight sliders: convex rows (sum 1) or free (exaggeration).
    pub convex: bool,
    /// Weight sliders move every primitive's weights together.
    pub same_for_all: bool,
}

impl Default for WeightsState {
    fn default() -> Self {
        Self {
            gradient: (0, 1),
            convex: true,
            same_for_all: false,
        }
    }
}

/// Side of the barycentric pad (points).
const PAD_PX: f32 = 150.0;

impl WeightsState {
    /// The weights section of the side panel.
    pub fn ui(&mut self, ui: &mut egui::Ui, view: &PanelView) -> Option<Action> {
        let p = view.project;
        if p.primitive_names.is_empty() || view.figures.len() < 2 {
            return None;
        }
        ui.separator();
        ui.heading("Weights");
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.convex, "convex").on_hover_text(
                "Each row sums to 1; off: free weights for exaggerations (-0.5 to 1.5)",
            );
            ui.checkbox(&mut self.same_for_all, "same for all")
                .on_hover_text("Move every primitive's weight together");
        });
        // An edit and the drag gesture it belongs to (one undo step per drag).
        let mut command = self.presets_row(ui, view).map(|c| (c, None));
        if view.figures.len() == 3 {
            if let Some(c) = self.barycentric_pad(ui, view) {
                command = Some(c);
            }
        }
        if let Some(c) = self.slider_rows(ui, view) {
            command = Some(c);
        }
        guard_warnings(ui, view);
        if let Some(c) = lambda_row(ui, view) {
            command = Some(c);
        }
        if let Some(c) = align_row(ui, view) {
            command = Some(c);
        }
        let mut contacts = view.project.contacts;
        if ui
            .checkbox(&mut contacts, "plant feet")
            .on_hover_text(
                "While the weighted prototypes' feet touch the floor, the result's feet stay \
                 planted (moving only as the prototypes' do) and never sink under the floor; \
                 knees and hips follow by leg IK. Off: the feet as the morph makes them",
            )
            .changed()
        {
            command = Some((Command::SetContacts(contacts), None));
        }
        // The feet where they are low, against the prototypes', by measures that do not use
        // the contact detector that decides what is planted.
        if let Some(feet) = &view.morph.low_feet {
            let ratio = |r: Option<f64>| r.map_or("-".to_string(), |r| format!("{r:.2}"));
            let step = view
                .morph
                .contacts
                .as_ref()
                .map(|c| {
                    format!(
                        "; planting moves a foot at most {:.2} cm a frame",
                        c.largest_correction_step_cm
                    )
                })
                .unwrap_or_default();
            ui.label(
                egui::RichText::new(format!(
                    "feet where low: {} × the prototypes' speed (lowest fifth), {} × (within 2 cm of the floor){step}",
                    ratio(feet.lowest_fifth_ratio),
                    ratio(feet.near_floor_ratio),
                ))
                .small(),
            )
            .on_hover_text(
                "Each foot joint's horizontal speed over the frames where it is lowest (its \
                 lowest 20 %), and over those within 2 cm of its lowest height in the \
                 prototypes, as a ratio to the same for the prototypes: 1 skates as much as \
                 they do, below 1 less",
            );
        }
        // How far the result travels against the weighted prototypes (bodies that travel).
        if let Some((path_m, ratio)) = view.morph.root_path {
            ui.label(
                egui::RichText::new(format!(
                    "root path {path_m:.2} m: {:.1} % of the weighted prototypes'",
                    100.0 * ratio
                ))
                .small(),
            )
            .on_hover_text(
                "The hips' path along the floor against the prototypes' own paths, each \
                 weighted by its weight over the primitives played. With the default number \
                 of cycles the lead-in and lead-out are cut to go as far as they do",
            );
        }
        // Why the feet are left alone, when the prototypes have none to plant.
        let finishing = view.morph.model.as_ref().map(|(_, built)| &built.finishing);
        // Marker figures only: a skeleton's result is rigid by forward kinematics, pen data
        // has no figure.
        let writing = view.figures.iter().all(|f| f.motion.pen_down().is_some());
        if !writing && finishing.is_some_and(|f| f.rotations.is_err()) {
            let mut rigid = view.project.rigid_edges;
            if ui
                .checkbox(&mut rigid, "rigid marker edges")
                .on_hover_text(
                    "Keep the stick figure's edges that stay within 5 % in every prototype \
                     (heel to toe, thigh to knee marker) at the weighted prototypes' lengths",
                )
                .changed()
            {
                command = Some((Command::SetRigidEdges(rigid), None));
            }
        }
        if let Some(Err(
            why @ (crate::contacts::ContactsOff::NoFeet { .. }
            | crate::contacts::ContactsOff::NoLegs { .. }),
        )) = finishing.map(|f| &f.contacts)
        {
            ui.label(egui::RichText::new(why.to_string()).small().weak());
        }
        let mut action = command.map(|(command, gesture)| Action::Edit { command, gesture });
        ui.horizontal(|ui| {
            if ui
                .add_enabled(view.can_undo, egui::Button::new("Undo"))
                .on_hover_text("Ctrl+Z")
                .clicked()
            {
                action = Some(Action::Undo);
            }
            if ui
                .add_enabled(view.can_redo, egui::Button::new("Redo"))
                .on_hover_text("Ctrl+Shift+Z")
                .clicked()
            {
                action = Some(Action::Redo);
            }
        });
        action
    }

    fn presets_row(&mut self, ui: &mut egui::Ui, view: &PanelView) -> Option<Command> {
        let n = view.figures.len();
        let primitives = view.project.primitive_names.len();
        let names: Vec<String> = view.figures.iter().map(|f| f.motion.name.clone()).collect();
        self.gradient.0 = self.gradient.0.min(n - 1);
        self.gradient.1 = self.gradient.1.min(n - 1);
        let mut command = None;
        ui.horizontal_wrapped(|ui| {
            if ui
                .button("All equal")
                .on_hover_text("Every prototype the same weight in every primitive")
                .clicked()
            {
                command = Some(Command::SetWeights {
                    primitive: None,
                    weights: presets::equal(n),
                });
            }
            if ui
                .button("Gradient")
                .on_hover_text(
                    "From all of the first prototype in the first primitive to all of the \
                     second in the last (LC 2 of Fig. 4)",
                )
                .clicked()
            {
                command = Some(presets::gradient_command(
                    primitives,
                    n,
                    self.gradient.0,
                    self.gradient.1,
                ));
            }
            for (which, label) in [(0, "from"), (1, "to")] {
                let current = if which == 0 {
                    &mut self.gradient.0
                } else {
                    &mut self.gradient.1
                };
                egui::ComboBox::new(("gradient", which), label)
                    .selected_text(names[*current].as_str())
                    .show_ui(ui, |ui| {
                        for (k, name) in names.iter().enumerate() {
                            ui.selectable_value(current, k, name);
                        }
                    });
            }
        });
        command
    }

    /// A triangle whose corners are the three prototypes; dragging the handle sets the chosen
    /// primitive's weights (every primitive's with "same for all") barycentrically.
    fn barycentric_pad(
        &mut self,
        ui: &mut egui::Ui,
        view: &PanelView,
    ) -> Option<(Command, Option<u64>)> {
        let l = view
            .selected
            .min(view.project.weights.len().saturating_sub(1));
        let row = view.project.weights.get(l)?.clone();
        let width = ui.available_width().clamp(PAD_PX, 2.0 * PAD_PX);
        let (rect, response) =
            ui.allocate_exact_size(egui::vec2(width, PAD_PX), egui::Sense::click_and_drag());
        response.widget_info(|| {
            egui::WidgetInfo::labeled(egui::Role::Group, true, "barycentric weights")
        });
        let response = response.on_hover_text(if self.same_for_all {
            "Drag: the weights of the three prototypes for every primitive".to_string()
        } else {
            format!(
                "Drag: the weights of the three prototypes for primitive {:?} (choose it on the \
                 timeline)",
                view.project.primitive_names[l]
            )
        });
        // An equilateral triangle in the middle, room for the names below and above.
        let side = (rect.width() * 0.6).min((rect.height() - 30.0) / 0.866);
        let top = egui::pos2(rect.center().x, rect.top() + 14.0);
        let corners_px = [
            top + egui::vec2(-side / 2.0, side * 0.866),
            top + egui::vec2(side / 2.0, side * 0.866),
            top,
        ];
        let corners = corners_px.map(|p| [p.x as f64, p.y as f64]);
        let painter = ui.painter_at(rect);
        painter.add(egui::Shape::convex_polygon(
            corners_px.to_vec(),
            ui.visuals().extreme_bg_color,
            egui::Stroke::new(1.0, ui.visuals().text_color()),
        ));
        for (k, c) in corners_px.iter().enumerate() {
            let f = &view.figures[k];
            painter.circle_filled(*c, 5.0, f.color32());
            // The lower names run outwards from their corners, so long names never meet.
            let (shift, align) = match k {
                0 => (egui::vec2(6.0, 7.0), egui::Align2::RIGHT_TOP),
                1 => (egui::vec2(-6.0, 7.0), egui::Align2::LEFT_TOP),
                _ => (egui::vec2(0.0, -8.0), egui::Align2::CENTER_BOTTOM),
            };
            painter.text(
                *c + shift,
                align,
                &f.motion.name,
                egui::FontId::proportional(10.0),
                ui.visuals().text_color(),
            );
        }
        let w = [row[0], row[1], row[2]];
        let at = presets::barycentric_point(w, corners);
        painter.circle(
            egui::pos2(at[0] as f32, at[1] as f32),
            6.0,
            ui.visuals().strong_text_color(),
            egui::Stroke::new(1.5, ui.visuals().extreme_bg_color),
        );
        let pos = response.interact_pointer_pos()?;
        if !(response.dragged() || response.clicked()) {
            return None;
        }
        let w = presets::barycentric([pos.x as f64, pos.y as f64], corners);
        let command = Command::SetWeights {
            primitive: if self.same_for_all { None } else { Some(l) },
            weights: w.to_vec(),
        };
        Some((command, response.dragged().then(|| response.id.value())))
    }

    fn slider_rows(
        &mut self,
        ui: &mut egui::Ui,
        view: &PanelView,
    ) -> Option<(Command, Option<u64>)> {
        let p = &view.project;
        let range = if self.convex { 0.0..=1.0 } else { -0.5..=1.5 };
        let names: Vec<String> = view.figures.iter().map(|f| f.motion.name.clone()).collect();
        let mut command = None;
        for (l, primitive) in p.primitive_names.iter().enumerate() {
            ui.label(primitive);
            for (k, name) in names.iter().enumerate() {
                let mut w = p.weights[l][k];
                let slider = ui
                    .add(
                        egui::Slider::new(&mut w, range.clone())
                            .text(format!("{} {primitive} · {name}", l + 1)),
                    )
                    .on_hover_text(format!(
                        "Weight of {name} in primitive {primitive} (eq. 9); drag, or type a value"
                    ));
                if slider.changed() {
                    let c = Command::SetWeight {
                        primitive: if self.same_for_all { None } else { Some(l) },
                        prototype: k,
                        value: w,
                        convex: self.convex,
                    };
                    command = Some((c, slider.dragged().then(|| slider.id.value())));
                }
            }
        }
        command
    }
}

/// λ of eq. 6 (normalised, so the same at any unit and size) and what it is in the
/// positions' units for each primitive of the current model.
fn lambda_row(ui: &mut egui::Ui, view: &PanelView) -> Option<(Command, Option<u64>)> {
    let mut lambda = view.project.lambda;
    let effective: Vec<f64> = view
        .morph
        .model
        .as_ref()
        .map(|(_, m)| {
            m.model
                .primitives
                .iter()
                .map(|p| p.effective_lambda)
                .collect()
        })
        .unwrap_or_default();
    let mut command = None;
    ui.horizontal(|ui| {
        let drag = ui
            .add(
                egui::DragValue::new(&mut lambda)
                    .range(0.0..=100.0)
                    .speed(0.01)
                    .prefix("λ = "),
            )
            .on_hover_text(
                "λ of eq. 6: how much a time shift costs against a spatial shift, measured \
                 against the prototypes' own spatial variance (a pure number: the same in \
                 mm or m and at any size). Larger: closer to uniform time; 0: time warps \
                 freely",
            );
        if drag.changed() {
            command = Some((
                Command::SetLambda(lambda),
                drag.dragged().then(|| drag.id.value()),
            ));
        }
        let lo = effective.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = effective.iter().cloned().fold(0.0, f64::max);
        if lo.is_finite() {
            let text = if hi > lo * 1.0001 {
                format!("effective {lo:.2e}..{hi:.2e} m²")
            } else {
                format!("effective {lo:.2e} m²")
            };
            ui.label(text).on_hover_text(
                "λ times each primitive's spatial variance: the weight of τ² against |ξ|² \
                 in metres squared that the correspondence used",
            );
        }
    });
    command
}

/// Where the morph's time had to be held back to stay monotone (section 2.4).
fn guard_warnings(ui: &mut egui::Ui, view: &PanelView) {
    if view.morph.guards.is_empty() {
        return;
    }
    let names = &view.project.primitive_names;
    let fps = view.morph.result.as_ref().map_or(1.0, |r| r.motion.fps());
    for g in &view.morph.guards {
        ui.colored_label(
            egui::Color32::from_rgb(255, 200, 0),
            format!(
                "Time held back in {} ({:.2}-{:.2} s): these weights run its time \
                 backwards",
                names.get(g.primitive).map_or("?", String::as_str),
                g.start_frame as f64 / fps,
                g.end_frame as f64 / fps
            ),
        )
        .on_hover_text("The time-monotonicity guard fired (yellow on the result track)");
    }
}

/// Whether prototypes are aligned (auto, always, never), and what was done and why.
fn align_row(ui: &mut egui::Ui, view: &PanelView) -> Option<(Command, Option<u64>)> {
    use crate::align::AlignMode;
    let mut mode = view.project.align;
    ui.horizontal(|ui| {
        ui.label("align prototypes");
        egui::ComboBox::from_id_salt("align mode")
            .selected_text(align_mode_label(mode))
            .show_ui(ui, |ui| {
                for m in AlignMode::ALL {
                    ui.selectable_value(&mut mode, m, align_mode_label(m));
                }
            })
            .response
            .on_hover_text(
                "Aligned, each prototype is morphed in the frame of its root on the floor and \
                 its heading, frame by frame, and the result walks on from where the weighted \
                 prototypes start. Auto aligns bodies that travel (hips or pelvis, a left/right \
                 pair, a root crossing at least the figure's height of floor); arms, hands, pens \
                 and marker sets without a body stay where they were recorded",
            );
    });
    // The names the prototypes list shows.
    let names: Vec<String> = view.figures.iter().map(|f| f.motion.name.clone()).collect();
    if let Some(reason) = view.morph.alignment_reason(&names) {
        ui.weak(reason);
    }
    (mode != view.project.align).then_some((Command::SetAlign(mode), None))
}

fn align_mode_label(mode: crate::align::AlignMode) -> &'static str {
    match mode {
        crate::align::AlignMode::Auto => "auto: bodies that travel",
        crate::align::AlignMode::On => "always",
        crate::align::AlignMode::Off => "never",
    }
}
