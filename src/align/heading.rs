//! Which way a body faces in every frame: the direction of its left→right hip line (else its
//! shoulders'), on the floor, smoothed over half a second so that the pelvis's own swing in a
//! stride stays part of the motion and only the facing is taken out.

use crate::motion::Motion;

/// The smoothing window of a heading track (seconds).
const HEADING_SMOOTH_S: f64 = 0.5;

/// The name of the right-side point of a left-side name (`UpperLeg_L` → `UpperLeg_R`,
/// `LeftUpLeg` → `RightUpLeg`, `LASI` → `RASI`), or `None` when the name is not a left one.
fn mirrored(name: &str) -> Option<String> {
    if let Some(stem) = name.strip_suffix("_L") {
        return Some(format!("{stem}_R"));
    }
    if let Some(stem) = name.strip_suffix("_l") {
        return Some(format!("{stem}_r"));
    }
    if name.contains("Left") {
        return Some(name.replacen("Left", "Right", 1));
    }
    if name.contains("left") {
        return Some(name.replacen("left", "right", 1));
    }
    let mut chars = name.chars();
    match (chars.next(), chars.next()) {
        (Some('L'), Some(c)) if c.is_ascii_uppercase() => Some(format!("R{}", &name[1..])),
        _ => None,
    }
}

/// The (left, right) point pair a heading is taken from: hips (by the names of hip joints,
/// thighs and pelvis markers), else shoulders.
pub fn side_pair(m: &Motion) -> Option<(usize, usize)> {
    const SHOULDERS: [&str; 4] = ["shoulder", "sho", "upperarm", "clavicle"];
    hip_pair(m).or_else(|| pair_with(m, &SHOULDERS))
}

/// The (left, right) pair of hip joints, thighs or pelvis markers (`LeftUpLeg`, `LASI`), by
/// name: with it a marker set has a pelvis even when no point is called one.
pub fn hip_pair(m: &Motion) -> Option<(usize, usize)> {
    const HIPS: [&str; 6] = ["upleg", "upperleg", "hip", "asi", "thigh", "femur"];
    pair_with(m, &HIPS)
}

/// The first left point whose name holds one of `words` and whose mirrored name is present.
fn pair_with(m: &Motion, words: &[&str]) -> Option<(usize, usize)> {
    let names = m.point_names();
    names.iter().enumerate().find_map(|(l, name)| {
        let lower = name.to_ascii_lowercase();
        if !words.iter().any(|w| lower.contains(w)) {
            return None;
        }
        let right = mirrored(name)?;
        let r = names.iter().position(|n| *n == right)?;
        (r != l).then_some((l, r))
    })
}

/// The body's heading in every frame (radians, counter-clockwise seen from above, of the
/// left→right side line), unwrapped and smoothed; `None` without a side pair or with a side
/// line that never has a length.
pub fn heading_track(m: &Motion) -> Option<Vec<f64>> {
    let (l, r) = side_pair(m)?;
    let raw: Vec<Option<f64>> = (0..m.frame_count())
        .map(|f| side_line_heading(m, (l, r), f))
        .collect();
    let first = raw.iter().flatten().next().copied()?;
    // Gaps take the last heading; angles are unwrapped so that the average does not jump.
    let mut unwrapped = Vec::with_capacity(raw.len());
    let mut last = first;
    for h in raw {
        let h = h.unwrap_or(last);
        last += wrap(h - last);
        unwrapped.push(last);
    }
    let half = ((HEADING_SMOOTH_S * m.fps() / 2.0).round() as usize).max(1);
    let n = unwrapped.len();
    let mut prefix = vec![0.0; n + 1];
    for (i, h) in unwrapped.iter().enumerate() {
        prefix[i + 1] = prefix[i] + h;
    }
    Some(
        (0..n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(half), (i + half + 1).min(n));
                (prefix[b] - prefix[a]) / (b - a) as f64
            })
            .collect(),
    )
}

/// Whether [`heading_track`] has a heading to give: a side pair apart on the floor in some
/// frame (found at the first such frame, without making the track).
pub fn has_heading(m: &Motion) -> bool {
    side_pair(m)
        .is_some_and(|pair| (0..m.frame_count()).any(|f| side_line_heading(m, pair, f).is_some()))
}

/// The heading of the (left, right) side line in frame `f`, on the floor; `None` where a
/// point is missing or the two are not apart.
fn side_line_heading(m: &Motion, (l, r): (usize, usize), f: usize) -> Option<f64> {
    let (a, b) = (m.position(f, l)?, m.position(f, r)?);
    let (a, b) = (super::ground(m.up_axis, a), super::ground(m.up_axis, b));
    let d = [b[0] - a[0], b[1] - a[1]];
    (d[0].hypot(d[1]) > 1e-6).then(|| d[1].atan2(d[0]))
}

/// An angle in (−π, π].
pub fn wrap(mut a: f64) -> f64 {
    use std::f64::consts::PI;
    while a > PI {
        a -= 2.0 * PI;
    }
    while a <= -PI {
        a += 2.0 * PI;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn left_names_find_their_right_side() {
        assert_eq!(mirrored("UpperLeg_L").as_deref(), Some("UpperLeg_R"));
        assert_eq!(mirrored("LeftUpLeg").as_deref(), Some("RightUpLeg"));
        assert_eq!(mirrored("LASI").as_deref(), Some("RASI"));
        assert_eq!(mirrored("Lower"), None);
        assert_eq!(mirrored("Hips"), None);
    }
}
