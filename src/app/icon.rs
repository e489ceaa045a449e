//! The application's icon, drawn in code: two prototype figures in their colours and their
//! morph in white between them, as shaded capsules on a dark rounded square.
//! `cargo run --example assets` writes it to `assets/icon.png`, which the window uses (a test
//! checks that the file is what this code draws).

/// A figure's bones in the unit square (y down): head, spine, arms, legs.
fn bones(lean: f32, kick: f32) -> Vec<([f32; 2], [f32; 2])> {
    let hip = [0.5 + lean * 0.2, 0.6];
    let neck = [0.5 + lean * 0.6, 0.33];
    let head = [neck[0] + lean * 0.15, 0.22];
    let hand_l = [neck[0] - 0.2, 0.46 - kick * 0.1];
    let hand_r = [neck[0] + 0.22, 0.34 - kick * 0.12];
    let knee_l = [hip[0] - 0.08, 0.76];
    let foot_l = [hip[0] - 0.12, 0.92];
    let knee_r = [hip[0] + 0.1 + kick * 0.12, 0.74 - kick * 0.08];
    let foot_r = [hip[0] + 0.16 + kick * 0.24, 0.9 - kick * 0.2];
    vec![
        (head, neck),
        (neck, hip),
        (neck, hand_l),
        (neck, hand_r),
        (hip, knee_l),
        (knee_l, foot_l),
        (hip, knee_r),
        (knee_r, foot_r),
    ]
}

/// Distance from `p` to the segment `a`-`b`, and the unit vector from the segment to `p`.
fn to_segment(p: [f32; 2], a: [f32; 2], b: [f32; 2]) -> (f32, [f32; 2]) {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let ap = [p[0] - a[0], p[1] - a[1]];
    let len2 = (ab[0] * ab[0] + ab[1] * ab[1]).max(1e-12);
    let t = ((ap[0] * ab[0] + ap[1] * ab[1]) / len2).clamp(0.0, 1.0);
    let d = [ap[0] - t * ab[0], ap[1] - t * ab[1]];
    let dist = (d[0] * d[0] + d[1] * d[1]).sqrt();
    (dist, [d[0] / dist.max(1e-9), d[1] / dist.max(1e-9)])
}

/// The icon as RGBA pixels, `size` × `size`.
pub fn icon_rgba(size: u32) -> Vec<u8> {
    let n = size as usize;
    let mut rgba = vec![0u8; n * n * 4];
    let figures: [(f32, f32, f32, [f32; 3]); 3] = [
        (-0.24, 0.2, -0.22, [0.35, 0.6, 1.0]),
        (0.24, 1.0, 0.22, [1.0, 0.55, 0.25]),
        (0.0, 0.6, 0.0, [0.95, 0.95, 0.95]),
    ];
    let radius = 0.028;
    for y in 0..n {
        for x in 0..n {
            let p = [(x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32];
            // A rounded square: distance outside a square of half side 0.5 - r with corners r.
            let r = 0.18;
            let q = [
                ((p[0] - 0.5).abs() - (0.5 - r)).max(0.0),
                ((p[1] - 0.5).abs() - (0.5 - r)).max(0.0),
            ];
            let outside = (q[0] * q[0] + q[1] * q[1]).sqrt() - r;
            let cover = (0.5 - outside * n as f32).clamp(0.0, 1.0);
            let shade = 0.16 + 0.1 * (1.0 - p[1]);
            let mut colour = [shade * 0.8, shade * 0.85, shade * 1.1];
            for &(shift, kick, lean, tint) in &figures {
                let mut best = (f32::INFINITY, [0.0, 0.0]);
                // Each figure at 60 % of the square, side by side.
                let place = |q: [f32; 2]| {
                    [
                        0.5 + (q[0] - 0.5) * 0.6 + shift,
                        0.52 + (q[1] - 0.55) * 0.72,
                    ]
                };
                for (a, b) in bones(lean, kick) {
                    let (a, b) = (place(a), place(b));
                    let hit = to_segment(p, a, b);
                    if hit.0 < best.0 {
                        best = hit;
                    }
                }
                let inside = ((radius - best.0) * n as f32 + 0.5).clamp(0.0, 1.0);
                if inside > 0.0 {
                    let k = (best.0 / radius).min(1.0);
                    let nz = (1.0 - k * k).max(0.0).sqrt();
                    let normal = [best.1[0] * k, -best.1[1] * k, nz];
                    let light = [-0.45f32, 0.6, 0.65];
                    let l =
                        (light[0] * light[0] + light[1] * light[1] + light[2] * light[2]).sqrt();
                    let diffuse =
                        ((normal[0] * light[0] + normal[1] * light[1] + normal[2] * light[2]) / l)
                            .max(0.0);
                    for c in 0..3 {
                        let lit = tint[c] * (0.42 + 0.58 * diffuse);
                        colour[c] += (lit - colour[c]) * inside;
                    }
                }
            }
            let i = (y * n + x) * 4;
            for c in 0..3 {
                rgba[i + c] = (colour[c].clamp(0.0, 1.0) * 255.0).round() as u8;
            }
            rgba[i + 3] = (cover * 255.0).round() as u8;
        }
    }
    rgba
}

/// The icon's size in `assets/icon.png`.
pub const ICON_PX: u32 = 256;

/// The window icon from `assets/icon.png` (`None` if it cannot be decoded).
pub fn window_icon() -> Option<eframe::egui::IconData> {
    eframe::icon_data::from_png_bytes(include_bytes!("../../assets/icon.png")).ok()
}
