//! Demo (c) of section 5: the word "ICAR" written on a board by two different hands (slant,
//! size, speed, roundness of the curves), with the writer's shoulders, torso, upper arm, elbow,
//! forearm, hand and index finger markers (the paper's ten). The pen slows in curves (speed
//! falls with curvature as the two-thirds power law of handwriting has it) and lifts between
//! strokes.

use glam::DVec3;

use super::body::min_jerk;
use super::sequence::Built;
use crate::motion::{Motion, MotionError, UpAxis};

/// A writer's hand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Writer {
    pub name: &'static str,
    /// Forward slant: x += slant · y.
    pub slant: f64,
    /// Cap height, metres.
    pub size_m: f64,
    /// Width of the letters relative to their height.
    pub width: f64,
    /// Pen speed on straight stretches, m/s.
    pub speed_mps: f64,
    /// How much curves slow the pen (0: not at all).
    pub curve_slowing: f64,
    /// How round the strokes are (spline tension; 0 = sharp corners).
    pub roundness: f64,
    /// Where the elbow points (board frame: x right, y up, z towards the writer).
    pub elbow_hint: [f64; 3],
}

pub const WRITER_A: Writer = Writer {
    name: "A",
    slant: 0.22,
    size_m: 0.06,
    width: 0.85,
    speed_mps: 0.16,
    curve_slowing: 0.9,
    roundness: 0.3,
    elbow_hint: [0.5, -1.0, 0.4],
};

pub const WRITER_B: Writer = Writer {
    name: "B",
    slant: -0.04,
    size_m: 0.045,
    width: 1.15,
    speed_mps: 0.1,
    curve_slowing: 0.5,
    roundness: 0.8,
    elbow_hint: [0.1, -1.0, 0.7],
};

/// Strokes of a letter in units of its height (x, y), drawn in order.
fn letter(c: char) -> Vec<Vec<[f64; 2]>> {
    let arc = |cx: f64, cy: f64, rx: f64, ry: f64, from: f64, to: f64, n: usize| -> Vec<[f64; 2]> {
        (0..=n)
            .map(|k| {
                let a = from + (to - from) * k as f64 / n as f64;
                [cx + rx * a.cos(), cy + ry * a.sin()]
            })
            .collect()
    };
    let deg = f64::to_radians;
    match c {
        'I' => vec![vec![[0.15, 1.0], [0.15, 0.5], [0.15, 0.0]]],
        'C' => vec![arc(0.35, 0.5, 0.35, 0.5, deg(40.0), deg(320.0), 10)],
        'A' => vec![
            vec![[0.0, 0.0], [0.15, 0.5], [0.3, 1.0], [0.45, 0.5], [0.6, 0.0]],
            vec![[0.12, 0.38], [0.48, 0.38]],
        ],
        'R' => {
            let mut s = vec![[0.0, 0.0], [0.0, 0.5], [0.0, 1.0], [0.25, 1.0]];
            s.extend(
                arc(0.25, 0.75, 0.27, 0.25, deg(80.0), deg(-90.0), 6)
                    .into_iter()
                    .skip(1),
            );
            s.extend([[0.0, 0.5], [0.25, 0.5], [0.58, 0.0]]);
            vec![s]
        }
        _ => Vec::new(),
    }
}

