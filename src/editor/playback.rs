//! Playback: play/pause, loop, speed, frame steps and scrubbing, with every figure kept in sync
//! by absolute time or by normalised time (each figure's start to end).

use serde::{Deserialize, Serialize};

/// How figures of different durations play together.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Sync {
    /// The same seconds for all (a shorter figure holds its last frame).
    Absolute,
    /// The same fraction of each figure's duration.
    Normalized,
}

/// The playback clock.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Playback {
    pub playing: bool,
    pub looping: bool,
    /// Playback rate (1 = real time).
    pub speed: f64,
    pub sync: Sync,
    time_s: f64,
    duration_s: f64,
    /// Rate that frame steps use.
    fps: f64,
}

impl Playback {
    /// A clock over `duration_s` (the longest figure) stepping frames at `fps`.
    pub fn new(duration_s: f64, fps: f64) -> Self {
        Self {
            playing: false,
            looping: true,
            speed: 1.0,
            sync: Sync::Absolute,
            time_s: 0.0,
            duration_s: duration_s.max(0.0),
            fps: if fps > 0.0 { fps } else { 30.0 },
        }
    }

    pub fn time_s(&self) -> f64 {
        self.time_s
    }
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }
    /// Where in [0, 1] the clock is.
    pub fn fraction(&self) -> f64 {
        if self.duration_s > 0.0 {
            self.time_s / self.duration_s
        } else {
            0.0
        }
    }

    /// Changes the span (figures added or removed), keeping the time inside it.
    pub fn set_duration(&mut self, duration_s: f64, fps: f64) {
        self.duration_s = duration_s.max(0.0);
        if fps > 0.0 {
            self.fps = fps;
        }
        self.time_s = self.time_s.clamp(0.0, self.duration_s);
    }

    /// Advances by `dt_s` of wall time when playing; loops or stops at the end.
    pub fn update(&mut self, dt_s: f64) {
        if !self.playing || !dt_s.is_finite() || dt_s <= 0.0 {
            return;
        }
        self.time_s += dt_s * self.speed;
        if self.time_s > self.duration_s {
            if self.looping && self.duration_s > 0.0 {
                self.time_s %= self.duration_s;
            } else {
                self.time_s = self.duration_s;
                self.playing = false;
            }
        } else if self.time_s < 0.0 {
            self.time_s = if self.looping {
                self.duration_s + self.time_s % self.duration_s.max(1e-9)
            } else {
                0.0
            };
        }
    }

    pub fn toggle(&mut self) {
        if !self.playing && self.time_s >= self.duration_s && !self.looping {
            self.time_s = 0.0;
        }
        self.playing = !self.playing;
    }

    /// Moves `frames` frames (negative: back) and pauses.
    pub fn step(&mut self, frames: i64) {
        self.playing = false;
        self.time_s = (self.time_s + frames as f64 / self.fps).clamp(0.0, self.duration_s);
        // Land exactly on a frame.
        self.time_s = (self.time_s * self.fps).round() / self.fps;
        self.time_s = self.time_s.min(self.duration_s);
    }

    /// Jumps to `time_s` (scrubbing).
    pub fn seek(&mut self, time_s: f64) {
        if time_s.is_finite() {
            self.time_s = time_s.clamp(0.0, self.duration_s);
        }
    }

    /// The frame a figure of `frames` frames at `fps` shows now.
    pub fn frame_of(&self, frames: usize, fps: f64) -> usize {
        if frames == 0 {
            return 0;
        }
        let last = frames - 1;
        let f = match self.sync {
            Sync::Absolute => self.time_s * fps,
            Sync::Normalized => self.fraction() * last as f64,
        };
        (f.round().max(0.0) as usize).min(last)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plays_loops_steps_and_syncs() {
        let mut p = Playback::new(2.0, 100.0);
        p.update(0.5);
        assert_eq!(p.time_s(), 0.0, "paused clocks stand still");
        p.toggle();
        p.update(0.5);
        assert!((p.time_s() - 0.5).abs() < 1e-12);
        p.speed = 2.0;
        p.update(1.0);
        assert!((p.time_s() - 0.5).abs() < 1e-12, "looped: {}", p.time_s());
        p.looping = false;
        p.update(10.0);
        assert_eq!((p.time_s(), p.playing), (2.0, false));
        p.toggle();
        assert_eq!(p.time_s(), 0.0, "play at the end starts over");
        p.step(3);
        assert!(!p.playing && (p.time_s() - 0.03).abs() < 1e-12);
        p.step(-10);
        assert_eq!(p.time_s(), 0.0);
        p.seek(1.0);
        // A 1 s figure at 50 Hz: absolute time holds its last frame; normalised shows its middle.
        p.seek(1.5);
        assert_eq!(p.frame_of(51, 50.0), 50);
        p.sync = Sync::Normalized;
        assert_eq!(p.frame_of(51, 50.0), 38);
        p.seek(f64::NAN);
        assert_eq!(p.time_s(), 1.5);
    }
}
