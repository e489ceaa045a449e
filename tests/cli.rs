//! The `hstmm` binary: `info`, its JSON, and exit code 2 with a one-line error on bad input.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::Path;
use std::process::Command;

use common::fixtures;
use hstmm::formats::{read_bytes, write_string, Format, ReadOptions};

fn hstmm(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hstmm"))
        .args(args)
        .output()
        .unwrap()
}

fn info_json(path: &Path) -> serde_json::Value {
    let out = hstmm(&["info", path.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}: {}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        text.trim().lines().count(),
        1,
        "one JSON object on one line"
    );
    serde_json::from_str(&text).unwrap()
}

#[test]
fn info_json_for_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let bvh = fixtures::bvh_text(24, "\r\n");
    let m = read_bytes(
        bvh.as_bytes(),
        Format::Bvh,
        "m",
        None,
        &ReadOptions::default(),
    )
    .unwrap();
    let frames = fixtures::c3d_frames();
    let c3d = fixtures::c3d_bytes(&fixtures::C3dSpec {
        processor: fixtures::Processor::Mips,
        float: false,
        labels: &["LHEE", "RHEE", "C7"],
        frames: &frames,
        rate_hz: 200.0,
        scale: 0.1,
        analog_channels: 4,
        units: "mm",
    });
    // name, bytes, format, frames, fps, points, gaps
    type Case<'a> = (&'a str, Vec<u8>, &'a str, usize, f64, usize, usize);
    let files: Vec<Case> = vec![
        ("walk.bvh", bvh.clone().into_bytes(), "bvh", 24, 120.0, 9, 0),
        (
            "walk.trc",
            write_string(&m, Format::Trc).unwrap().into_bytes(),
            "trc",
            24,
            120.0,
            9,
            0,
        ),
        (
            "walk.csv",
            write_string(&m, Format::Csv).unwrap().into_bytes(),
            "csv",
            24,
            120.0,
            9,
            0,
        ),
        ("gait.c3d", c3d, "c3d", 40, 200.0, 3, 1),
        (
            "word.dat",
            fixtures::unipen_text().into_bytes(),
            "unipen",
            0,
            100.0,
            1,
            0,
        ),
    ];
    for (name, bytes, format, frames, fps, points, gaps) in files {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let j = info_json(&path);
        assert_eq!(j["format"], format, "{name}");
        if frames > 0 {
            assert_eq!(j["frames"], frames, "{name}");
        }
        assert_eq!(j["fps"].as_f64().unwrap(), fps, "{name}");
        assert_eq!(j["points"].as_array().unwrap().len(), points, "{name}");
        assert_eq!(j["gaps"], gaps, "{name}");
        let duration = j["duration_s"].as_f64().unwrap();
        let frames_seen = j["frames"].as_u64().unwrap() as f64;
        assert!(
            (duration - (frames_seen - 1.0) / fps).abs() < 1e-9,
            "{name}"
        );
    }
    // 3 strokes of 20 samples 10 ms apart with 0.2 s + 10 ms between them: 2.6 s of path.
    let j = info_json(&dir.path().join("word.dat"));
    assert_eq!(j["frames"], 1 + 3 * 19 + 2 * 21);
    assert_eq!(j["labels"][0], "abc");
}

#[test]
fn info_json_on_real_files() {
    let Some(data) = common::shared_data("info_json_on_real_files") else {
        return;
    };
    let j = info_json(&data.join("bandai-walk/data/dataset-1_walk_sad_001.bvh"));
    assert_eq!(j["fps"].as_f64().unwrap(), 30.0);
    assert_eq!(j["points"].as_array().unwrap().len(), 27);
    let text =
        std::fs::read_to_string(data.join("bandai-walk/data/dataset-1_walk_sad_001.bvh")).unwrap();
    let frames: u64 = text
        .lines()
        .find_map(|l| l.strip_prefix("Frames:"))
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    assert_eq!(j["frames"].as_u64().unwrap(), frames);

    for (file, frames, fps, points) in [
        ("c3d/sample_01/Eb015vr.c3d", 450, 50.0, 26),
        ("c3d/sample_02/sgi_real.c3d", 89, 50.0, 36),
        ("c3d/sample_03/gait-pig.c3d", 142, 50.0, 77),
        ("c3d/sample_06/newwalk.c3d", 360, 60.0, 25),
    ] {
        let j = info_json(&data.join(file));
        assert_eq!(j["format"], "c3d");
        assert_eq!(j["frames"], frames, "{file}");
        assert_eq!(j["fps"].as_f64().unwrap(), fps, "{file}");
        assert_eq!(j["points"].as_array().unwrap().len(), points, "{file}");
    }
    let j = info_json(&data.join("unipen/data/6/sie/word/gsaa/gsaa1007.dat"));
    assert_eq!(j["format"], "unipen");
    assert_eq!(j["labels"][0], "Hotel");
}

