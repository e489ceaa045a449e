//! Building a demo recording from movements one after another: each movement is a pose over its
//! own time, starting where the previous one left the body (position and heading); the first
//! moments of each cross-fade from the previous pose with a minimum-jerk profile.

use glam::DVec3;

use super::body::{min_jerk, mix, Body, Pose, MARKERS};
use crate::motion::{Motion, MotionError, UpAxis};

/// Marker indices of the heels, toes and fifth metatarsals.
const FEET: [usize; 6] = [35, 36, 37, 38, 39, 40];

/// Where a movement starts: the pelvis on the floor plane and the heading.
#[derive(Debug, Clone, Copy)]
pub struct Start {
    pub position: DVec3,
    pub heading: f64,
}

/// One movement: a duration and the pose at each local time.
pub struct Movement {
    pub name: &'static str,
    pub duration_s: f64,
    pub pose: Box<dyn Fn(f64) -> Pose>,
}

/// Makes a movement from a start (the previous movement's end).
pub type MovementMaker = Box<dyn Fn(Start) -> Movement>;

/// A recording built from movements, and the frame ranges they occupy (the true cuts).
pub struct Built {
    pub motion: Motion,
    pub cuts: Vec<(usize, usize)>,
    pub names: Vec<&'static str>,
}

/// Samples the movements at `fps`; each cross-fades from the previous pose over `fade_s`.
pub fn build(
    name: &str,
    body: &Body,
    makers: Vec<MovementMaker>,
    fps: f64,
    fade_s: f64,
) -> Result<Built, MotionError> {
    let mut start = Start {
        position: DVec3::new(0.0, body.standing_pelvis_height(), 0.0),
        heading: 0.0,
    };
    let mut positions = Vec::new();
    let mut cuts = Vec::new();
    let mut names = Vec::new();
    let mut previous: Option<Pose> = None;
    let mut frame = 0usize;
    for make in makers {
        let movement = make(start);
        let frames = (movement.duration_s * fps).round().max(2.0) as usize;
        let first = frame;
        let from = if first == 0 { 0 } else { 1 };
        let mut last_pose = None;
        for k in from..=frames {
            let t = k as f64 / fps;
            let mut pose = (movement.pose)(t);
            if let Some(prev) = previous {
                if t < fade_s {
                    pose = mix(&prev, &pose, min_jerk(t / fade_s));
                }
            }
            // Keep the lowest point of the feet on the floor (y = 0).
            let markers = body.markers(&pose);
            let floor = FEET
                .iter()
                .map(|&i| markers[i].y)
                .fold(f64::INFINITY, f64::min);
            for m in markers {
                positions.extend((m - DVec3::Y * floor).to_array());
            }
            last_pose = Some(pose);
        }
        frame = first + frames;
        cuts.push((first, frame));
        names.push(movement.name);
        let end = (movement.pose)(movement.duration_s);
        start = Start {
            position: DVec3::new(end.pelvis.x, body.standing_pelvis_height(), end.pelvis.z),
            heading: end.heading,
        };
        previous = last_pose;
    }
    let names_owned = MARKERS.iter().map(|s| s.to_string()).collect();
    let mut motion = Motion::new(name, fps, names_owned, positions, None)?;
    motion.edges = super::body::edges();
    motion.up_axis = UpAxis::Y;
    Ok(Built {
        motion,
        cuts,
        names,
    })
}
