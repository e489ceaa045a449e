//! The motion data model: named 3-D points sampled at a fixed rate (the trajectories ζ(t) of
//! section 2.3 of the paper), in metres, with gaps, stick-figure edges, the BVH hierarchy where
//! the motion came from BVH, and the pen state for handwriting.
//!
//! Positions are stored frame-major: frame `f` is the `3 * point_count()` numbers
//! `x0 y0 z0 x1 y1 z1 ...`, the vector ζ(t_f) the algorithms work on.

mod error;
mod marker_sets;
pub mod names;
pub mod recorded;
mod resample;
mod skeleton;
pub mod up;

pub use error::MotionError;
pub use marker_sets::{marker_edges, stick_figure};
pub use skeleton::{Channel, Joint, Skeleton};

use serde::{Deserialize, Serialize};

/// Which axis of the motion's coordinates points up (for display and for ground-relative maths).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum UpAxis {
    Y,
    Z,
}

impl UpAxis {
    /// The unit vector up.
    pub fn vector(self) -> glam::DVec3 {
        match self {
            UpAxis::Y => glam::DVec3::Y,
            UpAxis::Z => glam::DVec3::Z,
        }
    }
}

/// A labelled frame range, e.g. a word of a UNIPEN file (`.SEGMENT WORD ... "Hotel"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Label {
    pub text: String,
    pub start_frame: usize,
    /// Inclusive.
    pub end_frame: usize,
}

/// A motion: point trajectories at a fixed rate.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// Usually the file stem.
    pub name: String,
    /// Unit the source file used for lengths ("mm", "cm", "m", "in", "pt/508in" ...).
    pub source_units: String,
    /// How the unit was chosen when the file does not say (BVH).
    pub unit_guess: Option<UnitGuess>,
    pub up_axis: UpAxis,
    /// Time of frame 0 in seconds (C3D first frame, CSV first time stamp).
    pub start_time_s: f64,
    /// Stick-figure edges as pairs of point indices.
    pub edges: Vec<[usize; 2]>,
    /// Labelled frame ranges carried by the file.
    pub labels: Vec<Label>,
    fps: f64,
    point_names: Vec<String>,
    /// `frame_count * point_count * 3` numbers, metres.
    positions_m: Vec<f64>,
    /// `frame_count * point_count` flags; `false` marks a gap (missing sample).
    present: Vec<bool>,
    skeleton: Option<Skeleton>,
    /// Per frame: whether the pen touches the paper (handwriting only).
    pen_down: Option<Vec<bool>>,
}

/// The length unit of a file that does not name one, guessed from the figure's size against a
/// person's.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct UnitGuess {
    /// The unit chosen ("cm", "cmu", ...).
    pub unit: String,
    /// The figure's height in the file's units: the median over frames of its joints' vertical
    /// extent.
    pub height_units: f64,
    /// That height in metres with the chosen unit.
    pub height_m: f64,
    /// True when the chosen unit gives a person's joints' extent (1.2-2.1 m, for people
    /// 1.4-2.1 m tall); false when no unit did and centimetres, the commonest BVH unit, were
    /// taken.
    pub sure: bool,
}

