//! Resampling a motion to another rate or number of frames.
//!
//! Positions are interpolated linearly in time; an interpolated sample is a gap when either
//! neighbour is one. BVH joint rotations are interpolated by quaternion slerp (on the shorter
//! arc), positions of joints linearly, and the channels re-expressed in each joint's own order.

use glam::DVec3;

use super::{Motion, MotionError};

/// The largest frame count resampling will produce (about 2.3 hours at 1 kHz).
pub const MAX_RESAMPLED_FRAMES: usize = 8_388_608;

impl Motion {
    /// The motion at `fps`, spanning the same time (the last frame lands on or before the old end).
    pub fn resample_to_rate(&self, fps: f64) -> Result<Self, MotionError> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(MotionError::BadRate { fps });
        }
        let frames_f = (self.duration_s() * fps + 1e-9).floor() + 1.0;
        if frames_f > MAX_RESAMPLED_FRAMES as f64 {
            return Err(MotionError::BadFrameCount {
                frames: frames_f as usize,
                limit: MAX_RESAMPLED_FRAMES,
            });
        }
        let frames = frames_f as usize;
        let step = self.fps / fps;
        self.resample_at(frames, fps, |k| k as f64 * step)
    }

    /// The motion with `frames` frames spanning the same time (first and last frame kept).
    pub fn resample_to_frames(&self, frames: usize) -> Result<Self, MotionError> {
        if frames == 0 || frames > MAX_RESAMPLED_FRAMES {
            return Err(MotionError::BadFrameCount {
                frames,
                limit: MAX_RESAMPLED_FRAMES,
            });
        }
        let last = self.frame_count().saturating_sub(1) as f64;
        let step = if frames > 1 {
            last / (frames - 1) as f64
        } else {
            0.0
        };
        // Keep the duration: the new rate makes (frames - 1) intervals span the old duration.
        let fps = if frames > 1 && last > 0.0 {
            (frames - 1) as f64 / self.duration_s()
        } else {
            self.fps
        };
        self.resample_at(frames, fps, |k| k as f64 * step)
    }

    /// Samples the motion at fractional frame positions `at(k)` for `k in 0..frames`.
    fn resample_at(
        &self,
        frames: usize,
        fps: f64,
        at: impl Fn(usize) -> f64,
    ) -> Result<Self, MotionError> {
        let n = self.point_count();
        let last = self.frame_count().saturating_sub(1);
        let mut positions = Vec::with_capacity(frames * n * 3);
        let mut present = Vec::with_capacity(frames * n);
        let mut pen = self.pen_down().map(|_| Vec::with_capacity(frames));
        let mut poses = Vec::new();
        for k in 0..frames {
            let u = at(k).clamp(0.0, last as f64);
            let f0 = (u.floor() as usize).min(last);
            let f1 = (f0 + 1).min(last);
            let a = u - f0 as f64;
            for p in 0..n {
                let ok = self.is_present(f0, p) && (a == 0.0 || self.is_present(f1, p));
                present.push(ok);
                let s0 = (f0 * n + p) * 3;
                let s1 = (f1 * n + p) * 3;
                for c in 0..3 {
                    let v0 = self.positions_m[s0 + c];
                    let v1 = self.positions_m[s1 + c];
                    positions.push(if ok { v0 + a * (v1 - v0) } else { 0.0 });
                }
            }
            if let (Some(out), Some(src)) = (pen.as_mut(), self.pen_down()) {
                out.push(if a < 0.5 { src[f0] } else { src[f1] });
            }
            if let Some(sk) = self.skeleton() {
                let p0 = sk.local_pose(f0);
                let p1 = sk.local_pose(f1);
                poses.push(
                    p0.iter()
                        .zip(&p1)
                        .map(|((t0, q0), (t1, q1))| {
                            let q1 = if q0.dot(*q1) < 0.0 { -*q1 } else { *q1 };
                            (t0.lerp(*t1, a), q0.slerp(q1, a).normalize())
                        })
                        .collect::<Vec<(DVec3, glam::DQuat)>>(),
                );
            }
        }
        let mut out = Self::new(
            self.name.clone(),
            fps,
            self.point_names.clone(),
            positions,
            Some(present),
        )?;
        self.copy_metadata_into(&mut out, 0.0);
        // Old frame f sits at new frame f / step.
        let step = if frames > 1 { at(1) } else { 0.0 };
        let map = |f: usize| {
            if step > 0.0 {
                ((f as f64 / step).round() as usize).min(frames - 1)
            } else {
                0
            }
        };
        out.labels = self
            .labels
            .iter()
            .map(|l| super::Label {
                text: l.text.clone(),
                start_frame: map(l.start_frame),
                end_frame: map(l.end_frame),
            })
            .collect();
        if let Some(pen) = pen {
            out = out.with_pen_down(pen)?;
        }
        if let Some(sk) = self.skeleton() {
            out = out.with_skeleton(sk.with_poses(&poses, 1.0 / fps))?;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use crate::motion::tests::line_motion;

    #[test]
    fn resample_rate_keeps_linear_motion() {
        let m = line_motion(31, 30.0); // 1 s
        let r = m.resample_to_rate(120.0).unwrap();
        assert_eq!(r.frame_count(), 121);
        assert!((r.duration_s() - 1.0).abs() < 1e-12);
        let p = r.position(60, 1).unwrap();
        assert!((p[0] - 0.5).abs() < 1e-12 && (p[2] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn resample_frames_keeps_ends_and_duration() {
        let m = line_motion(31, 30.0);
        let r = m.resample_to_frames(11).unwrap();
        assert_eq!(r.frame_count(), 11);
        assert!((r.duration_s() - 1.0).abs() < 1e-12);
        assert_eq!(r.position(10, 0).unwrap()[0], 1.0);
        assert!(m.resample_to_frames(0).is_err());
    }
}
