//! The glTF export judged by real clients: the Khronos glTF validator (npm `gltf-validator`)
//! and Blender 3.4 (Debian's `blender`, headless). `.ci/test.sh` installs both when missing;
//! outside CI a missing client skips its test visibly, under `CI=true` it fails.
//!
//! - The validator reports no error and no warning on the glTF export of a BVH morph of two
//!   shared Bandai walks (`.gltf` and `.glb`), of a marker morph (TRC) and of every shared C3D
//!   file converted.
//! - Blender imports the glTF and the BVH export of the same morph: at five frames every bone's
//!   head is where the project's own forward kinematics puts its joint, after Blender's axis
//!   conversion (x, y, z) → (x, −z, y), within 1e-4 of the figure's height; the frame count and
//!   rate are kept. Markers of a Z-up C3D land where they were recorded.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use hstmm::formats::read_file;
use hstmm::Motion;

const HSTMM: &str = env!("CARGO_BIN_EXE_hstmm");

/// A client this machine may lack: `Some` when it is there; otherwise the test is noted as
/// skipped, or fails under `CI=true`, where `.ci/test.sh` has installed it.
fn client(test: &str, what: &str, found: Option<PathBuf>) -> Option<PathBuf> {
    if found.is_none() {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "{test}: {what} is missing, and CI=true (.ci/test.sh installs it)"
        );
        common::note_skipped(test, &format!("{what} is not installed"));
    }
    found
}

fn on_path(program: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join(program))
            .find(|p| p.is_file())
    })
}

/// The folder holding the `gltf-validator` npm package (`HSTMM_GLTF_VALIDATOR_MODULES`, else
/// where `.ci/test.sh` installs it), when node is there too.
fn validator_modules(test: &str) -> Option<PathBuf> {
    let modules = std::env::var_os("HSTMM_GLTF_VALIDATOR_MODULES")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("target/client-tools/node_modules")
        });
    let found =
        (on_path("node").is_some() && modules.join("gltf-validator").is_dir()).then_some(modules);
    client(
        test,
        "the Khronos glTF validator (node and npm's gltf-validator)",
        found,
    )
}

fn blender(test: &str) -> Option<PathBuf> {
    client(
        test,
        "Blender (Debian's blender and python3-numpy)",
        on_path("blender"),
    )
}

