//! The built-in demos, generated in code (nothing is downloaded or copied): (a) walking, waving,
//! turning and walking back in three emotional styles (section 3), (b) the kata Heian Shodan
//! (20 techniques) by seven karatekas of the belt levels white to black (section 4), (c) the word "ICAR" written by two hands with the writer's arm
//! markers (section 5). Each comes with the true frame ranges of its movement primitives.

pub mod body;
pub mod handwriting;
pub mod kata;
pub mod large;
pub mod sequence;
pub mod walking;

pub use sequence::Built;

use crate::motion::MotionError;

/// The built-in demos: the one catalogue the editor, the CLI (`demo:NAME`, `hstmm demo`) and
/// projects (`demo:<prototype>` entries) use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Demo {
    Walking,
    Kata,
    Handwriting,
    /// The 7 × 20 × 41-point workload of the speed targets.
    Large,
}

impl Demo {
    /// Every demo, in menu order.
    pub const ALL: [Demo; 4] = [Self::Walking, Self::Kata, Self::Handwriting, Self::Large];

    /// `walking`, `kata`, `handwriting` or `large` (also as `demo:NAME`).
    pub fn from_name(name: &str) -> Option<Self> {
        let name = name.trim_start_matches("demo:");
        if name == "icar" {
            return Some(Self::Handwriting);
        }
        Self::ALL.into_iter().find(|d| d.name() == name)
    }

    /// Its name on the command line (`demo:NAME`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Walking => "walking",
            Self::Kata => "kata",
            Self::Handwriting => "handwriting",
            Self::Large => "large",
        }
    }

    /// Its title in the editor's menu.
    pub fn title(self) -> &'static str {
        match self {
            Self::Walking => "Walking styles",
            Self::Kata => "Kata: Heian Shodan by 7 belt levels",
            Self::Handwriting => "Handwriting ICAR",
            Self::Large => "Large morph (7 × 20 × 41 points)",
        }
    }

    /// Whether `hstmm demo --out` writes it (the large workload is for measuring only).
    pub fn is_written(self) -> bool {
        self != Self::Large
    }

    /// Its prototypes, generated, with their true primitives.
    pub fn prototypes(self) -> Result<Vec<Built>, MotionError> {
        match self {
            Self::Walking => [walking::SAD, walking::NEUTRAL, walking::HAPPY]
                .iter()
                .map(|s| walking::walking_sequence(*s))
                .collect(),
            Self::Kata => kata::BELTS
                .iter()
                .map(|b| kata::heian_shodan(f64::from(b.level)))
                .collect(),
            Self::Handwriting => [handwriting::WRITER_A, handwriting::WRITER_B]
                .iter()
                .map(|w| handwriting::icar(*w))
                .collect(),
            Self::Large => large::large_morph(),
        }
    }
}

/// Why a `demo:<prototype>` entry could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DemoError {
    #[error("no built-in demo prototype named {name:?}")]
    Unknown { name: String },
    #[error("demo prototype {name:?}: {source}")]
    Motion { name: String, source: MotionError },
}

/// The demo prototype a project names `demo:<name>` (`demo:walk_sad`, ...).
pub fn prototype(path: &str) -> Result<Built, DemoError> {
    let name = path.trim_start_matches("demo:");
    for demo in Demo::ALL {
        let built = demo.prototypes().map_err(|source| DemoError::Motion {
            name: name.to_string(),
            source,
        })?;
        if let Some(b) = built.into_iter().find(|b| b.motion.name == name) {
            return Ok(b);
        }
    }
    Err(DemoError::Unknown {
        name: name.to_string(),
    })
}
