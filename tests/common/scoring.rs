//! How the real-data segmentation evaluations score a found boundary: right within 5 % of
//! the shorter neighbour's duration (whole frames at the Bandai takes' rate), or anywhere in
//! the rest between the two actions (`tests/real_data_segmentation.rs`, and the spotting
//! evaluation of `tests/real_data_spotting.rs`).

/// Rest: every characteristic point slower than this (m/s) relative to the hips.
pub const REST_SPEED_M_S: f64 = 0.15;

/// Per frame, whether every characteristic point moves slower than the rest speed.
pub fn at_rest(kappa: &[f64], dims: usize, fps: f64) -> Vec<bool> {
    let frames = kappa.len() / dims;
    (0..frames)
        .map(|f| {
            let (a, b) = (f.saturating_sub(1), (f + 1).min(frames - 1));
            let dt = (b - a) as f64 / fps;
            (0..dims / 3).all(|p| {
                let d: f64 = (0..3)
                    .map(|c| (kappa[b * dims + p * 3 + c] - kappa[a * dims + p * 3 + c]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                d / dt < REST_SPEED_M_S
            })
        })
        .collect()
}

/// The rest between two actions joined at `truth` (frames at `fps`): rest frames touching the
/// cross-fade (the fade itself is the transition), extended outwards; `(truth, truth)` when
/// there is none.
pub fn rest_around(rest: &[bool], truth: usize, fps: f64) -> (usize, usize) {
    let fade = (0.3 * fps).round() as usize;
    let (fade_lo, fade_hi) = (
        truth.saturating_sub(fade / 2 + 1),
        (truth + fade / 2 + 1).min(rest.len() - 1),
    );
    let (mut lo, mut hi) = (truth, truth);
    if let Some(first) = (fade_lo..=fade_hi).find(|&f| rest[f]) {
        lo = first.min(truth);
        while lo > 0 && rest[lo - 1] {
            lo -= 1;
        }
    }
    if let Some(last) = (fade_lo..=fade_hi).rev().find(|&f| rest[f]) {
        hi = last.max(truth);
        while hi + 1 < rest.len() && rest[hi + 1] {
            hi += 1;
        }
    }
    if (fade_lo..=fade_hi).any(|f| rest[f]) {
        lo = lo.min(fade_lo);
        hi = hi.max(fade_hi);
    }
    (lo, hi)
}

/// Whether a boundary found at frame `found` is right for the one at `truth` (frames at
/// `fps`): within `tol_s` of it, or anywhere in the rest `lo..=hi` around it.
pub fn right_at(
    found: usize,
    truth: usize,
    tol_s: f64,
    fps: f64,
    (lo, hi): (usize, usize),
) -> bool {
    found.abs_diff(truth) as f64 / fps <= tol_s + 1e-9 || (lo..=hi).contains(&found)
}

/// The Bandai recordings' rate: a tolerance is whole frames of it.
pub const RECORDED_FPS: f64 = 30.0;

/// How far (s) a boundary may be from the truth: 5 % of the shorter neighbour's duration
/// (`shorter_s`), rounded up to whole frames at the recordings' rate (at least one), so that a
/// sequence resampled to another rate is held to the same tolerance.
pub fn tolerance_s(shorter_s: f64) -> f64 {
    (0.05 * shorter_s * RECORDED_FPS - 1e-9).ceil().max(1.0) / RECORDED_FPS
}

/// The tolerance ([`tolerance_s`]) of the boundary between takes `c` and `c + 1` of `cuts`
/// (frames at `fps`).
pub fn boundary_tolerance_s(cuts: &[(usize, usize)], c: usize, fps: f64) -> f64 {
    let duration = |(a, b): (usize, usize)| b - a;
    tolerance_s(duration(cuts[c]).min(duration(cuts[c + 1])) as f64 / fps)
}
