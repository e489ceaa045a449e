//! Points a capture never recorded. Marker captures often name markers that were never seen
//! (a Vicon session's Plug-in Gait set with no heel or arm markers placed, a Motion Analysis
//! walk's spare ankle and knee markers): every sample of such a point is a gap. Nothing can be
//! bridged or blended from it, so before prototypes are morphed together such points are left
//! out of all of them, by name, and the caller says which.

use super::{Motion, MotionError};

/// Prototypes without the points that some prototype never recorded.
#[derive(Debug, Clone)]
pub struct RecordedPoints {
    pub motions: Vec<Motion>,
    /// The points left out, by name, in the first prototype's order.
    pub left_out: Vec<String>,
}

impl RecordedPoints {
    /// What to tell the user about [`Self::left_out`] (`None` when nothing was).
    pub fn note(&self) -> Option<String> {
        (!self.left_out.is_empty()).then(|| {
            format!(
                "{} point{} never recorded in some prototype left out: {}",
                self.left_out.len(),
                if self.left_out.len() == 1 { "" } else { "s" },
                self.left_out.join(", ")
            )
        })
    }
}

/// The points of `motion` with no sample in any frame.
pub fn never_recorded(motion: &Motion) -> Vec<usize> {
    let (points, frames) = (motion.point_count(), motion.frame_count());
    (0..points)
        .filter(|&p| (0..frames).all(|f| !motion.is_present(f, p)))
        .collect()
}

/// `motions` without every point that one of them never recorded (their skeletons kept when
/// nothing is left out). Fails only when that leaves no point.
pub fn with_recorded_points(motions: Vec<Motion>) -> Result<RecordedPoints, MotionError> {
    let mut left_out: Vec<String> = Vec::new();
    for m in &motions {
        for p in never_recorded(m) {
            let name = &m.point_names()[p];
            if !left_out.contains(name) {
                left_out.push(name.clone());
            }
        }
    }
    if left_out.is_empty() {
        return Ok(RecordedPoints { motions, left_out });
    }
    if let Some(first) = motions.first() {
        left_out.sort_by_key(|n| first.point_index(n).unwrap_or(usize::MAX));
    }
    let motions = motions
        .iter()
        .map(|m| {
            let keep: Vec<&str> = m
                .point_names()
                .iter()
                .filter(|n| !left_out.contains(n))
                .map(String::as_str)
                .collect();
            if keep.is_empty() {
                return Err(MotionError::NoPoints);
            }
            m.select_points(&keep)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(RecordedPoints { motions, left_out })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three points over four frames; `gaps` lists the (frame, point) samples not recorded.
    fn markers(gaps: &[(usize, usize)]) -> Motion {
        let names = vec!["a".to_string(), "b".to_string(), "c".to_string()];
        let positions: Vec<f64> = (0..4 * 3 * 3).map(|i| i as f64 * 0.01).collect();
        let present: Vec<bool> = (0..4 * 3)
            .map(|s| !gaps.contains(&(s / 3, s % 3)))
            .collect();
        Motion::new("m", 30.0, names, positions, Some(present)).unwrap()
    }

    #[test]
    fn a_point_one_prototype_never_recorded_is_left_out_of_all() {
        let never_b: Vec<(usize, usize)> = (0..4).map(|f| (f, 1)).collect();
        let first = markers(&[(0, 2)]);
        let second = markers(&never_b);
        assert_eq!(never_recorded(&second), vec![1]);
        // A gap is not a point never recorded.
        assert!(never_recorded(&first).is_empty());
        let r = with_recorded_points(vec![first.clone(), second]).unwrap();
        assert_eq!(r.left_out, vec!["b".to_string()]);
        for m in &r.motions {
            assert_eq!(m.point_names(), &["a".to_string(), "c".to_string()]);
            assert_eq!(m.frame_count(), 4);
        }
        // The kept points' samples and gaps are as they were.
        assert_eq!(r.motions[0].position(1, 1), first.position(1, 2));
        assert!(!r.motions[0].is_present(0, 1));
        assert_eq!(
            r.note().as_deref(),
            Some("1 point never recorded in some prototype left out: b")
        );
    }

    #[test]
    fn nothing_left_out_keeps_the_motions_as_they_are() {
        let m = markers(&[(3, 0)]);
        let r = with_recorded_points(vec![m.clone()]).unwrap();
        assert!(r.left_out.is_empty() && r.note().is_none());
        assert_eq!(r.motions[0].positions_m(), m.positions_m());
    }

    #[test]
    fn no_point_recorded_at_all_is_an_error() {
        let all: Vec<(usize, usize)> = (0..4).flat_map(|f| (0..3).map(move |p| (f, p))).collect();
        let m = markers(&all);
        assert!(matches!(
            with_recorded_points(vec![m]),
            Err(MotionError::NoPoints)
        ));
    }
}
