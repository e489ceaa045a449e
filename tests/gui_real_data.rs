//! The editor's three uses with real recordings from `../shared/data`, as a new user would try
//! them (skipped, with a note, when the folder is absent): blend happy and sad Bandai walks
//! opened as files; segment a UNIPEN word from a hand-cut template and inspect δ; morph two
//! writers' word, watch the arm write it and change α.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::gui::{harness, inspect_delta};
use eframe::egui;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use hstmm::app::HstmmApp;
use hstmm::editor::command::Command;
use hstmm::segmentation::SegmentationParams;

fn open(h: &mut Harness<'static, HstmmApp>, files: &[std::path::PathBuf]) {
    h.state_mut().open_paths(files);
    h.state_mut().wait_for_background();
    h.run();
    assert!(
        h.state().diagnostics.errors.is_empty(),
        "{:?}",
        h.state().diagnostics.errors
    );
}

#[test]
fn happy_and_sad_bandai_walks_opened_as_files_blend() {
    let Some(data) = common::shared_data("happy_and_sad_bandai_walks_opened_as_files_blend") else {
        return;
    };
    let dir = data.join("bandai-walk/data");
    let mut h = harness();
    open(
        &mut h,
        &[
            dir.join("dataset-1_walk_happy_001.bvh"),
            dir.join("dataset-1_walk_sad_001.bvh"),
        ],
    );
    let app = h.state();
    assert_eq!(app.session.figures.len(), 2, "the files replace the demo");
    let (happy, sad) = (
        app.session.figures[0].motion.duration_s(),
        app.session.figures[1].motion.duration_s(),
    );
    let result = app
        .session
        .morph
        .result
        .as_ref()
        .expect("the two walks blend at once")
        .motion
        .duration_s();
    assert!(
        result > happy.min(sad) && result < happy.max(sad),
        "halfway: {result} between {happy} and {sad}"
    );
    // All happy: the result is the happy walk (same duration).
    h.state_mut().edit(Command::SetWeights {
        primitive: None,
        weights: vec![1.0, 0.0],
    });
    h.run();
    let all_happy = h
        .state()
        .session
        .morph
        .result
        .as_ref()
        .unwrap()
        .motion
        .duration_s();
    assert!((all_happy - happy).abs() < 0.05, "{all_happy} vs {happy}");
    // Opened as whole takes, the walks were cut into their cycles; to cut by hand, cycles off.
    assert_eq!(h.state().editor.project.primitive_names[0], "lead-in");
    h.state_mut().set_cycles(hstmm::cycles::CycleChoice::Off);
    h.state_mut().wait_for_background();
    h.run();
    assert_eq!(h.state().editor.project.primitive_names, ["whole"]);
    // Split in two at the cursor: two primitives, each with its weights, the morph rebuilt.
    h.state_mut().playback.seek(happy / 2.0);
    h.run();
    h.key_press(egui::Key::S);
    h.run();
    h.state_mut().wait_for_background();
    h.run();
    assert_eq!(h.state().editor.project.primitive_names.len(), 2);
    assert_eq!(h.state().session.morph.boundaries.len(), 3);
    assert!(
        h.state().diagnostics.errors.is_empty(),
        "{:?}",
        h.state().diagnostics.errors
    );
}