/// Catmull-Rom points through `points` with `tension` (0 sharp, 1 round), `per` per segment.
fn smooth(points: &[[f64; 2]], tension: f64, per: usize) -> Vec<[f64; 2]> {
    let n = points.len();
    if n < 2 {
        return points.to_vec();
    }
    let p = |i: isize| points[i.clamp(0, n as isize - 1) as usize];
    let mut out = Vec::new();
    for i in 0..n - 1 {
        let (p0, p1, p2, p3) = (
            p(i as isize - 1),
            p(i as isize),
            p(i as isize + 1),
            p(i as isize + 2),
        );
        for k in 0..per {
            let t = k as f64 / per as f64;
            let c = |a: f64, b: f64, c: f64, d: f64| {
                let m1 = tension * 0.5 * (c - a);
                let m2 = tension * 0.5 * (d - b);
                let (t2, t3) = (t * t, t * t * t);
                (2.0 * t3 - 3.0 * t2 + 1.0) * b
                    + (t3 - 2.0 * t2 + t) * m1
                    + (-2.0 * t3 + 3.0 * t2) * c
                    + (t3 - t2) * m2
            };
            out.push([c(p0[0], p1[0], p2[0], p3[0]), c(p0[1], p1[1], p2[1], p3[1])]);
        }
    }
    out.push(points[n - 1]);
    out
}

/// Samples a polyline at `fps` with speed `v0 / (1 + k·curvature·size)^(1/3)`, starting and
/// ending at rest (a minimum-jerk ramp over the first and last 15 % of the stroke).
fn time_stroke(path: &[DVec3], writer: &Writer, fps: f64) -> Vec<DVec3> {
    if path.len() < 2 {
        return path.to_vec();
    }
    // Arc length and curvature per vertex.
    let mut s = vec![0.0];
    for w in path.windows(2) {
        s.push(s[s.len() - 1] + (w[1] - w[0]).length());
    }
    let curvature: Vec<f64> = (0..path.len())
        .map(|i| {
            if i == 0 || i + 1 == path.len() {
                return 0.0;
            }
            let (a, b) = (path[i] - path[i - 1], path[i + 1] - path[i]);
            let angle = a.angle_between(b);
            angle / (0.5 * (a.length() + b.length())).max(1e-9)
        })
        .collect();
    // Time of each vertex from the local speed.
    let mut t = vec![0.0];
    for i in 1..path.len() {
        let k = 0.5 * (curvature[i - 1] + curvature[i]) * writer.size_m;
        let v = writer.speed_mps / (1.0 + 10.0 * writer.curve_slowing * k).powf(1.0 / 3.0);
        t.push(t[i - 1] + (s[i] - s[i - 1]) / v);
    }
    let total = t[t.len() - 1] * 1.35; // the ramps take time
    let frames = (total * fps).ceil().max(2.0) as usize;
    let mut cursor = crate::time_axis::AxisCursor::new(&t);
    (0..=frames)
        .map(|f| {
            // Progress along the stroke's own timing, with rest at both ends.
            let u = f as f64 / frames as f64;
            let warped = 0.15 * min_jerk(u / 0.3)
                + 0.7 * ((u - 0.15) / 0.7).clamp(0.0, 1.0)
                + 0.15 * min_jerk(((u - 0.7) / 0.3).max(0.0));
            // Progress is monotone, so one cursor walks the whole stroke.
            let (i, j, a) = cursor.locate(warped * t[t.len() - 1]);
            path[i].lerp(path[j], a)
        })
        .collect()
}

/// Two-bone IK: the elbow for shoulder `s`, wrist `w`, bone lengths and a direction hint.
fn elbow(s: DVec3, w: DVec3, upper: f64, lower: f64, hint: DVec3) -> DVec3 {
    let d = (w - s).length().clamp(1e-6, upper + lower - 1e-6);
    let u = (w - s) / (w - s).length().max(1e-9);
    let a = (upper * upper - lower * lower + d * d) / (2.0 * d);
    let h = (upper * upper - a * a).max(0.0).sqrt();
    let v = (hint - u * hint.dot(u)).normalize_or_zero();
    s + u * a + v * h
}

/// The marker names of the writing demos.
pub const WRITING_MARKERS: [&str; 10] = [
    "LSHO", "RSHO", "CLAV", "STRN", "C7", "RUPA", "RELB", "RFRM", "RHAN", "RFIN",
];

