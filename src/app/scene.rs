//! What the viewport shows: figures (a motion, a colour, a place) turned into the shapes of one
//! frame: bones as shaded capsules with round joints and their shadows on the floor (or, in the
//! old style, thin lines and square markers), the pen trace of handwriting, a short trail of the
//! result, and the ground grid.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::renderer::{Capsule, Segment};
use crate::motion::{Motion, UpAxis};

/// A figure in the scene.
#[derive(Debug, Clone)]
pub struct Figure {
    pub motion: Motion,
    pub color: [f32; 4],
    pub visible: bool,
    /// Where the figure stands (side by side), display frame.
    pub offset: DVec3,
    /// The result of a morph (drawn thicker).
    pub highlighted: bool,
    /// Bounding box of the motion in the display frame without the offset (the motion does not
    /// change after the figure is made; the box is asked for every frame).
    extent: Option<(DVec3, DVec3)>,
    /// Walking on the spot: per frame, the shift that takes out the root's travel.
    travel: Option<Vec<DVec3>>,
    /// Points joined to nothing far from the figure (a BVH root left at the world origin while
    /// the body walks away): not drawn, and not in the figure's box.
    detached: Vec<bool>,
}

/// Colours for figures in turn (the result is drawn in white or black).
pub const PALETTE: [[f32; 4]; 8] = [
    [0.35, 0.6, 1.0, 1.0],
    [1.0, 0.55, 0.25, 1.0],
    [0.4, 0.85, 0.45, 1.0],
    [0.9, 0.4, 0.75, 1.0],
    [0.95, 0.85, 0.3, 1.0],
    [0.5, 0.85, 0.9, 1.0],
    [0.75, 0.55, 0.35, 1.0],
    [0.65, 0.5, 0.95, 1.0],
];

/// How figures are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum FigureStyle {
    /// Shaded capsules with round joints and ground shadows.
    #[default]
    Shaded,
    /// Thin lines and square markers (cheaper on a slow software renderer).
    Lines,
}

/// Bone radius as a fraction of the figure's size (1.9 cm for a person 1.7 m tall).
const BONE_RADIUS: f64 = 0.011;
/// Joint radius over the bone radius.
const JOINT_SCALE: f32 = 1.2;

/// The shapes of one frame of a view: lines first, then capsules.
#[derive(Debug, Clone, Default)]
pub struct Shapes {
    pub lines: Vec<Segment>,
    pub capsules: Vec<Capsule>,
}

/// A motion's point in the display frame (Y up).
pub fn display(motion: &Motion, p: [f64; 3]) -> DVec3 {
    match motion.up_axis {
        UpAxis::Y => DVec3::from_array(p),
        UpAxis::Z => DVec3::new(p[0], p[2], -p[1]),
    }
}

impl Figure {
    /// A figure; a marker file without edges gets those of its known marker set, or the bones
    /// of the skeleton its points were exported from ([`crate::motion::stick_figure`]).
    pub fn new(mut motion: Motion, index: usize) -> Self {
        if motion.edges.is_empty() {
            motion.edges = crate::motion::stick_figure(&motion);
        }
        motion.edges = drop_long_edges(&motion);
        let detached = detached_points(&motion);
        let extent = extent_shifted(&motion, None, &detached);
        Self {
            motion,
            color: PALETTE[index % PALETTE.len()],
            visible: true,
            offset: DVec3::ZERO,
            highlighted: false,
            extent,
            travel: None,
            detached,
        }
    }

    /// Whether the figure walks on the spot: its root's travel, smoothed over a second so that
    /// the body still sways over its feet, is taken out of every frame (figures that hardly
    /// travel, and writing, are left as they are).
    pub fn set_in_place(&mut self, on: bool) {
        let travel = if on {
            in_place_travel(&self.motion)
        } else {
            None
        };
        if travel.is_some() != self.travel.is_some() {
            self.extent = extent_shifted(&self.motion, travel.as_deref(), &self.detached);
        }
        self.travel = travel;
    }

    /// Where frame `f`'s points are moved to: the offset, and the travel taken out in place.
    fn shift(&self, f: usize) -> DVec3 {
        self.offset
            + self
                .travel
                .as_ref()
                .and_then(|t| t.get(f))
                .copied()
                .unwrap_or(DVec3::ZERO)
    }

    /// The figure's colour for egui (legends, swatches, plot lines).
    pub fn color32(&self) -> eframe::egui::Color32 {
        let [r, g, b, _] = self.color.map(|c| (c.clamp(0.0, 1.0) * 255.0) as u8);
        eframe::egui::Color32::from_rgb(r, g, b)
    }

