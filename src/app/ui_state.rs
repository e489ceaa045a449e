//! The UI state that persists between runs (eframe storage): recent files, theme, which panels
//! are shown.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::PlotTab;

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
        }
    }
}