/// "ICAR" by `writer` at 120 Hz on a board (z = 0, y up, the writer at +z): 10 markers, pen
/// state, and each letter's frames (including the pen's travel to the next letter).
pub fn icar(writer: Writer) -> Result<Built, MotionError> {
    let fps = 120.0;
    let origin = DVec3::new(-0.1, 1.4, 0.0);
    let mut pen: Vec<DVec3> = Vec::new();
    let mut down: Vec<bool> = Vec::new();
    let mut cuts = Vec::new();
    let mut x0 = 0.0;
    let lift = DVec3::new(0.0, 0.0, 0.006);
    for c in "ICAR".chars() {
        let first = pen.len().saturating_sub(1);
        for stroke in letter(c) {
            let points: Vec<[f64; 2]> = stroke
                .iter()
                .map(|p| [x0 + p[0] * writer.width, p[1]])
                .collect();
            let curve = smooth(&points, writer.roundness, 12);
            let path: Vec<DVec3> = curve
                .iter()
                .map(|p| {
                    origin
                        + DVec3::new(
                            (p[0] + writer.slant * p[1]) * writer.size_m,
                            p[1] * writer.size_m,
                            0.0,
                        )
                })
                .collect();
            // Pen-up travel from where the pen is to the stroke's start.
            if let Some(&last) = pen.last() {
                let target = path[0];
                let travel = ((target - last).length() / (writer.speed_mps * 1.3)).max(0.12);
                let n = (travel * fps).round() as usize;
                for k in 1..=n {
                    let s = min_jerk(k as f64 / n as f64);
                    pen.push(last.lerp(target, s) + lift * (std::f64::consts::PI * s).sin());
                    down.push(false);
                }
            }
            for p in time_stroke(&path, &writer, fps) {
                pen.push(p);
                down.push(true);
            }
        }
        cuts.push((first, pen.len() - 1));
        x0 += 0.8 * writer.width + 0.25;
    }
    // The letters' frame ranges run from one letter's first frame to the next one's.
    for i in 0..cuts.len().saturating_sub(1) {
        cuts[i].1 = cuts[i + 1].0;
    }
    // Arm and torso markers.
    let right_shoulder = origin + DVec3::new(0.12, 0.02, 0.42);
    let left_shoulder = right_shoulder + DVec3::new(-0.36, 0.0, 0.05);
    let hint = DVec3::from_array(writer.elbow_hint).normalize();
    let mut positions = Vec::with_capacity(pen.len() * 30);
    for (k, p) in pen.iter().enumerate() {
        let sway = 0.01 * (k as f64 / fps * 1.3).sin();
        let rs = right_shoulder + DVec3::new(sway, 0.0, 0.0);
        let ls = left_shoulder + DVec3::new(sway, 0.0, 0.0);
        let hand = *p + DVec3::new(0.01, -0.03, 0.05);
        let wrist = hand + DVec3::new(0.01, -0.03, 0.05);
        let e = elbow(rs, wrist, 0.3, 0.27, hint);
        let markers = [
            ls,
            rs,
            (ls + rs) * 0.5 + DVec3::new(0.0, -0.03, -0.06),
            (ls + rs) * 0.5 + DVec3::new(0.0, -0.2, -0.08),
            (ls + rs) * 0.5 + DVec3::new(0.0, 0.02, 0.1),
            rs.lerp(e, 0.5) + DVec3::new(0.03, 0.0, 0.0),
            e,
            e.lerp(wrist, 0.5) + DVec3::new(0.02, 0.0, 0.0),
            hand,
            *p,
        ];
        for m in markers {
            positions.extend(m.to_array());
        }
    }
    let names = WRITING_MARKERS.iter().map(|s| s.to_string()).collect();
    let mut motion = Motion::new(format!("icar_{}", writer.name), fps, names, positions, None)?
        .with_pen_down(down)?;
    motion.up_axis = UpAxis::Y;
    motion.edges = crate::motion::marker_edges(motion.point_names());
    Ok(Built {
        motion,
        cuts,
        names: vec!["I", "C", "A", "R"],
    })
}
