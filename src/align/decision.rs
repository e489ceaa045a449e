//! Whether prototypes are aligned at all: only bodies that travel are. A body has a root (the
//! hips or pelvis by name, or a pair of hip joints or pelvis markers) and a left/right pair to
//! face by; it travels when its root crosses at least its own height of floor. Arms, hands,
//! faces, pens and marker sets without a body are morphed where they were recorded: turning a
//! fingertip-and-elbow recording about the vertical to fit another one's "root path" (the
//! centroid of two points) only moves the morph away from both. `--align` and `--no-align`
//! override the choice, and the result says which was done and why ([`AlignReason`]).

use serde::{Deserialize, Deserializer, Serialize};

use super::{figure_height, heading, resampled, root_path};
use crate::motion::Motion;

/// A root travels when the extent of its path on the floor is at least this many figure
/// heights.
pub const MIN_TRAVEL_HEIGHTS: f64 = 1.0;
/// Samples of a root path its extent is measured over (by normalised time).
const EXTENT_SAMPLES: usize = 64;

/// What the user asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AlignMode {
    /// Bodies that travel are aligned, everything else is not ([`decide`]).
    #[default]
    Auto,
    /// Aligned whatever the data (`--align`).
    On,
    /// Morphed where recorded (`--no-align`).
    Off,
}

impl AlignMode {
    /// Every mode, in the order the editor lists them.
    pub const ALL: [AlignMode; 3] = [AlignMode::Auto, AlignMode::On, AlignMode::Off];

    /// The mode's name as the CLI and the project file spell it.
    pub fn name(self) -> &'static str {
        match self {
            AlignMode::Auto => "auto",
            AlignMode::On => "on",
            AlignMode::Off => "off",
        }
    }
}

/// Projects written before the three modes stored a flag: `true` (align bodies) reads as
/// `auto`, `false` as `off`.
impl<'de> Deserialize<'de> for AlignMode {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Stored {
            Flag(bool),
            Name(String),
        }
        match Stored::deserialize(deserializer)? {
            Stored::Flag(true) => Ok(AlignMode::Auto),
            Stored::Flag(false) => Ok(AlignMode::Off),
            Stored::Name(name) => AlignMode::ALL
                .into_iter()
                .find(|m| m.name() == name)
                .ok_or_else(|| {
                    serde::de::Error::custom(format!(
                        "alignment \"{name}\" is not one of auto, on, off"
                    ))
                }),
        }
    }
}

/// Why the prototypes were aligned or not.
#[derive(Debug, Clone, PartialEq)]
pub enum AlignReason {
    /// `--align` (the editor's "always").
    Asked,
    /// `--no-align` (the editor's "never").
    AskedNot,
    /// Fewer than two prototypes: nothing to align to.
    OnePrototype,
    /// Pen data is placed where it was written.
    Writing,
    /// Prototype `prototype` has no hips or pelvis by name and no pair of hip joints or pelvis
    /// markers.
    NoRoot { prototype: usize },
    /// Prototype `prototype` has no left/right pair (hips or shoulders) to face by.
    NoSidePair { prototype: usize },
    /// No prototype's root crosses its own height of floor: the one that travels furthest
    /// covers `extent_m` against its height `height_m`.
    StaysInPlace {
        prototype: usize,
        extent_m: f64,
        height_m: f64,
    },
    /// Bodies that travel: prototype `prototype` covers `extent_m` against its height.
    Travels {
        prototype: usize,
        extent_m: f64,
        height_m: f64,
    },
}

