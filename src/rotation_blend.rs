//! Morphing motions with joint rotations (BVH): the joints' local rotations are combined on the
//! same spatio-temporal correspondence as the positions (section 2.3), so the BVH result moves
//! in step with the position morph.
//!
//! Per joint, the prototypes' unit quaternions at corresponding times are brought to the
//! hemisphere of the most-weighted one (q and −q are the same rotation), summed with the
//! weights and normalised. Joints whose translation moves over time (roots, and joints such as
//! the hips of exporters that give every joint position channels) are placed where the position
//! morph puts them, so the skeleton keeps the seam-free concatenation of section 2.4; constant
//! translations (bone offsets) are combined linearly.

use glam::{DQuat, DVec3};

use crate::hierarchy::{FrameSource, HierarchicalModel, MorphError, Synthesis};
use crate::motion::{Motion, Skeleton};

type Pose = Vec<(DVec3, DQuat)>;

/// The legs whose feet a rigid result puts where the position morph has them, and the up axis.
#[derive(Debug, Clone, Copy)]
pub struct Follow<'a> {
    pub legs: &'a [crate::contacts::Leg],
    pub up: crate::motion::UpAxis,
}

/// Local poses of every prototype's segments, read at corresponding times through each
/// primitive's time maps.
#[derive(Debug, Clone)]
pub struct RotationModel {
    /// `[primitive][prototype][frame of the segment]`.
    frames: Vec<Vec<Vec<Pose>>>,
    skeleton: Skeleton,
    /// (joint, point) pairs of joints whose translation moves over time.
    moving: Vec<(usize, usize)>,
    /// Each prototype's joint offsets and end sites (file units): takes of one hierarchy by
    /// other people differ in bone lengths, blended with the weights.
    offsets: Vec<Vec<[f64; 3]>>,
    end_sites: Vec<Vec<Option<[f64; 3]>>>,
}

/// Why a rotation model cannot be built (the position morph still works).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RotationError {
    #[error("prototype {prototype} has no BVH hierarchy")]
    NoSkeleton { prototype: usize },
    #[error("prototype {prototype}'s hierarchy differs from prototype 0's: {what}")]
    HierarchyDiffers { prototype: usize, what: String },
}

fn lerp_pose(a: &Pose, b: &Pose, t: f64) -> Pose {
    a.iter()
        .zip(b)
        .map(|((ta, qa), (tb, qb))| {
            let qb = if qa.dot(*qb) < 0.0 { -*qb } else { *qb };
            (ta.lerp(*tb, t), qa.slerp(qb, t).normalize())
        })
        .collect()
}

/// Pose at fractional index `x` of `poses`.
fn pose_at(poses: &[Pose], x: f64) -> Pose {
    match crate::time_axis::bracket(poses.len(), x) {
        (i, j, _) if i == j => poses[i].clone(),
        (i, j, a) => lerp_pose(&poses[i], &poses[j], a),
    }
}

/// The rotations' version of the continuity rules of section 2.4 (eq. 9 and the joins of
/// [`crate::hierarchy`]): where two output segments meet, natural neighbours meet halfway
/// between the poses each gives the shared frame, and a segment out of its place starts where
/// the previous one ends. Each segment turns its joints by a correction that goes from its start's
/// (at its start) to its end's (at its end), slerped over the segment, so no joint jumps at a
/// boundary whatever the weights on each side. `starts[i]` is segment `i + 1`'s own pose at the
/// shared frame; `boundaries` the synthesis's.
fn join_rotations(poses: &mut [Pose], starts: &[Pose], boundaries: &[usize], order: &[usize]) {
    let segments = order.len();
    if segments < 2 || starts.len() != segments - 1 || boundaries.len() != segments + 1 {
        return;
    }
    // The correction that takes `from` to `to`, on the short way.
    let correction = |from: DQuat, to: DQuat| {
        let c = to * from.inverse();
        if c.w < 0.0 { -c } else { c }.normalize()
    };
    // Per boundary k (between segments k and k + 1): the corrections at the end of k and at
    // the start of k + 1, per joint.
    let mut at_end: Vec<Vec<DQuat>> = Vec::with_capacity(segments - 1);
    let mut at_start: Vec<Vec<DQuat>> = Vec::with_capacity(segments - 1);
    for k in 0..segments - 1 {
        let shared = boundaries[k + 1];
        let (before, after) = (&poses[shared], &starts[k]);
        let natural = order[k + 1] == order[k] + 1;
        let (mut end, mut start) = (Vec::new(), Vec::new());
        for ((_, qa), (_, qb)) in before.iter().zip(after) {
            let qb = if qa.dot(*qb) < 0.0 { -*qb } else { *qb };
            let meet = if natural { qa.slerp(qb, 0.5) } else { *qa };
            end.push(correction(*qa, meet));
            start.push(correction(qb, meet));
        }
        at_end.push(end);
        at_start.push(start);
    }
    for i in 0..segments {
        let (first, last) = (boundaries[i], boundaries[i + 1]);
        let span = (last - first).max(1) as f64;
        let from = if i == 0 { first } else { first + 1 };
        for (f, pose) in poses.iter_mut().enumerate().take(last + 1).skip(from) {
            let t = (f - first) as f64 / span;
            for (j, (_, q)) in pose.iter_mut().enumerate() {
                let mut c = DQuat::IDENTITY;
                if i > 0 {
                    c = DQuat::IDENTITY.slerp(at_start[i - 1][j], 1.0 - t) * c;
                }
                if i + 1 < segments {
                    c = DQuat::IDENTITY.slerp(at_end[i][j], t) * c;
                }
                *q = (c * *q).normalize();
            }
        }
    }
}

