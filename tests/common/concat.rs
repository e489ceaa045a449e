//! Real takes joined into one performance with known boundaries (for the segmentation
//! evaluation): each take turned about the up axis so that it starts facing where the previous
//! one ends, moved so that its root continues the previous root path, and cross-faded with it;
//! handwritten words written one after another on a line; and mirror images of takes (left and
//! right swapped).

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

/// `m` turned by `degrees` about the up axis through the origin, then moved by `moved_m` along
/// the two ground axes ([`ground_axes`]).
pub fn turned(m: &Motion, degrees: f64, moved_m: [f64; 2]) -> Motion {
    let (a, b) = ground_axes(m);
    let (sin, cos) = degrees.to_radians().sin_cos();
    let positions = m
        .positions_m()
        .chunks_exact(3)
        .flat_map(|p| {
            let mut q = [p[0], p[1], p[2]];
            q[a] = cos * p[a] - sin * p[b] + moved_m[0];
            q[b] = sin * p[a] + cos * p[b] + moved_m[1];
            q
        })
        .collect();
    m.with_positions(positions, m.present().to_vec()).unwrap()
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

/// Handwritten words (one point, the pen; same rate) written one after another on a line: each
/// word moved so that it starts `gap_m` to the right of the previous one's rightmost point, at
/// the previous one's mean height, and joined to it by a pen-up travel of `travel_s` (straight,
/// minimum-jerk timing). A cut `(start, end)` per word; consecutive words meet in the middle of
/// the travel between them. Returns the travel's frames too (first, last; inclusive).
pub fn write_on_a_line(
    words: &[Motion],
    gap_m: f64,
    travel_s: f64,
) -> (Joined, Vec<(usize, usize)>) {
    let first = &words[0];
    let fps = first.fps();
    // The writing plane: x to the right, and whichever other axis the pen moves along.
    let extent = |m: &Motion, c: usize| {
        let v = m.positions_m().chunks_exact(3).map(|p| p[c]);
        v.clone().fold(f64::MIN, f64::max) - v.fold(f64::MAX, f64::min)
    };
    let up = if extent(first, 1) >= extent(first, 2) {
        1
    } else {
        2
    };
    let mean = |pos: &[f64], c: usize| {
        pos.chunks_exact(3).map(|p| p[c]).sum::<f64>() / (pos.len() / 3) as f64
    };
    let travel = ((travel_s * fps).round() as usize).max(1);
    let mut out: Vec<f64> = Vec::new();
    let mut pen: Vec<bool> = Vec::new();
    let mut cuts: Vec<(usize, usize)> = Vec::new();
    let mut travels = Vec::new();
    let mut word_start = 0;
    for (k, word) in words.iter().enumerate() {
        assert_eq!(word.point_count(), 1);
        assert!((word.fps() - fps).abs() < 1e-9, "words at other rates");
        let mut pos = word.positions_m().to_vec();
        let down: Vec<bool> = word
            .pen_down()
            .map(<[bool]>::to_vec)
            .unwrap_or_else(|| vec![true; word.frame_count()]);
        if k > 0 {
            let right = out.chunks_exact(3).map(|p| p[0]).fold(f64::MIN, f64::max);
            let left = pos.chunks_exact(3).map(|p| p[0]).fold(f64::MAX, f64::min);
            let last_word = &out[word_start * 3..];
            let shift = [
                right + gap_m - left,
                if up == 1 {
                    mean(last_word, 1) - mean(&pos, 1)
                } else {
                    0.0
                },
                if up == 2 {
                    mean(last_word, 2) - mean(&pos, 2)
                } else {
                    0.0
                },
            ];
            for p in pos.chunks_exact_mut(3) {
                for c in 0..3 {
                    p[c] += shift[c];
                }
            }
            let from: Vec<f64> = out[out.len() - 3..].to_vec();
            let start = out.len() / 3;
            for j in 1..=travel {
                let s = j as f64 / (travel + 1) as f64;
                let s = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
                for c in 0..3 {
                    out.push(from[c] + s * (pos[c] - from[c]));
                }
                pen.push(false);
            }
            travels.push((start, start + travel - 1));
            let boundary = start + travel / 2;
            if let Some(last) = cuts.last_mut() {
                last.1 = boundary - 1;
            }
            cuts.push((boundary, 0));
        } else {
            cuts.push((0, 0));
        }
        word_start = out.len() / 3;
        out.extend_from_slice(&pos);
        pen.extend(down);
        if let Some(last) = cuts.last_mut() {
            last.1 = out.len() / 3 - 1;
        }
    }
    let motion = Motion::new("written", fps, first.point_names().to_vec(), out, None)
        .unwrap()
        .with_pen_down(pen)
        .unwrap();
    let mut motion = motion;
    motion.up_axis = first.up_axis;
    (Joined { motion, cuts }, travels)
}
