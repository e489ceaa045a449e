//! Parsing of the command line's list arguments: cuts `"s,e;s,e"`, weights `"w,w;w,w"`,
//! orders `"0,2,1"` and point lists `"A,B"`.

/// The key-feature settings a user may change (section 2.1).
#[derive(Debug, Clone, clap::Args)]
pub struct FeatureOptions {
    /// Savitzky-Golay window in seconds (0.2 suits body motion; handwriting needs about 0.1).
    #[arg(long)]
    pub window_s: Option<f64>,
    /// Speed (m/s) below which a coordinate counts as not moving.
    #[arg(long)]
    pub min_speed: Option<f64>,
}

impl FeatureOptions {
    pub fn apply(&self, params: &mut crate::features::KeyFeatureParams) {
        if let Some(w) = self.window_s {
            params.savgol.window_s = w;
        }
        if let Some(v) = self.min_speed {
            params.min_speed = v;
        }
    }
}

/// `"s0,e0;s1,e1"` → inclusive frame ranges.
pub fn cuts(text: &str) -> Result<Vec<(usize, usize)>, String> {
    text.split(';')
        .filter(|p| !p.trim().is_empty())
        .enumerate()
        .map(|(i, pair)| {
            let (s, e) = pair
                .split_once(',')
                .ok_or_else(|| format!("cut {i} ({pair:?}): expected \"start,end\""))?;
            let parse = |v: &str| {
                v.trim()
                    .parse::<usize>()
                    .map_err(|_| format!("cut {i} ({pair:?}): {v:?} is not a frame index"))
            };
            let (s, e) = (parse(s)?, parse(e)?);
            if e <= s {
                return Err(format!("cut {i} ({pair:?}): end must be after start"));
            }
            Ok((s, e))
        })
        .collect()
}

/// `"w_A,w_B;w_A,w_B"` → one list per primitive (or one list for all).
pub fn weights(text: &str) -> Result<Vec<Vec<f64>>, String> {
    text.split(';')
        .filter(|p| !p.trim().is_empty())
        .enumerate()
        .map(|(i, list)| {
            list.split(',')
                .map(|v| match v.trim().parse::<f64>() {
                    Ok(w) if w.is_finite() => Ok(w),
                    _ => Err(format!(
                        "weight list {i} ({list:?}): {v:?} is not a finite number"
                    )),
                })
                .collect()
        })
        .collect()
}

/// Weights beyond this (in absolute value) are refused without `--allow-extrapolation`: far
/// outside [0, 1] a morph is a caricature nobody asked for, more often a typo (`55` for `0.55`).
pub const EXTRAPOLATION_LIMIT: f64 = 10.0;

/// Checks that no weight lies beyond ±[`EXTRAPOLATION_LIMIT`].
pub fn within_extrapolation_limit(weights: &[Vec<f64>]) -> Result<(), String> {
    for (i, list) in weights.iter().enumerate() {
        if let Some((p, w)) = list
            .iter()
            .enumerate()
            .find(|(_, w)| w.abs() > EXTRAPOLATION_LIMIT)
        {
            return Err(format!(
                "weight list {i}, prototype {p}: weight {w:?} is beyond ±{EXTRAPOLATION_LIMIT}; \
                 give --allow-extrapolation to morph that far outside the prototypes"
            ));
        }
    }
    Ok(())
}

/// `"0,2,1"` → primitive indices.
pub fn order(text: &str) -> Result<Vec<usize>, String> {
    text.split(',')
        .map(|v| {
            v.trim()
                .parse::<usize>()
                .map_err(|_| format!("order: {v:?} is not a primitive index"))
        })
        .collect()
}

/// `"A,B"` → names.
pub fn names(text: &str) -> Vec<String> {
    text.split(',')
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect()
}

/// One `--cuts` per prototype, in order, or (none given) each prototype whole.
pub fn prototype_cuts(
    given: &[String],
    prototypes: &[crate::motion::Motion],
) -> Result<Vec<Vec<(usize, usize)>>, String> {
    if given.is_empty() {
        return Ok(prototypes
            .iter()
            .map(|m| vec![(0, m.frame_count().saturating_sub(1))])
            .collect());
    }
    if given.len() != prototypes.len() {
        return Err(format!(
            "{} --cuts for {} prototypes (give one per prototype, in order)",
            given.len(),
            prototypes.len()
        ));
    }
    given.iter().map(|c| cuts(c)).collect()
}

/// How the commands read motion files: `--units` for BVH, whose files do not name one, and
/// `--columns` for CSV files in other layouts.
#[derive(Debug, Clone, clap::Args)]
pub struct ReadArgs {
    /// Length unit of BVH files (mm, cm, in, cmu = 1/0.45 in, m), instead of the one guessed
    /// from the figure's size.
    #[arg(long)]
    pub units: Option<String>,
    /// The column layout of CSV files that do not follow the documented one, as
    /// `time=COL | time_ms=COL | time=MIN,SEC,HUNDREDTHS | rate=HZ; POINT=X,Y[,Z]; ...;
    /// units=m|cm|mm|in|METRES`, columns by header name or #N (1-based). Example (the
    /// lateral-kick files): `--columns "time=min,seg,milseg; kick=x,y; units=cm"`.
    #[arg(long)]
    pub columns: Option<String>,
    /// The axis that points up (y or z), instead of BVH's convention (Y) and the one decided
    /// from C3D, TRC and CSV data (the axis a standing figure spreads most along).
    #[arg(long, value_enum)]
    pub up: Option<UpChoice>,
}

/// `--up`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum UpChoice {
    Y,
    Z,
}

impl From<UpChoice> for crate::motion::UpAxis {
    fn from(up: UpChoice) -> Self {
        match up {
            UpChoice::Y => Self::Y,
            UpChoice::Z => Self::Z,
        }
    }
}

impl ReadArgs {
    /// Reads `path` with these settings; the error names the file.
    pub fn read(
        &self,
        path: &std::path::Path,
    ) -> Result<(crate::formats::Format, crate::motion::Motion), super::error::CliError> {
        if let Some(in_memory) = super::embedded::input(path) {
            return in_memory;
        }
        let bvh_units = match &self.units {
            None => None,
            Some(text) => Some(
                crate::formats::LengthUnit::parse(text)
                    .ok_or_else(|| format!("--units: {text:?} is not one of mm, cm, in, cmu, m"))?,
            ),
        };
        let csv_columns = match &self.columns {
            None => None,
            Some(text) => Some(
                crate::formats::csv_columns::ColumnMapping::parse(text)
                    .map_err(|e| format!("--columns: {e}"))?,
            ),
        };
        let options = crate::formats::ReadOptions {
            bvh_units,
            csv_columns,
            up: self.up.map(Into::into),
            ..crate::formats::ReadOptions::default()
        };
        Ok(crate::formats::read_file_with(path, &options)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists() {
        assert_eq!(cuts("0,10; 10,25;").unwrap(), [(0, 10), (10, 25)]);
        assert!(cuts("5,5").is_err() && cuts("a,b").is_err() && cuts("3").is_err());
        assert_eq!(
            weights("0.5,0.5;1,0").unwrap(),
            [vec![0.5, 0.5], vec![1.0, 0.0]]
        );
        assert!(weights("NaN,1").is_err() && weights("inf,0").is_err());
        assert_eq!(order("0, 2,1").unwrap(), [0, 2, 1]);
        assert!(order("0,-1").is_err());
        assert_eq!(names("A, B,"), ["A", "B"]);
    }
}
