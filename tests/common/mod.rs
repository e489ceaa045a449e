//! Shared helpers of the integration tests: where the real recordings are, and fixtures the
//! project generates itself (none of `../shared/data` is copied).
#![allow(dead_code)]

pub mod concat;
pub mod fixtures;
#[cfg(feature = "gui")]
pub mod gui;
pub mod scoring;
pub mod synth;
pub mod warped_pairs;

use std::path::{Path, PathBuf};

/// The 15 styles of the Bandai takes (most actions are performed in all of them).
pub const BANDAI_STYLES: [&str; 15] = [
    "normal",
    "happy",
    "sad",
    "angry",
    "proud",
    "not-confident",
    "masculinity",
    "feminine",
    "childish",
    "old",
    "tired",
    "active",
    "musical",
    "giant",
    "chimpira",
];

/// `../shared/data` beside the checkout, or `None` (and a note on stderr) when it is absent.
/// Under CI (`CI=true`, where the folder is always there) a missing folder fails the test.
pub fn shared_data(test: &str) -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    if dir.is_dir() {
        Some(dir)
    } else {
        assert!(
            std::env::var("CI").map_or(true, |v| v != "true"),
            "{test}: ../shared/data is missing beside the checkout ({}), and CI=true",
            dir.display()
        );
        note_skipped(test, "../shared/data is not beside the checkout");
        None
    }
}

/// Says that `test` was skipped and why: on stderr (which libtest shows only on failure) and,
/// when `HSTMM_SKIPPED_LOG` names a file, as a line appended to it, so that `.ci/test.sh` prints
/// the count of skipped tests after the run, where it is seen.
pub fn note_skipped(test: &str, why: &str) {
    eprintln!("SKIPPED {test}: {why}");
    if let Some(log) = std::env::var_os("HSTMM_SKIPPED_LOG") {
        use std::io::Write as _;
        let line = format!("{test}: {why}\n");
        let appended = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&log)
            .and_then(|mut f| f.write_all(line.as_bytes()));
        if let Err(e) = appended {
            eprintln!("{}: {e}", std::path::Path::new(&log).display());
        }
    }
}

/// Files under `dir` (recursively) whose extension is `ext` (case-insensitive), sorted.
pub fn files_with_ext(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p
                .extension()
                .and_then(|x| x.to_str())
                .is_some_and(|x| x.eq_ignore_ascii_case(ext))
            {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// How far a percentage the docs claim may be from what a test measures: 2 points either way
/// (issue 41). The real evaluations are deterministic, so a change beyond it is a change of the
/// method and the figure in the docs must be measured again.
pub const CLAIM_MARGIN_POINTS: f64 = 2.0;

/// `right` of `total` (a share of boundaries, occurrences, ...) is within
/// [`CLAIM_MARGIN_POINTS`] of the `claimed_pct` the docs state for `what`.
#[allow(dead_code)]
pub fn at_claim(what: &str, right: usize, total: usize, claimed_pct: f64) {
    assert!(total > 0, "{what}: nothing counted");
    let pct = 100.0 * right as f64 / total as f64;
    assert!(
        (pct - claimed_pct).abs() <= CLAIM_MARGIN_POINTS,
        "{what}: {right} of {total} ({pct:.1} %), the docs claim {claimed_pct:.1} % (margin {CLAIM_MARGIN_POINTS} points)"
    );
}

/// Asserts that at least `share` of `total` evaluated boundaries are right.
#[allow(dead_code)]
pub fn right_at_least(right: usize, total: usize, share: f64) {
    assert!(
        right as f64 >= share * total as f64,
        "{right} of {total} right, under {:.1} %",
        100.0 * share
    );
}

/// Largest absolute difference between the present samples of two motions of the same shape.
pub fn max_position_difference(a: &hstmm::Motion, b: &hstmm::Motion) -> f64 {
    assert_eq!(a.frame_count(), b.frame_count(), "frame counts");
    assert_eq!(a.point_count(), b.point_count(), "point counts");
    let mut worst: f64 = 0.0;
    for f in 0..a.frame_count() {
        for p in 0..a.point_count() {
            match (a.position(f, p), b.position(f, p)) {
                (Some(x), Some(y)) => {
                    for c in 0..3 {
                        worst = worst.max((x[c] - y[c]).abs());
                    }
                }
                (None, None) => {}
                _ => panic!("gap differs at frame {f}, point {p}"),
            }
        }
    }
    worst
}

/// The median over frames of the distance between a Bandai skeleton's upper arms (its shoulder
/// width).
#[allow(dead_code)]
pub fn shoulder_width(m: &hstmm::Motion) -> f64 {
    let (l, r) = (
        m.point_index("UpperArm_L").unwrap(),
        m.point_index("UpperArm_R").unwrap(),
    );
    let mut w: Vec<f64> = (0..m.frame_count())
        .map(|f| {
            let (a, b) = (m.position(f, l).unwrap(), m.position(f, r).unwrap());
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        })
        .collect();
    w.sort_by(f64::total_cmp);
    w[w.len() / 2]
}

/// `m` (a BVH take) with the samples `missing(frame, point)` names missing, its skeleton kept:
/// a capture that loses markers now and then.
pub fn with_samples_missing(
    m: &hstmm::Motion,
    missing: impl Fn(usize, usize) -> bool,
) -> hstmm::Motion {
    let points = m.point_count();
    let present: Vec<bool> = (0..m.frame_count() * points)
        .map(|s| !missing(s / points, s % points))
        .collect();
    hstmm::Motion::new(
        &m.name,
        m.fps(),
        m.point_names().to_vec(),
        m.positions_m().to_vec(),
        Some(present),
    )
    .unwrap()
    .with_skeleton(m.skeleton().unwrap().clone())
    .unwrap()
}

/// Whether walk frame `f` of `n` lacks its hips in the gap tests: every fifth frame (the first
/// among them) and 10 frames a third of the way in.
pub fn hips_missing_at(f: usize, n: usize) -> bool {
    f % 5 == 0 || (n / 3..n / 3 + 10).contains(&f)
}

/// `items` mapped through `f` on every core (`hstmm::parallel::map`), in their order: the
/// evaluations are deterministic, so their tallies do not depend on it. A panic in `f` (an
/// assertion) fails the test.
pub fn on_every_core<T: Send, R: Send>(items: Vec<T>, f: impl Fn(T) -> R + Sync) -> Vec<R> {
    hstmm::parallel::map(items, hstmm::parallel::cores(), f)
        .expect("a worker panicked (its message is above)")
}
