//! Imitation on the PA-10 (section 5.2): kinematics against an independent DH implementation,
//! the null-space step against a general constrained optimiser, real handwriting retargeted.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use glam::DVec3;
use hstmm::formats::read_file;
use hstmm::robot::arm::{Arm, Joints, JOINTS};
use hstmm::robot::execution::{step, StepProblem};
use hstmm::robot::posture::robot_elbow_normal;
use hstmm::robot::{retarget, ArmMarkers, RetargetParams};
use hstmm::Motion;

/// Forward kinematics straight from the DH table of pa10.md with 4x4 matrices.
fn independent_fk(q: &Joints) -> [f64; 3] {
    let alpha = [-90.0f64, 90.0, -90.0, 90.0, -90.0, 90.0, 0.0];
    let d = [0.315, 0.0, 0.45, 0.0, 0.5, 0.0, 0.08];
    let mut t = [[0.0f64; 4]; 4];
    for (i, row) in t.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for i in 0..7 {
        let (ct, st) = (q[i].cos(), q[i].sin());
        let (ca, sa) = (alpha[i].to_radians().cos(), alpha[i].to_radians().sin());
        let a = [
            [ct, -st * ca, st * sa, 0.0],
            [st, ct * ca, -ct * sa, 0.0],
            [0.0, sa, ca, d[i]],
            [0.0, 0.0, 0.0, 1.0],
        ];
        let mut n = [[0.0; 4]; 4];
        for r in 0..4 {
            for c in 0..4 {
                n[r][c] = (0..4).map(|k| t[r][k] * a[k][c]).sum();
            }
        }
        t = n;
    }
    [t[0][3], t[1][3], t[2][3]]
}

fn pen_path(m: &Motion) -> Vec<DVec3> {
    (0..m.frame_count())
        .map(|f| DVec3::from_array(m.position(f, 0).unwrap()))
        .collect()
}

/// Arm markers for a pen path, made by our code: the writer's right shoulder 35 cm above and in
/// front of the word's start, the left 35 cm to its left, the elbow swinging out as the pen moves
/// along the line and in as it moves up (a forearm pivoting about the elbow).
fn writer_markers(pen: &[DVec3]) -> ArmMarkers {
    let start = pen[0];
    let right = start + DVec3::new(0.05, -0.05, 0.35);
    let left = right + DVec3::new(-0.35, 0.0, 0.0);
    let elbow = pen
        .iter()
        .map(|p| {
            let d = *p - start;
            right + DVec3::new(0.1 + 4.0 * d.x, -0.28 + 2.0 * d.y, -0.05 - 3.0 * d.y)
        })
        .collect();
    ArmMarkers {
        left_shoulder: vec![left; pen.len()],
        right_shoulder: vec![right; pen.len()],
        elbow,
        hand: None,
    }
}

fn check_retargeting(
    pen: &[DVec3],
    alpha: f64,
    markers: Option<&ArmMarkers>,
) -> hstmm::robot::Retargeting {
    let params = RetargetParams {
        alpha,
        ..RetargetParams::default()
    };
    let r = retarget(pen, markers, &params).unwrap();
    assert_eq!(r.default_posture, markers.is_none());
    assert!(
        r.unreachable.is_empty(),
        "{:?}",
        &r.unreachable[..r.unreachable.len().min(3)]
    );
    assert!(r.limits_ok);
    let arm = Arm::default();
    for (i, (q, target)) in r.joints.iter().zip(&r.targets).enumerate() {
        let p = independent_fk(q);
        let err =
            ((p[0] - target.x).powi(2) + (p[1] - target.y).powi(2) + (p[2] - target.z).powi(2))
                .sqrt();
        assert!(err < 1e-6, "sample {i}: {err} m");
        assert!(arm.within_limits(q));
    }
    // ζ* is the input path up to rotation, translation and one scale factor.
    for (a, b) in [
        (0usize, pen.len() / 3),
        (pen.len() / 4, pen.len() - 1),
        (5, pen.len() / 2),
    ] {
        let ratio = (r.targets[a] - r.targets[b]).length() / (pen[a] - pen[b]).length();
        assert!(
            (ratio - r.scale).abs() < 1e-9 * r.scale.max(1.0),
            "{ratio} vs {}",
            r.scale
        );
    }
    r
}

