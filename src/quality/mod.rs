//! What makes a motion usable by an animator, measured: bones that keep their length, feet that
//! stay planted while they touch the floor and never sink under it, and the path the root
//! travels (`hstmm quality`, and `morph --json` for its result).
//!
//! Foot contacts are found as [`crate::contacts`] finds them (low and slow feet, by name); the
//! measures of [`low_feet`] judge the feet without that detector.

pub mod low_feet;

use serde::Serialize;

use crate::motion::Motion;

/// The measures of one motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Quality {
    /// The largest change of a bone's length over the motion, in % of its median length
    /// (`None`: no bones).
    pub bone_length_change_pct: Option<f64>,
    /// The bone that changes most (`a-b`).
    pub worst_bone: Option<String>,
    /// The feet found, and why contacts were not measured when there are none.
    pub feet: Vec<String>,
    pub contacts_note: Option<String>,
    /// Foot speed while in contact: mean and 95th percentile, cm/s.
    pub skate_mean_cm_s: Option<f64>,
    pub skate_p95_cm_s: Option<f64>,
    /// Frames in contact, summed over the feet.
    pub contact_frames: usize,
    /// The feet's horizontal speed where they are low, by measures that use no contact
    /// detector ([`low_feet`]; near the floor: of each joint's own lowest height).
    pub low_feet: low_feet::LowFootSpeeds,
    /// How far the lowest foot goes below the floor (the feet's 2nd percentile height), cm.
    pub floor_penetration_cm: Option<f64>,
    /// The root's (hips, pelvis, else the points' centroid) horizontal path length, m, and its
    /// heading change, degrees.
    pub root_path_m: f64,
    pub heading_change_deg: f64,
}

/// The horizontal path length of `m`'s root (the hips or pelvis by name, else the points'
/// centroid), m: [`Quality::root_path_m`].
pub fn root_path_m(m: &Motion) -> f64 {
    crate::align::path_length_m(&crate::align::root_path(m))
}

/// A morph's root path against its prototypes': `result_path_m` over the prototypes' own
/// root paths ([`root_path_m`]) weighted by `weights` (one per prototype, each prototype's
/// weight over the primitives played, [`played_weights`]). 1 travels as far as the weighted
/// prototypes do. `None` where they do not travel (a weighted path under 1 mm) or the numbers
/// are not finite.
pub fn root_path_ratio(
    result_path_m: f64,
    prototype_paths_m: &[f64],
    weights: &[f64],
) -> Option<f64> {
    let weighted: f64 = prototype_paths_m
        .iter()
        .zip(weights)
        .map(|(p, w)| p * w)
        .sum();
    let ratio = result_path_m / weighted;
    (weighted > 1e-3 && ratio.is_finite()).then_some(ratio)
}

/// Each prototype's weight averaged over the primitives `order` plays (`weights`: one list
/// per primitive of the model); empty when `order` is empty or names a primitive not there.
pub fn played_weights(weights: &[Vec<f64>], order: &[usize]) -> Vec<f64> {
    let Some(first) = order.first().and_then(|&q| weights.get(q)) else {
        return Vec::new();
    };
    let mut mean = vec![0.0; first.len()];
    for &q in order {
        let Some(w) = weights.get(q) else {
            return Vec::new();
        };
        for (m, v) in mean.iter_mut().zip(w) {
            *m += v / order.len() as f64;
        }
    }
    mean
}

/// A point's height (along the up axis).
fn height(m: &Motion, p: [f64; 3]) -> f64 {
    crate::align::height(m.up_axis, p)
}