impl Motion {
    /// A motion from frame-major positions in metres; `present` marks valid samples
    /// (`None`: all present). Gap samples may hold any value; they are stored as 0.
    pub fn new(
        name: impl Into<String>,
        fps: f64,
        point_names: Vec<String>,
        mut positions_m: Vec<f64>,
        present: Option<Vec<bool>>,
    ) -> Result<Self, MotionError> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(MotionError::BadRate { fps });
        }
        let point_count = point_names.len();
        if point_count == 0 {
            return Err(MotionError::NoPoints);
        }
        if positions_m.len() % (point_count * 3) != 0 {
            return Err(MotionError::ShapeMismatch {
                values: positions_m.len(),
                point_count,
            });
        }
        let frame_count = positions_m.len() / (point_count * 3);
        let present = match present {
            Some(p) => {
                if p.len() != frame_count * point_count {
                    return Err(MotionError::MaskMismatch {
                        mask: p.len(),
                        samples: frame_count * point_count,
                    });
                }
                p
            }
            None => vec![true; frame_count * point_count],
        };
        for (sample_idx, &ok) in present.iter().enumerate() {
            let xyz = &mut positions_m[sample_idx * 3..sample_idx * 3 + 3];
            if !ok {
                xyz.fill(0.0);
            } else if xyz.iter().any(|v| !v.is_finite()) {
                return Err(MotionError::NonFinite {
                    frame_idx: sample_idx / point_count,
                    point: point_names[sample_idx % point_count].clone(),
                });
            }
        }
        Ok(Self {
            name: name.into(),
            source_units: "m".into(),
            unit_guess: None,
            up_axis: UpAxis::Y,
            start_time_s: 0.0,
            edges: Vec::new(),
            labels: Vec::new(),
            fps,
            point_names,
            positions_m,
            present,
            skeleton: None,
            pen_down: None,
        })
    }

    /// Attaches the BVH hierarchy the positions were computed from (same frame count).
    pub fn with_skeleton(mut self, skeleton: Skeleton) -> Result<Self, MotionError> {
        if skeleton.frame_count() != self.frame_count() {
            return Err(MotionError::FrameCountMismatch {
                what: "skeleton",
                expected: self.frame_count(),
                found: skeleton.frame_count(),
            });
        }
        self.skeleton = Some(skeleton);
        Ok(self)
    }

    /// Attaches the per-frame pen state (same frame count).
    pub fn with_pen_down(mut self, pen_down: Vec<bool>) -> Result<Self, MotionError> {
        if pen_down.len() != self.frame_count() {
            return Err(MotionError::FrameCountMismatch {
                what: "pen state",
                expected: self.frame_count(),
                found: pen_down.len(),
            });
        }
        self.pen_down = Some(pen_down);
        Ok(self)
    }

    pub fn fps(&self) -> f64 {
        self.fps
    }
    pub fn frame_count(&self) -> usize {
        self.present.len() / self.point_names.len()
    }
    pub fn point_count(&self) -> usize {
        self.point_names.len()
    }
    pub fn point_names(&self) -> &[String] {
        &self.point_names
    }
    /// Time from the first to the last frame.
    pub fn duration_s(&self) -> f64 {
        self.frame_count().saturating_sub(1) as f64 / self.fps
    }
    pub fn skeleton(&self) -> Option<&Skeleton> {
        self.skeleton.as_ref()
    }
    pub fn pen_down(&self) -> Option<&[bool]> {
        self.pen_down.as_deref()
    }
    pub fn point_index(&self, name: &str) -> Option<usize> {
        self.point_names.iter().position(|n| n == name)
    }

    /// All positions, frame-major, metres (gap samples hold 0).
    pub fn positions_m(&self) -> &[f64] {
        &self.positions_m
    }
    /// Frame `frame_idx` as `3 * point_count()` numbers.
    pub fn frame(&self, frame_idx: usize) -> &[f64] {
        let n = self.point_count() * 3;
        &self.positions_m[frame_idx * n..(frame_idx + 1) * n]
    }
    /// Position of one point in one frame, `None` for a gap.
    pub fn position(&self, frame_idx: usize, point_idx: usize) -> Option<[f64; 3]> {
        let sample_idx = frame_idx * self.point_count() + point_idx;
        if !*self.present.get(sample_idx)? {
            return None;
        }
        let p = &self.positions_m[sample_idx * 3..sample_idx * 3 + 3];
        Some([p[0], p[1], p[2]])
    }
    pub fn is_present(&self, frame_idx: usize, point_idx: usize) -> bool {
        self.present
            .get(frame_idx * self.point_count() + point_idx)
            .copied()
            .unwrap_or(false)
    }
    /// Presence flags, frame-major.
    pub fn present(&self) -> &[bool] {
        &self.present
    }
    /// Number of missing samples (a sample is one point in one frame).
    pub fn gap_count(&self) -> usize {
        self.present.iter().filter(|p| !**p).count()
    }

    /// Frames `start..end` (end exclusive) as a new motion.
    pub fn slice(&self, start: usize, end: usize) -> Result<Self, MotionError> {
        if start >= end || end > self.frame_count() {
            return Err(MotionError::BadRange {
                start,
                end,
                frame_count: self.frame_count(),
            });
        }
        let n = self.point_count();
        let mut out = Self::new(
            self.name.clone(),
            self.fps,
            self.point_names.clone(),
            self.positions_m[start * n * 3..end * n * 3].to_vec(),
            Some(self.present[start * n..end * n].to_vec()),
        )?;
        self.copy_metadata_into(&mut out, start as f64 / self.fps);
        out.labels = self
            .labels
            .iter()
            .filter(|l| l.end_frame >= start && l.start_frame < end)
            .map(|l| Label {
                text: l.text.clone(),
                start_frame: l.start_frame.max(start) - start,
                end_frame: l.end_frame.min(end - 1) - start,
            })
            .collect();
        out.skeleton = self.skeleton.as_ref().map(|s| s.slice(start, end));
        out.pen_down = self.pen_down.as_ref().map(|p| p[start..end].to_vec());
        Ok(out)
    }

    /// The named points only, in the order given; edges between kept points are kept.
    /// The BVH hierarchy is dropped (it no longer matches the points).
    pub fn select_points(&self, names: &[&str]) -> Result<Self, MotionError> {
        let mut indices = Vec::with_capacity(names.len());
        for name in names {
            let idx = self
                .point_index(name)
                .ok_or_else(|| MotionError::UnknownPoint {
                    name: name.to_string(),
                    available: self.point_names.join(", "),
                })?;
            indices.push(idx);
        }
        let n = self.point_count();
        let frames = self.frame_count();
        let mut positions = Vec::with_capacity(frames * indices.len() * 3);
        let mut present = Vec::with_capacity(frames * indices.len());
        for f in 0..frames {
            for &i in &indices {
                let s = f * n + i;
                positions.extend_from_slice(&self.positions_m[s * 3..s * 3 + 3]);
                present.push(self.present[s]);
            }
        }
        let mut out = Self::new(
            self.name.clone(),
            self.fps,
            indices
                .iter()
                .map(|&i| self.point_names[i].clone())
                .collect(),
            positions,
            Some(present),
        )?;
        self.copy_metadata_into(&mut out, 0.0);
        out.labels = self.labels.clone();
        out.edges = self
            .edges
            .iter()
            .filter_map(|[a, b]| {
                let na = indices.iter().position(|i| i == a)?;
                let nb = indices.iter().position(|i| i == b)?;
                Some([na, nb])
            })
            .collect();
        out.pen_down = self.pen_down.clone();
        Ok(out)
    }

    /// The same motion (name, rate, points, metadata, labels, pen state) at other positions of
    /// the same frames; the skeleton is left out, as its poses no longer match them.
    pub fn with_positions(
        &self,
        positions_m: Vec<f64>,
        present: Vec<bool>,
    ) -> Result<Motion, MotionError> {
        let mut out = Motion::new(
            self.name.clone(),
            self.fps,
            self.point_names.clone(),
            positions_m,
            Some(present),
        )?;
        if out.frame_count() != self.frame_count() {
            return Err(MotionError::FrameCountMismatch {
                what: "positions",
                expected: self.frame_count(),
                found: out.frame_count(),
            });
        }
        self.copy_metadata_into(&mut out, 0.0);
        out.labels = self.labels.clone();
        out.pen_down = self.pen_down.clone();
        Ok(out)
    }

    /// `self`'s frames, then `after`'s (same points and rate; skeletons and pen states kept
    /// when both have them with one hierarchy, else dropped; labels of `self` only).
    pub fn concat(&self, after: &Motion) -> Result<Self, MotionError> {
        if after.point_names != self.point_names {
            return Err(MotionError::Skeleton {
                what: format!("{} and {} have different points", self.name, after.name),
            });
        }
        if (after.fps - self.fps).abs() > 1e-9 * self.fps {
            return Err(MotionError::BadRate { fps: after.fps });
        }
        let mut positions = self.positions_m.clone();
        positions.extend_from_slice(&after.positions_m);
        let mut present = self.present.clone();
        present.extend_from_slice(&after.present);
        let mut out = Self::new(
            self.name.clone(),
            self.fps,
            self.point_names.clone(),
            positions,
            Some(present),
        )?;
        self.copy_metadata_into(&mut out, 0.0);
        out.labels = self.labels.clone();
        out.skeleton = match (&self.skeleton, &after.skeleton) {
            (Some(a), Some(b)) => a.concat(b),
            _ => None,
        };
        out.pen_down = match (&self.pen_down, &after.pen_down) {
            (Some(a), Some(b)) => Some(a.iter().chain(b).copied().collect()),
            _ => None,
        };
        Ok(out)
    }

    fn copy_metadata_into(&self, out: &mut Self, time_offset_s: f64) {
        out.source_units = self.source_units.clone();
        out.unit_guess = self.unit_guess.clone();
        out.up_axis = self.up_axis;
        out.start_time_s = self.start_time_s + time_offset_s;
        out.edges = self.edges.clone();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn line_motion(frames: usize, fps: f64) -> Motion {
        let names = vec!["a".to_string(), "b".to_string()];
        let mut pos = Vec::new();
        for f in 0..frames {
            let t = f as f64 / fps;
            pos.extend_from_slice(&[t, 0.0, 0.0, t, 1.0, 2.0 * t]);
        }
        Motion::new("line", fps, names, pos, None).unwrap()
    }

    #[test]
    fn rejects_bad_shapes_and_values() {
        let names = vec!["a".to_string()];
        assert!(matches!(
            Motion::new("x", 0.0, names.clone(), vec![0.0; 3], None),
            Err(MotionError::BadRate { .. })
        ));
        assert!(matches!(
            Motion::new("x", 30.0, names.clone(), vec![0.0; 4], None),
            Err(MotionError::ShapeMismatch { .. })
        ));
        assert!(matches!(
            Motion::new("x", 30.0, names.clone(), vec![f64::NAN, 0.0, 0.0], None),
            Err(MotionError::NonFinite { frame_idx: 0, .. })
        ));
        // NaN in a gap is fine: the gap is not data.
        let m = Motion::new(
            "x",
            30.0,
            names,
            vec![f64::NAN, 0.0, 0.0],
            Some(vec![false]),
        )
        .unwrap();
        assert_eq!(m.gap_count(), 1);
        assert_eq!(m.position(0, 0), None);
    }

    #[test]
    fn slice_and_select() {
        let m = line_motion(10, 10.0);
        let s = m.slice(2, 5).unwrap();
        assert_eq!(s.frame_count(), 3);
        assert_eq!(s.position(0, 0), Some([0.2, 0.0, 0.0]));
        assert!((s.start_time_s - 0.2).abs() < 1e-12);
        assert!(m.slice(5, 5).is_err());
        assert!(m.slice(0, 11).is_err());
        let b = m.select_points(&["b"]).unwrap();
        assert_eq!(b.point_count(), 1);
        assert_eq!(b.position(3, 0), Some([0.3, 1.0, 0.6]));
        assert!(matches!(
            m.select_points(&["nope"]),
            Err(MotionError::UnknownPoint { .. })
        ));
    }
}
