//! Files in the editor: read in the background while the window keeps drawing, prototypes
//! added, removed and replaced as undoable edits, and CSVs in other layouts opened through a
//! column mapping that the project keeps.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::gui::harness;
use egui_kittest::kittest::Queryable;
use hstmm::editor::command::Command;

/// The session as a user sees it: the project, the figures' motions and the result's frames.
fn session_of(
    app: &hstmm::app::HstmmApp,
) -> (
    hstmm::editor::project::Project,
    Vec<hstmm::Motion>,
    Option<hstmm::Motion>,
) {
    (
        app.editor.project.clone(),
        app.session
            .figures
            .iter()
            .map(|f| f.motion.clone())
            .collect(),
        app.session.morph.result.as_ref().map(|f| f.motion.clone()),
    )
}

#[test]
fn undo_of_adding_a_prototype_restores_the_session_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let paths: Vec<_> = [
        hstmm::demo::walking::SAD,
        hstmm::demo::walking::HAPPY,
        hstmm::demo::walking::NEUTRAL,
    ]
    .iter()
    .enumerate()
    .map(|(k, style)| {
        let built = hstmm::demo::walking::walking_sequence(*style).unwrap();
        let path = dir.path().join(format!("walk{k}.trc"));
        hstmm::formats::write_file(&built.motion, &path).unwrap();
        path
    })
    .collect();
    let mut h = harness();
    h.state_mut().open_paths(&paths[..2]);
    h.state_mut().wait_for_background();
    h.run();
    assert!(
        h.state().diagnostics.errors.is_empty(),
        "{:?}",
        h.state().diagnostics.errors
    );
    assert_eq!(h.state().session.figures.len(), 2);
    // Some edits before, so that the history has something to keep.
    h.state_mut().edit(Command::SetWeights {
        primitive: None,
        weights: vec![0.3, 0.7],
    });
    h.state_mut().wait_for_background();
    h.run();
    let before = session_of(h.state());
    assert!(before.2.is_some(), "a result");
    h.state_mut().open_paths(&paths[2..]);
    h.state_mut().wait_for_background();
    h.run();
    assert_eq!(h.state().session.figures.len(), 3, "the third joins");
    assert_eq!(h.state().editor.project.weights[0], [0.3, 0.7, 0.0]);
    h.state_mut().undo_redo(true);
    h.state_mut().wait_for_background();
    h.run();
    assert_eq!(
        session_of(h.state()),
        before,
        "undo gives the session back exactly"
    );
    // Redo brings the third back without reading it again; removing it is an edit too.
    std::fs::remove_file(&paths[2]).unwrap();
    h.state_mut().undo_redo(false);
    h.state_mut().wait_for_background();
    h.run();
    assert_eq!(h.state().session.figures.len(), 3);
    h.state_mut().edit(Command::RemovePrototype { index: 2 });
    h.state_mut().wait_for_background();
    h.run();
    assert_eq!(session_of(h.state()), before);
    // And the first file opened over the demo: undo brings the demo back.
    common::gui::load(&mut h, hstmm::app::Demo::Walking);
    let demo = session_of(h.state());
    h.state_mut().open_paths(&paths[..1]);
    h.state_mut().wait_for_background();
    h.run();
    assert_eq!(h.state().session.figures.len(), 1);
    h.state_mut().undo_redo(true);
    h.state_mut().wait_for_background();
    h.run();
    assert_eq!(session_of(h.state()), demo);
    assert!(
        h.state().diagnostics.errors.is_empty(),
        "{:?}",
        h.state().diagnostics.errors
    );
}

#[test]
fn a_csv_in_another_layout_opens_through_a_mapping_the_project_keeps() {
    let dir = tempfile::tempdir().unwrap();
    // Two generated "kicks" in the lateral-kick layout: x, y, then minutes, seconds, hundredths.
    let write = |name: &str, amplitude: f64, frames: usize| {
        let mut text = String::from("x,y,min,seg,milseg\n");
        for k in 0..frames {
            let t = 62.0 + k as f64 / 60.0;
            let s = (k as f64 / (frames - 1) as f64 * std::f64::consts::PI).sin();
            let cs = ((t.fract() * 100.0) + 1e-6).floor();
            text.push_str(&format!(
                "{:.2},{:.2},1,{},{cs}\n",
                -200.0 + amplitude * s,
                -190.0 + 0.5 * amplitude * s,
                t.floor() as i64 - 60
            ));
        }
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        path
    };
    let novice = write("novice.csv", 40.0, 160);
    let expert = write("expert.csv", 80.0, 120);
    let mut h = harness();
    h.state_mut().open_paths(std::slice::from_ref(&novice));
    h.state_mut().wait_for_background();
    h.run();
    assert_eq!(
        h.state().pending_mapping().as_deref(),
        Some("time=min,seg,milseg; point=x,y; units=m"),
        "the dialog suggests the layout"
    );
    assert!(
        h.query_by_label("CSV column mapping").is_some(),
        "the dialog is shown"
    );
    h.state_mut().accept_mapping();
    h.state_mut().wait_for_background();
    h.run();
    h.state_mut().open_paths(std::slice::from_ref(&expert));
    h.state_mut().wait_for_background();
    h.state_mut().accept_mapping();
    h.state_mut().wait_for_background();
    h.run();
    let app = h.state();
    assert!(
        app.diagnostics.errors.is_empty(),
        "{:?}",
        app.diagnostics.errors
    );
    assert_eq!(app.session.figures.len(), 2);
    assert_eq!(app.session.figures[0].motion.fps(), 60.0);
    assert!(app.session.morph.result.is_some(), "the two kicks morph");
    assert!(app
        .editor
        .project
        .prototypes
        .iter()
        .all(|e| e.columns.is_some()));
    // Saved and opened again: the mapping comes with the project, no dialog.
    let project = dir.path().join("kicks.json");
    h.state_mut().save_project(&project);
    let mut again = harness();
    again.state_mut().open_project(&project);
    again.state_mut().wait_for_background();
    again.run();
    assert!(
        again.state().diagnostics.errors.is_empty(),
        "{:?}",
        again.state().diagnostics.errors
    );
    assert_eq!(again.state().pending_mapping(), None);
    assert_eq!(again.state().session.figures.len(), 2);
    assert_eq!(again.state().session.figures[1].motion.frame_count(), 120);
}

