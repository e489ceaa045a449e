//! The built-in demos, generated in code (nothing is downloaded or copied): (a) walking, waving,
//! turning and walking back in three emotional styles (section 3), (b) a short kata at three
//! skill levels (section 4), (c) the word "ICAR" written by two hands with the writer's arm
//! markers (section 5). Each comes with the true frame ranges of its movement primitives.

pub mod body;
pub mod handwriting;
pub mod kata;
pub mod large;
pub mod sequence;
pub mod walking;

pub use sequence::Built;
