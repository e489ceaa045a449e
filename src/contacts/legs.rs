//! The legs of a figure, found by name: a two-bone chain of hip, knee and ankle, with the points
//! that ride on the thigh, the shank and the foot. Taken from a skeleton's hierarchy (BVH), or
//! from a marker set's stick figure (the Plug-in Gait LASI-LTHI-LKNE-LTIB-LANK chain, say).

use std::collections::VecDeque;

use crate::motion::{Motion, Skeleton};

/// One leg: point indices of the motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    /// The ankle's name (`Foot_L`, `LANK`).
    pub name: String,
    pub hip: usize,
    pub knee: usize,
    pub ankle: usize,
    /// Points that move with the thigh (between hip and knee), with the shank (between knee
    /// and ankle), and the foot: the ankle and every point below it.
    pub thigh: Vec<usize>,
    pub shank: Vec<usize>,
    pub foot: Vec<usize>,
    /// The skeleton's joints of hip, knee and ankle, when the figure has a skeleton.
    pub joints: Option<[usize; 3]>,
}

/// Whether a point's name is a foot's: heels, toes, ankles, feet (`LeftToe`, `Toes_L`, `RHEE`,
/// `LANK`, `Foot_R`, ...).
pub fn is_foot_name(name: &str) -> bool {
    const WORDS: [&str; 9] = [
        "toe", "heel", "hee", "ank", "foot", "ball", "mt5", "mtp", "meta",
    ];
    let n = name.to_ascii_lowercase();
    WORDS.iter().any(|w| n.contains(w))
}

fn is_knee_name(name: &str) -> bool {
    let n = name.to_ascii_lowercase();
    // A skeleton's shank joint is its knee: `LowerLeg_L`, `LeftLeg` (not `LeftUpLeg`).
    let bare = n.rsplit(':').next().unwrap_or(&n);
    let shank = bare.contains("lowerleg")
        || ((bare.starts_with("left") || bare.starts_with("right")) && bare.ends_with("leg"))
            && !bare.contains("up");
    n.contains("kne") || n.contains("knee") || shank
}

fn is_hip_name(name: &str) -> bool {
    let n = name.to_ascii_lowercase();
    [
        "asi",
        "hip",
        "upleg",
        "upperleg",
        "pelvis",
        "gtr",
        "thighroot",
    ]
    .iter()
    .any(|w| n.contains(w))
}

/// The points that are feet, by name.
pub fn foot_points(m: &Motion) -> Vec<usize> {
    foot_points_named(m.point_names())
}

/// Of points named `names`, those that are feet ([`is_foot_name`]).
pub fn foot_points_named(names: &[String]) -> Vec<usize> {
    names
        .iter()
        .enumerate()
        .filter(|(_, n)| is_foot_name(n))
        .map(|(i, _)| i)
        .collect()
}

/// The legs of `m`: from its skeleton when it has one, else from its stick figure's edges.
pub fn legs(m: &Motion) -> Vec<Leg> {
    match m.skeleton() {
        Some(sk) if sk.point_names().len() == m.point_count() => skeleton_legs(sk),
        _ => edge_legs(m),
    }
}

/// A skeleton's legs: every foot joint whose parent is no foot joint and has a parent (knee and
/// hip).
fn skeleton_legs(sk: &Skeleton) -> Vec<Leg> {
    let points = sk.joint_points();
    let joints = &sk.joints;
    let mut children = vec![Vec::new(); joints.len()];
    for (j, joint) in joints.iter().enumerate() {
        if let Some(p) = joint.parent {
            children[p].push(j);
        }
    }
    // The points of joint `j` and every joint below it (end sites included).
    let subtree = |j: usize| -> Vec<usize> {
        let mut out = Vec::new();
        let mut stack = vec![j];
        while let Some(k) = stack.pop() {
            out.push(points[k]);
            if joints[k].end_site.is_some() {
                out.push(points[k] + 1);
            }
            stack.extend(&children[k]);
        }
        out.sort_unstable();
        out
    };
    let without = |all: Vec<usize>, minus: &[usize], me: usize| -> Vec<usize> {
        all.into_iter()
            .filter(|p| *p != me && !minus.contains(p))
            .collect()
    };
    joints
        .iter()
        .enumerate()
        .filter_map(|(j, joint)| {
            let knee = joint.parent?;
            let hip = joints[knee].parent?;
            (is_foot_name(&joint.name) && !is_foot_name(&joints[knee].name)).then(|| {
                let foot = subtree(j);
                let below_knee = subtree(knee);
                Leg {
                    name: joint.name.clone(),
                    hip: points[hip],
                    knee: points[knee],
                    ankle: points[j],
                    thigh: without(subtree(hip), &below_knee, points[hip]),
                    shank: without(below_knee, &foot, points[knee]),
                    foot,
                    joints: Some([hip, knee, j]),
                }
            })
        })
        .collect()
}