impl RotationModel {
    /// Builds the rotation model of `prototypes` for `model` (built from the same prototypes).
    pub fn build(prototypes: &[Motion], model: &HierarchicalModel) -> Result<Self, RotationError> {
        let skeletons: Vec<&Skeleton> = prototypes
            .iter()
            .enumerate()
            .map(|(p, m)| {
                m.skeleton()
                    .ok_or(RotationError::NoSkeleton { prototype: p })
            })
            .collect::<Result<_, _>>()?;
        let first = skeletons[0];
        for (p, sk) in skeletons.iter().enumerate().skip(1) {
            if sk.joints.len() != first.joints.len() {
                return Err(RotationError::HierarchyDiffers {
                    prototype: p,
                    what: format!(
                        "{} joints instead of {}",
                        sk.joints.len(),
                        first.joints.len()
                    ),
                });
            }
            for (a, b) in sk.joints.iter().zip(&first.joints) {
                if a.name != b.name || a.channels != b.channels || a.parent != b.parent {
                    return Err(RotationError::HierarchyDiffers {
                        prototype: p,
                        what: format!("joint {} vs {}", a.name, b.name),
                    });
                }
            }
        }
        // Joints whose translation is not constant in some prototype, or differs between
        // prototypes (a root that alignment moved): placed where the position morph puts them,
        // which joins segments of other weights continuously.
        let mut moving_joints: Vec<usize> =
            skeletons.iter().flat_map(|sk| sk.moving_joints()).collect();
        if let Some(f) = (first.frame_count() > 0).then(|| first.local_pose(0)) {
            for sk in skeletons.iter().skip(1).filter(|sk| sk.frame_count() > 0) {
                for (j, ((t, _), (t0, _))) in sk.local_pose(0).iter().zip(&f).enumerate() {
                    let channels = &first.joints[j].channels;
                    if channels.iter().any(|c| !c.is_rotation())
                        && (*t - *t0).length() > 1e-6 * (1.0 + t0.length())
                    {
                        moving_joints.push(j);
                    }
                }
            }
        }
        moving_joints.sort_unstable();
        moving_joints.dedup();
        let moving = moving_joints
            .into_iter()
            .filter_map(|j| {
                model
                    .point_names
                    .iter()
                    .position(|n| *n == first.joints[j].name)
                    .map(|pi| (j, pi))
            })
            .collect();
        let frames = model
            .primitives
            .iter()
            .map(|prim| {
                skeletons
                    .iter()
                    .enumerate()
                    .map(|(p, sk)| {
                        let (s, e) = prim.cuts[p];
                        (s..=e).map(|f| sk.local_pose(f)).collect()
                    })
                    .collect()
            })
            .collect();
        Ok(Self {
            frames,
            skeleton: first.clone(),
            moving,
            offsets: skeletons
                .iter()
                .map(|sk| sk.joints.iter().map(|j| j.offset).collect())
                .collect(),
            end_sites: skeletons
                .iter()
                .map(|sk| sk.joints.iter().map(|j| j.end_site).collect())
                .collect(),
        })
    }

    /// The pose that blends primitive `q`'s prototypes at their `frames` (fractional, one per
    /// prototype) with weights `w`: translations linearly, rotations as normalised weighted
    /// quaternion sums on the most-weighted prototype's hemisphere.
    fn blended_pose(&self, model: &HierarchicalModel, q: usize, frames: &[f64], w: &[f64]) -> Pose {
        let pivot = (0..w.len())
            .max_by(|&a, &b| w[a].abs().total_cmp(&w[b].abs()))
            .unwrap_or(0);
        let per: Vec<Pose> = self.frames[q]
            .iter()
            .zip(&model.primitives[q].cuts)
            .zip(frames)
            .map(|((own, &(start, _)), &frame)| pose_at(own, frame - start as f64))
            .collect();
        (0..self.skeleton.joints.len())
            .map(|j| {
                let reference = per[pivot][j].1;
                let mut t = DVec3::ZERO;
                let mut sum = glam::DVec4::ZERO;
                for (p, &wp) in w.iter().enumerate() {
                    let (tp, qp) = per[p][j];
                    let qp = if qp.dot(reference) < 0.0 { -qp } else { qp };
                    t += wp * tp;
                    sum += wp * glam::DVec4::new(qp.x, qp.y, qp.z, qp.w);
                }
                let len = sum.length();
                let q = if len > 1e-9 {
                    DQuat::from_vec4(sum / len)
                } else {
                    reference
                };
                (t, q)
            })
            .collect()
    }