    /// Bounding box of frame `frame_idx` (display frame, offset applied); writing shows its
    /// whole trace, so its box is that of all frames.
    pub fn pose_bounds(&self, frame_idx: usize) -> Option<(DVec3, DVec3)> {
        let m = &self.motion;
        if m.frame_count() == 0 {
            return None;
        }
        if m.pen_down().is_some() {
            return self.bounds();
        }
        let f = frame_idx.min(m.frame_count() - 1);
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        let shift = self.shift(f);
        for p in (0..m.point_count()).filter(|&p| !self.detached[p]) {
            if let Some(x) = m.position(f, p) {
                let d = display(m, x) + shift;
                lo = lo.min(d);
                hi = hi.max(d);
            }
        }
        lo.is_finite().then_some((lo, hi))
    }

    /// Bounding box of all frames (display frame, offset applied).
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        self.extent
            .map(|(lo, hi)| (lo + self.offset, hi + self.offset))
    }

    /// The shapes of frame `frame_idx` in `style`.
    pub fn shapes(&self, frame_idx: usize, style: FigureStyle, out: &mut Shapes) {
        if !self.visible || self.motion.frame_count() == 0 {
            return;
        }
        match style {
            FigureStyle::Lines => self.segments(frame_idx, &mut out.lines),
            FigureStyle::Shaded => {
                self.capsules(frame_idx, &mut out.capsules);
                self.pen_trace(frame_idx, &mut out.lines);
            }
        }
    }

    /// The figure's size: its height (1.7 m for a standing person), or a tenth of its box's
    /// longest side for a flat figure (writing on a table).
    fn size_m(&self) -> f64 {
        self.extent
            .map_or(1.0, |(lo, hi)| {
                let d = hi - lo;
                d.y.max(0.1 * d.max_element())
            })
            .max(1e-3)
    }

    /// Bones as capsules and points as round joints, and their shadows on the floor (the
    /// lowest point of the figure's box) when the figure stands on one (a skeleton).
    fn capsules(&self, frame_idx: usize, out: &mut Vec<Capsule>) {
        let m = &self.motion;
        let f = frame_idx.min(m.frame_count() - 1);
        let shift = self.shift(f);
        let at = |p: usize| m.position(f, p).map(|x| display(m, x) + shift);
        let scale = if self.highlighted { 1.25 } else { 1.0 };
        let radius = (BONE_RADIUS * self.size_m() * scale) as f32;
        // Bodies cast shadows on their floor; writing (a pen state) stands at a board.
        let floor = self
            .extent
            .filter(|_| m.pen_down().is_none())
            .map(|(lo, _)| lo.y + self.offset.y + 0.002);
        let shadow = [0.0, 0.0, 0.0, 0.16];
        for &[a, b] in &m.edges {
            let (Some(pa), Some(pb)) = (at(a), at(b)) else {
                continue;
            };
            if let Some(y) = floor {
                out.push(Capsule {
                    a: [pa.x as f32, y as f32, pa.z as f32],
                    radius_m: radius * 1.2,
                    b: [pb.x as f32, y as f32, pb.z as f32],
                    shade: 0.0,
                    color: shadow,
                });
            }
            out.push(Capsule {
                a: pa.as_vec3().to_array(),
                radius_m: radius,
                b: pb.as_vec3().to_array(),
                shade: 1.0,
                color: self.color,
            });
        }
        let joint_color = [
            self.color[0] * 0.8 + 0.2,
            self.color[1] * 0.8 + 0.2,
            self.color[2] * 0.8 + 0.2,
            self.color[3],
        ];
        let joint = if m.edges.is_empty() {
            radius * 1.5
        } else {
            radius * JOINT_SCALE
        };
        for p in (0..m.point_count()).filter(|&p| !self.detached[p]) {
            if let Some(pa) = at(p) {
                let pa = pa.as_vec3().to_array();
                out.push(Capsule {
                    a: pa,
                    radius_m: joint,
                    b: pa,
                    shade: 1.0,
                    color: joint_color,
                });
            }
        }
    }

    /// The segments of frame `frame_idx` in the old style: thin bones, square markers, the pen
    /// trace.
    pub fn segments(&self, frame_idx: usize, out: &mut Vec<Segment>) {
        let m = &self.motion;
        if !self.visible || m.frame_count() == 0 {
            return;
        }
        let f = frame_idx.min(m.frame_count() - 1);
        let shift = self.shift(f);
        let at = |p: usize| {
            m.position(f, p)
                .map(|x| (display(m, x) + shift).as_vec3().to_array())
        };
        let width = if self.highlighted { 4.0 } else { 2.5 };
        for &[a, b] in &m.edges {
            if let (Some(pa), Some(pb)) = (at(a), at(b)) {
                out.push(Segment {
                    a: pa,
                    width_px: width,
                    b: pb,
                    depth_bias: 0.0,
                    color: self.color,
                });
            }
        }
        let marker_color = [
            self.color[0] * 0.7 + 0.3,
            self.color[1] * 0.7 + 0.3,
            self.color[2] * 0.7 + 0.3,
            1.0,
        ];
        for p in (0..m.point_count()).filter(|&p| !self.detached[p]) {
            if let Some(pa) = at(p) {
                out.push(Segment {
                    a: pa,
                    width_px: width + 1.5,
                    b: pa,
                    depth_bias: 1e-4,
                    color: marker_color,
                });
            }
        }
        self.pen_trace(f, out);
    }

    /// The pen's trace so far (handwriting), and faintly what is still to be written.
    fn pen_trace(&self, frame_idx: usize, out: &mut Vec<Segment>) {
        let m = &self.motion;
        let f = frame_idx.min(m.frame_count().saturating_sub(1));
        if let Some(pen) = m.pen_down() {
            let tip = m.point_count() - 1;
            let ahead = [self.color[0], self.color[1], self.color[2], 0.3];
            for k in 1..m.frame_count() {
                if !(pen[k] && pen[k - 1]) {
                    continue;
                }
                let (Some(a), Some(b)) = (m.position(k - 1, tip), m.position(k, tip)) else {
                    continue;
                };
                let written = k <= f;
                out.push(Segment {
                    a: (display(m, a) + self.offset).as_vec3().to_array(),
                    width_px: if written { 2.0 } else { 1.0 },
                    b: (display(m, b) + self.offset).as_vec3().to_array(),
                    depth_bias: 0.0,
                    color: if written {
                        [0.9, 0.9, 0.95, 1.0]
                    } else {
                        ahead
                    },
                });
            }
        }
    }

    /// The last `seconds` of the path of the figure's centre up to frame `frame_idx`, fading out
    /// into the past (a trail).
    pub fn trail(&self, frame_idx: usize, seconds: f64, out: &mut Vec<Segment>) {
        let m = &self.motion;
        if !self.visible || m.frame_count() < 2 {
            return;
        }
        let f = frame_idx.min(m.frame_count() - 1);
        let steps = 40usize;
        let span = ((seconds * m.fps()) as usize).min(f);
        if span == 0 {
            return;
        }
        let centre = |k: usize| -> Option<DVec3> {
            let mut sum = DVec3::ZERO;
            let mut n = 0.0;
            for p in 0..m.point_count() {
                if let Some(x) = m.position(k, p) {
                    sum += display(m, x);
                    n += 1.0;
                }
            }
            (n > 0.0).then(|| sum / n + self.shift(k))
        };
        let frame_at = |i: usize| f - span + span * i / steps;
        let mut previous = centre(frame_at(0));
        for i in 1..=steps {
            let next = centre(frame_at(i));
            if let (Some(a), Some(b)) = (previous, next) {
                let age = 1.0 - i as f32 / steps as f32;
                out.push(Segment {
                    a: a.as_vec3().to_array(),
                    width_px: 3.0,
                    b: b.as_vec3().to_array(),
                    depth_bias: 0.0,
                    color: [
                        self.color[0],
                        self.color[1],
                        self.color[2],
                        0.7 * (1.0 - age),
                    ],
                });
            }
            previous = next;
        }
    }
}

