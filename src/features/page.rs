//! The page writing lies on, found as the robot's mapping finds its drawing plane (section
//! 5.2, eq. 11: the least principal direction of the pen-down positions), and κ of writing
//! with the pen lifted off it while up, in the recording's axes or in the page's own.
//!
//! A word written on a tablet, on a board in front of the writer or on a page turned on the
//! desk is the same movement; in the recording's axes it is not (the segmentation's key
//! features are zero velocities per coordinate, its alignment compares coordinates). In the
//! page's axes (across the line the way the writing goes, up the page, off it) it is.

use glam::DVec3;

use crate::linalg::principal_components;

/// How far the pen is lifted off the page while it is up, as a fraction of the writing's
/// spread (the RMS distance of the pen-down positions from their mean). On the UNIPEN words
/// of two writers segmented across writers (`tests/real_data_words.rs`, README) 0 / 0.1 /
/// 0.2 / **0.3** / 0.5 / 1 / 2 give 78.9 / 83.9 / 87.5 / **88.6** / 90.4 / 87.9 / 83.2 % of the
/// boundaries right, learning from the batch 90.7 / 94.6 / 96.8 / **95.0** / 96.1 / 88.6 /
/// 88.6 %: a plateau from 0.2 to 0.5, of which this is the middle, not the best.
pub const PEN_LIFT_OF_SPREAD: f64 = 0.3;

/// The pen-up positions' mean distance from the page says which side the pen lifts to when
/// it is this many times the pen-down positions' RMS distance from it (the page's noise)...
const LIFT_SEEN_OVER_NOISE: f64 = 3.0;
/// ... and at least this fraction of the writing's spread (a tablet's pen-up samples, where
/// it has any, are on the page).
const LIFT_SEEN_OF_SPREAD: f64 = 0.01;
/// The writing goes the way its pen-down positions drift with time (least squares) when they
/// drift by at least this many times their spread from the first pen-down sample to the last.
/// Every one of the 969 UNIPEN words of the two writers drifts 2.0 to 4 times (median 3.1), a
/// loop traced twice in place 0.95 times. Less, and the writing is read horizontally on a
/// standing page, along its longest direction on a flat one.
const DRIFT_OF_SPREAD: f64 = 1.5;

/// A page whose normal is within this cosine of the recording's up axis lies flat (a desk, a
/// tablet recorded from above), else it stands (a board, an easel, a tablet's own axes).
const FLAT_COS: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// `d` or `-d`, whichever has its largest coordinate positive.
fn largest_positive(d: DVec3) -> DVec3 {
    let a = d.to_array();
    let largest = (0..3)
        .max_by(|&i, &j| a[i].abs().total_cmp(&a[j].abs()))
        .unwrap_or(0);
    d * a[largest].signum()
}

/// The axes of the page one κ point writes on, in the recording's coordinates: a right-handed
/// frame with `up = off × across`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PageAxes {
    /// The mean of the pen-down positions.
    pub origin: DVec3,
    /// Along the line, the way the writing goes: the least-squares drift of the pen-down
    /// positions with time, in the page.
    pub across: DVec3,
    /// Up the page.
    pub up: DVec3,
    /// Off the page, to the side the writer sees it from: where the recording shows the pen
    /// lifted off it (a motion capture of a pen), that side; else a standing page is seen
    /// the way its `up` points up (a board; a tablet, whose y is up), one lying flat from
    /// above.
    pub off: DVec3,
    /// The RMS distance of the pen-down positions from `origin`.
    pub spread: f64,
}