#[test]
fn bad_files_exit_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("empty.bvh", vec![]),
        ("cut.bvh", fixtures::bvh_text(5, "\n").into_bytes()[..300].to_vec()),
        ("nan.csv", b"time,a.x,a.y,a.z\n0,1,2,3\n0.1,NaN,inf,3\n".to_vec()),
        ("count.trc", b"PathFileType\t4\t(X/Y/Z)\tx.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n100\t100\t4000000000\t1\tmm\nFrame#\tTime\tA\nX1\tY1\tZ1\n1\t0\t1\t2\t3\n".to_vec()),
        ("junk.c3d", vec![7u8; 2000]),
        ("word.dat", b".COORD X Y T\n.PEN_DOWN\n1 2 3\n4 5\n".to_vec()),
    ];
    for (name, bytes) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let out = hstmm(&["info", path.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(name),
            "{name}: {err}"
        );
        assert!(!err.contains("panicked"), "{name}: {err}");
    }
    let out = hstmm(&["info", dir.path().to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn help_lists_the_commands() {
    let out = hstmm(&["--help"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for command in [
        "info", "convert", "features", "segment", "morph", "retarget", "demo",
    ] {
        assert!(text.contains(command), "{command} missing from:\n{text}");
    }
}

/// Without the editor, no arguments print the help (with it, they open the editor).
#[cfg(not(feature = "gui"))]
#[test]
fn no_arguments_print_help_without_the_editor() {
    let out = hstmm(&[]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("info"));
}

fn write_csv(dir: &Path, name: &str, m: &hstmm::Motion) -> String {
    let path = dir.join(name);
    hstmm::formats::write_file(m, &path).unwrap();
    path.to_str().unwrap().to_string()
}

fn cuts_arg(cuts: &[(usize, usize)]) -> String {
    cuts.iter()
        .map(|(s, e)| format!("{s},{e}"))
        .collect::<Vec<_>>()
        .join(";")
}

#[test]
fn segment_command_prints_the_segments() {
    use common::synth;
    let dir = tempfile::tempdir().unwrap();
    let prims = synth::library(4, 31);
    let order: Vec<usize> = (0..4).collect();
    let template = synth::perform(&prims, &order, 120.0, synth::CLEAN, 1);
    let seq = synth::perform(&prims, &order, 120.0, synth::SLOPPY, 2);
    let t = write_csv(dir.path(), "template.csv", &template.motion);
    let s = write_csv(dir.path(), "sequence.csv", &seq.motion);
    let out = hstmm(&[
        "segment",
        &t,
        "--cuts",
        &cuts_arg(&template.cuts),
        "--points",
        "hand-shoulder",
        &s,
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let segments = j["segments"].as_array().unwrap();
    assert_eq!(segments.len(), 4);
    // The same segments as the library finds (its accuracy is tested in tests/segmentation.rs).
    let kappa = |m: &hstmm::Motion| {
        let specs = hstmm::features::parse_point_specs(m, &["hand-shoulder"]).unwrap();
        hstmm::features::reduced_trajectory(m, &specs).unwrap()
    };
    let params = hstmm::segmentation::SegmentationParams::default();
    let (_, t_read) = hstmm::read_file(Path::new(&t)).unwrap();
    let (_, s_read) = hstmm::read_file(Path::new(&s)).unwrap();
    let templates = hstmm::segmentation::templates_from_cuts(
        &kappa(&t_read),
        3,
        120.0,
        &template.cuts,
        &params,
    )
    .unwrap();
    let expected = hstmm::segmentation::segment_with_templates(
        std::slice::from_ref(&templates),
        &kappa(&s_read),
        3,
        120.0,
        &params,
    )
    .unwrap();
    let same = |segments: &[serde_json::Value], want: &[hstmm::segmentation::Segment]| {
        assert_eq!(segments.len(), want.len());
        for (l, (seg, want)) in segments.iter().zip(want).enumerate() {
            assert_eq!(seg["primitive"], l);
            assert_eq!(seg["start"], want.start);
            assert_eq!(seg["end"], want.end);
            assert!((seg["delta"].as_f64().unwrap() - want.delta).abs() < 1e-9);
        }
    };
    same(segments, &expected.segments);
    for (((b, c), w), alternative) in j["boundaries"]
        .as_array()
        .unwrap()
        .iter()
        .zip(&expected.boundary_confidence)
        .zip(expected.segments.windows(2))
        .zip(&expected.boundary_alternative)
    {
        assert!((b["confidence"].as_f64().unwrap() - c).abs() < 1e-12);
        assert_eq!(b["doubtful"], *c < hstmm::segmentation::DOUBTFUL_CONFIDENCE);
        // In the middle of any pause between the two primitives.
        let frame = hstmm::segmentation::boundary_frame(w[0].end, w[1].start);
        assert_eq!(b["frame"], frame);
        // Where the best segmentation with it elsewhere puts it: beyond 5 % of the shorter
        // primitive's duration.
        let other = alternative.expect("every boundary has somewhere else to go");
        assert_eq!(b["alternative"], other);
        let shorter = (w[0].end - w[0].start).min(w[1].end - w[1].start);
        assert!(
            other.abs_diff(frame) as f64 > 0.05 * shorter as f64,
            "{other} vs {frame}"
        );
    }
    // --first-stage: eqs. 1-4 alone, as the library's first stage gives them.
    let cuts = cuts_arg(&template.cuts);
    // The sequence segmented from the template with `extra` arguments: its stdout.
    let text = |extra: &[&str]| {
        let mut a = vec![
            "segment",
            &t,
            "--cuts",
            &cuts,
            "--points",
            "hand-shoulder",
            &s,
        ];
        a.extend_from_slice(extra);
        let out = hstmm(&a);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let first = |extra: &[&str]| {
        let mut a = extra.to_vec();
        a.push("--json");
        serde_json::from_str::<serde_json::Value>(&text(&a)).unwrap()
    };
    let eqs = hstmm::segmentation::segment_sequence(&templates, &kappa(&s_read), 3, 120.0, &params)
        .unwrap();
    same(
        first(&["--first-stage"])["segments"].as_array().unwrap(),
        &eqs.segments,
    );
    // --no-adapt: the templates as cut, as the library aligns them with `adapt` off.
    let unadapted = hstmm::segmentation::SegmentationParams {
        refine: hstmm::segmentation::RefineParams {
            adapt: false,
            ..params.refine
        },
        ..params
    };
    let as_cut = hstmm::segmentation::segment_with_templates(
        std::slice::from_ref(&templates),
        &kappa(&s_read),
        3,
        120.0,
        &unadapted,
    )
    .unwrap();
    // (The adapted templates fit differently: at least the costs differ.)
    assert_ne!(as_cut.segments, expected.segments);
    same(
        first(&["--no-adapt"])["segments"].as_array().unwrap(),
        &as_cut.segments,
    );
    // A second cut example (here the same one again): every primitive says which matched.
    let also = format!("{t}={cuts}");
    let two = first(&["--also", &also]);
    same(two["segments"].as_array().unwrap(), &expected.segments);
    assert_eq!(two["template_set"].as_array().unwrap().len(), 4);
    let _ = &seq;
    // With --curves the δ curve of every primitive comes too.
    let out = hstmm(&[
        "segment",
        &t,
        "--cuts",
        &cuts_arg(&template.cuts),
        "--points",
        "hand",
        &s,
        "--json",
        "--curves",
    ]);
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["curves"].as_array().unwrap().len(), 4);
    // As text: a table of the primitives, then one of the boundaries with where else each
    // could be; every boundary doubtful below a confidence of 1 (none is fully sure here).
    let table = text(&["--doubtful-below", "1"]);
    let rows: Vec<&str> = table
        .lines()
        .skip_while(|l| !l.starts_with("boundary"))
        .skip(1)
        .collect();
    assert_eq!(rows.len(), 3, "{table}");
    for (b, row) in rows.iter().enumerate() {
        let fields: Vec<&str> = row.split_whitespace().collect();
        assert_eq!(fields[0], format!("{b}|{}", b + 1), "{row}");
        assert_eq!(fields[1], j["boundaries"][b]["frame"].to_string(), "{row}");
        assert_eq!(
            fields[3],
            j["boundaries"][b]["alternative"].to_string(),
            "{row}"
        );
        let sure = j["boundaries"][b]["confidence"].as_f64().unwrap() >= 1.0;
        assert_eq!(fields.last() == Some(&"doubtful"), !sure, "{row}");
    }
    assert!(!text(&["--doubtful-below", "0"]).contains("doubtful"));
    // Bad arguments: exit 2 with one line.
    for args in [
        vec!["--cuts", "5,3"],
        vec!["--cuts", "0,10", "--points", "nose"],
        vec!["--cuts", "0,10", "--doubtful-below", "1.5"],
        vec!["--cuts", "0,10", "--doubtful-below", "NaN"],
    ] {
        let mut full = vec!["segment", &t];
        full.extend(args.iter().copied());
        if !args.contains(&"--points") {
            full.extend(["--points", "hand"]);
        }
        full.push(&s);
        let out = hstmm(&full);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert_eq!(
            String::from_utf8_lossy(&out.stderr)
                .trim_end()
                .lines()
                .count(),
            1
        );
    }
}

#[test]
fn morph_command_whole_and_hierarchical() {
    use common::synth;
    let dir = tempfile::tempdir().unwrap();
    let prims = synth::library(3, 41);
    let order: Vec<usize> = (0..3).collect();
    let a = synth::perform(&prims, &order, 100.0, synth::SLOPPY, 5);
    let b = synth::perform(&prims, &order, 100.0, synth::SLOPPY, 6);
    let pa = write_csv(dir.path(), "a.csv", &a.motion);
    let pb = write_csv(dir.path(), "b.csv", &b.motion);
    let out_path = dir.path().join("m.trc");
    let out_str = out_path.to_str().unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["morph", pa.as_str(), pb.as_str()];
        args.extend_from_slice(extra);
        hstmm(&args)
    };
    let json = |o: &std::process::Output| -> serde_json::Value {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let j = json(&run(&["--weights", "1,0", "--out", out_str, "--json"]));
    assert_eq!(j["frames"], a.motion.frame_count());
    let (_, written) = hstmm::read_file(&out_path).unwrap();
    assert_eq!(written.frame_count(), a.motion.frame_count());
    let j = json(&run(&[
        "--weights",
        "0.5,0.5",
        "--lambda",
        "0.1",
        "--out",
        out_str,
        "--json",
    ]));
    let mean = 0.5 * (a.motion.duration_s() + b.motion.duration_s());
    assert!(
        (j["duration_s"].as_f64().unwrap() - mean).abs() <= 0.011,
        "{j}"
    );
    assert!(j["guards"].as_array().unwrap().is_empty());
    // λ is reported as given (normalised) and in the positions' units per primitive.
    assert_eq!(j["lambda"], 0.1);
    let effective = j["effective_lambda"].as_array().unwrap();
    assert_eq!(effective.len(), 1);
    assert!(effective[0].as_f64().unwrap() > 0.0, "{j}");
    // Hierarchical: one --cuts per prototype, a weight list per primitive, another order.
    let ca = cuts_arg(&a.cuts);
    let cb = cuts_arg(&b.cuts);
    let j = json(&run(&[
        "--cuts",
        &ca,
        "--cuts",
        &cb,
        "--weights",
        "1,0;0.5,0.5;0,1",
        "--order",
        "0,2,1",
        "--out",
        out_str,
        "--json",
    ]));
    assert_eq!(j["primitives"], 3);
    assert_eq!(j["order"], serde_json::json!([0, 2, 1]));
    assert_eq!(j["boundaries"].as_array().unwrap().len(), 4);
    // Exaggeration reports itself.
    let j = json(&run(&["--weights", "-0.5,1.5", "--out", out_str, "--json"]));
    assert_eq!(j["extrapolated"], true);
    // Bad weights, bad cuts, bad output: exit 2 with one line.
    for extra in [
        vec!["--weights", "0.5", "--out", out_str],
        vec!["--weights", "nan,1", "--out", out_str],
        vec!["--weights", "0.5,0.5", "--cuts", "0,10", "--out", out_str],
        vec!["--weights", "0.5,0.5", "--out", "/tmp/out.xyz"],
        vec![
            "--weights",
            "0.5,0.5",
            "--out",
            dir.path().join("m.bvh").to_str().unwrap(),
        ],
    ] {
        let o = run(&extra);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{extra:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(
            String::from_utf8_lossy(&o.stderr)
                .trim_end()
                .lines()
                .count(),
            1,
            "{extra:?}"
        );
    }
}

#[test]
fn morph_command_writes_bvh_from_real_walks() {
    let Some(data) = common::shared_data("morph_command_writes_bvh_from_real_walks") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("walk.bvh");
    let f = |s: &str| {
        data.join(format!("bandai-walk/data/dataset-1_walk_{s}_001.bvh"))
            .to_str()
            .unwrap()
            .to_string()
    };
    let o = hstmm(&[
        "morph",
        &f("happy"),
        &f("sad"),
        &f("normal"),
        "--weights",
        "0.2,0.3,0.5",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j = info_json(&out);
    assert_eq!(j["format"], "bvh");
    assert_eq!(j["joints"], 22);
}

/// A real Vicon gait capture names 14 markers it never recorded: `morph` leaves them out, says
/// so in its JSON (and on the terminal) and cuts the walk into its cycles; the result has the
/// 13 it did record. Before, it stopped at "point \"LKD1\" of prototype 0 has no valid sample".
#[test]
fn morph_leaves_out_markers_a_capture_never_recorded() {
    let Some(data) = common::shared_data("morph_leaves_out_markers_a_capture_never_recorded")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("gait.trc");
    let gait = data.join("c3d/sample_03/gait-raw.c3d");
    let gait = gait.to_str().unwrap();
    let o = hstmm(&[
        "morph",
        gait,
        gait,
        "--weights",
        "0.5,0.5",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let left_out: Vec<&str> = j["left_out_points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(left_out.len(), 14, "{left_out:?}");
    assert!(left_out.contains(&"LHEE") && left_out.contains(&"RWRI"));
    assert!(j["cycles"].is_object(), "{}", j["cycles_note"]);
    assert_eq!(info_json(&out)["point_count"], 13);
}

#[test]
fn morph_and_convert_write_gltf_by_the_extension() {
    let dir = tempfile::tempdir().unwrap();
    let built = [
        hstmm::demo::walking::walking_sequence(hstmm::demo::walking::SAD).unwrap(),
        hstmm::demo::walking::walking_sequence(hstmm::demo::walking::HAPPY).unwrap(),
    ];
    let files: Vec<String> = built
        .iter()
        .map(|b| {
            let path = dir.path().join(format!("{}.trc", b.motion.name));
            hstmm::formats::write_file(&b.motion, &path).unwrap();
            path.to_str().unwrap().to_string()
        })
        .collect();
    let glb = dir.path().join("walk.glb");
    let o = hstmm(&[
        "morph",
        &files[0],
        &files[1],
        "--weights",
        "0.5,0.5",
        "--out",
        glb.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["format"], "glb");
    assert_eq!(&std::fs::read(&glb).unwrap()[..4], b"glTF");
    let gltf = dir.path().join("sad walk.gltf");
    let o = hstmm(&["convert", &files[0], "--out", gltf.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("(glTF, "),
        "{o:?}"
    );
    let root = gltf_json::Root::from_slice(&std::fs::read(&gltf).unwrap()).unwrap();
    assert_eq!(root.buffers[0].uri.as_deref(), Some("sad%20walk.bin"));
    assert!(dir.path().join("sad walk.bin").is_file());
    assert_eq!(root.nodes.len(), 1 + built[0].motion.point_count());
}

#[test]
fn estimate_command_places_a_morph_between_its_prototypes_and_survives_a_bad_file() {
    use hstmm::demo::kata::{kata_sequence, BEGINNER, EXPERT, INTERMEDIATE};
    let dir = tempfile::tempdir().unwrap();
    let built: Vec<_> = [BEGINNER, EXPERT, INTERMEDIATE]
        .iter()
        .map(|s| kata_sequence(*s).unwrap())
        .collect();
    let files: Vec<String> = built
        .iter()
        .enumerate()
        .map(|(i, b)| write_csv(dir.path(), &format!("k{i}.csv"), &b.motion))
        .collect();
    let missing = dir.path().join("missing.csv");
    let missing = missing.to_str().unwrap();
    let (c0, c1, c2) = (
        cuts_arg(&built[0].cuts),
        cuts_arg(&built[1].cuts),
        cuts_arg(&built[2].cuts),
    );
    let out = hstmm(&[
        "estimate",
        &files[0],
        &files[1],
        "--cuts",
        &c0,
        "--cuts",
        &c1,
        "--labels",
        "1,3",
        &files[2],
        missing,
        "--performance-cuts",
        &c2,
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let performances = j["performances"].as_array().unwrap();
    assert_eq!(performances.len(), 2);
    let p = &performances[0];
    assert_eq!(p["segmentation"], "hand");
    let weights = p["weights"].as_array().unwrap();
    assert_eq!(weights.len(), 2);
    let label = p["label"].as_f64().unwrap();
    assert!(label > 1.5 && label < 2.5, "intermediate placed at {label}");
    assert!(p["residual"].as_f64().unwrap() < 0.1, "{p}");
    let primitives = p["primitives"].as_array().unwrap();
    assert_eq!(primitives.len(), built[2].cuts.len());
    for (k, q) in primitives.iter().enumerate() {
        assert_eq!(q["primitive"], k);
        assert_eq!(q["start"], built[2].cuts[k].0);
        assert_eq!(q["end"], built[2].cuts[k].1);
        assert!(q["label"].is_number() && q["residual"].is_number());
    }
    // The bad file is reported in its place; the batch goes on.
    assert!(performances[1]["error"]
        .as_str()
        .unwrap()
        .contains("missing.csv"));
    // One JSON line per performance with --jsonl, categorical labels as strings.
    let out = hstmm(&[
        "estimate",
        &files[0],
        &files[1],
        "--cuts",
        &c0,
        "--cuts",
        &c1,
        "--labels",
        "beginner,expert",
        &files[2],
        "--performance-cuts",
        &c2,
        "--jsonl",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.trim().lines().count(), 1);
    let line: serde_json::Value = serde_json::from_str(text.trim()).unwrap();
    assert!(line["label"].is_string());
    assert!(line["label_margin"].is_number());
    // Not saying how many files are prototypes is an argument error.
    let out = hstmm(&["estimate", &files[0], &files[1], &files[2]]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr).trim().lines().count(),
        1
    );
}

#[test]
fn an_unknown_word_exits_2_with_the_nearest_command_and_no_editor() {
    // No display is needed: the word is refused before the editor starts.
    let out = Command::new(env!("CARGO_BIN_EXE_hstmm"))
        .arg("estimat")
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("\"estimat\"") && err.contains("hstmm estimate"),
        "{err}"
    );
    let out = hstmm(&["no-such-word"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!err.contains("did you mean"), "{err}");
    // The help names the editor's own form.
    let out = hstmm(&["--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("hstmm [FILE | demo:NAME | PROJECT.json]..."),
        "{text}"
    );
}

/// The lateral-kick CSVs through `--columns`: a novice's and an expert's kick morph, and unit
/// weights give the novice's trial back.
#[test]
fn morph_command_maps_the_karate_kick_columns() {
    let Some(data) = common::shared_data("morph_command_maps_the_karate_kick_columns") else {
        return;
    };
    let kick = data.join("karate-kick");
    let novice = kick.join("novice/02_MEDIA/DM1_LAT_P1.csv");
    let expert = kick.join("expert/02_MEDIA/DM1_LAT_P3.csv");
    let columns = "time=min,seg,milseg; kick=x,y; units=cm";
    let dir = tempfile::tempdir().unwrap();
    let read = |path: &Path| {
        let options = ReadOptions {
            csv_columns: Some(hstmm::formats::csv_columns::ColumnMapping::parse(columns).unwrap()),
            ..ReadOptions::default()
        };
        hstmm::formats::read_file_with(path, &options).unwrap().1
    };
    let original = read(&novice);
    for (weights, name) in [("1,0", "unit.csv"), ("0.5,0.5", "half.csv")] {
        let out = dir.path().join(name);
        let o = hstmm(&[
            "morph",
            novice.to_str().unwrap(),
            expert.to_str().unwrap(),
            "--columns",
            columns,
            "--weights",
            weights,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let m = hstmm::formats::read_file(&out).unwrap().1;
        assert!(m.frame_count() > 100);
        if name == "unit.csv" {
            assert_eq!(m.frame_count(), original.frame_count());
            assert!(common::max_position_difference(&m, &original) < 1e-6);
        }
    }
    let o = hstmm(&[
        "info",
        novice.to_str().unwrap(),
        "--columns",
        "time=min; kick=x",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("--columns"), "{err}");
}

/// `quality --json` on real walks (feet found by name, bones rigid, a path travelled) and on a
/// pen path (no feet: said so); `morph --json` of two walks is rigid in every format and goes
/// as far as they do.
#[test]
fn quality_of_real_walks_and_a_rigid_morph_in_every_format() {
    let Some(data) = common::shared_data("quality_of_real_walks_and_a_rigid_morph_in_every_format")
    else {
        return;
    };
    let walks = data.join("bandai-walk/data");
    let happy = walks.join("dataset-1_walk_happy_001.bvh");
    let sad = walks.join("dataset-1_walk_sad_001.bvh");
    let pen = data.join("unipen/data/6/sie/word/gsaa/gsaa1007.dat");
    let o = hstmm(&[
        "quality",
        happy.to_str().unwrap(),
        sad.to_str().unwrap(),
        pen.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let lines: Vec<serde_json::Value> = String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3);
    for walk in &lines[..2] {
        assert_eq!(walk["feet"].as_array().unwrap().len(), 6, "{walk}");
        let skate = walk["skate_mean_cm_s"].as_f64().unwrap();
        assert!(skate > 0.5 && skate < 10.0, "{walk}");
        assert!(
            walk["bone_length_change_pct"].as_f64().unwrap() < 1e-6,
            "{walk}"
        );
        assert!(
            walk["floor_penetration_cm"].as_f64().unwrap() < 0.5,
            "{walk}"
        );
        assert!(walk["root_path_m"].as_f64().unwrap() > 3.0, "{walk}");
    }
    assert!(lines[2]["contacts_note"].as_str().unwrap().contains("foot"));
    let dir = tempfile::tempdir().unwrap();
    for ext in ["trc", "csv", "bvh"] {
        let out = dir.path().join(format!("m.{ext}"));
        let o = hstmm(&[
            "morph",
            happy.to_str().unwrap(),
            sad.to_str().unwrap(),
            "--weights",
            "0.5,0.5",
            "--out",
            out.to_str().unwrap(),
            "--json",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(j["rigid"], true, "{ext}");
        let change = j["quality"]["bone_length_change_pct"].as_f64().unwrap();
        assert!(change < 0.1, "{ext}: {change}");
        // Cut into cycles with the default count: as far as the two walks go (100.0 %
        // measured; 99.8 % before lead-in and lead-out were cut to keep it).
        let ratio = j["root_path_ratio"].as_f64().unwrap();
        assert!((ratio - 1.0).abs() < 0.01, "{ext}: root path {ratio}");
    }
}

/// `segment` of many sequences: one JSON line each in the given order, a bad file's line names
/// its error and the rest go on; every primitive and boundary has a confidence in [0, 1], and
/// a sequence segmented from itself is sure of every boundary.
#[test]
fn segment_command_batches_sequences_with_confidences() {
    use common::synth;
    let dir = tempfile::tempdir().unwrap();
    let prims = synth::library(4, 31);
    let order: Vec<usize> = (0..4).collect();
    let template = synth::perform(&prims, &order, 120.0, synth::CLEAN, 1);
    let t = write_csv(dir.path(), "template.csv", &template.motion);
    let mut files = vec![t.clone()];
    for seed in 2..5 {
        let seq = synth::perform(&prims, &order, 120.0, synth::SLOPPY, seed);
        files.push(write_csv(dir.path(), &format!("s{seed}.csv"), &seq.motion));
    }
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "time,a.x\n0,1\n").unwrap();
    files.insert(2, bad.to_str().unwrap().to_string());
    let cuts = cuts_arg(&template.cuts);
    let mut args = vec!["segment", &t, "--cuts", &cuts, "--points", "hand-shoulder"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--jsonl", "--jobs", "2"]);
    // A successful run's JSON lines, and its stderr.
    let run = |args: &[&str]| {
        let out = hstmm(args);
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "{err}");
        let lines: Vec<serde_json::Value> = String::from_utf8(out.stdout)
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(lines.len(), files.len(), "one line per sequence");
        (lines, err)
    };
    let (lines, err) = run(&args);
    for (line, file) in lines.iter().zip(&files) {
        assert_eq!(line["file"], file.as_str());
        if file.ends_with("bad.csv") {
            assert!(
                line["error"].as_str().unwrap().contains("bad.csv"),
                "{line}"
            );
            continue;
        }
        let confidence = line["confidence"].as_array().unwrap();
        assert_eq!(confidence.len(), 4);
        assert!(confidence
            .iter()
            .all(|c| (0.0..=1.0).contains(&c.as_f64().unwrap())));
        assert_eq!(line["boundaries"].as_array().unwrap().len(), 3);
    }
    // The summary on stderr: the failed file counted, the doubtful boundaries counted and
    // the least sure named with their files.
    let doubtful: Vec<(String, f64)> = lines
        .iter()
        .filter_map(|l| Some((l["file"].as_str()?.to_string(), l["boundaries"].as_array()?)))
        .flat_map(|(f, bs)| {
            bs.iter()
                .filter(|b| b["doubtful"] == true)
                .map(move |b| (f.clone(), b["confidence"].as_f64().unwrap()))
                .collect::<Vec<_>>()
        })
        .collect();
    assert!(
        err.contains(&format!(
            "segmented 4 of 5 sequences (1 failed: see their \"error\" lines); {} boundaries \
             doubtful (confidence below 0.30)",
            doubtful.len()
        )),
        "{err}"
    );
    for (file, confidence) in &doubtful {
        assert!(err.contains(&format!("{file}: boundary")), "{err}");
        assert!(*confidence < 0.3);
    }
    // The template against itself: every boundary sure.
    let own = lines[0]["boundaries"].as_array().unwrap();
    assert!(
        own.iter().all(|b| b["confidence"].as_f64().unwrap() > 0.5),
        "{own:?}"
    );
    // --learn: the sure primitives of the others help each sequence (never its own); every
    // line still has its segments, the bad file its error, and stderr says what was learned.
    args.push("--learn");
    let (learned, err) = run(&args);
    for (line, file) in learned.iter().zip(&files) {
        if file.ends_with("bad.csv") {
            assert!(line["error"].is_string(), "{line}");
            continue;
        }
        let from: Vec<&str> = line["learned_from"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_str().unwrap())
            .collect();
        assert!(!from.is_empty(), "{line}");
        assert!(!from.contains(&file.as_str()), "{file} learned from itself");
        assert!(from.iter().all(|f| files.iter().any(|g| g == f)));
        assert_eq!(line["segments"].as_array().unwrap().len(), 4);
    }
    assert!(
        err.contains("learned ") && err.contains("of 4 primitives"),
        "{err}"
    );
    // Bad learning settings, or nothing to learn from: exit 2 naming the option.
    for (extra, name) in [
        (vec!["--learn-sets", "0"], "--learn-sets"),
        (vec!["--learn-confidence", "2"], "--learn-confidence"),
        (vec!["--learned-surcharge", "1e9"], "--learned-surcharge"),
        (vec!["--learned-surcharge", "-0.5"], "--learned-surcharge"),
        (vec!["--warp-penalty", "NaN"], "--warp-penalty"),
        (vec!["--warp-penalty", "-1"], "--warp-penalty"),
        (vec!["--max-speedup", "0"], "--max-speedup"),
        (vec!["--first-stage"], "--first-stage"),
    ] {
        let mut bad = args.clone();
        bad.extend(extra);
        let out = hstmm(&bad);
        assert_eq!(out.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&out.stderr).contains(name));
    }
    // Stiffer warps (as handwriting across writers wants): every sequence still segmented.
    let mut stiff = args.clone();
    stiff.extend(["--warp-penalty", "0.1", "--max-speedup", "4"]);
    let (lines, _) = run(&stiff);
    for (line, file) in lines.iter().zip(&files) {
        if !file.ends_with("bad.csv") {
            assert_eq!(line["segments"].as_array().unwrap().len(), 4, "{line}");
        }
    }
    // The batch's arguments up to its sequences, with one sequence.
    let mut one = args[..6].to_vec();
    one.extend([files[1].as_str(), "--learn"]);
    let out = hstmm(&one);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("two or more"));
}

/// `segment --learn --body-frame` on real takes: four Bandai actions of one style joined with
/// 0.3 s cross-fades (`common::concat`) are the template, the same actions of four other
/// styles the batch. Every sequence learns from the others only, and most boundaries land
/// within half a second of where the takes were joined.
#[test]
fn segment_learns_from_a_batch_of_real_takes() {
    let Some(data) = common::shared_data("segment_learns_from_a_batch_of_real_takes") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let actions = ["walk", "bye", "bow", "dash", "byebye"];
    let joined = |style: &str| {
        let takes: Vec<hstmm::Motion> = actions
            .iter()
            .map(|a| {
                let path = match *a {
                    "walk" => data.join(format!("bandai-walk/data/dataset-1_walk_{style}_001.bvh")),
                    a => data.join(format!("bandai-actions/data/dataset-1_{a}_{style}_001.bvh")),
                };
                hstmm::formats::read_file(&path).unwrap().1
            })
            .collect();
        common::concat::join(&takes, 0.3)
    };
    let template = joined("angry");
    let t = write_csv(dir.path(), "angry.csv", &template.motion);
    let styles = ["happy", "sad", "proud", "tired"];
    let sequences: Vec<(String, Vec<(usize, usize)>)> = styles
        .iter()
        .map(|s| {
            let j = joined(s);
            (
                write_csv(dir.path(), &format!("{s}.csv"), &j.motion),
                j.cuts,
            )
        })
        .collect();
    let cuts = cuts_arg(&template.cuts);
    let mut args = vec![
        "segment",
        &t,
        "--cuts",
        &cuts,
        "--points",
        "Head-Hips,Hand_L-Hips,Hand_R-Hips,Foot_L-Hips,Foot_R-Hips",
        "--body-frame",
        "--jsonl",
        "--learn",
    ];
    args.extend(sequences.iter().map(|(f, _)| f.as_str()));
    let out = hstmm(&args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("learned "), "{err}");
    eprintln!("{err}");
    let (mut right, mut total) = (0, 0);
    for (line, (file, truth)) in String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .zip(&sequences)
    {
        let j: serde_json::Value = serde_json::from_str(line).unwrap();
        assert_eq!(j["file"], file.as_str());
        let from = j["learned_from"].as_array().unwrap();
        assert!(
            !from.is_empty() && from.iter().all(|f| f != file.as_str()),
            "{line}"
        );
        let frames: Vec<i64> = j["boundaries"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b["frame"].as_i64().unwrap())
            .collect();
        for (found, t) in frames.iter().zip(&truth[1..]) {
            total += 1;
            // Half a second at 30 fps.
            right += ((found - t.0 as i64).abs() <= 15) as usize;
        }
        eprintln!("{file}: boundaries {frames:?}, joined at {:?}", &truth[1..]);
    }
    assert_eq!(total, (actions.len() - 1) * styles.len());
    assert!(4 * right >= 3 * total, "{right} of {total} within 0.5 s");
}

/// Points all relative to another are compared in the body's frame unless `--world-frame` is
/// given: a real sequence turned 137° about the vertical is segmented from an unturned
/// template as `--body-frame` segments it, and as recorded it is not.
#[test]
fn segment_compares_a_body_in_its_own_frame_by_default() {
    let Some(data) = common::shared_data("segment_compares_a_body_in_its_own_frame_by_default")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let joined = |style: &str| {
        let takes: Vec<hstmm::Motion> = ["bye", "bow", "byebye"]
            .iter()
            .map(|a| {
                let path = data.join(format!("bandai-actions/data/dataset-1_{a}_{style}_001.bvh"));
                hstmm::formats::read_file(&path).unwrap().1
            })
            .collect();
        common::concat::join(&takes, 0.3)
    };
    let template = joined("angry");
    let sequence = joined("proud");
    let turned = common::concat::turned(&sequence.motion, 137.0, [0.0, 0.0]);
    let t = write_csv(dir.path(), "angry.csv", &template.motion);
    let s = write_csv(dir.path(), "proud_turned.csv", &turned);
    let cuts = cuts_arg(&template.cuts);
    let run = |frame: &[&str]| {
        let mut args = vec![
            "segment",
            &t,
            "--cuts",
            &cuts,
            "--points",
            "Head-Hips,Hand_L-Hips,Hand_R-Hips,Foot_L-Hips,Foot_R-Hips",
            &s,
            "--json",
        ];
        args.extend(frame);
        let out = hstmm(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        j["boundaries"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b["frame"].as_i64().unwrap())
            .collect::<Vec<i64>>()
    };
    let natural = run(&[]);
    assert_eq!(natural, run(&["--body-frame"]));
    let within = |frames: &[i64]| {
        frames
            .iter()
            .zip(&sequence.cuts[1..])
            .filter(|(f, t)| (**f - t.0 as i64).abs() <= 15)
            .count()
    };
    eprintln!(
        "natural {natural:?}, as recorded {:?}, joined at {:?}",
        run(&["--world-frame"]),
        &sequence.cuts[1..]
    );
    assert_eq!(within(&natural), 2, "{natural:?} vs {:?}", sequence.cuts);
    assert_ne!(natural, run(&["--world-frame"]));
    let both = hstmm(&[
        "segment",
        &t,
        "--cuts",
        &cuts,
        "--points",
        "Head-Hips",
        &s,
        "--body-frame",
        "--world-frame",
    ]);
    assert_eq!(both.status.code(), Some(2));
}

/// `morph` of whole walks cuts them into cycles by default (`--cycles auto`), a number of cycles
/// on request, and says what it did in the JSON: each prototype's cycles and touchdowns, the
/// result's, the feet's speed where low against the prototypes' (no contact detector) and the
/// largest frame-to-frame correction of planting. `--cycles off` morphs whole takes; a number
/// of cycles with `--cuts`, or of prototypes that are not cyclic, is refused with exit code 2.
#[test]
fn morph_cuts_walks_into_cycles_and_reports_the_feet() {
    let Some(data) = common::shared_data("morph_cuts_walks_into_cycles_and_reports_the_feet")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("walk.bvh");
    let out = out.to_str().unwrap();
    let walk = |s: &str| {
        data.join(format!("bandai-walk/data/dataset-1_walk_{s}_001.bvh"))
            .to_str()
            .unwrap()
            .to_string()
    };
    let (giant, shy) = (walk("giant"), walk("not-confident"));
    let json = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec![
            "morph",
            &giant,
            &shy,
            "--weights",
            "0.5,0.5",
            "--out",
            out,
            "--json",
        ];
        args.extend_from_slice(extra);
        let o = hstmm(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let j = json(&[]);
    assert_eq!(j["cycles"]["prototype_cycles"], serde_json::json!([4, 10]));
    assert_eq!(
        j["cycles"]["result_cycles"], 7,
        "the weighted mean of 4 and 10"
    );
    assert_eq!(j["primitives"], 12);
    assert_eq!(j["primitive_names"][0], "lead-in");
    let a = j["low_feet"]["lowest_fifth_ratio"].as_f64().unwrap();
    let b = j["low_feet"]["near_floor_ratio"].as_f64().unwrap();
    assert!(a <= 1.2 && b <= 1.2, "{a} {b}");
    assert!(
        j["contacts"]["largest_correction_step_cm"]
            .as_f64()
            .unwrap()
            < 2.0
    );
    let three = json(&["--cycles", "3"]);
    assert_eq!(three["cycles"]["result_cycles"], 3);
    assert!(three["duration_s"].as_f64().unwrap() < j["duration_s"].as_f64().unwrap());
    let whole = json(&["--cycles", "off"]);
    assert!(whole["cycles"].is_null());
    assert_eq!(whole["primitives"], 1);
    // Refused: cycles with cuts, a count of prototypes that are not cyclic, a bad value.
    let kick = data
        .join("bandai-walk/data/dataset-1_kick_normal_001.bvh")
        .to_str()
        .unwrap()
        .to_string();
    for args in [
        vec![
            "morph",
            &giant,
            &shy,
            "--weights",
            "0.5,0.5",
            "--out",
            out,
            "--cycles",
            "3",
            "--cuts",
            "0,50",
            "--cuts",
            "0,50",
        ],
        vec![
            "morph",
            &giant,
            &kick,
            "--weights",
            "0.5,0.5",
            "--out",
            out,
            "--cycles",
            "3",
        ],
        vec![
            "morph",
            &giant,
            &shy,
            "--weights",
            "0.5,0.5",
            "--out",
            out,
            "--cycles",
            "lots",
        ],
    ] {
        let o = hstmm(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        // The first line names what is wrong (clap adds a hint below its own usage errors).
        let first = err.lines().next().unwrap_or_default();
        assert!(
            first.starts_with("error:") && first.contains("cycle"),
            "{err}"
        );
    }
    // Not cyclic under auto: whole takes, and why.
    let o = hstmm(&[
        "morph",
        &giant,
        &kick,
        "--weights",
        "0.5,0.5",
        "--out",
        out,
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(j["cycles_note"].as_str().unwrap().contains("kick"), "{j}");
}

/// `estimate` of whole walks analyses them cycle by cycle: each cycle's weights and the
/// prototype it is nearest to, the label by the nearest prototype (eq. 6's energy) with the
/// most-weighted label beside it, the roots' travel compared; `--label-by weights` uses the
/// weights.
#[test]
fn estimate_analyses_walks_cycle_by_cycle() {
    let Some(data) = common::shared_data("estimate_analyses_walks_cycle_by_cycle") else {
        return;
    };
    let walk = |s: &str, take: u32| {
        data.join(format!("bandai-walk/data/dataset-1_walk_{s}_00{take}.bvh"))
            .to_str()
            .unwrap()
            .to_string()
    };
    let files = [
        walk("happy", 1),
        walk("sad", 1),
        walk("giant", 1),
        walk("sad", 2),
    ];
    let mut args: Vec<&str> = vec!["estimate"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--labels", "happy,sad,giant", "--convex", "--json"]);
    let o = hstmm(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let p = &j["performances"][0];
    assert_eq!(p["segmentation"], "cycles");
    assert_eq!(p["label"], "sad");
    assert_eq!(p["cycles"]["label_by"], "nearest");
    assert_eq!(p["cycles"]["nearest"], 1);
    // Walks are aligned frame by frame: the roots' travel is compared beside the points.
    assert_eq!(p["cycles"]["travel"], true);
    assert_eq!(p["cycles"]["support"], true, "walks have feet");
    let cycles = p["cycles"]["cycles"].as_array().unwrap();
    assert!(cycles.len() >= 4, "{cycles:?}");
    for c in cycles {
        assert_eq!(c["weights"].as_array().unwrap().len(), 3);
        assert!(c["end"].as_u64() > c["start"].as_u64());
    }
    args.extend(["--label-by", "weights"]);
    let o = hstmm(&args);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["performances"][0]["cycles"]["label_by"], "weights");
}

/// Weights that cancel out, weights far outside the prototypes without saying so, an estimate
/// with one prototype, and a one-frame motion to write: each is an error that says why (exit
/// 2), and nothing is written.
#[test]
fn unusable_weights_one_prototype_and_one_frame_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for b in hstmm::demo::Demo::Walking.prototypes().unwrap() {
        let path = dir.path().join(format!("{}.trc", b.motion.name));
        hstmm::formats::write_file(&b.motion, &path).unwrap();
        files.push(path.to_string_lossy().into_owned());
    }
    let out = dir.path().join("out.trc");
    let out_s = out.to_str().unwrap();
    let morph = |weights: &str, extra: &[&str]| {
        let mut args = vec!["morph", &files[0], &files[1], "--cycles", "off"];
        args.extend_from_slice(&["--weights", weights, "--out", out_s]);
        args.extend_from_slice(extra);
        hstmm(&args)
    };
    let cases = [
        ("1e308,-1e308", "sum to 0"),
        ("0.3,-0.3", "sum to 0"),
        ("1e308,1e308", "sum to inf"),
        ("20,-19", "--allow-extrapolation"),
    ];
    for (weights, says) in cases {
        let o = morph(weights, &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{weights}: {err}");
        assert!(
            err.contains(says) && !err.contains("panicked"),
            "{weights}: {err}"
        );
        assert!(!out.exists(), "{weights}: nothing is written");
    }
    let o = morph("20,-19", &["--allow-extrapolation"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.exists());

    let o = hstmm(&["estimate", &files[0], &files[1], "--prototypes", "1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("at least two"), "{err}");

    let m = hstmm::demo::Demo::Walking
        .prototypes()
        .unwrap()
        .remove(0)
        .motion;
    let one = m.slice(0, 1).unwrap();
    for format in [Format::Trc, Format::Csv, Format::Bvh] {
        let e = write_string(&one, format).unwrap_err().to_string();
        assert!(
            e.contains("1 frame") && e.contains("at least 2"),
            "{format:?}: {e}"
        );
    }
}
