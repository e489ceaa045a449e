//! Projects: the prototypes (file paths relative to the project), their cuts, the segmentation
//! settings, the weights, λ and the view, as versioned JSON. Saving writes a temporary file and
//! renames it; unsaved changes are autosaved into the recovery folder ([`super::recovery`]).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::playback::Sync;
use crate::segmentation::SegmentationParams;

/// The project format's version; files of newer versions are refused, not misread. Version 2:
/// λ is the normalised λ of eq. 6 (a pure number); version 1 kept it in metres squared, which
/// cannot be converted without the data, so a version-1 project opens with the default λ.
/// Version 3: the alignment's settings (`segmentation.refine`) can be edited in the editor;
/// before, a project only kept the defaults of the day it was saved (a warp penalty of 0.1, a
/// coarse pass at 5 Hz, no saturation), so a project of version 1 or 2 opens with today's.
pub const PROJECT_VERSION: u32 = 3;
/// Project files larger than this are not read.
const MAX_PROJECT_BYTES: u64 = 64 << 20;

/// One prototype of a project.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PrototypeEntry {
    /// The file, relative to the project's folder (or absolute), or `demo:<name>` for a
    /// built-in demo.
    pub path: String,
    /// Its primitives as inclusive frame ranges.
    pub cuts: Vec<(usize, usize)>,
    /// Frames of the file when the project was saved (0: unknown), to check cuts against.
    #[serde(default)]
    pub frames: usize,
    /// The length unit the file was read in when the user chose one (BVH files do not name
    /// theirs); `None`: guessed from the figure's size.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<crate::formats::LengthUnit>,
    /// The column layout of a CSV file that does not follow the documented one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub columns: Option<crate::formats::csv_columns::ColumnMapping>,
}

impl PrototypeEntry {
    /// How its file is read: in its units and through its column mapping.
    pub fn read_options(&self) -> crate::formats::ReadOptions {
        crate::formats::ReadOptions {
            bvh_units: self.units,
            csv_columns: self.columns.clone(),
            ..crate::formats::ReadOptions::default()
        }
    }
}

/// How the viewport looks at the figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct View {
    pub yaw: f64,
    pub pitch: f64,
    pub distance_m: f64,
    pub target: [f64; 3],
    pub sync: Sync,
    pub side_by_side: bool,
    /// Figures that travel walk on the spot (their root's travel over a second taken out), so
    /// that every prototype and the result stay in view side by side.
    #[serde(default)]
    pub in_place: bool,
}

impl Default for View {
    fn default() -> Self {
        Self {
            yaw: 0.6,
            pitch: 0.35,
            distance_m: 6.0,
            target: [0.0, 0.9, 0.0],
            sync: Sync::Normalized,
            side_by_side: true,
            in_place: false,
        }
    }
}

/// A project.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Project {
    pub version: u32,
    pub prototypes: Vec<PrototypeEntry>,
    pub primitive_names: Vec<String>,
    /// Points whose trajectories are κ for segmentation (`A-B`: A relative to B).
    pub characteristic_points: Vec<String>,
    pub segmentation: SegmentationParams,
    /// Per primitive, one weight per prototype.
    pub weights: Vec<Vec<f64>>,
    /// The primitives of the result, in order (repeats allowed).
    pub order: Vec<usize>,
    /// λ of eq. 6, normalised by the prototypes' spatial variance.
    pub lambda: f64,
    /// α of eq. 18.
    pub alpha: f64,
    /// Whether prototypes are aligned before the morph (`crate::align::decide`: by default
    /// bodies that travel are); projects that stored a flag read `true` as auto.
    #[serde(default)]
    pub align: crate::align::AlignMode,
    /// Feet of bodies are planted during their contacts (`crate::contacts`).
    #[serde(default = "yes")]
    pub contacts: bool,
    /// A marker figure's rigid edges are kept rigid (`crate::rigid_edges`).
    #[serde(default)]
    pub rigid_edges: bool,
    /// Cyclic prototypes (walks, runs) opened as whole takes are cut into cycles
    /// (`crate::cycles`); the result has the weighted mean number of cycles or the one chosen.
    #[serde(default)]
    pub cycles: crate::cycles::CycleChoice,
    pub view: View,
}