/// Two walks of other step counts (giant: 4 cycles, not-confident: 10) opened as files are cut
/// into their cycles and shown on the stage for walks (side by side, in place, all framed); the
/// result's number of cycles follows the weights or the number chosen; boundaries are not cut by
/// hand while cycles are on; off gives whole takes back and undo the cycles; a second take
/// analysed cycle by cycle is nearest to its own style.
#[test]
fn walks_of_other_step_counts_are_cut_into_cycles_on_a_stage() {
    use hstmm::cycles::CycleChoice;
    use hstmm::editor::cycle_layout::result_cycles;
    let Some(data) =
        common::shared_data("walks_of_other_step_counts_are_cut_into_cycles_on_a_stage")
    else {
        return;
    };
    let dir = data.join("bandai-walk/data");
    let mut h = harness();
    open(
        &mut h,
        &[
            dir.join("dataset-1_walk_giant_001.bvh"),
            dir.join("dataset-1_walk_not-confident_001.bvh"),
        ],
    );
    let wait = |h: &mut Harness<'static, HstmmApp>| {
        h.state_mut().wait_for_background();
        h.run();
    };
    wait(&mut h);
    let p = &h.state().editor.project;
    assert_eq!(p.primitive_names.len(), 12, "{:?}", p.primitive_names);
    assert_eq!(result_cycles(p), Some(7));
    assert!(p.view.in_place && p.view.side_by_side);
    assert_eq!(h.state().session.morph.boundaries.len(), 7 + 2 + 1);
    // The stage: every figure walks on the spot, so its box now and at the end are close.
    for f in h.state().all_figures() {
        let (a, _) = f.pose_bounds(0).unwrap();
        let (b, _) = f.pose_bounds(f.motion.frame_count() - 1).unwrap();
        let moved = ((a.x - b.x).powi(2) + (a.z - b.z).powi(2)).sqrt();
        assert!(
            moved < 1.5,
            "{} moved {moved} m on the stage",
            f.motion.name
        );
    }
    // All giant: its four cycles, its duration.
    h.state_mut().edit(Command::SetWeights {
        primitive: None,
        weights: vec![1.0, 0.0],
    });
    wait(&mut h);
    assert_eq!(result_cycles(&h.state().editor.project), Some(4));
    let giant = h.state().session.figures[0].motion.duration_s();
    let result = h
        .state()
        .session
        .morph
        .result
        .as_ref()
        .unwrap()
        .motion
        .duration_s();
    assert!((result - giant).abs() < 0.05, "{result} against {giant}");
    // A chosen number of cycles.
    h.state_mut().set_cycles(CycleChoice::Count(3));
    wait(&mut h);
    assert_eq!(h.state().session.morph.boundaries.len(), 3 + 2 + 1);
    // No boundary is moved by hand while cycles are on.
    let cut = h.state().editor.project.prototypes[0].cuts[1];
    h.state_mut().edit(Command::MoveBoundary {
        prototype: 0,
        primitive: 1,
        edge: hstmm::editor::command::Edge::End,
        frame: cut.1 - 2,
    });
    assert!(h
        .state()
        .diagnostics
        .errors
        .last()
        .is_some_and(|e| e.contains("cycles")));
    h.state_mut().diagnostics.errors.clear();
    // Off: whole takes; undo: the cycles again.
    h.state_mut().set_cycles(CycleChoice::Off);
    wait(&mut h);
    assert_eq!(h.state().editor.project.primitive_names, ["whole"]);
    h.state_mut().undo_redo(true);
    wait(&mut h);
    assert_eq!(h.state().editor.project.primitive_names.len(), 12);
    assert_eq!(h.state().editor.project.cycles, CycleChoice::Count(3));
    // A second take of the giant walk, analysed cycle by cycle, is nearest to the giant one.
    h.state_mut()
        .analyse_performance(&dir.join("dataset-1_walk_giant_002.bvh"));
    h.state_mut().wait_for_analysis();
    h.run();
    let analysis = h.state().session.analysis.as_ref().unwrap();
    assert_eq!(analysis.nearest, Some(0), "{}", analysis.how);
    assert!(
        analysis.how.contains("the root's travel compared"),
        "{}",
        analysis.how
    );
    let e = analysis.outcome.as_ref().unwrap();
    assert!(e.primitives.len() >= 3);
    // Two prototypes span little: this take lies further from their best blend than they
    // lie from their mean (residual 2.03 when measured), and the panel says so rather than
    // "explained 0 %".
    assert!(e.residual >= 1.0, "residual {}", e.residual);
    h.get_by_label_contains("outside every blend");
    assert!(h.query_by_label_contains("explained").is_none());
    // The prototypes' sequence of cycles is no movement a recording repeats: no search for
    // occurrences of it (which would find none).
    h.get_by_label_contains("Occurrences: not searched (prototypes in cycles)");
    // Cycles off: whole takes, one primitive each; the recording is looked at again with the
    // prototypes as they now are, and the panel says why nothing is searched.
    h.state_mut().set_cycles(CycleChoice::Off);
    h.state_mut().wait_for_background();
    h.state_mut().wait_for_analysis();
    h.run();
    h.get_by_label_contains("Occurrences: a model of two or more primitives is needed");
    assert!(
        h.state().diagnostics.errors.is_empty(),
        "{:?}",
        h.state().diagnostics.errors
    );
}

