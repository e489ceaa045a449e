//! A BVH joint hierarchy with its per-frame channel values, and its forward kinematics.
//!
//! Channel values are kept exactly as the file had them (file length units, degrees), so a motion
//! read from BVH can be written back with the same hierarchy. Forward kinematics follows the
//! common BVH convention: `parent_from_joint = T(offset, with position channels replacing the
//! offset's components) * R(rotation channels, multiplied in the order they are listed)`.

use glam::{DQuat, DVec3, EulerRot};

use super::MotionError;

/// One BVH channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    Xposition,
    Yposition,
    Zposition,
    Xrotation,
    Yrotation,
    Zrotation,
}

impl Channel {
    pub fn parse(text: &str) -> Option<Self> {
        Some(match text.to_ascii_lowercase().as_str() {
            "xposition" => Self::Xposition,
            "yposition" => Self::Yposition,
            "zposition" => Self::Zposition,
            "xrotation" => Self::Xrotation,
            "yrotation" => Self::Yrotation,
            "zrotation" => Self::Zrotation,
            _ => return None,
        })
    }
    pub fn name(self) -> &'static str {
        match self {
            Self::Xposition => "Xposition",
            Self::Yposition => "Yposition",
            Self::Zposition => "Zposition",
            Self::Xrotation => "Xrotation",
            Self::Yrotation => "Yrotation",
            Self::Zrotation => "Zrotation",
        }
    }
    pub fn axis(self) -> usize {
        match self {
            Self::Xposition | Self::Xrotation => 0,
            Self::Yposition | Self::Yrotation => 1,
            Self::Zposition | Self::Zrotation => 2,
        }
    }
    pub fn is_rotation(self) -> bool {
        matches!(self, Self::Xrotation | Self::Yrotation | Self::Zrotation)
    }
}

/// One joint of the hierarchy.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub parent: Option<usize>,
    /// Offset from the parent in file units.
    pub offset: [f64; 3],
    pub channels: Vec<Channel>,
    /// Index of this joint's first channel in a frame's channel values.
    pub first_channel: usize,
    /// Offset of the `End Site` below this joint, if it has one.
    pub end_site: Option<[f64; 3]>,
}

/// A BVH hierarchy and its motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    /// Joints in file order; a parent always comes before its children.
    pub joints: Vec<Joint>,
    /// Metres per file length unit.
    pub metres_per_unit: f64,
    /// Seconds per frame as the file gave it (kept for writing).
    pub frame_time_s: f64,
    channel_count: usize,
    /// `frame_count * channel_count` values.
    values: Vec<f64>,
}

impl Skeleton {
    /// Builds a skeleton; checks that parents precede children and channel indices are dense.
    pub fn new(
        joints: Vec<Joint>,
        metres_per_unit: f64,
        frame_time_s: f64,
        values: Vec<f64>,
    ) -> Result<Self, MotionError> {
        let mut next_channel = 0;
        for (idx, joint) in joints.iter().enumerate() {
            if joint.parent.is_some_and(|p| p >= idx) {
                return Err(MotionError::Skeleton {
                    what: format!("joint {} comes before its parent", joint.name),
                });
            }
            if joint.first_channel != next_channel {
                return Err(MotionError::Skeleton {
                    what: format!("joint {}: channels are not contiguous", joint.name),
                });
            }
            next_channel += joint.channels.len();
        }
        if joints.is_empty() {
            return Err(MotionError::Skeleton {
                what: "no joints".into(),
            });
        }
        let channel_count = next_channel;
        if channel_count == 0 && !values.is_empty()
            || channel_count > 0 && values.len() % channel_count != 0
        {
            return Err(MotionError::Skeleton {
                what: format!(
                    "{} channel values do not split into frames of {channel_count}",
                    values.len()
                ),
            });
        }
        Ok(Self {
            joints,
            metres_per_unit,
            frame_time_s,
            channel_count,
            values,
        })
    }

    pub fn channel_count(&self) -> usize {
        self.channel_count
    }
    pub fn frame_count(&self) -> usize {
        self.values
            .len()
            .checked_div(self.channel_count)
            .unwrap_or(0)
    }
    /// Channel values of one frame (file units, degrees).
    pub fn frame_values(&self, frame_idx: usize) -> &[f64] {
        &self.values[frame_idx * self.channel_count..(frame_idx + 1) * self.channel_count]
    }
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Names of the points forward kinematics produces: every joint, then `<joint>_End` for
    /// every end site, in joint order (end sites right after their joint).
    pub fn point_names(&self) -> Vec<String> {
        let mut names = Vec::new();
        for joint in &self.joints {
            names.push(joint.name.clone());
            if joint.end_site.is_some() {
                names.push(format!("{}_End", joint.name));
            }
        }
        names
    }

