//! The morph result the editor shows: the hierarchical model of the prototypes and cuts is built
//! in the background whenever they change (the old result stays on screen until it is ready),
//! and a weight, order or α change only synthesises (eqs. 8-9) and retargets (section 5).

use glam::DVec3;

use std::collections::VecDeque;

use super::jobs::Job;
use super::scene::Figure;
use super::sources::PrototypeKey;
use super::HstmmApp;
use crate::finish::Finishing;
use crate::hierarchy::{
    to_common_rate, HierarchicalModel, HierarchyParams, SegmentCache, SegmentGuard,
};
use crate::robot::Retargeting;

/// The morph result and the model behind it (the result panel, the PA-10 panel).
#[derive(Default)]
pub struct MorphState {
    pub result: Option<Figure>,
    /// The PA-10 writing the result (handwriting).
    pub robot: Option<Figure>,
    /// The hierarchical model of the prototypes and cuts with its key (rebuilt in the
    /// background only when they change; a weight change only synthesises).
    pub(super) model: Option<(ModelKey, Built)>,
    /// Recently used models (undo of a cut edit is instant).
    pub(super) cache: VecDeque<(ModelKey, Built)>,
    /// The last synthesis's output segments and the key of the model that made them (a weight
    /// change recomputes only the segments it touches).
    pub(super) segment_cache: Option<(ModelKey, SegmentCache)>,
    pub(super) job: Option<Job<ModelOutcome, ModelKey>>,
    /// The key whose model failed (not retried until the cuts change).
    pub(super) failed: Option<ModelKey>,
    /// Where the last synthesis held time back.
    pub guards: Vec<SegmentGuard>,
    /// The PA-10's retargeting of the result (Fig. 16 series).
    pub retargeting: Option<Retargeting>,
    /// First frame of each of the result's primitives, then its last frame.
    pub boundaries: Vec<usize>,
    /// The result's foot contacts as planted (`None`: contacts off).
    pub contacts: Option<crate::contacts::ContactReport>,
    /// The result's feet where they are low against the prototypes', measured without the
    /// contact detector (`crate::quality::low_feet`; `None`: no feet).
    pub low_feet: Option<crate::quality::low_feet::LowFeetVsPrototypes>,
    /// Bodies that travel: the result's root path (m) and its ratio to the weighted
    /// prototypes' own (`crate::quality::root_path_ratio`).
    pub root_path: Option<(f64, f64)>,
}

impl MorphState {
    /// Whether the current model's prototypes were aligned, and why, naming prototypes by
    /// `names` (`None` before a model is built).
    pub fn alignment_reason(&self, names: &[String]) -> Option<String> {
        let (_, built) = self.model.as_ref()?;
        Some(built.finishing.alignment_reason.describe(names))
    }
}

/// Models kept for undo besides the current one.
const MODEL_CACHE: usize = 3;

/// A model as the editor keeps it: the hierarchical model, and the rotation model when the
/// prototypes share one BVH hierarchy (the result is then that skeleton's forward kinematics:
/// rigid bones).
pub struct Built {
    pub model: HierarchicalModel,
    /// Rigid skeleton, planted feet and placement of the results.
    pub finishing: Finishing,
    /// The prototypes' cycles, when the model is built from them (lead-in, slots, lead-out).
    pub plan: Option<crate::cycles::CyclePlan>,
    /// The prototypes' side of the independent foot measures, found once with the model.
    pub feet: crate::quality::low_feet::LowFeetReference,
    /// Each prototype's root path as recorded, m (`crate::quality::root_path_m`).
    pub prototype_paths_m: Vec<f64>,
    /// What was said of points some prototype never recorded, left out of the model.
    pub left_out_note: Option<String>,
}

/// The model, or why it could not be built.
pub type ModelOutcome = Result<Built, String>;