fn run(command: &mut Command) -> String {
    let out = command.output().unwrap();
    assert!(
        out.status.success(),
        "{command:?} failed: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// `hstmm morph` of the shared happy and sad walks (first takes) at 0.5/0.5, every default,
/// written to `out`.
fn walk_morph(data: &Path, out: &Path) {
    let walks = data.join("bandai-walk/data");
    run(Command::new(HSTMM).args([
        "morph".as_ref(),
        walks.join("dataset-1_walk_happy_001.bvh").as_os_str(),
        walks.join("dataset-1_walk_sad_001.bvh").as_os_str(),
        "--weights".as_ref(),
        "0.5,0.5".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]));
}

/// The validator's report on one file: (errors, warnings, the first messages).
fn validate(modules: &Path, file: &Path) -> (u64, u64, String) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/clients/validate_gltf.js");
    let report = run(Command::new("node")
        .arg(script)
        .arg(file)
        .env("NODE_PATH", modules));
    let report: serde_json::Value = serde_json::from_str(&report).unwrap();
    let issues = &report["issues"];
    let messages: Vec<String> = issues["messages"]
        .as_array()
        .unwrap()
        .iter()
        .take(5)
        .map(|m| format!("{} at {}: {}", m["code"], m["pointer"], m["message"]))
        .collect();
    (
        issues["numErrors"].as_u64().unwrap(),
        issues["numWarnings"].as_u64().unwrap(),
        messages.join("; "),
    )
}

#[test]
fn khronos_validator_finds_no_error_or_warning_in_morphs_and_conversions() {
    let test = "khronos_validator_finds_no_error_or_warning_in_morphs_and_conversions";
    let Some(data) = common::shared_data(test) else {
        return;
    };
    let Some(modules) = validator_modules(test) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for name in ["walks.gltf", "walks.glb"] {
        walk_morph(&data, &dir.path().join(name));
        files.push(dir.path().join(name));
    }
    // A marker morph: two of the project's own generated TRC walks.
    let demo = dir.path().join("demo");
    run(Command::new(HSTMM).arg("demo").arg("--out").arg(&demo));
    let markers = dir.path().join("markers.glb");
    run(Command::new(HSTMM)
        .arg("morph")
        .arg(demo.join("walk_happy.trc"))
        .arg(demo.join("walk_sad.trc"))
        .args(["--weights", "0.3,0.7", "--out"])
        .arg(&markers));
    files.push(markers);
    let c3ds = common::files_with_ext(&data.join("c3d"), "c3d");
    assert!(c3ds.len() >= 10, "the shared C3D samples");
    for (k, c3d) in c3ds.iter().enumerate() {
        let out = dir.path().join(format!("c3d_{k}.gltf"));
        run(Command::new(HSTMM)
            .arg("convert")
            .arg(c3d)
            .arg("--out")
            .arg(&out));
        files.push(out);
    }
    for file in &files {
        let (errors, warnings, messages) = validate(&modules, file);
        eprintln!("{}: {errors} errors, {warnings} warnings", file.display());
        assert_eq!((errors, warnings), (0, 0), "{}: {messages}", file.display());
    }
}

/// Blender's report of an imported file at `frames` (see `tests/clients/blender_pose.py`).
struct BlenderPose {
    fps: f64,
    frame_count: usize,
    /// Per asked frame: each bone head's or marker's name and world position (Blender's axes).
    frames: Vec<Vec<(String, [f64; 3])>>,
}

fn blender_pose(
    blender: &Path,
    file: &Path,
    fps: f64,
    frames: &[usize],
    bvh_metres_per_unit: f64,
) -> BlenderPose {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/clients/blender_pose.py");
    let out = file.with_extension("pose.json");
    let frame_list: Vec<String> = frames.iter().map(|f| f.to_string()).collect();
    run(Command::new(blender)
        .args(["-b", "--factory-startup", "--python"])
        .arg(script)
        .arg("--")
        .arg(file)
        .arg(fps.to_string())
        .arg(frame_list.join(","))
        .arg(&out)
        .arg(bvh_metres_per_unit.to_string()));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    let at = |f: &usize| -> Vec<(String, [f64; 3])> {
        report["frames"][f.to_string()]
            .as_object()
            .unwrap()
            .iter()
            .map(|(name, p)| {
                let p = p.as_array().unwrap();
                (name.clone(), [0, 1, 2].map(|c| p[c].as_f64().unwrap()))
            })
            .collect()
    };
    let start = report["frame_start"].as_f64().unwrap();
    let end = report["frame_end"].as_f64().unwrap();
    BlenderPose {
        fps: report["fps"].as_f64().unwrap(),
        frame_count: (end - start).round() as usize + 1,
        frames: frames.iter().map(at).collect(),
    }
}

/// Our coordinates as Blender shows a Y-up import: (x, y, z) → (x, −z, y).
fn blender_from_y_up(p: [f64; 3]) -> [f64; 3] {
    [p[0], -p[2], p[1]]
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The figure's height: the extent along the up axis (`up`: 1 for Y, 2 for Z) of every point
/// seen in any frame.
fn height_m(m: &Motion, up: usize) -> f64 {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for f in 0..m.frame_count() {
        for p in 0..m.point_count() {
            if let Some(at) = m.position(f, p).filter(|_| m.is_present(f, p)) {
                lo = lo.min(at[up]);
                hi = hi.max(at[up]);
            }
        }
    }
    hi - lo
}

#[test]
fn blender_imports_the_gltf_and_bvh_exports_of_a_walk_morph_at_our_forward_kinematics() {
    let test = "blender_imports_the_gltf_and_bvh_exports_of_a_walk_morph_at_our_forward_kinematics";
    let Some(data) = common::shared_data(test) else {
        return;
    };
    let Some(blender) = blender(test) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let (gltf, bvh) = (dir.path().join("walks.gltf"), dir.path().join("walks.bvh"));
    walk_morph(&data, &gltf);
    walk_morph(&data, &bvh);
    // Our forward kinematics of the result, read back from the BVH the morph wrote.
    let (_, ours) = read_file(&bvh).unwrap();
    let sk = ours.skeleton().unwrap();
    let n = ours.frame_count();
    let frames = [0, n / 4, n / 2, 3 * n / 4, n - 1];
    let tolerance_m = 1e-4 * height_m(&ours, 1);
    for (file, bones) in [(&gltf, ours.point_count()), (&bvh, sk.joints.len())] {
        let pose = blender_pose(&blender, file, ours.fps(), &frames, sk.metres_per_unit);
        assert_eq!(pose.frame_count, n, "{}: frames kept", file.display());
        assert!(
            (pose.fps - ours.fps()).abs() < 1e-6,
            "{}: rate kept",
            file.display()
        );
        let mut worst_m: f64 = 0.0;
        for (at, &f) in pose.frames.iter().zip(&frames) {
            assert_eq!(at.len(), bones, "{}: one bone per joint", file.display());
            for (name, got) in at {
                let p = ours
                    .point_index(name)
                    .unwrap_or_else(|| panic!("{}: bone {name} is no joint", file.display()));
                let want = blender_from_y_up(ours.position(f, p).unwrap());
                worst_m = worst_m.max(distance(*got, want));
            }
        }
        eprintln!(
            "{}: worst joint {worst_m:.2e} m off our forward kinematics ({:.1e} of the height)",
            file.display(),
            worst_m / height_m(&ours, 1)
        );
        assert!(worst_m < tolerance_m, "{}: {worst_m} m", file.display());
    }
}

#[test]
fn blender_imports_c3d_markers_where_they_were_recorded() {
    let test = "blender_imports_c3d_markers_where_they_were_recorded";
    let Some(data) = common::shared_data(test) else {
        return;
    };
    let Some(blender) = blender(test) else {
        return;
    };
    let c3d = data.join("c3d/sample_06/newwalk.c3d");
    let (_, ours) = read_file(&c3d).unwrap();
    assert_eq!(ours.up_axis, hstmm::motion::UpAxis::Z);
    assert!(ours.gap_count() > 0);
    let dir = tempfile::tempdir().unwrap();
    let glb = dir.path().join("newwalk.glb");
    run(Command::new(HSTMM)
        .arg("convert")
        .arg(&c3d)
        .arg("--out")
        .arg(&glb));
    let n = ours.frame_count();
    let frames = [0, n / 4, n / 2, 3 * n / 4, n - 1];
    let pose = blender_pose(&blender, &glb, ours.fps(), &frames, 1.0);
    assert!((pose.fps - ours.fps()).abs() < 1e-6);
    // Z up: glTF's (x, z, −y), which Blender turns back to the recorded (x, y, z).
    let size_m = height_m(&ours, 2);
    assert!(size_m > 0.5, "the walker's markers span {size_m} m");
    let mut compared = 0;
    for (at, &f) in pose.frames.iter().zip(&frames) {
        for (p, name) in ours.point_names().iter().enumerate() {
            if !ours.is_present(f, p) {
                continue;
            }
            let (_, got) = at
                .iter()
                .find(|(n, _)| n == name)
                .unwrap_or_else(|| panic!("marker {name} imported"));
            let want = ours.position(f, p).unwrap();
            assert!(
                distance(*got, want) < 1e-4 * size_m,
                "{name} at frame {f}: {got:?} {want:?}"
            );
            compared += 1;
        }
    }
    eprintln!("{compared} marker samples where they were recorded");
    assert!(compared >= 20);
}