/// The real lateral-kick trials through the mapping: a novice's and an expert's kick morph.
#[test]
fn the_real_kick_trials_morph_through_the_mapping() {
    let Some(data) = common::shared_data("the_real_kick_trials_morph_through_the_mapping") else {
        return;
    };
    let kick = data.join("karate-kick");
    let files = [
        kick.join("novice/02_MEDIA/DM1_LAT_P1.csv"),
        kick.join("expert/02_MEDIA/DM1_LAT_P3.csv"),
    ];
    let mut h = harness();
    for f in &files {
        h.state_mut().open_paths(std::slice::from_ref(f));
        h.state_mut().wait_for_background();
        assert_eq!(
            h.state().pending_mapping().as_deref(),
            Some("time=min,seg,milseg; point=x,y; units=m")
        );
        h.state_mut().accept_mapping();
        h.state_mut().wait_for_background();
    }
    h.run();
    let app = h.state();
    assert!(
        app.diagnostics.errors.is_empty(),
        "{:?}",
        app.diagnostics.errors
    );
    let rates: Vec<f64> = app.session.figures.iter().map(|f| f.motion.fps()).collect();
    assert_eq!(rates, [60.0, 30.0], "each trial at its camera's rate");
    assert!(app.session.morph.result.is_some());
}

/// A real Vicon gait capture whose marker set names 14 markers it never recorded (heels, arms,
/// the knee devices of Plug-in Gait): opened twice, its prototypes morph without them, the
/// result lacks them, and the panel says which were left out (before, the morph failed on
/// "point \"LKD1\" of prototype 0 has no valid sample").
#[test]
fn markers_a_capture_never_recorded_are_left_out_and_named() {
    let Some(data) = common::shared_data("markers_a_capture_never_recorded_are_left_out_and_named")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let source = data.join("c3d/sample_03/gait-raw.c3d");
    let paths: Vec<_> = ["first.c3d", "second.c3d"]
        .iter()
        .map(|name| {
            let path = dir.path().join(name);
            std::fs::copy(&source, &path).unwrap();
            path
        })
        .collect();
    let mut h = harness();
    h.state_mut().open_paths(&paths);
    h.state_mut().wait_for_background();
    h.run();
    h.state_mut().wait_for_background();
    h.run();
    let app = h.state();
    assert!(
        app.diagnostics.errors.is_empty(),
        "{:?}",
        app.diagnostics.errors
    );
    let result = &app.session.morph.result.as_ref().expect("a result").motion;
    assert_eq!(result.point_count(), 27 - 14);
    assert!(result.point_index("LHEE").is_none() && result.point_index("LANK").is_some());
    // The result's stick figure joins its own points, as the prototypes' joins theirs.
    let names = |m: &hstmm::Motion, [a, b]: [usize; 2]| {
        (m.point_names()[a].clone(), m.point_names()[b].clone())
    };
    let figure = &app.session.figures[0].motion;
    let mut expected: Vec<(String, String)> = figure
        .edges
        .iter()
        .map(|&e| names(figure, e))
        .filter(|(a, b)| result.point_index(a).is_some() && result.point_index(b).is_some())
        .collect();
    let mut got: Vec<(String, String)> = result.edges.iter().map(|&e| names(result, e)).collect();
    expected.sort();
    got.sort();
    assert!(
        !got.is_empty() && got == expected,
        "{got:?} against {expected:?}"
    );
    let note = "14 points never recorded in some prototype left out: LKD1, LKD2, LHEE, LMAK, \
                RKD1, RKD2, RHEE, RMAK, LSHO, LELB, LWRI, RSHO, RELB, RWRI";
    assert!(h.query_by_label(note).is_some(), "the panel names them");
}