/// Why a project's parts do not fit together.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InvalidProject {
    #[error("prototype {prototype} ({path}) has {cuts} cuts for {primitives} primitives")]
    CutCount {
        prototype: usize,
        path: String,
        cuts: usize,
        primitives: usize,
    },
    #[error("prototype {prototype} ({path}), primitive {primitive}: cut {}..{} is not inside its {frames} frames", cut.0, cut.1)]
    CutOutside {
        prototype: usize,
        path: String,
        primitive: usize,
        cut: (usize, usize),
        frames: usize,
    },
    #[error("{rows} weight rows for {primitives} primitives")]
    WeightRows { rows: usize, primitives: usize },
    #[error("primitive {primitive}: {weights} weights for {prototypes} prototypes")]
    WeightCount {
        primitive: usize,
        weights: usize,
        prototypes: usize,
    },
    #[error("primitive {primitive}: weight {weight} is not finite")]
    NonFiniteWeight { primitive: usize, weight: f64 },
    #[error("order lists primitive {primitive}, but there are {primitives}")]
    OrderOutOfRange { primitive: usize, primitives: usize },
    #[error("segmentation settings out of range: {0:?}")]
    Segmentation(Box<SegmentationParams>),
    #[error("λ = {lambda} and α = {alpha} must be finite (λ ≥ 0, α > 0)")]
    LambdaAlpha { lambda: f64, alpha: f64 },
}

fn yes() -> bool {
    true
}

/// Ways a project can fail to load or save.
#[derive(Debug, thiserror::Error)]
pub enum ProjectError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: line {line}, column {column}: {message}", path.display())]
    Parse {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{}: project version {version} is newer than this hstmm reads ({supported})", path.display())]
    TooNew {
        path: PathBuf,
        version: u32,
        supported: u32,
    },
    #[error("{}: {reason}", path.display())]
    Invalid {
        path: PathBuf,
        reason: InvalidProject,
    },
    #[error("{}: {message}", path.display())]
    Serialize { path: PathBuf, message: String },
    #[error("{}: {size_bytes} bytes is larger than a project can be", path.display())]
    TooLarge { path: PathBuf, size_bytes: u64 },
}

impl Project {
    /// The project of a built-in demo's prototypes: `demo:<name>` entries with their true cuts,
    /// the first one's primitive names, equal weights.
    pub fn of_demo(built: &[crate::demo::Built]) -> Self {
        let entries = built
            .iter()
            .map(|b| PrototypeEntry {
                path: format!("demo:{}", b.motion.name),
                cuts: b.cuts.clone(),
                frames: b.motion.frame_count(),
                units: None,
                columns: None,
            })
            .collect();
        let names = built
            .first()
            .map(|b| b.names.iter().map(|s| s.to_string()).collect())
            .unwrap_or_default();
        Self::new(entries, names)
    }

    /// An empty project over `prototypes` with equal weights for one primitive each.
    pub fn new(prototypes: Vec<PrototypeEntry>, primitive_names: Vec<String>) -> Self {
        let p = prototypes.len().max(1);
        let weights = vec![vec![1.0 / p as f64; prototypes.len()]; primitive_names.len()];
        let order = (0..primitive_names.len()).collect();
        Self {
            version: PROJECT_VERSION,
            prototypes,
            primitive_names,
            characteristic_points: Vec::new(),
            segmentation: SegmentationParams::default(),
            weights,
            order,
            lambda: crate::correspondence::DEFAULT_LAMBDA,
            alpha: 0.1,
            align: crate::align::AlignMode::Auto,
            contacts: true,
            rigid_edges: false,
            cycles: crate::cycles::CycleChoice::Auto,
            view: View::default(),
        }
    }

