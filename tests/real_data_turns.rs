//! A walk, a turn and a walk on, morphed primitive by primitive (issue 12): real Bandai walks
//! turned in their middle (by half a turn and by a quarter turn, over 1.5 s, the root's path
//! bending as a walker's does) are cut there into two primitives. The 0.5 morph turns by the
//! mean of the two turns, travels as far as they do with its shoulders as wide, and unit
//! weights give each back. Skipped, with a note, without `../shared/data`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use hstmm::align::{placed_frames, prepare, root_path, Placement};
use hstmm::finish::Finishing;
use hstmm::formats::read_file;
use hstmm::hierarchy::{HierarchicalModel, HierarchyParams};
use hstmm::Motion;

/// `m` turned by `turn_rad` (counter-clockwise seen from above) over `over_s` seconds from its
/// middle frame: each frame's steps and pose turned by the angle reached then.
fn turned(m: &Motion, turn_rad: f64, over_s: f64) -> Motion {
    let path = root_path(m);
    assert_eq!(path.len(), m.frame_count());
    let mid = m.frame_count() / 2;
    let ramp = over_s * m.fps();
    let angle = |f: usize| {
        let t = ((f as f64 - mid as f64) / ramp).clamp(0.0, 1.0);
        turn_rad * t * t * (3.0 - 2.0 * t)
    };
    let mut placements = Vec::with_capacity(path.len());
    let mut root = path[0];
    for f in 0..path.len() {
        if f > 0 {
            let step = Placement {
                heading_rad: angle(f),
                offset_m: [0.0, 0.0],
            }
            .apply([path[f][0] - path[f - 1][0], path[f][1] - path[f - 1][1]]);
            root = [root[0] + step[0], root[1] + step[1]];
        }
        let spun = Placement {
            heading_rad: angle(f),
            offset_m: [0.0, 0.0],
        }
        .apply(path[f]);
        placements.push(Placement {
            heading_rad: angle(f),
            offset_m: [root[0] - spun[0], root[1] - spun[1]],
        });
    }
    placed_frames(m, &|f| placements[f])
}

/// The direction of travel over the first and the last second, radians.
fn travel_directions(m: &Motion) -> (f64, f64) {
    let path = root_path(m);
    let s = m.fps() as usize;
    let dir = |a: [f64; 2], b: [f64; 2]| (b[1] - a[1]).atan2(b[0] - a[0]);
    let n = path.len();
    (dir(path[0], path[s]), dir(path[n - 1 - s], path[n - 1]))
}

fn wrap(a: f64) -> f64 {
    hstmm::align::wrap(a)
}

#[test]
fn a_walk_turn_and_walk_on_morphs_primitive_by_primitive() {
    let Some(data) = common::shared_data("a_walk_turn_and_walk_on_morphs_primitive_by_primitive")
    else {
        return;
    };
    let walk = |s: &str| {
        read_file(&data.join(format!("bandai-walk/data/dataset-1_walk_{s}_001.bvh")))
            .unwrap()
            .1
    };
    use std::f64::consts::PI;
    let protos = vec![
        turned(&walk("normal"), PI, 1.5),
        turned(&walk("happy"), 0.5 * PI, 1.5),
    ];
    let turns: Vec<f64> = protos
        .iter()
        .map(|m| {
            let (a, b) = travel_directions(m);
            wrap(b - a)
        })
        .collect();
    let cuts: Vec<Vec<(usize, usize)>> = protos
        .iter()
        .map(|m| {
            let (n, mid) = (m.frame_count() - 1, m.frame_count() / 2);
            vec![(0, mid), (mid, n)]
        })
        .collect();
    let prepared = prepare(protos.clone(), hstmm::align::AlignMode::Auto);
    assert!(matches!(
        prepared.alignment,
        hstmm::align::Alignment::Frames(_)
    ));
    let model =
        HierarchicalModel::build(&prepared.motions, &cuts, &HierarchyParams::default()).unwrap();
    let finishing = Finishing::build(&prepared, &model, true);
    let morph = |w: &[f64]| {
        let weights = vec![w.to_vec(), w.to_vec()];
        let s = model.synthesize(&weights, &[0, 1]).unwrap();
        finishing
            .finish(&model, s, &weights, &[0, 1], &prepared.motions[0], None)
            .unwrap()
            .motion
    };
    for (k, proto) in protos.iter().enumerate() {
        let mut unit = [0.0, 0.0];
        unit[k] = 1.0;
        let back = morph(&unit);
        let worst = common::max_position_difference(&back, proto);
        assert!(worst < 1e-3, "prototype {k}: {worst} m");
    }
    let half = morph(&[0.5, 0.5]);
    let (a, b) = travel_directions(&half);
    let turn = wrap(b - a);
    let mean_turn = 0.5 * (turns[0] + turns[1]);
    let paths: Vec<f64> = protos
        .iter()
        .map(|m| hstmm::quality::measure(m, None).root_path_m)
        .collect();
    let path = hstmm::quality::measure(&half, None).root_path_m;
    let mean_path = 0.5 * (paths[0] + paths[1]);
    let (width, mean_width) = (
        common::shoulder_width(&half),
        0.5 * (common::shoulder_width(&protos[0]) + common::shoulder_width(&protos[1])),
    );
    eprintln!(
        "turns {:.0}° and {:.0}°: the 0.5 morph turns {:.0}°, travels {path:.2} m of {mean_path:.2} m, shoulders {width:.3} vs {mean_width:.3} m",
        turns[0].to_degrees(),
        turns[1].to_degrees(),
        turn.to_degrees()
    );
    assert!(
        (turn - mean_turn).abs() < 20f64.to_radians(),
        "turn {turn} vs {mean_turn}"
    );
    assert!(path >= 0.8 * mean_path, "{path} of {mean_path}");
    assert!(
        (width / mean_width - 1.0).abs() < 0.02,
        "{width} vs {mean_width}"
    );
}
