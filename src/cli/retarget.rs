//! `hstmm retarget INPUT --alpha X [--pen POINT] [--arm L,R,E] [--plane "p;u;v"] [--size W,H]
//! --out joints.csv [--json]`: imitation of a writing movement on the PA-10 (section 5.2).

use super::error::CliError;
use std::fmt::Write as _;
use std::path::PathBuf;

use glam::DVec3;
use serde::Serialize;

use crate::motion::Motion;
use crate::robot::{retarget, ArmMarkers, RetargetParams, StartPosture, Unreachable};
use crate::signal::bridge_gaps;

#[derive(Debug, clap::Args)]
pub struct RetargetArgs {
    /// A motion with the pen (or finger) point, e.g. a morph written by `hstmm morph`.
    input: PathBuf,
    /// α of eq. 18 (joint motion against posture imitation).
    #[arg(long)]
    alpha: f64,
    /// The pen/finger point (default: the only point, or one named like a finger or pen).
    #[arg(long)]
    pen: Option<String>,
    /// The writer's left shoulder, right shoulder and elbow markers.
    #[arg(long)]
    arm: Option<String>,
    /// A hand or wrist marker (with --arm): fits the rest of the arm by eq. 17.
    #[arg(long)]
    hand: Option<String>,
    /// Drawing plane "px,py,pz;ux,uy,uz;vx,vy,vz" (start point, writing direction, up), base frame.
    #[arg(long, allow_hyphen_values = true)]
    plane: Option<String>,
    /// Drawing area "W,H" in metres.
    #[arg(long)]
    size: Option<String>,
    /// Joint trajectory CSV: time,q1..q7,target.x,target.y,target.z,joint_velocity,elbow_error.
    #[arg(long)]
    out: PathBuf,
    /// Print a JSON summary.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    read: super::parse::ReadArgs,
}

#[derive(Serialize)]
struct Summary {
    samples: usize,
    max_position_error_m: f64,
    max_joint_step_rad: f64,
    mean_elbow_error: f64,
    limits_ok: bool,
    unreachable_samples: usize,
    unreachable: Vec<Unreachable>,
    default_posture: bool,
    hand_posture_fitted: bool,
    scale: f64,
    /// Eq. 18 at the first sample, solved to convergence before tracking.
    start_posture: StartPosture,
    out: String,
}