/// What a hierarchical model is built from: each prototype's source and cuts, its length, and
/// λ (bit for bit).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelKey {
    prototypes: Vec<(PrototypeKey, Vec<(usize, usize)>)>,
    frames: Vec<usize>,
    lambda_bits: u64,
    align: crate::align::AlignMode,
    contacts: bool,
    rigid_edges: bool,
    /// Laid out in cycles: the prototypes' lead-in and lead-out are completed (`crate::cycles`).
    cycles: bool,
}

impl HstmmApp {
    /// Each prototype's source and cuts, in order: what a model (and a search for
    /// occurrences) is made of.
    pub(super) fn sources_and_cuts(&self) -> Vec<(PrototypeKey, Vec<(usize, usize)>)> {
        self.session
            .sources
            .iter()
            .zip(&self.editor.project.prototypes)
            .map(|(k, e)| (k.clone(), e.cuts.clone()))
            .collect()
    }

    /// What the model depends on: the prototypes, their cuts and λ (not the weights).
    fn model_key(&self) -> ModelKey {
        let p = &self.editor.project;
        ModelKey {
            prototypes: self.sources_and_cuts(),
            frames: self
                .session
                .figures
                .iter()
                .map(|f| f.motion.frame_count())
                .collect(),
            lambda_bits: p.lambda.to_bits(),
            align: p.align,
            contacts: p.contacts,
            rigid_edges: p.rigid_edges,
            cycles: crate::editor::cycle_layout::is_cycle_layout(p),
        }
    }

    /// Brings the result up to date with the project: synthesises at once when the model is
    /// current, else starts building it in the background (the old result stays meanwhile).
    pub fn recompute_result(&mut self) {
        let p = &self.editor.project;
        if self.session.figures.len() < 2
            || p.primitive_names.is_empty()
            || self.session.figures.len() != p.prototypes.len()
        {
            self.session.morph.result = None;
            self.session.morph.robot = None;
            self.session.morph.model = None;
            self.session.morph.job = None;
            return;
        }
        let key = self.model_key();
        if self
            .session
            .morph
            .model
            .as_ref()
            .is_some_and(|(k, _)| *k == key)
        {
            self.synthesize();
            return;
        }
        if let Some(i) = self.session.morph.cache.iter().position(|(k, _)| *k == key) {
            if let Some(cached) = self.session.morph.cache.remove(i) {
                self.keep_model(cached);
            }
            self.session.morph.job = None;
            self.synthesize();
            return;
        }
        let pending = self
            .session
            .morph
            .job
            .as_ref()
            .is_some_and(|j| j.key == key);
        if pending || self.session.morph.failed.as_ref() == Some(&key) {
            return;
        }
        let (motions, cuts) = prototypes_and_cuts(&self.session.figures, p);
        let mut params = HierarchyParams::default();
        params.correspondence.lambda = p.lambda;
        let total = cuts.first().map_or(1, Vec::len);
        let (align, contacts, rigid_edges) = (p.align, p.contacts, p.rigid_edges);
        let cycles = key.cycles.then_some(p.cycles);
        self.session.morph.job = Some(Job::spawn(key, total, move |progress| {
            let feet =
                crate::quality::low_feet::LowFeetReference::of(&motions.iter().collect::<Vec<_>>());
            let prototype_paths_m: Vec<f64> =
                motions.iter().map(crate::quality::root_path_m).collect();
            // Markers some prototype never recorded are left out of all of them; prototypes at
            // other rates (UNIPEN writers, mixed captures) are resampled to the first one's,
            // their cuts with them.
            let recorded = crate::motion::recorded::with_recorded_points(motions)
                .map_err(|e| format!("prototypes: {e}"));
            let made = recorded
                .and_then(|r| {
                    let note = r.note();
                    to_common_rate(&r.motions, &cuts)
                        .map(|made| (made, note))
                        .map_err(|e| e.to_string())
                })
                .and_then(|((motions, cuts), left_out_note)| {
                    // Walks laid out in cycles: lead-in and lead-out completed to whole cycles.
                    let Completed {
                        motions,
                        cuts,
                        plan,
                    } = completed_cycles(motions, cuts, cycles);
                    // Bodies aligned (pen data is placed where it was written).
                    let prepared = crate::align::prepare(motions, align);
                    let model = HierarchicalModel::build(&prepared.motions, &cuts, &params)
                        .map_err(|e| e.to_string())?;
                    let mut finishing = Finishing::build(&prepared, &model, contacts);
                    if rigid_edges {
                        finishing = finishing.with_rigid_edges(&prepared);
                    }
                    if let Some(plan) = &plan {
                        finishing = finishing.with_lead_crop(plan.lead_crop());
                    }
                    Ok(Built {
                        model,
                        finishing,
                        plan,
                        feet,
                        prototype_paths_m,
                        left_out_note,
                    })
                });
            progress.store(total, std::sync::atomic::Ordering::Relaxed);
            made
        }));
    }