    /// Checks the project's parts against each other.
    pub fn validate(&self) -> Result<(), InvalidProject> {
        let l = self.primitive_names.len();
        for (p, entry) in self.prototypes.iter().enumerate() {
            if entry.cuts.len() != l {
                return Err(InvalidProject::CutCount {
                    prototype: p,
                    path: entry.path.clone(),
                    cuts: entry.cuts.len(),
                    primitives: l,
                });
            }
            for (i, &(s, e)) in entry.cuts.iter().enumerate() {
                if s >= e || (entry.frames > 0 && e >= entry.frames) {
                    return Err(InvalidProject::CutOutside {
                        prototype: p,
                        path: entry.path.clone(),
                        primitive: i,
                        cut: (s, e),
                        frames: entry.frames,
                    });
                }
            }
        }
        if self.weights.len() != l {
            return Err(InvalidProject::WeightRows {
                rows: self.weights.len(),
                primitives: l,
            });
        }
        for (i, row) in self.weights.iter().enumerate() {
            if row.len() != self.prototypes.len() {
                return Err(InvalidProject::WeightCount {
                    primitive: i,
                    weights: row.len(),
                    prototypes: self.prototypes.len(),
                });
            }
            if let Some(&w) = row.iter().find(|w| !w.is_finite()) {
                return Err(InvalidProject::NonFiniteWeight {
                    primitive: i,
                    weight: w,
                });
            }
        }
        if let Some(&o) = self.order.iter().find(|&&o| o >= l) {
            return Err(InvalidProject::OrderOutOfRange {
                primitive: o,
                primitives: l,
            });
        }
        let f = &self.segmentation.features;
        let sane = f.savgol.window_s.is_finite()
            && f.savgol.window_s > 0.0
            && f.savgol.window_s <= 10.0
            && f.low_fraction > 0.0
            && f.low_fraction < f.high_fraction
            && f.high_fraction < 1.0
            && f.min_speed.is_finite()
            && f.min_speed >= 0.0
            && f.rest_s.is_finite()
            && f.rest_s > 0.0
            && f.merge_s.is_finite()
            && f.merge_s >= 0.0
            && self.segmentation.skip_penalty.is_finite()
            && self.segmentation.skip_penalty >= 0.0
            && (1..=16).contains(&self.segmentation.window_factor)
            && self.segmentation.refine.validate().is_ok();
        if !sane {
            return Err(InvalidProject::Segmentation(Box::new(self.segmentation)));
        }
        let lambda_ok = self.lambda.is_finite() && self.lambda >= 0.0;
        let alpha_ok = self.alpha.is_finite() && self.alpha > 0.0;
        if !(lambda_ok && alpha_ok) {
            return Err(InvalidProject::LambdaAlpha {
                lambda: self.lambda,
                alpha: self.alpha,
            });
        }
        Ok(())
    }

    /// Where prototype `index`'s file is, for a project saved at `project_path`.
    pub fn resolve(&self, index: usize, project_path: &Path) -> Option<PathBuf> {
        let entry = self.prototypes.get(index)?;
        if entry.path.starts_with("demo:") {
            return None;
        }
        let p = Path::new(&entry.path);
        Some(if p.is_absolute() {
            p.to_path_buf()
        } else {
            project_path.parent().unwrap_or(Path::new(".")).join(p)
        })
    }

