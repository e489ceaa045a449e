//! The environment switches of scripted runs, read once at start.
//!
//! - `HSTMM_MEASURE_FRAMES=N`: play and report the frame times of N frames on stderr, then quit;
//!   `HSTMM_MEASURE_DRAG=N`: the same while a weight slider is dragged on the large morph.
//! - `HSTMM_MEASURE_OPEN=FILE`: while measuring, open FILE in the background halfway through
//!   (the frame time while a large file loads).
//! - `HSTMM_MEASURE_COMPARE=1`: while measuring, draw the figures as thin lines and as shaded
//!   capsules in turns of 20 frames (the new drawing's cost in one run).
//! - `HSTMM_SCREENSHOT=PATH.png`: save the viewport once, two seconds in.
//! - `HSTMM_SCREENSHOT_WINDOW=1`: the screenshot takes the whole window.
//! - `HSTMM_START_AT_S=T`: the playback cursor starts at T seconds (for screenshots).
//! - `HSTMM_SOFT_PAINT=0`: leave all painting to egui on a software renderer (to compare).
//! - `HSTMM_VSYNC=0`: do not wait for the display (for measuring).
//! - `HSTMM_RECOVERY_DIR=DIR`: keep autosaves in DIR instead of the data folder's `recovery`.

use std::path::PathBuf;
use std::sync::OnceLock;

/// The switches, as the environment gave them at start.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Switches {
    /// Frames to measure, and whether a weight is dragged meanwhile.
    pub measure: Option<(usize, bool)>,
    pub measure_open: Option<PathBuf>,
    /// Measure the old drawing (thin lines) against the new (capsules) in one run.
    pub measure_compare: bool,
    pub screenshot: Option<PathBuf>,
    /// The screenshot takes the whole window, not only the viewport.
    pub screenshot_window: bool,
    /// Where the playback cursor is put at start (seconds; scripted screenshots).
    pub start_at_s: Option<f64>,
    pub soft_paint: bool,
    pub vsync: bool,
    /// Where autosaves are kept (instead of the platform's data folder).
    pub recovery_dir: Option<PathBuf>,
}

impl Switches {
    /// The switches of this run (read from the environment the first time).
    pub fn get() -> &'static Switches {
        static SWITCHES: OnceLock<Switches> = OnceLock::new();
        SWITCHES.get_or_init(|| Self::from_vars(|name| std::env::var_os(name)))
    }

    /// The switches `var` gives (the environment, or a test's table).
    pub fn from_vars(var: impl Fn(&str) -> Option<std::ffi::OsString>) -> Self {
        let number = |name: &str| -> Option<usize> { var(name)?.to_str()?.trim().parse().ok() };
        let measure = match (number("HSTMM_MEASURE_DRAG"), number("HSTMM_MEASURE_FRAMES")) {
            (Some(n), _) => Some((n.max(1), true)),
            (None, Some(n)) => Some((n.max(1), false)),
            (None, None) => None,
        };
        let off = |name: &str| var(name).is_some_and(|v| v == "0");
        Self {
            measure,
            measure_open: var("HSTMM_MEASURE_OPEN").map(PathBuf::from),
            measure_compare: var("HSTMM_MEASURE_COMPARE").is_some_and(|v| v == "1"),
            screenshot: var("HSTMM_SCREENSHOT").map(PathBuf::from),
            screenshot_window: var("HSTMM_SCREENSHOT_WINDOW").is_some_and(|v| v == "1"),
            start_at_s: var("HSTMM_START_AT_S")
                .and_then(|v| v.to_str()?.trim().parse().ok())
                .filter(|t: &f64| t.is_finite() && *t >= 0.0),
            soft_paint: !off("HSTMM_SOFT_PAINT"),
            vsync: !off("HSTMM_VSYNC"),
            recovery_dir: var("HSTMM_RECOVERY_DIR")
                .filter(|v| !v.is_empty())
                .map(PathBuf::from),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn switches_parse_from_a_table() {
        let table = |pairs: &'static [(&'static str, &'static str)]| {
            move |name: &str| {
                pairs
                    .iter()
                    .find(|(k, _)| *k == name)
                    .map(|(_, v)| std::ffi::OsString::from(v))
            }
        };
        let none = Switches::from_vars(table(&[]));
        assert_eq!(none.measure, None);
        assert!(none.soft_paint && none.vsync);
        let s = Switches::from_vars(table(&[
            ("HSTMM_MEASURE_FRAMES", "200"),
            ("HSTMM_SOFT_PAINT", "0"),
            ("HSTMM_VSYNC", "0"),
            ("HSTMM_SCREENSHOT", "/tmp/a.png"),
        ]));
        assert_eq!(s.measure, Some((200, false)));
        assert!(!s.soft_paint && !s.vsync);
        assert_eq!(s.screenshot, Some(PathBuf::from("/tmp/a.png")));
        let drag = Switches::from_vars(table(&[("HSTMM_MEASURE_DRAG", "50")]));
        assert_eq!(drag.measure, Some((50, true)));
    }
}
