//! What the viewport shows: figures (a motion, a colour, a place) turned into the segments of
//! one frame: bones, markers, the pen trace of handwriting, and the ground grid.

use glam::DVec3;

use super::renderer::Segment;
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
}

/// Colours for figures in turn (the result is drawn in white or black).
pub const PALETTE: [[f32; 4]; 6] = [
    [0.35, 0.6, 1.0, 1.0],
    [1.0, 0.55, 0.25, 1.0],
    [0.4, 0.85, 0.45, 1.0],
    [0.9, 0.4, 0.75, 1.0],
    [0.95, 0.85, 0.3, 1.0],
    [0.5, 0.85, 0.9, 1.0],
];

/// A motion's point in the display frame (Y up).
pub fn display(motion: &Motion, p: [f64; 3]) -> DVec3 {
    match motion.up_axis {
        UpAxis::Y => DVec3::from_array(p),
        UpAxis::Z => DVec3::new(p[0], p[2], -p[1]),
    }
}

impl Figure {
    /// A figure; a marker file without edges gets those of its known marker set.
    pub fn new(mut motion: Motion, index: usize) -> Self {
        if motion.edges.is_empty() {
            motion.edges = crate::motion::marker_edges(motion.point_names());
        }
        motion.edges = drop_long_edges(&motion);
        let extent = extent(&motion);
        Self {
            motion,
            color: PALETTE[index % PALETTE.len()],
            visible: true,
            offset: DVec3::ZERO,
            highlighted: false,
            extent,
        }
    }

    /// The figure's colour for egui (legends, swatches, plot lines).
    pub fn color32(&self) -> eframe::egui::Color32 {
        let [r, g, b, _] = self.color.map(|c| (c.clamp(0.0, 1.0) * 255.0) as u8);
        eframe::egui::Color32::from_rgb(r, g, b)
    }

    /// Bounding box of all frames (display frame, offset applied).
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        self.extent
            .map(|(lo, hi)| (lo + self.offset, hi + self.offset))
    }

    /// The segments of frame `frame_idx`.
    pub fn segments(&self, frame_idx: usize, out: &mut Vec<Segment>) {
        let m = &self.motion;
        if !self.visible || m.frame_count() == 0 {
            return;
        }
        let f = frame_idx.min(m.frame_count() - 1);
        let at = |p: usize| {
            m.position(f, p)
                .map(|x| (display(m, x) + self.offset).as_vec3().to_array())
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
        for p in 0..m.point_count() {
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
        // The pen's trace so far (handwriting), and faintly what is still to be written.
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
}

/// Bounding box of (up to 200 sampled) frames of `m`, display frame.
fn extent(m: &Motion) -> Option<(DVec3, DVec3)> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    let step = (m.frame_count() / 200).max(1);
    for f in (0..m.frame_count()).step_by(step) {
        for p in 0..m.point_count() {
            if let Some(x) = m.position(f, p) {
                let d = display(m, x);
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