fn triple(text: &str, what: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = text
        .split(',')
        .map(|x| x.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<Vec<f64>>>()
        .ok_or_else(|| format!("{what}: {text:?} is not three numbers"))?;
    <[f64; 3]>::try_from(v).map_err(|_| format!("{what}: {text:?} is not three numbers"))
}

/// The point's trajectory with gaps bridged.
fn trajectory(m: &Motion, name: &str) -> Result<Vec<DVec3>, String> {
    let p = m
        .point_index(name)
        .ok_or_else(|| format!("no point {name:?} (points: {})", m.point_names().join(", ")))?;
    let present: Vec<bool> = (0..m.frame_count()).map(|f| m.is_present(f, p)).collect();
    let n = m.point_count();
    let mut axes = Vec::with_capacity(3);
    for axis in 0..3 {
        let values: Vec<f64> = (0..m.frame_count())
            .map(|f| m.positions_m()[(f * n + p) * 3 + axis])
            .collect();
        axes.push(
            bridge_gaps(&values, &present)
                .ok_or_else(|| format!("point {name:?} has no valid sample"))?,
        );
    }
    Ok((0..m.frame_count())
        .map(|f| DVec3::new(axes[0][f], axes[1][f], axes[2][f]))
        .collect())
}

fn pen_point(m: &Motion, requested: Option<&str>) -> Result<String, String> {
    if let Some(name) = requested {
        return Ok(name.to_string());
    }
    if m.point_count() == 1 {
        return Ok(m.point_names()[0].clone());
    }
    let like = ["pen", "finger", "index", "fin", "tip"];
    m.point_names()
        .iter()
        .find(|n| like.iter().any(|l| n.to_ascii_lowercase().contains(l)))
        .cloned()
        .ok_or_else(|| {
            format!(
                "which point is the pen? use --pen (points: {})",
                m.point_names().join(", ")
            )
        })
}

pub fn run(args: &RetargetArgs) -> Result<(), CliError> {
    let (_, motion) = args.read.read(&args.input)?;
    let pen_name = pen_point(&motion, args.pen.as_deref())?;
    let pen = trajectory(&motion, &pen_name)?;
    let markers = match &args.arm {
        Some(list) => {
            let names: Vec<&str> = list.split(',').map(str::trim).collect();
            let [l, r, e] = names.as_slice() else {
                return Err(format!("--arm {list:?}: give L_SHOULDER,R_SHOULDER,ELBOW").into());
            };
            Some(ArmMarkers {
                left_shoulder: trajectory(&motion, l)?,
                right_shoulder: trajectory(&motion, r)?,
                elbow: trajectory(&motion, e)?,
                hand: args
                    .hand
                    .as_deref()
                    .map(|h| trajectory(&motion, h))
                    .transpose()?,
            })
        }
        None => None,
    };
    let mut params = RetargetParams {
        alpha: args.alpha,
        source_up: motion.up_axis.vector().to_array(),
        ..RetargetParams::default()
    };
    if let Some(plane) = &args.plane {
        let parts: Vec<&str> = plane.split(';').collect();
        let [p, u, v] = parts.as_slice() else {
            return Err(format!("--plane {plane:?}: give \"px,py,pz;ux,uy,uz;vx,vy,vz\"").into());
        };
        params.plane.start = triple(p, "--plane start")?;
        params.plane.u = triple(u, "--plane u")?;
        params.plane.v = triple(v, "--plane v")?;
    }
    if let Some(size) = &args.size {
        let wh: Vec<f64> = size
            .split(',')
            .filter_map(|x| x.trim().parse().ok())
            .collect();
        let [w, h] = wh.as_slice() else {
            return Err(format!("--size {size:?}: give \"W,H\" in metres").into());
        };
        params.plane.size_m = [*w, *h];
    }
    let r = retarget(&pen, markers.as_ref(), &params).map_err(|e| e.to_string())?;
    if r.joints.len() < 2 {
        return Err(crate::formats::WriteError::TooFewFrames {
            name: motion.name.clone(),
            frames: r.joints.len(),
        }
        .into());
    }
    let mut csv = String::from(
        "time,q1,q2,q3,q4,q5,q6,q7,target.x,target.y,target.z,joint_velocity,elbow_error\n",
    );
    for (i, q) in r.joints.iter().enumerate() {
        let _ = write!(csv, "{}", motion.start_time_s + i as f64 / motion.fps());
        for v in q {
            let _ = write!(csv, ",{v}");
        }
        let t = r.targets[i];
        let _ = writeln!(
            csv,
            ",{},{},{},{},{}",
            t.x, t.y, t.z, r.joint_velocity[i], r.elbow_error[i]
        );
    }
    crate::atomic_write::write_atomically(&args.out, csv.as_bytes()).map_err(|source| {
        crate::formats::WriteError::Io {
            path: args.out.to_path_buf(),
            source,
        }
    })?;
    let summary = Summary {
        samples: r.joints.len(),
        max_position_error_m: r.position_error_m.iter().cloned().fold(0.0, f64::max),
        max_joint_step_rad: r.joint_velocity.iter().cloned().fold(0.0, f64::max),
        mean_elbow_error: r.elbow_error.iter().sum::<f64>() / r.elbow_error.len().max(1) as f64,
        limits_ok: r.limits_ok,
        unreachable_samples: r.unreachable.len(),
        unreachable: r.unreachable.clone(),
        default_posture: r.default_posture,
        hand_posture_fitted: r.hand_posture_fitted,
        scale: r.scale,
        start_posture: r.start,
        out: args.out.display().to_string(),
    };
    if args.json {
        super::print_json(&summary)?;
    } else {
        say!(
            "wrote {} ({} samples); position error <= {:.2e} m, largest joint step {:.4} rad, mean elbow error {:.4}, limits {}",
            summary.out,
            summary.samples,
            summary.max_position_error_m,
            summary.max_joint_step_rad,
            summary.mean_elbow_error,
            if summary.limits_ok { "held" } else { "VIOLATED" }
        );
        if r.default_posture {
            say!("note: no arm markers (--arm): the arm started from its default posture");
        }
        say!("start posture: {}", r.start);
        if !r.unreachable.is_empty() {
            say!(
                "warning: {} samples out of reach (first: sample {}, {:.3} m away)",
                r.unreachable.len(),
                r.unreachable[0].sample,
                r.unreachable[0].distance_m
            );
        }
    }
    Ok(())
}