    /// The index in [`Self::point_names`] of each joint's point (its end site, if it has one,
    /// is the next).
    pub fn joint_points(&self) -> Vec<usize> {
        let mut next = 0;
        self.joints
            .iter()
            .map(|joint| {
                let me = next;
                next += 1 + usize::from(joint.end_site.is_some());
                me
            })
            .collect()
    }

    /// Stick-figure edges between the points of [`Self::point_names`].
    pub fn edges(&self) -> Vec<[usize; 2]> {
        let points = self.joint_points();
        let mut edges = Vec::new();
        for (joint, &me) in self.joints.iter().zip(&points) {
            if let Some(parent) = joint.parent {
                edges.push([points[parent], me]);
            }
            if joint.end_site.is_some() {
                edges.push([me, me + 1]);
            }
        }
        edges
    }

    /// Local translation (file units) and rotation of each joint in one frame.
    pub fn local_pose(&self, frame_idx: usize) -> Vec<(DVec3, DQuat)> {
        let values = self.frame_values(frame_idx);
        self.joints
            .iter()
            .map(|joint| {
                let mut translation = joint.offset;
                let mut rotation = DQuat::IDENTITY;
                for (k, channel) in joint.channels.iter().enumerate() {
                    let v = values[joint.first_channel + k];
                    if channel.is_rotation() {
                        let angle = v.to_radians();
                        let q = match channel.axis() {
                            0 => DQuat::from_rotation_x(angle),
                            1 => DQuat::from_rotation_y(angle),
                            _ => DQuat::from_rotation_z(angle),
                        };
                        rotation *= q;
                    } else {
                        translation[channel.axis()] = v;
                    }
                }
                (DVec3::from_array(translation), rotation)
            })
            .collect()
    }

    /// Forward kinematics of one frame: positions of [`Self::point_names`] in metres, appended
    /// to `out` as `x y z` triples.
    pub fn forward_kinematics(&self, frame_idx: usize, out: &mut Vec<f64>) {
        let world = self.world_from_local(&self.local_pose(frame_idx));
        for (joint, (pos, rot)) in self.joints.iter().zip(world) {
            out.extend((pos * self.metres_per_unit).to_array());
            if let Some(end) = joint.end_site {
                let end_pos = pos + rot * DVec3::from_array(end);
                out.extend((end_pos * self.metres_per_unit).to_array());
            }
        }
    }

    /// Each joint's world_from_joint (position in file units, rotation) for a pose of local
    /// translations and rotations (one per joint).
    pub fn world_from_local(&self, pose: &[(DVec3, DQuat)]) -> Vec<(DVec3, DQuat)> {
        let mut world: Vec<(DVec3, DQuat)> = Vec::with_capacity(self.joints.len());
        for (joint, &(translation, rotation)) in self.joints.iter().zip(pose) {
            world.push(match joint.parent {
                Some(p) => {
                    let (parent_pos, parent_rot) = world[p];
                    (parent_pos + parent_rot * translation, parent_rot * rotation)
                }
                None => (translation, rotation),
            });
        }
        world
    }

    /// The joints whose local translation changes over the motion (roots, and joints an
    /// exporter gave moving position channels): the others keep their bone's length.
    pub fn moving_joints(&self) -> Vec<usize> {
        let first = match self.frame_count() {
            0 => return Vec::new(),
            _ => self.local_pose(0),
        };
        let mut moving = vec![false; self.joints.len()];
        for f in 1..self.frame_count() {
            for (j, (t, _)) in self.local_pose(f).iter().enumerate() {
                let t0 = first[j].0;
                moving[j] |= (*t - t0).length() > 1e-6 * (1.0 + t0.length());
            }
        }
        (0..self.joints.len()).filter(|&j| moving[j]).collect()
    }

    /// Positions of all frames in metres, frame-major.
    pub fn all_positions_m(&self) -> Vec<f64> {
        let per_frame = self.point_names().len() * 3;
        let mut out = Vec::with_capacity(self.frame_count() * per_frame);
        for f in 0..self.frame_count() {
            self.forward_kinematics(f, &mut out);
        }
        out
    }

    pub(crate) fn slice(&self, start: usize, end: usize) -> Self {
        Self {
            values: self.values[start * self.channel_count..end * self.channel_count].to_vec(),
            ..self.clone()
        }
    }

    /// `self`'s frames then `after`'s, when both have the same hierarchy (joints, offsets,
    /// channels and unit).
    pub(crate) fn concat(&self, after: &Skeleton) -> Option<Self> {
        (self.joints == after.joints && self.metres_per_unit == after.metres_per_unit).then(|| {
            let mut values = self.values.clone();
            values.extend_from_slice(&after.values);
            Self {
                values,
                ..self.clone()
            }
        })
    }

