//! Ways a motion can be built or transformed wrongly.

/// An invalid motion, or an operation that does not fit the motion.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotionError {
    #[error("sample rate {fps} is not a positive finite number")]
    BadRate { fps: f64 },
    #[error("a motion needs at least one point")]
    NoPoints,
    #[error("{values} position values do not split into frames of {point_count} points x 3")]
    ShapeMismatch { values: usize, point_count: usize },
    #[error("the gap mask has {mask} entries for {samples} samples")]
    MaskMismatch { mask: usize, samples: usize },
    #[error("frame {frame_idx}, point {point}: position is not finite")]
    NonFinite { frame_idx: usize, point: String },
    #[error("{what} has {found} frames, the motion {expected}")]
    FrameCountMismatch {
        what: &'static str,
        expected: usize,
        found: usize,
    },
    #[error("frame range {start}..{end} is not inside 0..{frame_count}")]
    BadRange {
        start: usize,
        end: usize,
        frame_count: usize,
    },
    #[error("no point named {name:?} (points: {available})")]
    UnknownPoint { name: String, available: String },
    #[error("cannot resample to {frames} frames (need at least 1, at most {limit})")]
    BadFrameCount { frames: usize, limit: usize },
    #[error("BVH: {what}")]
    Skeleton { what: String },
}