/// The page of `positions` (one a frame) where `pen_down`, in a recording whose up axis is
/// `world_up`; `None` with fewer than three pen-down samples or none apart.
pub fn page_axes(positions: &[DVec3], pen_down: &[bool], world_up: DVec3) -> Option<PageAxes> {
    let frames = positions.len().min(pen_down.len());
    let down: Vec<usize> = (0..frames).filter(|&f| pen_down[f]).collect();
    if down.len() < 3 {
        return None;
    }
    let on_page: Vec<DVec3> = down.iter().map(|&f| positions[f]).collect();
    let (origin, variances, directions) = principal_components(&on_page);
    let spread = variances.iter().sum::<f64>().max(0.0).sqrt();
    if !(spread.is_finite() && spread > 0.0) {
        return None;
    }
    let normal = directions[2];
    // Least-squares drift with time (per frame), in the page.
    let mean_f = down.iter().sum::<usize>() as f64 / down.len() as f64;
    let (mut covariance, mut variance) = (DVec3::ZERO, 0.0);
    for (&f, &p) in down.iter().zip(&on_page) {
        let t = f as f64 - mean_f;
        covariance += (p - origin) * t;
        variance += t * t;
    }
    let slope = covariance / variance.max(f64::MIN_POSITIVE);
    let slope = slope - normal * slope.dot(normal);
    let duration = (down[down.len() - 1] - down[0]) as f64;
    let drift = (slope.length() * duration >= DRIFT_OF_SPREAD * spread).then(|| slope.normalize());
    let standing = normal.dot(world_up).abs() < FLAT_COS;
    let noise = variances[2].max(0.0).sqrt();
    let up_frames: Vec<usize> = (0..frames).filter(|&f| !pen_down[f]).collect();
    let lifted = up_frames
        .iter()
        .map(|&f| (positions[f] - origin).dot(normal))
        .sum::<f64>()
        / up_frames.len().max(1) as f64;
    let side = if lifted.abs() > (LIFT_SEEN_OVER_NOISE * noise).max(LIFT_SEEN_OF_SPREAD * spread) {
        lifted
    } else {
        match drift {
            Some(across) if standing => normal.cross(across).dot(world_up),
            // Written in place on a standing page: which side it is seen from is unknown.
            None if standing => largest_positive(normal).dot(normal),
            _ => normal.dot(world_up),
        }
    };
    let off = if side < 0.0 { -normal } else { normal };
    let across = match drift {
        Some(across) => across,
        // Horizontal, so that the page's up is as near the recording's as it can be.
        None if standing => world_up.cross(off).normalize(),
        None => largest_positive(directions[0]),
    };
    Some(PageAxes {
        origin,
        across,
        up: off.cross(across).normalize(),
        off,
        spread,
    })
}

/// κ point `point`'s positions (`dims` coordinates a frame, three a point).
fn point_positions(kappa: &[f64], dims: usize, point: usize) -> Vec<DVec3> {
    kappa
        .chunks_exact(dims.max(1))
        .map(|v| DVec3::new(v[point * 3], v[point * 3 + 1], v[point * 3 + 2]))
        .collect()
}

/// Whether the pen is both down and up somewhere in the first `frames`.
fn pen_changes(pen_down: &[bool], frames: usize) -> bool {
    let known = &pen_down[..frames.min(pen_down.len())];
    let down = known.iter().filter(|d| **d).count();
    down > 0 && down < known.len()
}

/// Each κ point (`dims` coordinates a frame, three a point) that has a page ([`page_axes`]),
/// with it.
fn point_pages(
    kappa: &[f64],
    dims: usize,
    pen_down: &[bool],
    world_up: DVec3,
) -> Vec<(usize, PageAxes)> {
    (0..dims / 3)
        .filter_map(|point| {
            let page = page_axes(&point_positions(kappa, dims, point), pen_down, world_up)?;
            Some((point, page))
        })
        .collect()
}

/// Moves κ point `point` by [`PEN_LIFT_OF_SPREAD`] of its page's spread along `off` in the
/// frames where `pen_down` is false.
fn lift_point(kappa: &mut [f64], dims: usize, point: usize, page: &PageAxes, pen_down: &[bool]) {
    let lift = page.off * (PEN_LIFT_OF_SPREAD * page.spread);
    for (values, _) in kappa
        .chunks_exact_mut(dims)
        .zip(pen_down)
        .filter(|(_, down)| !**down)
    {
        for (v, l) in values[point * 3..point * 3 + 3]
            .iter_mut()
            .zip(lift.to_array())
        {
            *v += l;
        }
    }
}

/// Lifts each point of κ (`dims` coordinates a frame, three a point) off its page
/// ([`page_axes`], in a recording whose up axis is `world_up`) where `pen_down` is false, by
/// [`PEN_LIFT_OF_SPREAD`] of its spread along `off`, in the recording's axes. A pen position
/// alone cannot tell a stroke from the pen's travel above the page to the next one, nor the
/// end of a word from a pen lift inside it; the lifted coordinate does, in the key features
/// and the alignment alike, and keeps κ a position in metres. Nothing is lifted when the pen
/// is never down or never up.
pub fn lift_pen_ups(kappa: &mut [f64], dims: usize, pen_down: &[bool], world_up: DVec3) {
    let frames = kappa.len() / dims.max(1);
    if !pen_changes(pen_down, frames) {
        return;
    }
    for (point, page) in point_pages(kappa, dims, pen_down, world_up) {
        lift_point(kappa, dims, point, &page, pen_down);
    }
}