    /// Writes the project to `path` (paths made relative to its folder where possible) through
    /// a temporary file and a rename.
    pub fn save(&self, path: &Path) -> Result<(), ProjectError> {
        self.validate().map_err(|reason| ProjectError::Invalid {
            path: path.to_path_buf(),
            reason,
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let mut copy = self.clone();
        for entry in copy.prototypes.iter_mut() {
            if let Ok(rel) = Path::new(&entry.path).strip_prefix(dir) {
                entry.path = rel.to_string_lossy().into_owned();
            }
        }
        let text = serde_json::to_string_pretty(&copy).map_err(|e| ProjectError::Serialize {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        crate::atomic_write::write_atomically(path, text.as_bytes()).map_err(|source| {
            ProjectError::Io {
                path: path.to_path_buf(),
                source,
            }
        })
    }

    /// Reads a project (any version up to [`PROJECT_VERSION`]) and validates it.
    pub fn load(path: &Path) -> Result<Self, ProjectError> {
        let io = |source| ProjectError::Io {
            path: path.to_path_buf(),
            source,
        };
        let size = std::fs::metadata(path).map_err(io)?.len();
        if size > MAX_PROJECT_BYTES {
            return Err(ProjectError::TooLarge {
                path: path.to_path_buf(),
                size_bytes: size,
            });
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        let version: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| ProjectError::Parse {
                path: path.to_path_buf(),
                line: e.line(),
                column: e.column(),
                message: e.to_string(),
            })?;
        let found = version.get("version").and_then(|v| v.as_u64()).unwrap_or(0) as u32;
        if found > PROJECT_VERSION {
            return Err(ProjectError::TooNew {
                path: path.to_path_buf(),
                version: found,
                supported: PROJECT_VERSION,
            });
        }
        let mut project: Project =
            serde_json::from_value(version).map_err(|e| ProjectError::Parse {
                path: path.to_path_buf(),
                line: 0,
                column: 0,
                message: e.to_string(),
            })?;
        if found < 2 {
            // λ in metres squared (version 1) means nothing on the normalised scale.
            project.lambda = crate::correspondence::DEFAULT_LAMBDA;
        }
        if found < 3 {
            // Nobody chose these: they are the defaults of the day the project was saved.
            project.segmentation.refine = crate::segmentation::RefineParams::default();
        }
        project.version = PROJECT_VERSION;
        project.validate().map_err(|reason| ProjectError::Invalid {
            path: path.to_path_buf(),
            reason,
        })?;
        Ok(project)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(dir: &Path) -> Project {
        let entries = vec![
            PrototypeEntry {
                path: dir.join("a.trc").to_string_lossy().into_owned(),
                cuts: vec![(0, 10), (10, 30)],
                frames: 40,
                units: None,
                columns: None,
            },
            PrototypeEntry {
                path: "demo:walk_sad".into(),
                cuts: vec![(0, 12), (12, 25)],
                frames: 0,
                units: None,
                columns: None,
            },
        ];
        Project::new(entries, vec!["walk".into(), "wave".into()])
    }

    #[test]
    fn a_version_1_project_opens_with_the_default_normalised_lambda() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("old.json");
        let mut p = sample(dir.path());
        p.lambda = 0.02;
        p.save(&path).unwrap();
        let text = std::fs::read_to_string(&path)
            .unwrap()
            .replace(&format!("\"version\": {PROJECT_VERSION}"), "\"version\": 1");
        std::fs::write(&path, text).unwrap();
        let back = Project::load(&path).unwrap();
        assert_eq!(back.lambda, crate::correspondence::DEFAULT_LAMBDA);
        assert_eq!(back.version, PROJECT_VERSION);
        assert_eq!(back.weights, p.weights);
    }

    /// Alignment settings saved before they could be edited are the old defaults: a version-2
    /// project opens with today's; a version-3 project keeps what was chosen.
    #[test]
    fn a_version_2_project_opens_with_todays_alignment_settings() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("old.json");
        let mut p = sample(dir.path());
        p.segmentation.refine.warp_penalty = 0.1;
        p.segmentation.refine.coarse_rate_hz = 5.0;
        p.segmentation.features.savgol.window_s = 0.3;
        p.save(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let old = text.replace(&format!("\"version\": {PROJECT_VERSION}"), "\"version\": 2");
        assert_ne!(old, text);
        std::fs::write(&path, old).unwrap();
        let back = Project::load(&path).unwrap();
        assert_eq!(
            back.segmentation.refine,
            crate::segmentation::RefineParams::default()
        );
        assert_eq!(back.segmentation.features.savgol.window_s, 0.3);
        assert_eq!(back.lambda, p.lambda);
        assert_eq!(back.version, PROJECT_VERSION);
        std::fs::write(&path, text).unwrap();
        let kept = Project::load(&path).unwrap();
        assert_eq!(kept.segmentation.refine, p.segmentation.refine);
    }

    #[test]
    fn saves_relative_paths_and_reads_back_the_same() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.json");
        let mut p = sample(dir.path());
        p.weights[1] = vec![-0.5, 1.5];
        p.save(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.contains("\"path\": \"a.trc\"")
                && text.contains(&format!("\"version\": {PROJECT_VERSION}")),
            "{text}"
        );
        let back = Project::load(&path).unwrap();
        assert_eq!(back.resolve(0, &path).unwrap(), dir.path().join("a.trc"));
        assert_eq!(back.weights, p.weights);
        assert_eq!(back.prototypes[1], p.prototypes[1]);
    }

    #[test]
    fn bad_projects_are_named_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.json");
        std::fs::write(&path, "{\"version\": 1, \"prototypes\": [").unwrap();
        assert!(matches!(
            Project::load(&path),
            Err(ProjectError::Parse { line: 1, .. })
        ));
        std::fs::write(&path, "{\"version\": 99}").unwrap();
        assert!(matches!(
            Project::load(&path),
            Err(ProjectError::TooNew { version: 99, .. })
        ));
        let mut p = sample(dir.path());
        p.weights[0].pop();
        assert!(matches!(p.save(&path), Err(ProjectError::Invalid { .. })));
        let mut p = sample(dir.path());
        p.prototypes[0].cuts[1] = (10, 45);
        assert!(p.validate().unwrap_err().to_string().contains("40 frames"));
    }
}
