//! Frame-time measurement for scripted runs: `HSTMM_MEASURE_FRAMES=N` plays the scene and
//! reports N frames; `HSTMM_MEASURE_DRAG=N` opens the large morph (7 prototypes, 20 primitives,
//! 41 points) and moves a weight slider every frame through the editor's command path, as a
//! drag does. Both report on stderr the wall time between frames (what the user sees, with
//! rendering), the time the app's own update took (edit, morph, UI) and the CPU time of the
//! rasteriser's threads, then close the window. With `HSTMM_MEASURE_OPEN=FILE` the file starts
//! loading in the background halfway through, and the frames before the load and while it runs
//! are reported apart (the window must keep drawing while a large file loads). With
//! `HSTMM_MEASURE_COMPARE=1` the figures are drawn as thin lines (the old drawing) and as shaded
//! capsules in turns of 20 frames, reported apart: the new drawing's cost as a ratio in one run.

use std::time::Instant;

/// Frames skipped before measuring (start-up, first allocations).
const WARM_UP: usize = 30;

/// Where a frame stands in a measurement of two halves: before a background load
/// (`HSTMM_MEASURE_OPEN`) or with the old drawing (`HSTMM_MEASURE_COMPARE`), then while the
/// load runs or with the new drawing; after the load (not reported).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadPhase {
    Before,
    Loading,
    After,
}

/// A measurement in progress.
#[derive(Debug, Clone)]
pub struct Measure {
    pub frames: usize,
    /// Move a weight every frame.
    pub drag: bool,
    /// Old drawing in the first half, new in the second.
    pub compare: bool,
    wall_s: Vec<f64>,
    update_s: Vec<f64>,
    /// Each frame's phase of a background load: before it, while it runs, after it.
    loading: Vec<LoadPhase>,
    started: Option<Instant>,
    /// CPU seconds of this process's threads when measuring began (after the warm-up).
    cpu_at_start: Option<ThreadCpu>,
}

/// CPU time used so far by this process, split into the software rasteriser's threads (Mesa's
/// `llvmpipe-N`, which lavapipe draws with) and all the rest (including threads that have
/// exited, such as the synthesis's workers). Linux only; zero elsewhere.
#[derive(Debug, Clone, Copy, Default)]
struct ThreadCpu {
    rasteriser_s: f64,
    other_s: f64,
}

impl ThreadCpu {
    fn now() -> Self {
        let Some((_, process_s)) = cpu_of_stat("/proc/self/stat") else {
            return Self::default();
        };
        let mut rasteriser_s = 0.0;
        if let Ok(tasks) = std::fs::read_dir("/proc/self/task") {
            for task in tasks.flatten() {
                if let Some((comm, s)) = cpu_of_stat(task.path().join("stat")) {
                    if comm.starts_with("llvmpipe") {
                        rasteriser_s += s;
                    }
                }
            }
        }
        Self {
            rasteriser_s,
            other_s: (process_s - rasteriser_s).max(0.0),
        }
    }
}

/// The command name and the user + system CPU seconds in a `/proc` `stat` file (a process's
/// counts those of its exited threads too).
fn cpu_of_stat(path: impl AsRef<std::path::Path>) -> Option<(String, f64)> {
    // USER_HZ is 100 on every Linux architecture we build for.
    const TICKS_PER_S: f64 = 100.0;
    let stat = std::fs::read_to_string(path).ok()?;
    // "pid (comm) state ..." where comm may hold spaces: split after the last ')'.
    let (open, close) = (stat.find('(')?, stat.rfind(')')?);
    let comm = stat.get(open + 1..close)?.to_string();
    let fields: Vec<&str> = stat.get(close + 1..)?.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of stat, 12 and 13 after "state".
    let ticks = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok());
    Some((comm, (ticks(11)? + ticks(12)?) / TICKS_PER_S))
}

impl Measure {
    /// As the switches ask for ([`super::switches::Switches::measure`]).
    pub fn from_switches(switches: &super::switches::Switches) -> Option<Self> {
        let (frames, drag) = switches.measure?;
        Some(Self {
            frames: frames.max(1),
            drag,
            compare: switches.measure_compare,
            wall_s: Vec::new(),
            update_s: Vec::new(),
            loading: Vec::new(),
            started: None,
            cpu_at_start: None,
        })
    }

    /// Whether half the measured frames are in (a file to load starts then).
    pub fn halfway(&self) -> bool {
        self.wall_s.len() >= WARM_UP + self.frames / 2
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
    pub fn end(&mut self, wall_dt_s: f64, loading: LoadPhase) -> Option<String> {
        self.loading.push(loading);
        let update = self
            .started
            .take()
            .map_or(0.0, |t| t.elapsed().as_secs_f64());
        self.wall_s.push(wall_dt_s);
        self.update_s.push(update);
        if self.wall_s.len() == WARM_UP {
            self.cpu_at_start = Some(ThreadCpu::now());
        }
        if self.wall_s.len() != self.frames + WARM_UP {
            return None;
        }
        let start = self.cpu_at_start.unwrap_or_default();
        let end = ThreadCpu::now();
        let per_frame_ms = |a: f64, b: f64| 1000.0 * (b - a) / self.frames as f64;
        let rasteriser = per_frame_ms(start.rasteriser_s, end.rasteriser_s);
        let other = per_frame_ms(start.other_s, end.other_s);
        let stats = |v: &[f64]| {
            let mut t = v[WARM_UP..].to_vec();
            t.sort_by(f64::total_cmp);
            let mean = t.iter().sum::<f64>() / t.len().max(1) as f64;
            (1000.0 * mean, 1000.0 * t[t.len() * 95 / 100])
        };
        let (wall, wall95) = stats(&self.wall_s);
        let (update, update95) = stats(&self.update_s);
        let mut split = String::new();
        if self.loading.contains(&LoadPhase::Loading) {
            let of = |want: LoadPhase| -> Vec<f64> {
                self.wall_s[WARM_UP..]
                    .iter()
                    .zip(&self.loading[WARM_UP..])
                    .filter(|(_, l)| **l == want)
                    .map(|(w, _)| *w)
                    .collect()
            };
            let part = |v: &[f64]| {
                let mut t = v.to_vec();
                t.sort_by(f64::total_cmp);
                let mean = t.iter().sum::<f64>() / t.len().max(1) as f64;
                (
                    1000.0 * mean,
                    1000.0 * t.get(t.len() * 95 / 100).copied().unwrap_or(0.0),
                    t.len(),
                )
            };
            let (idle, idle95, n_idle) = part(&of(LoadPhase::Before));
            let (busy, busy95, n_busy) = part(&of(LoadPhase::Loading));
            let (first, second) = if self.compare {
                ("with thin lines", "with shaded capsules")
            } else {
                ("before loading", "while a file loads")
            };
            split = format!(
                "; {first} {idle:.2} ms (95th {idle95:.2} ms, {n_idle} frames), {second} \
                 {busy:.2} ms (95th {busy95:.2} ms, {n_busy} frames): ratio {:.2}",
                busy / idle.max(1e-9)
            );
        }
        Some(format!(
            "{} over {} frames: frame time mean {wall:.2} ms ({:.1} fps), 95th percentile \
             {wall95:.2} ms; the app's update (edit, morph, UI) mean {update:.2} ms, 95th \
             percentile {update95:.2} ms; CPU per frame: {rasteriser:.1} ms in software-rasteriser \
             threads, {other:.1} ms in the others{split}",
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
