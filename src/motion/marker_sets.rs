//! Stick-figure edges for marker files that carry none (TRC, CSV, C3D), by marker name: the
//! Vicon Plug-in Gait names (also the demos' full-body set), the Motion Analysis
//! "Helen Hayes" names, and the writing demo's arm markers. Pairs whose markers are both
//! present are connected; a label prefix such as `A22:` is ignored.

const PAIRS: &[(&str, &str)] = &[
    // Head and trunk.
    ("LFHD", "RFHD"),
    ("RFHD", "RBHD"),
    ("RBHD", "LBHD"),
    ("LBHD", "LFHD"),
    ("LFHD", "C7"),
    ("RFHD", "C7"),
    ("C7", "CLAV"),
    ("CLAV", "STRN"),
    ("C7", "T10"),
    ("T10", "RBAK"),
    ("C7", "LSHO"),
    ("C7", "RSHO"),
    ("LSHO", "RSHO"),
    // Arms.
    ("LSHO", "LUPA"),
    ("LUPA", "LELB"),
    ("LELB", "LFRM"),
    ("LFRM", "LWRA"),
    ("LWRA", "LWRB"),
    ("LWRB", "LFIN"),
    ("RSHO", "RUPA"),
    ("RUPA", "RELB"),
    ("RELB", "RFRM"),
    ("RFRM", "RWRA"),
    ("RWRA", "RWRB"),
    ("RWRB", "RFIN"),
    ("RFRM", "RHAN"),
    ("RHAN", "RFIN"),
    ("LSHO", "LELB"),
    ("RSHO", "RELB"),
    ("LELB", "LWRI"),
    ("RELB", "RWRI"),
    // Pelvis.
    ("LASI", "RASI"),
    ("RASI", "RPSI"),
    ("RPSI", "LPSI"),
    ("LPSI", "LASI"),
    ("LASI", "SACR"),
    ("RASI", "SACR"),
    ("LASI", "VSAC"),
    ("RASI", "VSAC"),
    ("STRN", "LASI"),
    ("STRN", "RASI"),
    ("T10", "LPSI"),
    ("T10", "RPSI"),
    // Legs.
    ("LASI", "LTHI"),
    ("LTHI", "LKNE"),
    ("LKNE", "LTIB"),
    ("LTIB", "LANK"),
    ("LANK", "LHEE"),
    ("LHEE", "LTOE"),
    ("LANK", "LMT5"),
    ("LMT5", "LTOE"),
    ("LANK", "LTOE"),
    ("LKNE", "LSHA"),
    ("LSHA", "LANK"),
    ("RASI", "RTHI"),
    ("RTHI", "RKNE"),
    ("RKNE", "RTIB"),
    ("RTIB", "RANK"),
    ("RANK", "RHEE"),
    ("RHEE", "RTOE"),
    ("RANK", "RMT5"),
    ("RMT5", "RTOE"),
    ("RANK", "RTOE"),
    ("RKNE", "RSHA"),
    ("RSHA", "RANK"),
];

/// Edges between the markers of `names` that a known marker set connects.
pub fn marker_edges(names: &[String]) -> Vec<[usize; 2]> {
    let bare: Vec<String> = names
        .iter()
        .map(|n| {
            n.rsplit(':')
                .next()
                .unwrap_or(n)
                .trim()
                .to_ascii_uppercase()
        })
        .collect();
    let find = |m: &str| bare.iter().position(|b| b == m);
    let mut edges: Vec<[usize; 2]> = PAIRS
        .iter()
        .filter_map(|(a, b)| Some([find(a)?, find(b)?]))
        .collect();
    edges.dedup();
    edges
}

/// A pair of points this rigid (the spread of their distance over its mean) is a bone.
const RIGID_SPREAD: f64 = 0.01;

/// At most this many frames, spread over the take, are compared.
const RIGID_FRAMES: usize = 64;

/// Point sets larger than this get no inferred figure (the pairs grow as the square).
const RIGID_MAX_POINTS: usize = 256;

/// The stick figure of `m` when it carries none: its known marker set's edges
/// ([`marker_edges`]), else the bones of a skeleton its points were exported from (joint
/// positions written to TRC or CSV, with joint names no marker set knows): the spanning tree of
/// the pairs of points whose distance hardly changes over the take (its spread within 1 % of
/// its mean), the most rigid first. Markers on skin move against each other more than that, so
/// a marker set without known names gets no edges; nor does a set of more than 256 points.
pub fn stick_figure(m: &super::Motion) -> Vec<[usize; 2]> {
    let known = marker_edges(m.point_names());
    if !known.is_empty() {
        return known;
    }
    let (n, frames) = (m.point_count(), m.frame_count());
    if !(2..=RIGID_MAX_POINTS).contains(&n) || frames == 0 {
        return Vec::new();
    }
    let step = frames.div_ceil(RIGID_FRAMES).max(1);
    let sampled: Vec<usize> = (0..frames).step_by(step).collect();
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for a in 0..n {
        for b in a + 1..n {
            let d: Vec<f64> = sampled
                .iter()
                .filter_map(|&f| {
                    let (p, q) = (m.position(f, a)?, m.position(f, b)?);
                    Some((0..3).map(|i| (p[i] - q[i]).powi(2)).sum::<f64>().sqrt())
                })
                .collect();
            if d.len() < 2 {
                continue;
            }
            let mean = d.iter().sum::<f64>() / d.len() as f64;
            if mean <= 1e-9 {
                continue;
            }
            let spread =
                (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / d.len() as f64).sqrt() / mean;
            if spread <= RIGID_SPREAD {
                pairs.push((spread, a, b));
            }
        }
    }
    // Kruskal: the most rigid pairs first, no cycles.
    pairs.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut edges = Vec::new();
    for (_, a, b) in pairs {
        let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
        if ra != rb {
            parent[ra] = rb;
            edges.push([a, b]);
        }
    }
    edges
}

#[cfg(test)]
mod tests {
    use crate::motion::Motion;

    /// A three-joint chain exported as points (rigid links, the chain swinging) and a point
    /// that moves on its own: the chain's two links, nothing to the loose point.
    #[test]
    fn joints_exported_as_points_get_their_bones() {
        let mut positions = Vec::new();
        for f in 0..40 {
            let a = 0.05 * f as f64;
            let hip = [0.0, 1.0, 0.02 * f as f64];
            let knee = [hip[0] + 0.4 * a.sin(), hip[1] - 0.4 * a.cos(), hip[2]];
            let ankle = [
                knee[0] + 0.4 * (2.0 * a).sin(),
                knee[1] - 0.4 * (2.0 * a).cos(),
                knee[2],
            ];
            let loose = [0.3 * (0.3 * f as f64).sin(), 0.5, 0.1 * f as f64];
            for p in [hip, knee, ankle, loose] {
                positions.extend(p);
            }
        }
        let names = ["Joint_A", "Joint_B", "Joint_C", "Thing"]
            .map(String::from)
            .to_vec();
        let m = Motion::new("m", 30.0, names, positions, None).unwrap();
        let mut edges = super::stick_figure(&m);
        edges.sort_unstable();
        assert_eq!(edges, [[0, 1], [1, 2]]);
    }

    #[test]
    fn connects_known_markers_only() {
        let names: Vec<String> = ["A22:LKNE", "A22:LTIB", "A22:LANK", "NOSE"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(super::marker_edges(&names), [[0, 1], [1, 2]]);
    }
}
