//! The timeline's Cycles control: walks and runs opened as whole takes are cut into cycles
//! (`crate::cycles`); it shows the result's count and sets auto, a number or off.

use eframe::egui;

use super::panel::{Action, PanelView};
use super::timeline::TimelineState;

impl TimelineState {
    /// The Cycles choice: walks cut into cycles (the result's count the weights' or a number),
    /// or whole takes cut by hand.
    pub(super) fn cycles_control(&mut self, ui: &mut egui::Ui, view: &PanelView) -> Option<Action> {
        use crate::cycles::CycleChoice;
        let current = view.project.cycles;
        let result = crate::editor::cycle_layout::result_cycles(view.project);
        let label = ui.label("Cycles").on_hover_text(
            "Walks and runs opened as whole takes are cut into cycles at the left foot's \
             touchdowns, so that every prototype's cycle k is the same step: auto gives the \
             result the weighted mean number of cycles, a number fixes it, off morphs whole \
             takes",
        );
        let shown = match (current, result) {
            (CycleChoice::Off, _) => "off".to_string(),
            (CycleChoice::Auto, Some(n)) => format!("auto ({n})"),
            (CycleChoice::Auto, None) => "auto".to_string(),
            (CycleChoice::Count(n), _) => n.to_string(),
        };
        let mut chosen = None;
        egui::ComboBox::from_id_salt("cycles")
            .selected_text(shown)
            .width(70.0)
            .show_ui(ui, |ui| {
                if ui
                    .selectable_label(current == CycleChoice::Auto, "auto")
                    .clicked()
                {
                    chosen = Some(CycleChoice::Auto);
                }
                if ui
                    .selectable_label(current == CycleChoice::Off, "off")
                    .clicked()
                {
                    chosen = Some(CycleChoice::Off);
                }
            })
            .response
            .labelled_by(label.id);
        if let Some(n) = result {
            let mut count = match current {
                CycleChoice::Count(c) => c,
                _ => n,
            };
            let drag = ui
                .add(egui::DragValue::new(&mut count).range(1..=99).speed(0.05))
                .on_hover_text("The result's number of cycles");
            if drag.changed() {
                chosen = Some(CycleChoice::Count(count));
            }
        }
        self.selected = self
            .selected
            .min(view.project.primitive_names.len().saturating_sub(1));
        chosen.filter(|c| *c != current).map(Action::SetCycles)
    }
}