impl AlignReason {
    /// One sentence for the CLI's JSON and the editor.
    pub fn describe(&self, names: &[String]) -> String {
        let name = |p: usize| {
            names
                .get(p)
                .cloned()
                .unwrap_or_else(|| format!("prototype {}", p + 1))
        };
        match self {
            AlignReason::Asked => "aligned because it was asked for".into(),
            AlignReason::AskedNot => "morphed where recorded because it was asked for".into(),
            AlignReason::OnePrototype => "one prototype: nothing to align to".into(),
            AlignReason::Writing => "pen data is morphed where it was written".into(),
            AlignReason::NoRoot { prototype } => format!(
                "morphed where recorded: {} has no hips or pelvis (not a body)",
                name(*prototype)
            ),
            AlignReason::NoSidePair { prototype } => format!(
                "morphed where recorded: {} has no left/right hips or shoulders to face by",
                name(*prototype)
            ),
            AlignReason::StaysInPlace {
                prototype,
                extent_m,
                height_m,
            } => format!(
                "morphed where recorded: bodies that stay in place (the furthest, {}, covers \
                 {extent_m:.2} m, less than its height {height_m:.2} m)",
                name(*prototype)
            ),
            AlignReason::Travels {
                prototype,
                extent_m,
                height_m,
            } => format!(
                "aligned: bodies that travel ({} covers {extent_m:.2} m, its height {height_m:.2} m)",
                name(*prototype)
            ),
        }
    }
}

/// Whether to align, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct AlignDecision {
    pub align: bool,
    pub reason: AlignReason,
}

/// The extent of `m`'s root path on the floor: the largest distance between two of its
/// positions (sampled at 64 normalised times), metres.
pub fn root_extent_m(m: &Motion) -> f64 {
    let path = resampled(&root_path(m), EXTENT_SAMPLES);
    let mut extent: f64 = 0.0;
    for (i, a) in path.iter().enumerate() {
        for b in &path[i + 1..] {
            extent = extent.max((b[0] - a[0]).hypot(b[1] - a[1]));
        }
    }
    extent
}