/// A point's horizontal coordinates.
fn ground(m: &Motion, p: [f64; 3]) -> [f64; 2] {
    crate::align::ground(m.up_axis, p)
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn percentile(values: &mut [f64], q: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let i = ((values.len() - 1) as f64 * q).round() as usize;
    Some(values[i])
}

/// The points whose joint's translation changes over the motion (a skeleton's root, or joints
/// an exporter gave moving position channels): the edge into such a point is no bone.
fn moving_points(m: &Motion) -> Vec<usize> {
    let Some(sk) = m.skeleton() else {
        return Vec::new();
    };
    let names = m.point_names();
    sk.moving_joints()
        .into_iter()
        .filter_map(|j| names.iter().position(|n| *n == sk.joints[j].name))
        .collect()
}

/// The largest change of a bone's length over the motion in % of its median length, and the
/// bone. With a skeleton, edges into joints that translate (a root) are not bones.
pub fn bone_length_change(m: &Motion) -> Option<(f64, String)> {
    let names = m.point_names();
    let moving = moving_points(m);
    let mut worst: Option<(f64, String)> = None;
    for &[a, b] in m
        .edges
        .iter()
        .filter(|[a, b]| !moving.contains(a) && !moving.contains(b))
    {
        let mut lengths: Vec<f64> = (0..m.frame_count())
            .filter_map(|f| Some(distance(m.position(f, a)?, m.position(f, b)?)))
            .collect();
        let Some(median) = percentile(&mut lengths, 0.5).filter(|l| *l > 1e-9) else {
            continue;
        };
        let (lo, hi) = (lengths[0], lengths[lengths.len() - 1]);
        let change = 100.0 * (hi - lo) / median;
        if worst.as_ref().is_none_or(|(w, _)| change > *w) {
            worst = Some((change, format!("{}-{}", names[a], names[b])));
        }
    }
    worst
}

pub use crate::contacts::foot_points;

/// All the measures of `m`; `floor` is the height of the floor to measure penetration against
/// (the prototypes' floor for a morph), else the motion's own.
pub fn measure(m: &Motion, floor: Option<f64>) -> Quality {
    let (bone, worst) = bone_length_change(m).map_or((None, None), |(c, b)| (Some(c), Some(b)));
    let feet = foot_points(m);
    let names = m.point_names();
    let mut q = Quality {
        bone_length_change_pct: bone,
        worst_bone: worst,
        feet: feet.iter().map(|&p| names[p].clone()).collect(),
        contacts_note: None,
        skate_mean_cm_s: None,
        skate_p95_cm_s: None,
        contact_frames: 0,
        low_feet: low_feet::low_foot_speeds(m, None),
        floor_penetration_cm: None,
        root_path_m: 0.0,
        heading_change_deg: 0.0,
    };
    let n = m.frame_count();
    if feet.is_empty() {
        q.contacts_note = Some(
            "no point is named like a foot (toe, heel, ankle, foot): contacts not measured".into(),
        );
    } else if n > 1 {
        let (on, own_floor) = crate::contacts::detect(m, &feet);
        let floor = floor.unwrap_or(own_floor);
        let mut speeds = Vec::new();
        for (k, &p) in feet.iter().enumerate() {
            for f in 1..n {
                if on[k][f] && on[k][f - 1] {
                    if let (Some(a), Some(b)) = (m.position(f - 1, p), m.position(f, p)) {
                        let (ga, gb) = (ground(m, a), ground(m, b));
                        let d = ((ga[0] - gb[0]).powi(2) + (ga[1] - gb[1]).powi(2)).sqrt();
                        speeds.push(100.0 * d * m.fps());
                    }
                }
            }
        }
        q.contact_frames = on.iter().flatten().filter(|c| **c).count();
        if speeds.is_empty() {
            q.contacts_note = Some("no foot stays low and slow for 0.1 s: no contacts".into());
        } else {
            q.skate_mean_cm_s = Some(speeds.iter().sum::<f64>() / speeds.len() as f64);
            q.skate_p95_cm_s = percentile(&mut speeds, 0.95);
        }
        let lowest = feet
            .iter()
            .flat_map(|&p| (0..n).filter_map(move |f| m.position(f, p).map(|x| height(m, x))))
            .fold(f64::INFINITY, f64::min);
        q.floor_penetration_cm = Some((100.0 * (floor - lowest)).max(0.0));
    }
    // The root: the hips or pelvis by name, else the centroid of the points.
    let root = crate::align::root_path(m);
    q.root_path_m = crate::align::path_length_m(&root);
    // Heading from the direction of travel over half-second windows.
    let lag = ((0.5 * m.fps()) as usize).max(1);
    let headings: Vec<f64> = root
        .windows(lag + 1)
        .step_by(lag)
        .filter_map(|w| {
            let (a, b) = (w[0], w[lag]);
            let d = [b[0] - a[0], b[1] - a[1]];
            ((d[0] * d[0] + d[1] * d[1]).sqrt() > 0.05).then(|| d[1].atan2(d[0]))
        })
        .collect();
    q.heading_change_deg = headings
        .windows(2)
        .map(|w| {
            let mut d = w[1] - w[0];
            while d > std::f64::consts::PI {
                d -= 2.0 * std::f64::consts::PI;
            }
            while d < -std::f64::consts::PI {
                d += 2.0 * std::f64::consts::PI;
            }
            d.abs()
        })
        .sum::<f64>()
        .to_degrees();
    q
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A walker 1.7 m tall (markers `Hips`, `Head`, `LToe`, `RToe`) stepping along x at 1 m/s:
    /// each foot planted half the time, swinging at 2 m/s the other half.
    fn walker(fps: f64, frames: usize, skate_m_s: f64, sink_m: f64) -> Motion {
        let names = ["Hips", "Head", "LToe", "RToe"].map(String::from).to_vec();
        // Heels swing at 2 m/s: above the contact speed.
        let mut positions = Vec::new();
        let period = (fps as usize).max(2);
        let mut feet = [0.0f64, 0.5];
        for f in 0..frames {
            let t = f as f64 / fps;
            let x = t;
            positions.extend([x, 0.95, 0.0, x, 1.7, 0.0]);
            for (k, foot) in feet.iter_mut().enumerate() {
                let phase = ((f + k * period / 2) % period) as f64 / period as f64;
                let planted = phase < 0.5;
                *foot += if planted {
                    skate_m_s
                } else {
                    2.0 * 1.0 + skate_m_s
                } / fps;
                let lift = if planted {
                    -sink_m
                } else {
                    0.1 * (std::f64::consts::PI * (phase - 0.5) * 2.0).sin()
                };
                positions.extend([*foot, lift.max(-sink_m), 0.1 * (k as f64 - 0.5)]);
            }
        }
        let mut m = Motion::new("walker", fps, names, positions, None).unwrap();
        m.edges = vec![[0, 1], [0, 2], [0, 3]];
        m
    }

    #[test]
    fn planted_feet_measure_no_skate_at_any_rate() {
        for fps in [30.0, 120.0] {
            let m = walker(fps, (4.0 * fps) as usize, 0.0, 0.0);
            let q = measure(&m, None);
            assert_eq!(q.feet, ["LToe", "RToe"]);
            assert!(q.contact_frames > m.frame_count() / 2, "{q:?}");
            assert!(q.skate_mean_cm_s.unwrap() < 0.5, "{q:?}");
            assert!((q.root_path_m - 4.0).abs() < 0.05, "{q:?}");
            assert!(q.heading_change_deg < 1.0, "{q:?}");
        }
        // Sliding 5 cm/s while planted.
        let m = walker(60.0, 240, 0.05, 0.0);
        let q = measure(&m, None);
        assert!((q.skate_mean_cm_s.unwrap() - 5.0).abs() < 1.0, "{q:?}");
    }

    #[test]
    fn bones_and_floor_and_missing_feet() {
        let m = walker(30.0, 90, 0.0, 0.0);
        let q = measure(&m, Some(0.03));
        assert!((q.floor_penetration_cm.unwrap() - 3.0).abs() < 0.1, "{q:?}");
        // Hips-Head is rigid; the feet's "bones" stretch as they swing.
        assert!(q.bone_length_change_pct.unwrap() > 10.0);
        let mut rigid = m.clone();
        rigid.edges = vec![[0, 1]];
        assert!(bone_length_change(&rigid).unwrap().0 < 1e-9);
        let names = ["a", "b"].map(String::from).to_vec();
        let no_feet = Motion::new("x", 30.0, names, vec![0.0; 2 * 3 * 10], None).unwrap();
        let q = measure(&no_feet, None);
        assert!(q.contacts_note.unwrap().contains("foot"));
        assert_eq!(q.skate_mean_cm_s, None);
    }

    #[test]
    fn the_root_path_is_judged_against_the_weighted_prototypes_over_the_primitives_played() {
        // Primitive 0 half and half, primitive 1 all the second: played 0, 1, 1.
        let weights = [vec![0.5, 0.5], vec![0.0, 1.0]];
        let played = played_weights(&weights, &[0, 1, 1]);
        assert!((played[0] - 1.0 / 6.0).abs() < 1e-12 && (played[1] - 5.0 / 6.0).abs() < 1e-12);
        assert!(played_weights(&weights, &[0, 2]).is_empty());
        assert!(played_weights(&weights, &[]).is_empty());
        // 3 m and 6 m: half and half goes 4.5 m.
        let ratio = root_path_ratio(4.5, &[3.0, 6.0], &[0.5, 0.5]).unwrap();
        assert!((ratio - 1.0).abs() < 1e-12);
        assert!((root_path_ratio(5.4, &[3.0, 6.0], &[0.5, 0.5]).unwrap() - 1.2).abs() < 1e-12);
        assert_eq!(
            root_path_ratio(0.5, &[0.0, 0.0], &[0.5, 0.5]),
            None,
            "standing still"
        );
        assert_eq!(root_path_ratio(f64::NAN, &[3.0, 6.0], &[0.5, 0.5]), None);
        // The path measured: the walker goes 1 m/s for 2 s.
        let m = walker(30.0, 61, 0.0, 0.0);
        assert!((root_path_m(&m) - 2.0).abs() < 1e-9);
    }
}
