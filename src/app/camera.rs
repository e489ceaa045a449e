//! The orbit camera: yaw and pitch about a target, a distance; drag to orbit, right/middle drag
//! to pan, scroll to zoom, and "frame all" for a bounding box. Pure maths on glam types.

use glam::{DMat4, DVec3};

use crate::editor::project::View;

/// Camera state (stored in the project's view).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    pub yaw: f64,
    pub pitch: f64,
    pub distance_m: f64,
    pub target: DVec3,
    /// Vertical field of view.
    pub fov_y: f64,
}

impl OrbitCamera {
    pub fn from_view(view: &View) -> Self {
        Self {
            yaw: view.yaw,
            pitch: view.pitch,
            distance_m: view.distance_m.max(0.05),
            target: DVec3::from_array(view.target),
            fov_y: 0.8,
        }
    }

    pub fn store(&self, view: &mut View) {
        view.yaw = self.yaw;
        view.pitch = self.pitch;
        view.distance_m = self.distance_m;
        view.target = self.target.to_array();
    }

    /// Where the camera is (Y up).
    pub fn eye(&self) -> DVec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + self.distance_m * DVec3::new(cp * cy, sp, cp * sy)
    }

    /// clip_from_world for an aspect ratio (width / height).
    pub fn clip_from_world(&self, aspect: f64) -> DMat4 {
        let view = glam::dcamera::rh::view::look_at_mat4(self.eye(), self.target, DVec3::Y);
        let near = (self.distance_m * 0.01).max(0.005);
        let far = self.distance_m * 20.0 + 50.0;
        // wgpu's clip space: z in [0, 1], y up.
        glam::dcamera::rh::proj::directx::perspective(self.fov_y, aspect.max(0.01), near, far)
            * view
    }

    /// Orbit by a drag of `dx`, `dy` pixels.
    pub fn orbit(&mut self, dx: f64, dy: f64) {
        self.yaw += dx * 0.008;
        self.pitch = (self.pitch + dy * 0.008).clamp(-1.5, 1.5);
    }

    /// Pan the target by a drag of `dx`, `dy` pixels in a viewport `height_px` tall.
    pub fn pan(&mut self, dx: f64, dy: f64, height_px: f64) {
        let per_px = 2.0 * self.distance_m * (self.fov_y * 0.5).tan() / height_px.max(1.0);
        let forward = (self.target - self.eye()).normalize_or_zero();
        let right = forward.cross(DVec3::Y).normalize_or_zero();
        let up = right.cross(forward);
        self.target += (-dx * right + dy * up) * per_px;
    }

    /// Zoom by scroll `amount` (positive: closer).
    pub fn zoom(&mut self, amount: f64) {
        self.distance_m = (self.distance_m * (-amount * 0.002).exp()).clamp(0.05, 500.0);
    }

    /// Looks at the box `lo..hi` from the current direction, as close as keeps its eight
    /// corners inside `fill` of the view (1: the edges) at `aspect` (width / height): the
    /// projected box, not a sphere around it, so that it fills the view.
    pub fn frame_tight(&mut self, lo: DVec3, hi: DVec3, aspect: f64, fill: f64) {
        if !(lo.is_finite() && hi.is_finite()) || hi.cmplt(lo).any() {
            return;
        }
        self.target = (lo + hi) * 0.5;
        let corners: Vec<DVec3> = (0..8)
            .map(|i| {
                DVec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                )
            })
            .collect();
        let fits = |camera: &OrbitCamera| {
            let m = camera.clip_from_world(aspect);
            corners.iter().all(|c| {
                let p = m * c.extend(1.0);
                p.w > 1e-6 && (p.x / p.w).abs() <= fill && (p.y / p.w).abs() <= fill
            })
        };
        // Fitting gets no worse farther away: bisect the distance.
        let (mut near, mut far) = (0.05_f64, 1000.0_f64);
        let mut probe = *self;
        for _ in 0..50 {
            probe.distance_m = (near * far).sqrt();
            if fits(&probe) {
                far = probe.distance_m;
            } else {
                near = probe.distance_m;
            }
        }
        self.distance_m = far;
    }

    /// Moves the target `rate` of the way (per second, over `dt_s`) towards `point`, keeping the
    /// direction and distance (following a figure that moves).
    pub fn follow(&mut self, point: DVec3, dt_s: f64, rate_per_s: f64) {
        if !point.is_finite() {
            return;
        }
        let a = 1.0 - (-rate_per_s * dt_s.max(0.0)).exp();
        self.target += (point - self.target) * a;
    }

    /// Looks at the box `lo..hi` so that it fills the view.
    pub fn frame(&mut self, lo: DVec3, hi: DVec3) {
        if !(lo.is_finite() && hi.is_finite()) || hi.cmplt(lo).any() {
            return;
        }
        self.target = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(0.05);
        self.distance_m = radius / (self.fov_y * 0.5).sin() * 1.1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn framing_puts_the_box_in_view() {
        let mut c = OrbitCamera::from_view(&View::default());
        c.frame(DVec3::new(-1.0, 0.0, -1.0), DVec3::new(3.0, 1.8, 1.0));
        let m = c.clip_from_world(1.6);
        for corner in [
            DVec3::new(-1.0, 0.0, -1.0),
            DVec3::new(3.0, 1.8, 1.0),
            DVec3::new(3.0, 0.0, -1.0),
        ] {
            let p = m * corner.extend(1.0);
            let ndc = p.truncate() / p.w;
            assert!(
                p.w > 0.0 && ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0,
                "{corner} -> {ndc}"
            );
        }
        // Tight framing fills the view: some corner reaches its edge.
        let mut tight = c;
        tight.frame_tight(
            DVec3::new(-1.0, 0.0, -1.0),
            DVec3::new(3.0, 1.8, 1.0),
            1.6,
            0.9,
        );
        assert!(tight.distance_m < c.distance_m);
        let m = tight.clip_from_world(1.6);
        let reach = (0..8)
            .map(|i| {
                let corner = DVec3::new(
                    if i & 1 == 0 { -1.0 } else { 3.0 },
                    if i & 2 == 0 { 0.0 } else { 1.8 },
                    if i & 4 == 0 { -1.0 } else { 1.0 },
                );
                let p = m * corner.extend(1.0);
                (p.x / p.w).abs().max((p.y / p.w).abs())
            })
            .fold(0.0, f64::max);
        assert!((reach - 0.9).abs() < 1e-3, "{reach}");
        let mut follow = tight;
        follow.follow(DVec3::new(10.0, 0.0, 0.0), 1.0, 100.0);
        assert!((follow.target - DVec3::new(10.0, 0.0, 0.0)).length() < 1e-6);
        let before = c.distance_m;
        c.zoom(100.0);
        assert!(c.distance_m < before);
        c.orbit(0.0, 10_000.0);
        assert!(c.pitch <= 1.5);
    }
}