/// κ (`dims` coordinates a frame, three a point) in each point's page axes ([`page_axes`]):
/// across, up and off the page from the pen-down positions' mean, lifted off it as
/// [`lift_pen_ups`] lifts it. A point with no page ([`page_axes`] is `None`) keeps the
/// recording's axes.
pub fn in_page_axes(kappa: &mut [f64], dims: usize, pen_down: &[bool], world_up: DVec3) {
    let frames = kappa.len() / dims.max(1);
    let lifts = pen_changes(pen_down, frames);
    for (point, page) in point_pages(kappa, dims, pen_down, world_up) {
        if lifts {
            lift_point(kappa, dims, point, &page, pen_down);
        }
        for values in kappa.chunks_exact_mut(dims) {
            let p = &mut values[point * 3..point * 3 + 3];
            let at = DVec3::new(p[0], p[1], p[2]) - page.origin;
            [p[0], p[1], p[2]] = [at.dot(page.across), at.dot(page.up), at.dot(page.off)];
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]

    use glam::{DMat3, DQuat};

    use super::*;
    use crate::features::{parse_point_specs, reduced_trajectory_in, KappaFrame};
    use crate::motion::{Motion, UpAxis};

    /// A line of writing on a tablet (x right, y up the page): a wave travelling right at
    /// 20 cm/s, the pen up for frames 20-29 and 55-59, `lift_m` above the page meanwhile;
    /// every position turned by `page_from_tablet` in a recording whose up axis is `up`.
    fn written(page_from_tablet: DMat3, up: UpAxis, lift_m: f64) -> Motion {
        let frames = 80;
        let down: Vec<bool> = (0..frames)
            .map(|f| !(20..30).contains(&f) && !(55..60).contains(&f))
            .collect();
        let positions: Vec<f64> = (0..frames)
            .flat_map(|f| {
                let on_tablet = DVec3::new(
                    0.002 * f as f64 + 0.3,
                    0.01 * (0.3 * f as f64).sin() - 0.2,
                    if down[f] { 0.0 } else { lift_m },
                );
                (page_from_tablet * on_tablet).to_array()
            })
            .collect();
        let mut m = Motion::new("line", 100.0, vec!["pen".into()], positions, None)
            .unwrap()
            .with_pen_down(down)
            .unwrap();
        m.up_axis = up;
        m
    }

    fn kappa(m: &Motion, frame: KappaFrame) -> Vec<f64> {
        let specs = parse_point_specs(m, &["pen"]).unwrap();
        reduced_trajectory_in(m, &specs, frame).unwrap()
    }

    fn close(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9)
    }

    /// The tablet, the tablet turned 30° on the desk, a board in front of a writer standing at
    /// −y (z up), the tablet lying on a desk seen from above in a z-up capture, an easel
    /// leaning back 35°.
    fn pages() -> Vec<(&'static str, DMat3, UpAxis)> {
        let board = DMat3::from_cols(DVec3::X, DVec3::Z, -DVec3::Y);
        vec![
            ("tablet", DMat3::IDENTITY, UpAxis::Y),
            (
                "turned",
                DMat3::from_rotation_z(30f64.to_radians()),
                UpAxis::Y,
            ),
            ("board", board, UpAxis::Z),
            ("desk", DMat3::IDENTITY, UpAxis::Z),
            (
                "easel",
                DMat3::from_quat(DQuat::from_rotation_x(-35f64.to_radians())) * board,
                UpAxis::Z,
            ),
        ]
    }

    fn axes_of(m: &Motion) -> PageAxes {
        let positions: Vec<DVec3> = m
            .positions_m()
            .chunks_exact(3)
            .map(DVec3::from_slice)
            .collect();
        page_axes(&positions, m.pen_down().unwrap(), m.up_axis.vector()).unwrap()
    }

    #[test]
    fn a_line_has_the_same_page_coordinates_on_any_page() {
        let on_tablet = written(DMat3::IDENTITY, UpAxis::Y, 0.0);
        let tablet = kappa(&on_tablet, KappaFrame::Page);
        let tablet_axes = axes_of(&on_tablet);
        // Across the tablet (the wave's drift tilts it a little), up it and off it.
        assert!(
            tablet_axes.across.distance(DVec3::X) < 0.01,
            "{tablet_axes:?}"
        );
        assert!(
            tablet_axes.off.distance(DVec3::Z) < 1e-12,
            "{tablet_axes:?}"
        );
        for (name, turn, up) in pages() {
            let m = written(turn, up, 0.0);
            assert!(close(&kappa(&m, KappaFrame::Page), &tablet), "{name}");
            let page = axes_of(&m);
            for (axis, on_tablet) in [
                (page.across, tablet_axes.across),
                (page.up, tablet_axes.up),
                (page.off, tablet_axes.off),
            ] {
                assert!(axis.distance(turn * on_tablet) < 1e-9, "{name}: {page:?}");
            }
            assert!(page.off.cross(page.across).distance(page.up) < 1e-12);
        }
        // Off the page: the lift while the pen is up, nothing while it is down.
        for f in 0..80 {
            let lifted = (20..30).contains(&f) || (55..60).contains(&f);
            let expected = if lifted {
                PEN_LIFT_OF_SPREAD * tablet_axes.spread
            } else {
                0.0
            };
            assert!((tablet[f * 3 + 2] - expected).abs() < 1e-9, "frame {f}");
        }
        assert!(tablet[79 * 3] - tablet[0] > 0.15);
    }

    #[test]
    fn in_the_recording_axes_the_pen_is_lifted_along_the_page_normal() {
        let flat = kappa(&written(DMat3::IDENTITY, UpAxis::Y, 0.0), KappaFrame::World);
        let spread_lift = flat[25 * 3 + 2];
        assert!(spread_lift > 0.0);
        for (name, turn, up) in pages() {
            let m = written(turn, up, 0.0);
            let expected: Vec<f64> = flat
                .chunks_exact(3)
                .flat_map(|p| (turn * DVec3::from_slice(p)).to_array())
                .collect();
            assert!(close(&kappa(&m, KappaFrame::World), &expected), "{name}");
        }
    }

    #[test]
    fn a_recorded_pen_lift_says_which_side_the_page_is_seen_from() {
        // Turned upside down about x: the page's y points down, which a standing page's up
        // would say is the writer's side seen from behind; the pen lifting to −z says not.
        let upside_down = DMat3::from_rotation_x(std::f64::consts::PI);
        let seen =
            |lift_m: f64, turn: DMat3| kappa(&written(turn, UpAxis::Y, lift_m), KappaFrame::Page);
        let lifting = seen(0.01, DMat3::IDENTITY);
        assert!(close(&seen(0.01, upside_down), &lifting));
        // Without a recorded lift the up axis decides, and the page is read upside down.
        let upright = seen(0.0, DMat3::IDENTITY);
        let read = seen(0.0, upside_down);
        assert!(!close(&read, &upright));
        for (a, b) in read.chunks_exact(3).zip(upright.chunks_exact(3)) {
            assert!((a[0] - b[0]).abs() < 1e-9 && (a[1] + b[1]).abs() < 1e-9);
        }
    }

    #[test]
    fn nothing_is_lifted_when_the_pen_never_changes() {
        for down in [true, false] {
            let m = written(DMat3::IDENTITY, UpAxis::Y, 0.0)
                .with_pen_down(vec![down; 80])
                .unwrap();
            assert_eq!(kappa(&m, KappaFrame::World), m.positions_m().to_vec());
        }
    }

    #[test]
    fn a_letter_written_in_place_on_a_standing_page_is_read_horizontally() {
        // An ellipse twice as wide as high, traced twice without moving on.
        let positions: Vec<DVec3> = (0..100)
            .map(|f| {
                let a = std::f64::consts::TAU * f as f64 / 50.0;
                DVec3::new(0.02 * a.cos(), 0.01 * a.sin(), 0.0)
            })
            .collect();
        let page = page_axes(&positions, &[true; 100], DVec3::Y).unwrap();
        assert!(page.across.distance(DVec3::X) < 1e-6, "{page:?}");
        assert!(page.off.distance(DVec3::Z) < 1e-9, "{page:?}");
        assert!(page_axes(&positions[..2], &[true; 2], DVec3::Y).is_none());
        assert!(page_axes(&[DVec3::ONE; 10], &[true; 10], DVec3::Y).is_none());
    }
}
