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
        let before = c.distance_m;
        c.zoom(100.0);
        assert!(c.distance_m < before);
        c.orbit(0.0, 10_000.0);
        assert!(c.pitch <= 1.5);
    }
}