/// Aligns bodies that travel (see the module's doc) unless `mode` says otherwise.
pub fn decide(prototypes: &[Motion], mode: AlignMode) -> AlignDecision {
    let no = |reason| AlignDecision {
        align: false,
        reason,
    };
    if prototypes.len() < 2 {
        return no(AlignReason::OnePrototype);
    }
    match mode {
        AlignMode::Off => return no(AlignReason::AskedNot),
        AlignMode::On => {
            return AlignDecision {
                align: true,
                reason: AlignReason::Asked,
            }
        }
        AlignMode::Auto => {}
    }
    if prototypes.iter().all(|m| m.pen_down().is_some()) {
        return no(AlignReason::Writing);
    }
    for (p, m) in prototypes.iter().enumerate() {
        if super::pelvis(m).is_none() && heading::hip_pair(m).is_none() {
            return no(AlignReason::NoRoot { prototype: p });
        }
        if !heading::has_heading(m) {
            return no(AlignReason::NoSidePair { prototype: p });
        }
    }
    let (prototype, extent_m, height_m) = prototypes
        .iter()
        .enumerate()
        .map(|(p, m)| (p, root_extent_m(m), figure_height(m)))
        .max_by(|a, b| (a.1 / a.2).total_cmp(&(b.1 / b.2)))
        .unwrap_or((0, 0.0, 1.0));
    if extent_m >= MIN_TRAVEL_HEIGHTS * height_m {
        AlignDecision {
            align: true,
            reason: AlignReason::Travels {
                prototype,
                extent_m,
                height_m,
            },
        }
    } else {
        no(AlignReason::StaysInPlace {
            prototype,
            extent_m,
            height_m,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `names` with positions `at(frame, point)`, 30 fps, Y up.
    fn motion(names: &[&str], frames: usize, at: impl Fn(usize, usize) -> [f64; 3]) -> Motion {
        let mut pos = Vec::new();
        for f in 0..frames {
            for p in 0..names.len() {
                pos.extend(at(f, p));
            }
        }
        let names = names.iter().map(|n| n.to_string()).collect();
        Motion::new("m", 30.0, names, pos, None).unwrap()
    }

    /// Hips and two shoulders 0.4 m apart (height 0.5 m), the hips moving `step_m` a frame
    /// along x.
    fn body(step_m: f64) -> Motion {
        motion(&["Hips", "LeftShoulder", "RightShoulder"], 90, |f, p| {
            let x = step_m * f as f64;
            match p {
                0 => [x, 0.95, 0.0],
                1 => [x, 1.45, -0.2],
                _ => [x, 1.45, 0.2],
            }
        })
    }

    /// A fingertip and an elbow sweeping 1.5 m, with no body around them.
    fn arm(phase: f64) -> Motion {
        motion(&["fingertip", "elbow"], 90, |f, p| {
            let t = f as f64 / 89.0 * std::f64::consts::PI + phase;
            match p {
                0 => [1.5 * t.cos(), 1.2 + 0.2 * t.sin(), 0.4],
                _ => [0.3 * t.cos(), 1.1, 0.1],
            }
        })
    }

    #[test]
    fn only_bodies_that_travel_are_aligned() {
        let travelling = decide(&[body(0.02), body(0.03)], AlignMode::Auto);
        assert!(travelling.align, "{travelling:?}");
        assert!(matches!(
            travelling.reason,
            AlignReason::Travels { prototype: 1, .. }
        ));
        // 0.89 m of travel for a 0.5 m figure is travelling; 0.27 m is not.
        assert!(decide(&[body(0.01), body(0.0)], AlignMode::Auto).align);
        let in_place = decide(&[body(0.003), body(0.0)], AlignMode::Auto);
        assert!(!in_place.align);
        let AlignReason::StaysInPlace {
            extent_m, height_m, ..
        } = in_place.reason
        else {
            panic!("{in_place:?}");
        };
        assert!((extent_m - 0.267).abs() < 1e-3 && (height_m - 0.5).abs() < 1e-9);
        let arms = decide(&[arm(0.0), arm(0.3)], AlignMode::Auto);
        assert_eq!(arms.reason, AlignReason::NoRoot { prototype: 0 });
        assert!(!arms.align);
        // The user's word wins; one prototype has nothing to align to.
        assert!(decide(&[arm(0.0), arm(0.3)], AlignMode::On).align);
        assert!(!decide(&[body(0.02), body(0.03)], AlignMode::Off).align);
        assert_eq!(
            decide(&[body(0.02)], AlignMode::On).reason,
            AlignReason::OnePrototype
        );
    }

    #[test]
    fn hips_without_a_side_pair_are_not_a_body_to_face_by() {
        let hips_only = || {
            motion(&["Hips", "Head"], 60, |f, p| {
                [0.05 * f as f64, 1.0 + p as f64 * 0.7, 0.0]
            })
        };
        let d = decide(&[hips_only(), hips_only()], AlignMode::Auto);
        assert_eq!(d.reason, AlignReason::NoSidePair { prototype: 0 });
        // Pelvis markers make a root without a point called one.
        let markers = || {
            motion(&["LASI", "RASI", "LFHD"], 60, |f, p| {
                let x = 0.05 * f as f64;
                [[x, 1.0, -0.12], [x, 1.0, 0.12], [x, 1.7, -0.08]][p]
            })
        };
        assert!(decide(&[markers(), markers()], AlignMode::Auto).align);
    }

    #[test]
    fn arm_recordings_are_morphed_exactly_where_they_were() {
        let prepared = super::super::prepare(vec![arm(0.0), arm(0.5)], AlignMode::Auto);
        assert_eq!(prepared.alignment, super::super::Alignment::None);
        assert_eq!(prepared.motions[1].positions_m(), arm(0.5).positions_m());
    }

    #[test]
    fn projects_that_stored_a_flag_read_as_auto_or_off() {
        let read = |s: &str| serde_json::from_str::<AlignMode>(s);
        assert_eq!(read("true").unwrap(), AlignMode::Auto);
        assert_eq!(read("false").unwrap(), AlignMode::Off);
        assert_eq!(read("\"on\"").unwrap(), AlignMode::On);
        let wrong = read("\"sideways\"").unwrap_err().to_string();
        assert!(
            wrong.contains("sideways") && wrong.contains("auto, on, off"),
            "{wrong}"
        );
        assert_eq!(serde_json::to_string(&AlignMode::Off).unwrap(), "\"off\"");
    }

    #[test]
    fn reasons_name_the_prototype_and_the_figures() {
        let names = ["a.trc".to_string(), "b.trc".to_string()];
        let text = AlignReason::NoRoot { prototype: 1 }.describe(&names);
        assert!(
            text.contains("b.trc") && text.contains("where recorded"),
            "{text}"
        );
        let text = AlignReason::Travels {
            prototype: 0,
            extent_m: 4.2,
            height_m: 1.7,
        }
        .describe(&names);
        assert!(text.contains("a.trc") && text.contains("4.20 m") && text.contains("1.70 m"));
    }
}
