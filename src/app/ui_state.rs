//! The UI state that persists between runs (eframe storage): recent files, theme, which panels
//! are shown.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::PlotTab;
use crate::segmentation::learn::LearnParams;

/// UI state that persists between runs (eframe storage).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct UiState {
    pub recent_files: Vec<PathBuf>,
    pub dark: bool,
    pub last_project: Option<PathBuf>,
    pub show_panel: bool,
    /// The plot panel under the viewport (off by default: on a software renderer it costs
    /// more than the 3-D view).
    #[serde(default)]
    pub show_plot: bool,
    #[serde(default = "default_plot_tab")]
    pub plot_tab: PlotTab,
    /// The timeline of primitives.
    #[serde(default = "yes")]
    pub show_timeline: bool,
    /// The PA-10 panel (for writing).
    #[serde(default = "yes")]
    pub show_robot: bool,
    /// Shaded capsules, or the old thin lines.
    #[serde(default)]
    pub figure_style: super::scene::FigureStyle,
    /// A short trail of the result's path.
    #[serde(default)]
    pub trail: bool,
    /// The camera follows the figures as they move.
    #[serde(default = "yes")]
    pub follow: bool,
    /// The segmentation panel's choices that are the researcher's way of working, not one
    /// session's.
    #[serde(default)]
    pub segmentation: SegmentationChoices,
}

/// How automatic segmentation judges and learns: below which confidence a proposed boundary
/// is doubtful, and whether (and how) the prototypes learn from each other's surely found
/// primitives ([`crate::segmentation::learn`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SegmentationChoices {
    pub doubtful_below: f64,
    pub learn: bool,
    pub learn_params: LearnParams,
}

impl Default for SegmentationChoices {
    fn default() -> Self {
        Self {
            doubtful_below: crate::editor::auto_segment::DOUBTFUL_CONFIDENCE,
            learn: false,
            learn_params: LearnParams::default(),
        }
    }
}

impl SegmentationChoices {
    /// These choices with any out of range (a storage file edited by hand, or written by a
    /// version with other ranges) put back to their defaults.
    pub fn validated(self) -> Self {
        let defaults = Self::default();
        Self {
            doubtful_below: if (0.0..=1.0).contains(&self.doubtful_below) {
                self.doubtful_below
            } else {
                defaults.doubtful_below
            },
            learn: self.learn,
            learn_params: if self.learn_params.validate().is_ok() {
                self.learn_params
            } else {
                defaults.learn_params
            },
        }
    }
}

fn yes() -> bool {
    true
}

fn default_plot_tab() -> PlotTab {
    PlotTab::Trajectory
}

impl Default for UiState {
    fn default() -> Self {
        Self {
            recent_files: Vec::new(),
            dark: true,
            last_project: None,
            show_panel: true,
            show_plot: false,
            plot_tab: PlotTab::Trajectory,
            show_timeline: true,
            show_robot: true,
            figure_style: super::scene::FigureStyle::Shaded,
            trail: false,
            follow: true,
            segmentation: SegmentationChoices::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        /// Whatever a storage file holds, the choices the editor starts with are in range, the
        /// ones that were in range are kept, and validating again changes nothing.
        #[test]
        fn stored_segmentation_choices_start_in_range(
            doubtful_below in proptest::num::f64::ANY,
            min_confidence in proptest::num::f64::ANY,
            sets in 0usize..40,
            learn: bool,
        ) {
            let stored = SegmentationChoices {
                doubtful_below,
                learn,
                learn_params: LearnParams { min_confidence, sets },
            };
            let v = stored.validated();
            proptest::prop_assert!((0.0..=1.0).contains(&v.doubtful_below));
            proptest::prop_assert!(v.learn_params.validate().is_ok());
            proptest::prop_assert_eq!(v.learn, learn);
            if (0.0..=1.0).contains(&doubtful_below) {
                proptest::prop_assert_eq!(v.doubtful_below, doubtful_below);
            }
            if stored.learn_params.validate().is_ok() {
                proptest::prop_assert_eq!(v.learn_params, stored.learn_params);
            }
            proptest::prop_assert_eq!(v.validated(), v);
        }
    }

    /// Storage written before the choices existed reads with the defaults.
    #[test]
    fn older_storage_reads_with_default_choices() {
        let mut value = serde_json::to_value(UiState::default()).unwrap();
        value.as_object_mut().unwrap().remove("segmentation");
        let read: UiState = serde_json::from_value(value).unwrap();
        assert_eq!(read.segmentation, SegmentationChoices::default());
    }
}
