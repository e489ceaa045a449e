//! The editor's state, UI-free so that tests drive it without a window: playback
//! ([`playback`]), the project file ([`project`]) and crash recovery ([`recovery`]), every edit as one [`command::Command`]
//! applied through one path with undo and redo ([`command`]), weight presets ([`presets`]) and
//! automatic segmentation from a template ([`auto_segment`]), every occurrence in a long
//! recording ([`occurrences`]), the timeline's rules
//! ([`timeline`]) and walks laid out in their cycles ([`cycle_layout`]). The GUI (feature
//! `gui`) draws this state and turns input into commands.

pub mod auto_segment;
pub mod command;
pub mod cycle_layout;
pub mod occurrences;
pub mod playback;
pub mod presentation;
pub mod presets;
pub mod project;
pub mod recovery;
pub mod timeline;