/// gsaa1007's "Hotel" cut into letters by hand (frames read off a plot of its pen path).
const GS_HOTEL_CUTS: [(usize, usize); 5] = [(0, 44), (44, 64), (64, 86), (86, 101), (101, 114)];

#[test]
fn a_unipen_word_is_segmented_from_a_hand_cut_template_and_delta_is_inspected() {
    let Some(data) = common::shared_data("a_unipen_word_is_segmented_from_a_hand_cut_template")
    else {
        return;
    };
    let dir = data.join("unipen/data/6/sie/word/gsaa");
    let mut h = harness();
    open(
        &mut h,
        &[dir.join("gsaa1007.dat"), dir.join("gsaa1027.dat")],
    );
    // Five letters: split four times, then the template's hand cuts.
    for (index, name) in ["o", "t", "e", "l"].iter().enumerate() {
        let frames: Vec<usize> = h
            .state()
            .editor
            .project
            .prototypes
            .iter()
            .map(|e| {
                let (s, e) = e.cuts[index];
                s + (e - s) / (5 - index)
            })
            .collect();
        h.state_mut().edit(Command::SplitPrimitive {
            index,
            frames,
            name: name.to_string(),
        });
    }
    h.state_mut().edit(Command::RenamePrimitive {
        index: 0,
        name: "H".into(),
    });
    h.state_mut().edit(Command::SetCuts {
        prototype: 0,
        cuts: GS_HOTEL_CUTS.to_vec(),
    });
    // Writing is slow and small: a shorter smoothing window and a lower still-speed.
    let mut params = SegmentationParams::default();
    params.features.savgol.window_s = 0.1;
    params.features.min_speed = 0.001;
    h.state_mut().edit(Command::SetSegmentation(params));
    h.run();
    assert!(
        h.state().diagnostics.errors.is_empty(),
        "{:?}",
        h.state().diagnostics.errors
    );
    assert_eq!(h.state().characteristic_points(), ["pen"]);
    h.get_by_label("compared in the page's axes");
    h.get_by_label("Segment automatically").click_accesskit();
    h.run();
    h.state_mut().wait_for_background();
    h.run();
    let app = h.state();
    assert!(
        app.diagnostics.errors.is_empty(),
        "{:?}",
        app.diagnostics.errors
    );
    let proposal = &app.session.proposals.list[0];
    assert_eq!(proposal.prototype, 1);
    assert_eq!(proposal.cuts.len(), 5);
    // The last letters within 5 frames (75 ms) of where a person cuts them (e 87, l 102).
    assert!(
        proposal.cuts[3].0.abs_diff(87) <= 5 && proposal.cuts[4].0.abs_diff(102) <= 5,
        "{:?}",
        proposal.cuts
    );
    h.get_by_label("Accept").click_accesskit();
    h.run();
    assert_eq!(
        h.state().editor.project.prototypes[1].cuts,
        proposal_cuts(&h)
    );
    inspect_delta(&mut h, 3);
    assert!(h.query_by_label("δ of e").is_some());
    assert!(h.query_by_label("best match").is_some());
}

fn proposal_cuts(h: &Harness<'static, HstmmApp>) -> Vec<(usize, usize)> {
    h.state().session.proposals.list[0].cuts.clone()
}

#[test]
fn two_writers_word_is_morphed_and_written_by_the_arm_and_alpha_changes_fig16() {
    let Some(data) = common::shared_data("two_writers_word_is_morphed_and_written_by_the_arm")
    else {
        return;
    };
    let dir = data.join("unipen/data/6/sie/word");
    let mut h = harness();
    open(
        &mut h,
        &[dir.join("gsaa/gsaa1007.dat"), dir.join("htca/htca1007.dat")],
    );
    let app = h.state();
    assert!(
        app.session.morph.result.is_some(),
        "the writers at 66.7 and 71.4 Hz morph"
    );
    let robot = app
        .session
        .morph
        .robot
        .as_ref()
        .expect("the arm writes the morph");
    assert_eq!(
        robot.motion.frame_count(),
        app.session
            .morph
            .result
            .as_ref()
            .unwrap()
            .motion
            .frame_count()
    );
    let first = app.session.morph.retargeting.clone().unwrap();
    assert!(first.limits_ok && first.unreachable.is_empty());
    let worst = first.position_error_m.iter().cloned().fold(0.0, f64::max);
    assert!(worst < 1e-4, "the flange follows the pen path: {worst} m");
    h.state_mut().edit(Command::SetAlpha(5.0));
    h.run();
    let second = h.state().session.morph.retargeting.clone().unwrap();
    let total = |v: &[f64]| v.iter().sum::<f64>();
    assert!(
        total(&second.joint_velocity) < total(&first.joint_velocity),
        "larger α: less joint motion ({} vs {})",
        total(&second.joint_velocity),
        total(&first.joint_velocity)
    );
}