/// Points of `m` that do not go with the body (a BVH root left at the world origin while the
/// body walks away): in some frame further from the root (hips or pelvis, else the points'
/// centroid) than twice the figure's height.
fn detached_points(m: &Motion) -> Vec<bool> {
    let n = m.point_count();
    if m.pen_down().is_some() || m.frame_count() == 0 {
        return vec![false; n];
    }
    let height = crate::align::figure_height(m);
    let pelvis = crate::align::pelvis(m);
    let step = (m.frame_count() / 100).max(1);
    let mut far = vec![false; n];
    for f in (0..m.frame_count()).step_by(step) {
        let Some(root) = crate::align::root_at(m, pelvis, f) else {
            continue;
        };
        for (p, far) in far.iter_mut().enumerate() {
            if let Some(x) = m.position(f, p) {
                let g = crate::align::ground(m.up_axis, x);
                *far |= (g[0] - root[0]).hypot(g[1] - root[1]) > 2.0 * height;
            }
        }
    }
    far
}

/// How long the root's travel is smoothed over to take it out (seconds).
const IN_PLACE_SMOOTH_S: f64 = 1.0;

/// Per frame, the shift (display frame, along the floor) that keeps the root of `m`, smoothed
/// over [`IN_PLACE_SMOOTH_S`], over the origin; `None` for writing and for figures whose root
/// travels less than a third of their height.
fn in_place_travel(m: &Motion) -> Option<Vec<DVec3>> {
    if m.pen_down().is_some() || m.frame_count() < 2 {
        return None;
    }
    let pelvis = crate::align::pelvis(m);
    let mut last = None;
    let root: Vec<DVec3> = (0..m.frame_count())
        .map(|f| {
            let r = crate::align::root_at(m, pelvis, f).or(last);
            last = r;
            r.map_or(DVec3::ZERO, |g| {
                let d = display(m, crate::align::with_ground(m.up_axis, [0.0; 3], g));
                DVec3::new(d.x, 0.0, d.z)
            })
        })
        .collect();
    let half = ((0.5 * IN_PLACE_SMOOTH_S * m.fps()).round() as usize).max(1);
    let n = root.len();
    let mut prefix = vec![DVec3::ZERO; n + 1];
    for (i, r) in root.iter().enumerate() {
        prefix[i + 1] = prefix[i] + *r;
    }
    let smooth: Vec<DVec3> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(half), (i + half + 1).min(n));
            (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect();
    let path: f64 = smooth.windows(2).map(|w| w[1].distance(w[0])).sum();
    let height = crate::align::figure_height(m);
    (path > height / 3.0).then(|| smooth.iter().map(|s| -*s).collect())
}

