//! Walks opened as whole takes are cut into their cycles (`crate::cycles`,
//! [`crate::editor::cycle_layout`]): when the prototypes change and the project asks for cycles,
//! and when the timeline's Cycles choice changes. Each is one edit with undo.

use super::HstmmApp;
use crate::cycles::{CycleChoice, CyclePlan};
use crate::editor::command::Command;
use crate::editor::cycle_layout::{cycle_layout, is_cycle_layout, is_whole, whole_layout};

impl HstmmApp {
    /// The prototypes' frame counts.
    fn figure_frames(&self) -> Vec<usize> {
        self.session
            .figures
            .iter()
            .map(|f| f.motion.frame_count())
            .collect()
    }

    /// The cycles of the prototypes, or why they have none.
    pub(super) fn cycle_plan(&self) -> Result<CyclePlan, String> {
        let motions: Vec<crate::Motion> = self
            .session
            .figures
            .iter()
            .map(|f| f.motion.clone())
            .collect();
        CyclePlan::find(&motions).map_err(|e| e.to_string())
    }

    /// After the prototypes changed: whole takes (or an earlier cycle layout) of cyclic
    /// prototypes are laid out in their cycles when the project asks for them. Returns whether
    /// the project changed.
    pub(super) fn lay_out_cycles(&mut self) -> bool {
        let p = &self.editor.project;
        let frames = self.figure_frames();
        if !p.cycles.is_on()
            || frames.len() < 2
            || frames.len() != p.prototypes.len()
            || !(is_whole(p, &frames) || is_cycle_layout(p))
        {
            return false;
        }
        let Ok(plan) = self.cycle_plan() else {
            return false;
        };
        let layout = cycle_layout(p, &plan, &frames);
        let unchanged = p
            .prototypes
            .iter()
            .zip(&layout.cuts)
            .all(|(e, c)| e.cuts == *c)
            && p.primitive_names == layout.names;
        if unchanged {
            return false;
        }
        let first_time = is_whole(p, &frames);
        match self.editor.apply(Command::SetLayout(Box::new(layout))) {
            Ok(()) => {
                if first_time {
                    // The stage for walks: every figure beside the others, walking on the spot;
                    // one slider per prototype moves every cycle.
                    self.editor.project.view.side_by_side = true;
                    self.editor.project.view.in_place = true;
                    self.weights.same_for_all = true;
                }
                true
            }
            Err(e) => {
                self.diagnostics.errors.push(format!("cycles: {e}"));
                false
            }
        }
    }

    /// Sets the project's Cycles choice: cutting whole takes into cycles, or back into whole
    /// takes (one undo step).
    pub fn set_cycles(&mut self, choice: CycleChoice) {
        let p = &self.editor.project;
        let frames = self.figure_frames();
        let mut commands = vec![Command::SetCycles(choice)];
        if choice.is_on() && !is_cycle_layout(p) && frames.len() >= 2 {
            match self.cycle_plan() {
                Ok(plan) => {
                    let mut asked = p.clone();
                    asked.cycles = choice;
                    commands.push(Command::SetLayout(Box::new(cycle_layout(
                        &asked, &plan, &frames,
                    ))));
                }
                Err(e) => {
                    self.diagnostics.errors.push(format!(
                        "cycles: the prototypes are not cut into cycles: {e}"
                    ));
                }
            }
        } else if !choice.is_on() && is_cycle_layout(p) {
            commands.push(Command::SetLayout(Box::new(whole_layout(p, &frames))));
        }
        self.edit(Command::Batch(commands));
    }
}
