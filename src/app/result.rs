//! The morph result the editor shows: the hierarchical model of the prototypes and cuts is built
//! in the background whenever they change (the old result stays on screen until it is ready),
//! and a weight, order or α change only synthesises (eqs. 8-9) and retargets (section 5).

use glam::DVec3;

use super::jobs::Job;
use super::scene::Figure;
use super::HstmmApp;
use crate::hierarchy::{to_common_rate, HierarchicalModel, HierarchyParams, SegmentCache};
use crate::robot::Retargeting;

/// Models kept for undo besides the current one.
const MODEL_CACHE: usize = 3;

/// The model, or why it could not be built.
pub type ModelOutcome = Result<HierarchicalModel, String>;

impl HstmmApp {
    /// What the model depends on: the prototypes, their cuts and λ (not the weights).
    fn model_key(&self) -> String {
        let p = &self.editor.project;
        format!(
            "{:?}|{}|{:?}",
            p.prototypes
                .iter()
                .map(|e| (&e.path, &e.cuts))
                .collect::<Vec<_>>(),
            p.lambda,
            self.figures
                .iter()
                .map(|f| (f.motion.name.as_str(), f.motion.frame_count()))
                .collect::<Vec<_>>()
        )
    }

    /// Brings the result up to date with the project: synthesises at once when the model is
    /// current, else starts building it in the background (the old result stays meanwhile).
    pub fn recompute_result(&mut self) {
        let p = &self.editor.project;
        if self.figures.len() < 2 || p.primitive_names.is_empty() {
            self.result = None;
            self.robot = None;
            self.model = None;
            self.model_job = None;
            return;
        }
        let key = self.model_key();
        if self.model.as_ref().is_some_and(|(k, _)| *k == key) {
            self.synthesize();
            return;
        }
        if let Some(i) = self.model_cache.iter().position(|(k, _)| *k == key) {
            let cached = self.model_cache.remove(i);
            self.keep_model(cached);
            self.model_job = None;
            self.synthesize();
            return;
        }
        let pending = self.model_job.as_ref().is_some_and(|j| j.key == key);
        if pending || self.model_failed.as_deref() == Some(key.as_str()) {
            return;
        }
        let motions: Vec<_> = self.figures.iter().map(|f| f.motion.clone()).collect();
        let cuts: Vec<_> = p.prototypes.iter().map(|e| e.cuts.clone()).collect();
        let mut params = HierarchyParams::default();
        params.correspondence.lambda = p.lambda;
        let total = cuts.first().map_or(1, Vec::len);
        self.model_job = Some(Job::spawn(key, total, move |progress| {
            // Prototypes at other rates (UNIPEN writers, mixed captures) are resampled to the
            // first one's, their cuts with them.
            let made = to_common_rate(&motions, &cuts)
                .and_then(|(motions, cuts)| HierarchicalModel::build(&motions, &cuts, &params))
                .map_err(|e| e.to_string());
            progress.store(total, std::sync::atomic::Ordering::Relaxed);
            made
        }));
    }

    /// Takes a finished model; true while one is still being built.
    pub(super) fn poll_model(&mut self) -> bool {
        match Job::take_finished(&mut self.model_job) {
            Some((key, outcome)) => {
                self.take_model(key, outcome);
                false
            }
            None => self.model_job.is_some(),
        }
    }

    fn take_model(&mut self, key: String, outcome: Option<ModelOutcome>) {
        match outcome {
            Some(Ok(model)) => {
                self.keep_model((key, model));
                self.model_failed = None;
                self.refresh_result();
            }
            Some(Err(e)) => {
                self.model_failed = Some(key);
                self.errors.push(format!("morph: {e}"));
            }
            None => self.errors.push("morph: the model worker stopped".into()),
        }
    }

    /// Makes `model` the current one; the previous goes to the cache of recent models.
    fn keep_model(&mut self, model: (String, HierarchicalModel)) {
        if let Some(previous) = self.model.replace(model) {
            self.model_cache.insert(0, previous);
            self.model_cache.truncate(MODEL_CACHE);
        }
    }

    /// Blocks until background work is done and takes its results (tests, scripted runs).
    pub fn wait_for_background(&mut self) {
        if let Some(job) = self.model_job.take() {
            let key = job.key.clone();
            let outcome = job.wait();
            self.take_model(key, outcome);
        }
        if let Some(job) = self.segment_job.take() {
            let outcome = job.wait();
            self.take_segmentation(outcome);
        }
    }

    /// The result (and the PA-10 writing it) from the current model and weights.
    fn synthesize(&mut self) {
        let Some((key, model)) = self.model.as_ref() else {
            return;
        };
        if self.segment_cache.0 != *key {
            self.segment_cache = (key.clone(), SegmentCache::default());
        }
        let p = &self.editor.project;
        let made = model
            .synthesize_with(&p.weights, &p.order, &mut self.segment_cache.1)
            .and_then(|mut s| {
                self.result_boundaries = std::mem::take(&mut s.boundaries);
                self.guards = std::mem::take(&mut s.guards);
                model.into_motion(s, "result", &self.figures[0].motion)
            });
        let made = made.and_then(|m| match self.result_pen(m.frame_count()) {
            Some(pen) => m.with_pen_down(pen).map_err(Into::into),
            None => Ok(m),
        });
        match made {
            Ok(m) => {
                // Writing (prototypes with a pen state) is also written by the PA-10.
                let writing = self.figures.iter().all(|f| f.motion.pen_down().is_some());
                let robot = if writing {
                    robot_writing(&m, p.alpha)
                } else {
                    None
                };
                self.robot = None;
                self.retargeting = None;
                if let Some((motion, retargeting)) = robot {
                    let mut f = Figure::new(motion, 4);
                    f.color = [0.85, 0.85, 0.3, 1.0];
                    self.robot = Some(f);
                    self.retargeting = Some(retargeting);
                }
                let mut f = Figure::new(m, 0);
                f.color = if self.state.dark {
                    [0.95, 0.95, 0.95, 1.0]
                } else {
                    [0.1, 0.1, 0.1, 1.0]
                };
                f.highlighted = true;
                f.visible = self.result.as_ref().is_none_or(|r| r.visible);
                self.result = Some(f);
            }
            Err(e) => self.errors.push(format!("morph: {e}")),
        }
    }