    /// A skeleton with the same hierarchy and new channel values (one frame per entry of
    /// `poses`: each joint's local translation in file units and rotation).
    pub fn with_poses(&self, poses: &[Vec<(DVec3, DQuat)>], frame_time_s: f64) -> Self {
        let mut values = Vec::with_capacity(poses.len() * self.channel_count);
        for pose in poses {
            for (joint, (translation, rotation)) in self.joints.iter().zip(pose) {
                let angles = euler_for_channels(&joint.channels, *rotation);
                let mut rot_k = 0;
                for channel in &joint.channels {
                    if channel.is_rotation() {
                        values.push(angles[rot_k]);
                        rot_k += 1;
                    } else {
                        values.push(translation[channel.axis()]);
                    }
                }
            }
        }
        Self {
            values,
            frame_time_s,
            ..self.clone()
        }
    }
}

/// Angles in degrees, one per rotation channel in the channel's order, whose product gives `q`.
/// For three distinct axes this is exact; for fewer (or repeated) axes the rotation is projected
/// on the available axes by a swing-twist split per axis, which is exact whenever `q` is a
/// rotation those channels can express.
fn euler_for_channels(channels: &[Channel], q: DQuat) -> Vec<f64> {
    let axes: Vec<usize> = channels
        .iter()
        .filter(|c| c.is_rotation())
        .map(|c| c.axis())
        .collect();
    let order = match axes.as_slice() {
        [0, 1, 2] => Some(EulerRot::XYZ),
        [0, 2, 1] => Some(EulerRot::XZY),
        [1, 0, 2] => Some(EulerRot::YXZ),
        [1, 2, 0] => Some(EulerRot::YZX),
        [2, 0, 1] => Some(EulerRot::ZXY),
        [2, 1, 0] => Some(EulerRot::ZYX),
        _ => None,
    };
    if let Some(order) = order {
        let (a, b, c) = q.to_euler(order);
        return vec![a.to_degrees(), b.to_degrees(), c.to_degrees()];
    }
    let mut remaining = q;
    axes.iter()
        .map(|&axis| {
            // Twist of `remaining` about `axis`.
            let v = DVec3::new(remaining.x, remaining.y, remaining.z);
            let along = v[axis];
            let angle = 2.0 * along.atan2(remaining.w);
            let twist = match axis {
                0 => DQuat::from_rotation_x(angle),
                1 => DQuat::from_rotation_y(angle),
                _ => DQuat::from_rotation_z(angle),
            };
            remaining = twist.inverse() * remaining;
            angle.to_degrees()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joint(
        name: &str,
        parent: Option<usize>,
        offset: [f64; 3],
        channels: Vec<Channel>,
        first: usize,
    ) -> Joint {
        Joint {
            name: name.into(),
            parent,
            offset,
            channels,
            first_channel: first,
            end_site: None,
        }
    }

    #[test]
    fn euler_round_trip_for_every_order() {
        use Channel::*;
        let orders = [
            [Xrotation, Yrotation, Zrotation],
            [Xrotation, Zrotation, Yrotation],
            [Yrotation, Xrotation, Zrotation],
            [Yrotation, Zrotation, Xrotation],
            [Zrotation, Xrotation, Yrotation],
            [Zrotation, Yrotation, Xrotation],
        ];
        for order in orders {
            let j = joint("j", None, [0.0; 3], order.to_vec(), 0);
            let sk = Skeleton::new(vec![j], 1.0, 0.1, vec![30.0, -50.0, 100.0]).unwrap();
            let (_, q) = sk.local_pose(0)[0];
            let back = euler_for_channels(&order, q);
            let sk2 = Skeleton::new(sk.joints.clone(), 1.0, 0.1, back).unwrap();
            let (_, q2) = sk2.local_pose(0)[0];
            assert!(q.dot(q2).abs() > 1.0 - 1e-12, "{order:?}");
        }
    }

    #[test]
    fn forward_kinematics_of_a_bent_chain() {
        use Channel::*;
        let joints = vec![
            joint(
                "root",
                None,
                [0.0; 3],
                vec![Xposition, Yposition, Zposition, Zrotation],
                0,
            ),
            Joint {
                end_site: Some([1.0, 0.0, 0.0]),
                ..joint("elbow", Some(0), [1.0, 0.0, 0.0], vec![Zrotation], 4)
            },
        ];
        // root at (0, 0, 0), rotated 90 deg about z; elbow another 90.
        let sk = Skeleton::new(joints, 0.01, 0.1, vec![0.0, 0.0, 0.0, 90.0, 90.0]).unwrap();
        let mut out = Vec::new();
        sk.forward_kinematics(0, &mut out);
        let expect = [0.0, 0.0, 0.0, 0.0, 0.01, 0.0, -0.01, 0.01, 0.0];
        for (a, b) in out.iter().zip(expect) {
            assert!((a - b).abs() < 1e-12, "{out:?}");
        }
        assert_eq!(sk.point_names(), ["root", "elbow", "elbow_End"]);
        assert_eq!(sk.edges(), [[0, 1], [1, 2]]);
    }
}