/// Bounding box of (up to 200 sampled) frames of `m`, display frame, frame `f` moved by
/// `travel[f]`, the `detached` points left out.
fn extent_shifted(
    m: &Motion,
    travel: Option<&[DVec3]>,
    detached: &[bool],
) -> Option<(DVec3, DVec3)> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    let step = (m.frame_count() / 200).max(1);
    for f in (0..m.frame_count()).step_by(step) {
        let shift = travel
            .and_then(|t| t.get(f))
            .copied()
            .unwrap_or(DVec3::ZERO);
        for p in (0..m.point_count()).filter(|&p| !detached.get(p).copied().unwrap_or(false)) {
            if let Some(x) = m.position(f, p) {
                let d = display(m, x) + shift;
                lo = lo.min(d);
                hi = hi.max(d);
            }
        }
    }
    lo.is_finite().then_some((lo, hi))
}

/// Edges more than four times as long as the median edge (mid-recording) are not bones: e.g. a
/// BVH root left at the world origin joined to the hips of a figure walking elsewhere.
fn drop_long_edges(m: &Motion) -> Vec<[usize; 2]> {
    let f = m.frame_count() / 2;
    let length = |[a, b]: [usize; 2]| -> Option<f64> {
        let (p, q) = (m.position(f, a)?, m.position(f, b)?);
        Some(((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt())
    };
    let mut lengths: Vec<f64> = m
        .edges
        .iter()
        .filter_map(|e| length(*e))
        .filter(|l| *l > 0.0)
        .collect();
    if lengths.len() < 4 {
        return m.edges.clone();
    }
    lengths.sort_by(f64::total_cmp);
    let limit = 4.0 * lengths[lengths.len() / 2];
    m.edges
        .iter()
        .copied()
        .filter(|e| length(*e).is_none_or(|l| l <= limit))
        .collect()
}

/// A round grid spacing (1, 2 or 5 × 10^k m) giving about 12 cells over the scene, at most 0.5 m.
pub fn grid_step_m(lo: DVec3, hi: DVec3) -> f64 {
    let size = (hi - lo).max_element();
    if !(size.is_finite() && size > 0.0) {
        return 0.5;
    }
    let raw = size / 12.0;
    let decade = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * decade);
    step.min(0.5)
}

/// A ground grid on y = 0 around `lo..hi`, lines every `step_m`.
pub fn grid(lo: DVec3, hi: DVec3, step_m: f64, color: [f32; 4], out: &mut Vec<Segment>) {
    let margin = (2.0 * step_m).min(1.0);
    let (x0, x1) = (
        ((lo.x - margin) / step_m).floor() * step_m,
        ((hi.x + margin) / step_m).ceil() * step_m,
    );
    let (z0, z1) = (
        ((lo.z - margin) / step_m).floor() * step_m,
        ((hi.z + margin) / step_m).ceil() * step_m,
    );
    let lines = ((x1 - x0) / step_m) as usize + ((z1 - z0) / step_m) as usize;
    if lines > 2000 {
        return;
    }
    let mut line = |a: [f64; 2], b: [f64; 2]| {
        out.push(Segment {
            a: [a[0] as f32, 0.0, a[1] as f32],
            width_px: 1.0,
            b: [b[0] as f32, 0.0, b[1] as f32],
            depth_bias: -1e-4,
            color,
        })
    };
    let mut x = x0;
    while x <= x1 + 1e-9 {
        line([x, z0], [x, z1]);
        x += step_m;
    }
    let mut z = z0;
    while z <= z1 + 1e-9 {
        line([x0, z], [x1, z]);
        z += step_m;
    }
}