    /// Takes a finished model; true while one is still being built.
    pub(super) fn poll_model(&mut self) -> bool {
        match Job::take_finished(&mut self.session.morph.job) {
            Some((key, outcome)) => {
                self.take_model(key, outcome);
                false
            }
            None => self.session.morph.job.is_some(),
        }
    }

    fn take_model(&mut self, key: ModelKey, outcome: Option<ModelOutcome>) {
        match outcome {
            Some(Ok(model)) => {
                self.keep_model((key, model));
                self.session.morph.failed = None;
                self.refresh_result();
            }
            Some(Err(e)) => {
                self.session.morph.failed = Some(key);
                self.diagnostics.errors.push(format!("morph: {e}"));
            }
            None => self
                .diagnostics
                .errors
                .push("morph: the model worker stopped".into()),
        }
    }

    /// Makes `model` the current one; the previous goes to the cache of recent models.
    fn keep_model(&mut self, model: (ModelKey, Built)) {
        if let Some(previous) = self.session.morph.model.replace(model) {
            self.session.morph.cache.push_front(previous);
            self.session.morph.cache.truncate(MODEL_CACHE);
        }
    }

    /// Blocks until background work is done and takes its results (tests, scripted runs).
    pub fn wait_for_background(&mut self) {
        self.wait_for_loading();
        if let Some(job) = self.session.morph.job.take() {
            let key = job.key.clone();
            let outcome = job.wait();
            self.take_model(key, outcome);
        }
        if let Some(job) = self.session.proposals.job.take() {
            let outcome = job.wait();
            self.take_segmentation(outcome);
        }
    }

