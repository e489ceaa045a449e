//! Automatic segmentation run from the editor (section 2.2): the key features boundaries snap
//! to, a run over the other prototypes in the background, and its proposals accepted (one
//! undoable edit), rejected or swapped for a boundary's alternative. The inspector
//! ([`super::inspector`]) draws it.

use super::inspector::KeyFeaturesKey;
use super::jobs::Job;
use super::proposals::SegmentOutcome;
use super::HstmmApp;
use crate::editor::auto_segment::segment_prototypes;
use crate::editor::command::Command;

impl HstmmApp {
    /// The project's characteristic points, or those guessed from the template's names.
    pub fn characteristic_points(&self) -> Vec<String> {
        super::panel::panel_view!(self).characteristic_points()
    }

    /// Brings the frames that boundaries snap to (key features of each prototype's
    /// characteristic points) up to date; they are recomputed only when the points, the
    /// settings or the prototypes change. Called once a frame, before the panels read them.
    pub(super) fn update_key_features(&mut self) {
        let points = self.characteristic_points();
        let key = KeyFeaturesKey {
            sources: self.session.sources.clone(),
            points,
            params: self.editor.project.segmentation,
        };
        if self.session.key_features.as_ref().map(|(k, _)| k) != Some(&key) {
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
            self.session.key_features = Some((key, all));
        }
    }

    /// Starts segmenting every prototype but the template, in the background.
    pub fn start_segmentation(&mut self) {
        let t = self
            .session
            .segmentation
            .template
            .min(self.session.figures.len().saturating_sub(1));
        let Some(template) = self.session.figures.get(t).map(|f| f.motion.clone()) else {
            return;
        };
        let Some(cuts) = self
            .editor
            .project
            .prototypes
            .get(t)
            .map(|e| e.cuts.clone())
        else {
            return;
        };
        let sequences: Vec<(usize, crate::Motion)> = self
            .session
            .figures
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != t)
            .map(|(i, f)| (i, f.motion.clone()))
            .collect();
        let points = self.characteristic_points();
        let params = self.editor.project.segmentation;
        // Learning needs two prototypes to learn from each other.
        let choices = self.state.segmentation;
        let learn = (choices.learn && sequences.len() >= 2).then_some(choices.learn_params);
        let total = sequences.len() * if learn.is_some() { 2 } else { 1 };
        self.session.proposals.pending = false;
        self.session.proposals.job =
            Some(Job::spawn(template.name.clone(), total, move |progress| {
                segment_prototypes(
                    &template, &cuts, &sequences, &points, &params, learn, progress,
                )
            }));
    }

    /// Takes a finished segmentation; true while one is running.
    pub(super) fn poll_segmentation(&mut self) -> bool {
        match Job::take_finished(&mut self.session.proposals.job) {
            Some((_, outcome)) => {
                self.take_segmentation(outcome);
                false
            }
            None => self.session.proposals.job.is_some(),
        }
    }

    pub(super) fn take_segmentation(&mut self, outcome: Option<SegmentOutcome>) {
        match outcome {
            Some(Ok(list)) => {
                self.session.proposals.list.clear();
                for item in list {
                    match item {
                        Ok(p) => self.session.proposals.list.push(p),
                        Err(e) => self.diagnostics.errors.push(format!("segmentation: {e}")),
                    }
                }
                self.session.proposals.pending = !self.session.proposals.list.is_empty();
            }
            Some(Err(e)) => self.diagnostics.errors.push(format!("segmentation: {e}")),
            None => self
                .diagnostics
                .errors
                .push("segmentation: the worker stopped".into()),
        }
    }

    /// Moves a proposed boundary to its alternative (or back, the second time), before the
    /// proposals are accepted.
    pub fn swap_alternative(&mut self, prototype: usize, after: usize) {
        let Some(proposal) = self
            .session
            .proposals
            .list
            .iter_mut()
            .find(|q| q.prototype == prototype)
        else {
            return;
        };
        if let Err(e) = proposal.swap_alternative(after) {
            self.diagnostics.errors.push(format!("segmentation: {e}"));
        }
    }

    /// Makes the proposed cuts the project's (one edit).
    pub fn accept_proposals(&mut self) {
        let commands = self
            .session
            .proposals
            .list
            .iter()
            .map(|p| Command::SetCuts {
                prototype: p.prototype,
                cuts: p.cuts.clone(),
            })
            .collect();
        self.session.proposals.pending = false;
        self.edit(Command::Batch(commands));
    }
}
