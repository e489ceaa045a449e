//! Frame-time measurement for scripted runs: `HSTMM_MEASURE_FRAMES=N` plays the scene and
//! reports N frames; `HSTMM_MEASURE_DRAG=N` opens the large morph (7 prototypes, 20 primitives,
//! 41 points) and moves a weight slider every frame through the editor's command path, as a
//! drag does. Both report on stderr the wall time between frames (what the user sees, with
//! rendering) and the time the app's own update took (edit, morph, UI).

use std::time::Instant;

/// Frames skipped before measuring (start-up, first allocations).
const WARM_UP: usize = 30;

/// A measurement in progress.
#[derive(Debug, Clone)]
pub struct Measure {
    pub frames: usize,
    /// Move a weight every frame.
    pub drag: bool,
    wall_s: Vec<f64>,
    update_s: Vec<f64>,
    started: Option<Instant>,
}

impl Measure {
    /// From the environment, if asked for.
    pub fn from_env() -> Option<Self> {
        let parse = |name: &str| -> Option<usize> { std::env::var(name).ok()?.parse().ok() };
        let (frames, drag) = match (parse("HSTMM_MEASURE_DRAG"), parse("HSTMM_MEASURE_FRAMES")) {
            (Some(n), _) => (n, true),
            (None, Some(n)) => (n, false),
            (None, None) => return None,
        };
        Some(Self {
            frames: frames.max(1),
            drag,
            wall_s: Vec::new(),
            update_s: Vec::new(),
            started: None,
        })
    }

    /// Frame `index` (0-based) of the measurement so far.
    pub fn frame_index(&self) -> usize {
        self.wall_s.len()
    }

    /// Marks the start of the app's update.
    pub fn begin(&mut self) {
        self.started = Some(Instant::now());
    }

    /// Records one frame: `wall_dt_s` since the last one; the update time since [`Self::begin`].
    /// Returns the report once all frames are in.
    pub fn end(&mut self, wall_dt_s: f64) -> Option<String> {
        let update = self
            .started
            .take()
            .map_or(0.0, |t| t.elapsed().as_secs_f64());
        self.wall_s.push(wall_dt_s);
        self.update_s.push(update);
        if self.wall_s.len() != self.frames + WARM_UP {
            return None;
        }
        let stats = |v: &[f64]| {
            let mut t = v[WARM_UP..].to_vec();
            t.sort_by(f64::total_cmp);
            let mean = t.iter().sum::<f64>() / t.len().max(1) as f64;
            (1000.0 * mean, 1000.0 * t[t.len() * 95 / 100])
        };
        let (wall, wall95) = stats(&self.wall_s);
        let (update, update95) = stats(&self.update_s);
        Some(format!(
            "{} over {} frames: frame time mean {wall:.2} ms ({:.1} fps), 95th percentile \
             {wall95:.2} ms; the app's update (edit, morph, UI) mean {update:.2} ms, 95th \
             percentile {update95:.2} ms",
            if self.drag {
                "weight drag on the large morph"
            } else {
                "playback"
            },
            self.frames,
            1000.0 / wall.max(1e-9),
        ))
    }
}