    /// The result's pen state, when every prototype has one: in each output segment that of the
    /// prototype weighted most in its primitive, at the same fraction of its cut.
    fn result_pen(&self, frames: usize) -> Option<Vec<bool>> {
        if frames == 0 {
            return None;
        }
        let p = &self.editor.project;
        let pens: Vec<&[bool]> = self
            .figures
            .iter()
            .map(|f| f.motion.pen_down())
            .collect::<Option<_>>()?;
        let b = &self.result_boundaries;
        let mut out = vec![true; frames];
        for (i, &q) in p.order.iter().enumerate() {
            let (Some(&start), Some(&end), Some(row)) = (b.get(i), b.get(i + 1), p.weights.get(q))
            else {
                continue;
            };
            let k = row
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map_or(0, |(k, _)| k);
            let (Some(&(s, e)), Some(pen)) =
                (p.prototypes.get(k).and_then(|e| e.cuts.get(q)), pens.get(k))
            else {
                continue;
            };
            let span = end.saturating_sub(start).max(1) as f64;
            for (f, slot) in out
                .iter_mut()
                .enumerate()
                .take(end.min(frames - 1) + 1)
                .skip(start)
            {
                let r = (f - start) as f64 / span;
                let src = (s as f64 + r * (e - s) as f64).round() as usize;
                *slot = pen
                    .get(src.min(pen.len().saturating_sub(1)))
                    .copied()
                    .unwrap_or(true);
            }
        }
        Some(out)
    }

    /// Updates the result after an edit: the figures keep their places and the camera stays
    /// (a result seen for the first time is laid out with the rest).
    pub(super) fn refresh_result(&mut self) {
        let offsets = (
            self.result.as_ref().map(|f| f.offset),
            self.robot.as_ref().map(|f| f.offset),
        );
        self.recompute_result();
        match offsets.0 {
            None if self.result.is_some() => self.layout(),
            _ => {
                if let (Some(r), Some(o)) = (self.result.as_mut(), offsets.0) {
                    r.offset = o;
                }
                if let (Some(r), Some(o)) = (self.robot.as_mut(), offsets.1.or(offsets.0)) {
                    r.offset = o;
                }
                self.fit_clock();
            }
        }
    }
}

/// The PA-10 writing `result`'s finger path with the writer's posture (section 5.2), as a
/// figure of the base, shoulder, elbow, wrist and flange, with the Fig. 16 series; `None` when it
/// has no finger or pen point or the path cannot be retargeted.
fn robot_writing(result: &crate::Motion, alpha: f64) -> Option<(crate::Motion, Retargeting)> {
    use crate::robot::{arm::JOINTS, retarget, ArmMarkers, RetargetParams};
    let track = |name: &str| -> Option<Vec<DVec3>> {
        let p = result.point_index(name)?;
        (0..result.frame_count())
            .map(|f| result.position(f, p).map(DVec3::from_array))
            .collect()
    };
    // The writing point: the finger marker, a pen, or the only point there is.
    let names = result.point_names();
    let tip = ["RFIN", "pen", "PEN", "Pen"]
        .into_iter()
        .find(|n| result.point_index(n).is_some())
        .map(String::from)
        .or_else(|| (names.len() == 1).then(|| names[0].clone()))?;
    let pen = track(&tip)?;
    let markers = match (track("LSHO"), track("RSHO"), track("RELB")) {
        (Some(l), Some(r), Some(e)) => Some(ArmMarkers {
            left_shoulder: l,
            right_shoulder: r,
            elbow: e,
            hand: track("RHAN"),
        }),
        _ => None,
    };
    let params = RetargetParams {
        alpha,
        ..RetargetParams::default()
    };
    let r = retarget(&pen, markers.as_ref(), &params).ok()?;
    let mut positions = Vec::with_capacity(r.joints.len() * 15);
    for q in &r.joints {
        let frames = params.arm.frames(q);
        for i in [0, 1, 3, 5, JOINTS] {
            positions.extend(frames[i].origin.to_array());
        }
    }
    let names = [
        "PA10_BASE",
        "PA10_SHOULDER",
        "PA10_ELBOW",
        "PA10_WRIST",
        "PA10_FLANGE",
    ]
    .map(String::from)
    .to_vec();
    let mut m = crate::Motion::new("PA-10", result.fps(), names, positions, None).ok()?;
    m.up_axis = crate::motion::UpAxis::Z;
    m.edges = vec![[0, 1], [1, 2], [2, 3], [3, 4]];
    let m = m.with_pen_down(vec![true; r.joints.len()]).ok()?;
    Some((m, r))
}