    /// The skeleton of a synthesis made with the same weights and order.
    pub fn synthesize(
        &self,
        model: &HierarchicalModel,
        synthesis: &Synthesis,
        weights: &[Vec<f64>],
        order: &[usize],
    ) -> Result<Skeleton, MorphError> {
        let sources = model.frame_sources(synthesis, order);
        self.synthesize_from(model, synthesis, &sources, weights, order, None)
    }

    /// [`Self::synthesize`] with the synthesis's frame sources
    /// ([`HierarchicalModel::frame_sources`]) already at hand.
    fn synthesize_from(
        &self,
        model: &HierarchicalModel,
        synthesis: &Synthesis,
        sources: &[FrameSource],
        weights: &[Vec<f64>],
        order: &[usize],
        follow: Option<Follow>,
    ) -> Result<Skeleton, MorphError> {
        let weights = model.expand_weights(weights)?;
        let dims = model.dims;
        let mut poses: Vec<Pose> = Vec::with_capacity(synthesis.frames);
        // Per output segment after the first, its pose at the frame it shares with the one
        // before (its own weights at its own start).
        let mut starts: Vec<Pose> = Vec::with_capacity(order.len());
        let b = &synthesis.boundaries;
        let joins = b.get(1..b.len().saturating_sub(1)).unwrap_or_default();
        for (f, source) in sources.iter().enumerate() {
            let q = source.primitive;
            if f > 0 && joins.contains(&(f - 1)) {
                starts.push(self.blended_pose(model, q, &source.previous, &weights[q]));
            }
            poses.push(self.blended_pose(model, q, &source.frames, &weights[q]));
        }
        join_rotations(&mut poses, &starts, &synthesis.boundaries, order);
        // The output skeleton's offsets and end sites: the prototypes' blended with the mean
        // weights over the order (bones are constant over a take).
        let mut skeleton = self.skeleton.clone();
        let count = self.offsets.len();
        let mut mean = vec![0.0; count];
        for &q in order {
            for (m, w) in mean.iter_mut().zip(&weights[q]) {
                *m += w / order.len() as f64;
            }
        }
        for (j, joint) in skeleton.joints.iter_mut().enumerate() {
            let mut offset = [0.0; 3];
            let mut end = [0.0; 3];
            for (p, &w) in mean.iter().enumerate() {
                for c in 0..3 {
                    offset[c] += w * self.offsets[p][j][c];
                    end[c] += w * self.end_sites[p][j].map_or(0.0, |e| e[c]);
                }
            }
            joint.offset = offset;
            if joint.end_site.is_some() {
                joint.end_site = Some(end);
            }
        }
        // Moving joints go where the position morph puts them: t = R_parent⁻¹ (P − p_parent).
        let joints = &skeleton.joints;
        for (f, pose) in poses.iter_mut().enumerate() {
            let mut world: Vec<(DVec3, DQuat)> = Vec::with_capacity(joints.len());
            for (j, joint) in joints.iter().enumerate() {
                if let Some(&(_, point)) = self.moving.iter().find(|(mj, _)| *mj == j) {
                    let p = &synthesis.positions[f * dims + point * 3..f * dims + point * 3 + 3];
                    let target = DVec3::new(p[0], p[1], p[2]) / self.skeleton.metres_per_unit;
                    pose[j].0 = match joint.parent {
                        Some(parent) => world[parent].1.inverse() * (target - world[parent].0),
                        None => target,
                    };
                }
                let (t, q) = pose[j];
                world.push(match joint.parent {
                    Some(parent) => (world[parent].0 + world[parent].1 * t, world[parent].1 * q),
                    None => (t, q),
                });
            }
        }
        // The feet where the position morph puts them (`contacts::follow`).
        if let Some(Follow { legs, up }) = follow {
            crate::contacts::follow_poses(&skeleton, &mut poses, legs, up, &synthesis.positions);
        }
        Ok(skeleton.with_poses(&poses, 1.0 / model.fps))
    }

    /// Makes `synthesis` rigid: its positions become the forward kinematics of the blended
    /// rotations with the morphed root, so that every bone has the skeleton's length (in the
    /// model's point order, which is the skeleton's). `sources` are the synthesis's
    /// ([`HierarchicalModel::frame_sources`]); with `follow` the legs are turned so that the feet
    /// go where the position morph puts them. Returns the skeleton.
    pub fn make_rigid(
        &self,
        model: &HierarchicalModel,
        synthesis: &mut Synthesis,
        sources: &[FrameSource],
        weights: &[Vec<f64>],
        order: &[usize],
        follow: Option<Follow>,
    ) -> Result<Skeleton, MorphError> {
        let skeleton = self.synthesize_from(model, synthesis, sources, weights, order, follow)?;
        let positions = skeleton.all_positions_m();
        if positions.len() == synthesis.positions.len() {
            synthesis.positions = positions;
        }
        Ok(skeleton)
    }
}
