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

#[cfg(test)]
mod tests {
    #[test]
    fn connects_known_markers_only() {
        let names: Vec<String> = ["A22:LKNE", "A22:LTIB", "A22:LANK", "NOSE"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(super::marker_edges(&names), [[0, 1], [1, 2]]);
    }
}
