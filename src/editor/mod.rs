//! The editor's state, UI-free so that tests drive it without a window: playback
//! ([`playback`]), the project file ([`project`]) and every edit as one [`command::Command`]
//! applied through one path with undo and redo ([`command`]). The GUI (feature `gui`) draws
//! this state and turns input into commands.

pub mod command;
pub mod playback;
pub mod project;