/// The non-foot points reached from `from` over the edges, at most `depth` edges away, not
/// passing `blocked` points and not going on from a point `stop` accepts: (reached, the first
/// point `stop` accepted).
fn reach(
    neighbours: &[Vec<usize>],
    from: usize,
    depth: usize,
    blocked: &[bool],
    stop: impl Fn(usize) -> bool,
) -> (Vec<usize>, Option<usize>) {
    let mut seen = vec![false; neighbours.len()];
    seen[from] = true;
    let mut queue = VecDeque::from([(from, 0)]);
    let mut reached = Vec::new();
    let mut found = None;
    while let Some((p, d)) = queue.pop_front() {
        if d == depth {
            continue;
        }
        for &n in &neighbours[p] {
            if seen[n] || blocked[n] {
                continue;
            }
            seen[n] = true;
            reached.push(n);
            if stop(n) {
                found = found.or(Some(n));
            } else {
                queue.push_back((n, d + 1));
            }
        }
    }
    (reached, found)
}

/// A stick figure's legs (a known marker set's when the motion has no edges): each group of connected foot points with an ankle (by name, else the
/// foot point next to the leg), a knee-named point within three edges up the leg and a
/// hip-named point within three edges above the knee.
fn edge_legs(m: &Motion) -> Vec<Leg> {
    let names = m.point_names();
    let n = names.len();
    let mut neighbours = vec![Vec::new(); n];
    // A marker file without a stick figure gets its known marker set's.
    let known;
    let edges = if m.edges.is_empty() {
        known = crate::motion::stick_figure(m);
        &known
    } else {
        &m.edges
    };
    for &[a, b] in edges {
        if a < n && b < n && a != b {
            neighbours[a].push(b);
            neighbours[b].push(a);
        }
    }
    let foot: Vec<bool> = names.iter().map(|s| is_foot_name(s)).collect();
    let mut grouped = vec![false; n];
    let mut legs = Vec::new();
    for start in 0..n {
        if !foot[start] || grouped[start] {
            continue;
        }
        // The connected foot points.
        let mut group = vec![start];
        grouped[start] = true;
        let mut k = 0;
        while k < group.len() {
            for &q in &neighbours[group[k]] {
                if foot[q] && !grouped[q] {
                    grouped[q] = true;
                    group.push(q);
                }
            }
            k += 1;
        }
        let touches_leg = |p: &usize| neighbours[*p].iter().any(|q| !foot[*q]);
        let ankle = group
            .iter()
            .find(|p| names[**p].to_ascii_lowercase().contains("ank") && touches_leg(p))
            .or_else(|| group.iter().find(|p| touches_leg(p)));
        let Some(&ankle) = ankle else { continue };
        let (shank, knee) = reach(&neighbours, ankle, 3, &foot, |p| is_knee_name(&names[p]));
        let Some(knee) = knee else { continue };
        let mut blocked = foot.clone();
        for &p in &shank {
            blocked[p] = p != knee;
        }
        let (thigh, hip) = reach(&neighbours, knee, 3, &blocked, |p| is_hip_name(&names[p]));
        let Some(hip) = hip else { continue };
        group.sort_unstable();
        legs.push(Leg {
            name: names[ankle].clone(),
            hip,
            knee,
            ankle,
            thigh: thigh.into_iter().filter(|p| *p != hip).collect(),
            shank: shank.into_iter().filter(|p| *p != knee).collect(),
            foot: group,
            joints: None,
        });
    }
    legs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skeleton_shank_joints_are_knees_and_thighs_are_not() {
        for knee in [
            "LKNE",
            "A22:RKNE",
            "LowerLeg_L",
            "LeftLeg",
            "mixamorig:RightLeg",
            "l_knee",
        ] {
            assert!(is_knee_name(knee), "{knee}");
        }
        for other in ["UpperLeg_L", "LeftUpLeg", "RightUpperLeg", "LTHI", "Hips"] {
            assert!(!is_knee_name(other), "{other}");
        }
    }

    #[test]
    fn plug_in_gait_legs_come_from_the_marker_set() {
        let names: Vec<String> = [
            "LASI", "RASI", "LTHI", "LKNE", "LTIB", "LANK", "LHEE", "LTOE", "RTHI", "RKNE", "RANK",
            "RTIB",
        ]
        .map(String::from)
        .to_vec();
        let mut m = Motion::new("m", 30.0, names.clone(), vec![0.0; 3 * 12], None).unwrap();
        m.edges = crate::motion::marker_edges(&names);
        let legs = legs(&m);
        assert_eq!(legs.len(), 2, "{legs:?}");
        let left = &legs[0];
        assert_eq!((left.hip, left.knee, left.ankle), (0, 3, 5));
        assert_eq!(left.thigh, [2]);
        assert_eq!(left.shank, [4]);
        assert_eq!(left.foot, [5, 6, 7]);
        assert_eq!((legs[1].hip, legs[1].knee, legs[1].ankle), (1, 9, 10));
        assert_eq!(
            (legs[1].thigh.as_slice(), legs[1].shank.as_slice()),
            (&[8][..], &[11][..])
        );
    }
}