/// Two real files of each kind open with the figure in focus filling at least half the
/// viewport's height: Bandai walks (BVH, centimetres) and two writers' UNIPEN "Hotel".
#[test]
fn real_files_open_with_the_figures_large() {
    let Some(data) = common::shared_data("real_files_open_with_the_figures_large") else {
        return;
    };
    let walks = data.join("bandai-walk/data");
    let words = data.join("unipen/data/6/sie/word");
    let cases = [
        vec![
            walks.join("dataset-1_walk_happy_001.bvh"),
            walks.join("dataset-1_walk_sad_001.bvh"),
        ],
        vec![
            words.join("gsaa/gsaa1007.dat"),
            words.join("htca/htca1007.dat"),
        ],
    ];
    for files in cases {
        let mut h = harness();
        open(&mut h, &files);
        let (each, together) = h.state().figure_heights_on_screen();
        let result = *each.last().unwrap();
        eprintln!("{files:?}: the result {result:.2}, together {together:.2}, each {each:.2?}");
        assert!(result >= 0.5, "{files:?}: the result fills {result:.2}");
    }
}

/// Two real BVH walks of one hierarchy: the editor's result is that skeleton's forward
/// kinematics, so every bone keeps its length (within 0.1 %) in the preview and in every export.
#[test]
fn the_preview_of_real_bvh_walks_keeps_its_bones() {
    let Some(data) = common::shared_data("the_preview_of_real_bvh_walks_keeps_its_bones") else {
        return;
    };
    let walks = data.join("bandai-walk/data");
    let mut h = harness();
    open(
        &mut h,
        &[
            walks.join("dataset-1_walk_active_001.bvh"),
            walks.join("dataset-1_walk_tired_001.bvh"),
        ],
    );
    let result = h
        .state()
        .session
        .morph
        .result
        .as_ref()
        .unwrap()
        .motion
        .clone();
    let (change, bone) = hstmm::quality::bone_length_change(&result).unwrap();
    eprintln!("preview: largest bone change {change:.2e} % ({bone})");
    assert!(change < 0.1, "{bone} changes {change} %");
    let dir = tempfile::tempdir().unwrap();
    for ext in ["trc", "csv", "bvh"] {
        let path = dir.path().join(format!("result.{ext}"));
        h.state_mut().export(&path);
        let back = hstmm::formats::read_file(&path).unwrap().1;
        let mut back = back;
        back.edges = result.edges.clone();
        let (change, bone) = hstmm::quality::bone_length_change(&back).unwrap();
        eprintln!("{ext}: largest bone change {change:.2e} % ({bone})");
        assert!(change < 0.1, "{ext}: {bone} changes {change} %");
    }
    // glTF: an armature over the result's joints (tests/gltf_export.rs checks the content).
    for ext in ["glb", "gltf"] {
        let path = dir.path().join(format!("result.{ext}"));
        h.state_mut().export(&path);
        let bytes = std::fs::read(&path).unwrap();
        let json = if ext == "glb" {
            assert_eq!(&bytes[..4], b"glTF");
            let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
            bytes[20..20 + json_len].to_vec()
        } else {
            assert!(dir.path().join("result.bin").is_file());
            bytes
        };
        let root = gltf_json::Root::from_slice(&json).unwrap();
        assert_eq!(root.skins[0].joints.len(), result.point_count(), "{ext}");
    }
    assert!(
        h.state().diagnostics.errors.is_empty(),
        "{:?}",
        h.state().diagnostics.errors
    );
}