    /// The result (and the PA-10 writing it) from the current model and weights.
    fn synthesize(&mut self) {
        let Some((key, built)) = self.session.morph.model.as_ref() else {
            return;
        };
        let model = &built.model;
        let cache = match &mut self.session.morph.segment_cache {
            Some((k, cache)) if k == key => cache,
            slot => &mut slot.insert((key.clone(), SegmentCache::default())).1,
        };
        let p = &self.editor.project;
        let order = crate::editor::cycle_layout::effective_order(p);
        let made = model
            .synthesize_with(&p.weights, &order, cache)
            .and_then(|s| {
                let like = &self.session.figures[0].motion;
                let finished = built
                    .finishing
                    .finish(model, s, &p.weights, &order, like, None)?;
                self.session.morph.contacts = finished.contacts;
                self.session.morph.boundaries = finished.boundaries;
                self.session.morph.guards = finished.guards;
                let feet = built.feet.against(&finished.motion);
                self.session.morph.low_feet = feet.lowest_fifth_ratio.is_some().then_some(feet);
                let path_m = crate::quality::root_path_m(&finished.motion);
                self.session.morph.root_path = built
                    .finishing
                    .root_path_ratio(model, &p.weights, &order, path_m, &built.prototype_paths_m)
                    .map(|ratio| (path_m, ratio));
                Ok(finished.motion)
            });
        let made = made.and_then(|m| match self.result_pen(m.frame_count()) {
            Some(pen) => m.with_pen_down(pen).map_err(Into::into),
            None => Ok(m),
        });
        match made {
            Ok(m) => {
                // Writing (prototypes with a pen state) is also written by the PA-10.
                let writing = self
                    .session
                    .figures
                    .iter()
                    .all(|f| f.motion.pen_down().is_some());
                let robot = if writing {
                    robot_writing(&m, p.alpha)
                } else {
                    None
                };
                self.session.morph.robot = None;
                self.session.morph.retargeting = None;
                if let Some((motion, retargeting)) = robot {
                    let mut f = Figure::new(motion, 4);
                    f.color = [0.85, 0.85, 0.3, 1.0];
                    self.session.morph.robot = Some(f);
                    self.session.morph.retargeting = Some(retargeting);
                }
                let mut f = Figure::new(m, 0);
                f.set_in_place(self.editor.project.view.in_place);
                f.color = if self.state.dark {
                    [0.95, 0.95, 0.95, 1.0]
                } else {
                    [0.1, 0.1, 0.1, 1.0]
                };
                f.highlighted = true;
                f.visible = self.session.morph.result.as_ref().is_none_or(|r| r.visible);
                self.session.morph.result = Some(f);
            }
            Err(e) => self.diagnostics.errors.push(format!("morph: {e}")),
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
            .session
            .figures
            .iter()
            .map(|f| f.motion.pen_down())
            .collect::<Option<_>>()?;
        let b = &self.session.morph.boundaries;
        let mut out = vec![true; frames];
        for (i, &q) in crate::editor::cycle_layout::effective_order(p)
            .iter()
            .enumerate()
        {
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
            self.session.morph.result.as_ref().map(|f| f.offset),
            self.session.morph.robot.as_ref().map(|f| f.offset),
        );
        self.recompute_result();
        match offsets.0 {
            None if self.session.morph.result.is_some() => self.layout(),
            _ => {
                if let (Some(r), Some(o)) = (self.session.morph.result.as_mut(), offsets.0) {
                    r.offset = o;
                }
                if let (Some(r), Some(o)) =
                    (self.session.morph.robot.as_mut(), offsets.1.or(offsets.0))
                {
                    r.offset = o;
                }
                self.fit_clock();
            }
        }
    }
}

/// What a model is built from: the prototypes (their lead-in and lead-out completed when laid
/// out in cycles), their cuts and their cycles.
struct Completed {
    motions: Vec<crate::Motion>,
    cuts: Vec<Vec<(usize, usize)>>,
    plan: Option<crate::cycles::CyclePlan>,
}

/// The prototypes and cuts of a project laid out in cycles (`cycles`: its choice) with their
/// lead-in and lead-out completed to whole cycles, and their cycles; as they are when not, or
/// when the prototypes' cycles no longer give the project's primitives.
fn completed_cycles(
    motions: Vec<crate::Motion>,
    cuts: Vec<Vec<(usize, usize)>>,
    cycles: Option<crate::cycles::CycleChoice>,
) -> Completed {
    let primitives = cuts.first().map_or(0, Vec::len);
    let as_they_are = |motions, cuts| Completed {
        motions,
        cuts,
        plan: None,
    };
    let Some(choice) = cycles else {
        return as_they_are(motions, cuts);
    };
    match crate::cycles::Cycled::prepare(motions.clone(), None, choice) {
        Ok(c)
            if c.plan
                .as_ref()
                .is_some_and(|p| p.primitive_count() == primitives) =>
        {
            Completed {
                motions: c.motions,
                cuts: c.cuts,
                plan: c.plan,
            }
        }
        _ => as_they_are(motions, cuts),
    }
}

/// Copies of the prototypes' motions and their cuts, for work in the background.
pub(super) fn prototypes_and_cuts(
    figures: &[Figure],
    project: &crate::editor::project::Project,
) -> (Vec<crate::Motion>, Vec<Vec<(usize, usize)>>) {
    let motions = figures.iter().map(|f| f.motion.clone()).collect();
    let cuts = project.prototypes.iter().map(|e| e.cuts.clone()).collect();
    (motions, cuts)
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
        source_up: result.up_axis.vector().to_array(),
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
