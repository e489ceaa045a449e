//! Real takes joined into one performance with known boundaries (for the segmentation
//! evaluation): each take turned about the up axis so that it starts facing where the previous
//! one ends, moved so that its root continues the previous root path, and cross-faded with it;
//! and mirror images of takes (left and right swapped).

use hstmm::Motion;

/// A performance made of takes and where each take's primitive is in it.
pub struct Joined {
    pub motion: Motion,
    /// Per take, its frames `[start, end]` (inclusive): consecutive takes meet in the middle of
    /// their cross-fade.
    pub cuts: Vec<(usize, usize)>,
}

pub fn ground_axes(m: &Motion) -> (usize, usize) {
    match m.up_axis {
        hstmm::motion::UpAxis::Y => (0, 2),
        hstmm::motion::UpAxis::Z => (0, 1),
    }
}

fn root_index(m: &Motion) -> usize {
    m.point_index("Hips").unwrap_or(0)
}

/// `takes` (same points, same rate) joined with cross-fades of `fade_s`.
pub fn join(takes: &[Motion], fade_s: f64) -> Joined {
    let first = &takes[0];
    let fps = first.fps();
    let n = first.point_count();
    let (a, b) = ground_axes(first);
    let fade = ((fade_s * fps).round() as usize).max(1);
    let mut out: Vec<f64> = Vec::new();
    let mut cuts = Vec::new();
    let mut frames = 0usize;
    for (k, take) in takes.iter().enumerate() {
        assert_eq!(take.point_count(), n);
        assert!(take.frame_count() > 2 * fade);
        let mut pos = take.positions_m().to_vec();
        if k > 0 {
            // Facing where the previous take ends, its root where the fade begins.
            let prev = &takes[k - 1];
            let h_prev = *hstmm::align::heading_track(prev).unwrap().last().unwrap();
            let h_here = hstmm::align::heading_track(take).unwrap()[0];
            let turn = h_prev - h_here;
            let (s, c) = turn.sin_cos();
            let r = root_index(take);
            let start = frames - fade;
            let target = [out[(start * n + r) * 3 + a], out[(start * n + r) * 3 + b]];
            let pivot = [pos[r * 3 + a], pos[r * 3 + b]];
            for p in pos.chunks_exact_mut(3) {
                let (x, y) = (p[a] - pivot[0], p[b] - pivot[1]);
                p[a] = c * x - s * y + target[0];
                p[b] = s * x + c * y + target[1];
            }
            for j in 0..fade {
                let alpha = (j as f64 + 0.5) / fade as f64;
                let o = (start + j) * n * 3;
                for v in 0..n * 3 {
                    out[o + v] = (1.0 - alpha) * out[o + v] + alpha * pos[j * n * 3 + v];
                }
            }
            out.extend_from_slice(&pos[fade * n * 3..]);
            let boundary = start + fade / 2;
            if let Some(last) = cuts.last_mut() {
                let last: &mut (usize, usize) = last;
                last.1 = boundary - 1;
            }
            frames = out.len() / (n * 3);
            cuts.push((boundary, frames - 1));
        } else {
            out.extend_from_slice(&pos);
            frames = out.len() / (n * 3);
            cuts.push((0, frames - 1));
        }
    }
    let motion = Motion::new("joined", fps, first.point_names().to_vec(), out, None).unwrap();
    let mut motion = motion;
    motion.up_axis = first.up_axis;
    Joined { motion, cuts }
}

/// The mirror image of a take: left and right points (`_L`/`_R`, `Left`/`Right`, leading
/// `L`/`R`) swapped and the lateral ground axis negated.
pub fn mirrored(m: &Motion) -> Motion {
    let names = m.point_names();
    let partner = |name: &str| -> Option<String> {
        for (l, r) in [("_L", "_R"), ("Left", "Right")] {
            if let Some(stem) = name.strip_suffix(l) {
                return Some(format!("{stem}{r}"));
            }
            if let Some(stem) = name.strip_suffix(r) {
                return Some(format!("{stem}{l}"));
            }
        }
        None
    };
    let n = m.point_count();
    let source: Vec<usize> = names
        .iter()
        .enumerate()
        .map(|(i, name)| partner(name).and_then(|p| m.point_index(&p)).unwrap_or(i))
        .collect();
    let (lateral, _) = ground_axes(m);
    let mut pos = vec![0.0; m.positions_m().len()];
    let mut present = vec![true; m.frame_count() * n];
    for f in 0..m.frame_count() {
        for p in 0..n {
            let s = source[p];
            present[f * n + p] = m.is_present(f, s);
            for c in 0..3 {
                let v = m.positions_m()[(f * n + s) * 3 + c];
                pos[(f * n + p) * 3 + c] = if c == lateral { -v } else { v };
            }
        }
    }
    m.with_positions(pos, present).unwrap()
}