#[test]
fn fk_matches_an_independent_dh_implementation() {
    let arm = Arm::default();
    let mut s = 3u64;
    for _ in 0..200 {
        let mut q = [0.0; JOINTS];
        for (j, v) in q.iter_mut().enumerate() {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            *v = ((s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * arm.links[j].limit_rad;
        }
        let a = arm.end_effector(&q);
        let b = independent_fk(&q);
        assert!((a - DVec3::from_array(b)).length() < 1e-12);
    }
}

/// A general constrained optimiser for eq. 18-19: quadratic penalty on the position with a rising
/// weight, each stage by gradient descent with finite differences and backtracking.
fn general_optimiser(arm: &Arm, previous: &Joints, problem: &StepProblem) -> (Joints, f64) {
    let rho = |q: &Joints| {
        let e = robot_elbow_normal(arm, q, problem.left_shoulder, problem.p) - problem.e_d;
        e.length_squared()
            + problem.alpha
                * q.iter()
                    .zip(previous)
                    .map(|(a, b)| (a - b).powi(2))
                    .sum::<f64>()
    };
    let mut q = *previous;
    for mu in [1e2, 1e4, 1e6, 1e8, 1e10] {
        let f = |q: &Joints| rho(q) + mu * (arm.end_effector(q) - problem.target).length_squared();
        for _ in 0..3000 {
            let mut g = [0.0; JOINTS];
            for j in 0..JOINTS {
                let h = 1e-7;
                let (mut a, mut b) = (q, q);
                a[j] += h;
                b[j] -= h;
                g[j] = (f(&a) - f(&b)) / (2.0 * h);
            }
            let norm: f64 = g.iter().map(|v| v * v).sum::<f64>().sqrt();
            if norm < 1e-12 {
                break;
            }
            let mut t = 1.0 / norm;
            let f0 = f(&q);
            loop {
                let mut c = q;
                for j in 0..JOINTS {
                    c[j] -= t * g[j];
                }
                if f(&c) < f0 {
                    q = c;
                    break;
                }
                t *= 0.5;
                if t < 1e-16 {
                    break;
                }
            }
        }
    }
    (q, rho(&q))
}

#[test]
fn null_space_step_finds_the_constrained_minimum() {
    let arm = Arm::default();
    let mut s = 11u64;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for trial in 0..6 {
        let previous: Joints = [
            0.2 * rnd(),
            0.6 + 0.3 * rnd(),
            0.3 * rnd(),
            1.3 + 0.3 * rnd(),
            0.3 * rnd(),
            0.8 + 0.3 * rnd(),
            0.3 * rnd(),
        ];
        let start = arm.end_effector(&previous);
        let target = start + DVec3::new(0.02 * rnd(), 0.02 * rnd(), 0.02 * rnd());
        let problem = StepProblem {
            target,
            e_d: DVec3::new(0.3 * rnd(), 1.0, 0.3 * rnd()).normalize(),
            left_shoulder: DVec3::new(0.0, 0.35, 0.315),
            p: start,
            alpha: 0.05,
        };
        let ours = step(&arm, &previous, &problem);
        assert!(
            ours.position_error_m < 1e-9,
            "trial {trial}: {}",
            ours.position_error_m
        );
        let rho = |q: &Joints| {
            let e = robot_elbow_normal(&arm, q, problem.left_shoulder, problem.p) - problem.e_d;
            e.length_squared()
                + problem.alpha
                    * q.iter()
                        .zip(&previous)
                        .map(|(a, b)| (a - b).powi(2))
                        .sum::<f64>()
        };
        let (theirs, theirs_cost) = general_optimiser(&arm, &previous, &problem);
        assert!((arm.end_effector(&theirs) - target).length() < 1e-4);
        let our_cost = rho(&ours.q);
        assert!(
            our_cost <= theirs_cost * (1.0 + 1e-3) + 1e-9,
            "trial {trial}: ours {our_cost} vs general {theirs_cost}"
        );
    }
}

#[test]
fn real_handwriting_is_written_exactly_within_limits() {
    let Some(data) = common::shared_data("real_handwriting_is_written_exactly_within_limits")
    else {
        return;
    };
    let (_, hotel) = read_file(&data.join("unipen/data/6/sie/word/gsaa/gsaa1007.dat")).unwrap();
    assert_eq!(hotel.labels[0].text, "Hotel");
    check_retargeting(&pen_path(&hotel), 0.01, None);
    check_retargeting(
        &pen_path(&hotel),
        0.01,
        Some(&writer_markers(&pen_path(&hotel))),
    );
}

/// The largest joint step and the mean elbow error for α = 0.001, 0.01, 0.1, 1 (Fig. 16).
fn alpha_sweep(pen: &[DVec3], markers: Option<&ArmMarkers>, what: &str) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    for alpha in [0.001, 0.01, 0.1, 1.0] {
        let r = check_retargeting(pen, alpha, markers);
        let max_step = r.joint_velocity.iter().cloned().fold(0.0, f64::max);
        let mean_elbow = r.elbow_error.iter().sum::<f64>() / r.elbow_error.len() as f64;
        eprintln!(
            "{what}, alpha {alpha}: largest joint step {max_step:.4} rad, mean elbow error {mean_elbow:.4}"
        );
        if let Some(&(s, e)) = out.last() {
            assert!(
                max_step < s,
                "{what}, alpha {alpha}: joint step {max_step} not below {s}"
            );
            assert!(
                mean_elbow > e,
                "{what}, alpha {alpha}: elbow error {mean_elbow} not above {e}"
            );
        }
        out.push((max_step, mean_elbow));
    }
    out
}

/// The "Hotel" of both writers.
fn hotels(data: &std::path::Path) -> Vec<(&'static str, Vec<DVec3>)> {
    ["gsaa/gsaa1007.dat", "htca/htca1007.dat"]
        .iter()
        .map(|f| {
            let (_, m) = read_file(&data.join("unipen/data/6/sie/word").join(f)).unwrap();
            assert_eq!(m.labels[0].text, "Hotel");
            (*f, pen_path(&m))
        })
        .collect()
}

#[test]
fn alpha_trades_joint_velocity_for_elbow_error() {
    let Some(data) = common::shared_data("alpha_trades_joint_velocity_for_elbow_error") else {
        return;
    };
    for (file, pen) in hotels(&data) {
        let markers = writer_markers(&pen);
        alpha_sweep(&pen, Some(&markers), &format!("{file} with arm markers"));
        alpha_sweep(&pen, None, &format!("{file} without arm markers"));
    }
}

#[test]
fn the_arm_starts_at_the_first_samples_optimum_without_a_jolt() {
    let Some(data) =
        common::shared_data("the_arm_starts_at_the_first_samples_optimum_without_a_jolt")
    else {
        return;
    };
    for (file, pen) in hotels(&data) {
        for alpha in [0.01, 0.1, 1.0] {
            let r = check_retargeting(&pen, alpha, None);
            assert!(r.start.converged, "{file}, α {alpha}: {:?}", r.start);
            assert!(r.start.cost <= r.start.cost_before + 1e-15, "{:?}", r.start);
            let overall = r.joint_velocity.iter().cloned().fold(0.0, f64::max);
            let after = r.joint_velocity[11..].iter().cloned().fold(0.0, f64::max);
            let first: Vec<String> = r.joint_velocity[1..7]
                .iter()
                .map(|v| format!("{v:.3}"))
                .collect();
            eprintln!(
                "{file}, α {alpha}: largest step {overall:.4} rad, after sample 10 {after:.4}; \
                 samples 1-6 {}; start cost {:.2e} (before settling {:.2e}, {} steps)",
                first.join(" "),
                r.start.cost,
                r.start.cost_before,
                r.start.iterations
            );
            assert!(
                overall <= 1.2 * after,
                "{file}, α {alpha}: largest step {overall} against {after} after sample 10"
            );
        }
    }
}

#[test]
fn a_morph_of_two_writers_is_written_by_the_arm() {
    let Some(data) = common::shared_data("a_morph_of_two_writers_is_written_by_the_arm") else {
        return;
    };
    use hstmm::hierarchy::{to_common_rate, HierarchicalModel, HierarchyParams};
    let word = |f: &str| {
        read_file(&data.join("unipen/data/6/sie/word").join(f))
            .unwrap()
            .1
    };
    let (gs, ht) = (word("gsaa/gsaa1007.dat"), word("htca/htca1007.dat"));
    let cuts = vec![
        vec![(0, gs.frame_count() - 1)],
        vec![(0, ht.frame_count() - 1)],
    ];
    let (writers, cuts) = to_common_rate(&[gs, ht], &cuts).unwrap();
    let model = HierarchicalModel::build(&writers, &cuts, &HierarchyParams::default()).unwrap();
    let s = model.synthesize(&[vec![0.5, 0.5]], &[0]).unwrap();
    let pen: Vec<DVec3> = (0..s.frames)
        .map(|f| {
            DVec3::new(
                s.positions[f * 3],
                s.positions[f * 3 + 1],
                s.positions[f * 3 + 2],
            )
        })
        .collect();
    check_retargeting(&pen, 0.1, None);
}

#[test]
fn retarget_command_writes_joints_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    // A handwriting-like path with the writer's markers, written as CSV by our own writer.
    let names = ["LSHO", "RSHO", "RELB", "RFIN"].map(String::from).to_vec();
    let mut pos = Vec::new();
    for k in 0..200 {
        let t = k as f64 / 199.0;
        let a = std::f64::consts::TAU * 4.0 * t;
        let pen = DVec3::new(0.05 * t + 0.004 * a.cos(), 0.006 * a.sin(), 0.0);
        let elbow = DVec3::new(0.15 + 2.0 * pen.x, -0.3 + 2.0 * pen.y, 0.3);
        for p in [
            DVec3::new(-0.3, 0.3, 0.4),
            DVec3::new(0.05, 0.3, 0.4),
            elbow,
            pen,
        ] {
            pos.extend(p.to_array());
        }
    }
    let m = Motion::new("writer", 100.0, names, pos, None).unwrap();
    let input = dir.path().join("writer.csv");
    hstmm::formats::write_file(&m, &input).unwrap();
    let out = dir.path().join("joints.csv");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hstmm"))
        .args([
            "retarget",
            input.to_str().unwrap(),
            "--alpha",
            "0.05",
            "--arm",
            "LSHO,RSHO,RELB",
            "--size",
            "0.2,0.1",
            "--out",
            out.to_str().unwrap(),
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "max_position_error_m",
        "max_joint_step_rad",
        "mean_elbow_error",
        "limits_ok",
        "unreachable_samples",
    ] {
        assert!(j.get(key).is_some(), "{key}");
    }
    assert!(j["max_position_error_m"].as_f64().unwrap() < 1e-6);
    assert_eq!(j["limits_ok"], true);
    assert_eq!(
        j["default_posture"], false,
        "the pen was found as RFIN and the markers used"
    );
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time,q1,q2,q3,q4,q5,q6,q7,target.x,target.y,target.z,joint_velocity,elbow_error"
    );
    assert_eq!(lines.count(), 200);
    // A bad α or plane is an error with exit code 2.
    for extra in [
        vec!["--alpha", "0"],
        vec!["--alpha", "0.1", "--plane", "1,2;3"],
    ] {
        let mut args = vec![
            "retarget",
            input.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_hstmm"))
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2));
    }
}

#[test]
fn an_unreachable_target_is_reported_not_approximated() {
    let pen: Vec<DVec3> = (0..50)
        .map(|k| DVec3::new(k as f64 * 0.001, 0.0, 0.0))
        .collect();
    let mut params = RetargetParams::default();
    params.plane.start = [1.5, 0.0, 0.3]; // beyond the arm's 1.03 m reach
    let r = retarget(&pen, None, &params).unwrap();
    assert_eq!(r.unreachable.len(), 50);
    assert!(r.unreachable.iter().all(|u| u.distance_m > 0.4));
}
