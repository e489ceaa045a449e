//! "Analyse performance" in the real app through egui_kittest: a generated karateka between two
//! skill levels opened as a performance is cut with the prototypes' templates and shows the
//! core's estimate, "Use these weights" sets exactly those weights in one undo step, and a
//! snapshot of the panel. (How well the estimate places performances is tested on the core in
//! `tests/estimate.rs`; the automatic cut of this one is off by the pauses, see the README.)

mod common;

use common::gui::{harness, load};
use eframe::egui;
use egui_kittest::kittest::Queryable;
use hstmm::app::Demo;
use hstmm::demo::kata::{kata_sequence, EXPERT, INTERMEDIATE};
use hstmm::estimate::{estimate, EstimateParams};
use hstmm::hierarchy::{to_common_rate, HierarchicalModel, HierarchyParams};

#[test]
fn a_performance_is_analysed_and_its_weights_are_used_with_undo() {
    let mut h = harness();
    load(&mut h, Demo::Kata);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("karateka.trc");
    let built = kata_sequence(INTERMEDIATE.towards(&EXPERT, 0.5)).unwrap();
    hstmm::formats::write_file(&built.motion, &path).unwrap();
    h.state_mut().analyse_performance(&path);
    h.run();
    let app = h.state();
    let analysis = app
        .analysis
        .as_ref()
        .expect("the performance is under analysis");
    let e = analysis.outcome.as_ref().expect("an estimate").clone();
    // The core's estimate for the same prototypes, cuts and performance cuts.
    let motions: Vec<_> = app.figures.iter().map(|f| f.motion.clone()).collect();
    let p = &app.editor.project;
    let cuts: Vec<_> = p.prototypes.iter().map(|e| e.cuts.clone()).collect();
    let mut params = HierarchyParams::default();
    params.correspondence.lambda = p.lambda;
    let (motions, cuts) = to_common_rate(&motions, &cuts).unwrap();
    let model = HierarchicalModel::build(&motions, &cuts, &params).unwrap();
    let performance_cuts: Vec<(usize, usize)> =
        e.primitives.iter().map(|q| (q.start, q.end)).collect();
    eprintln!(
        "found cuts {performance_cuts:?}, true {:?} ({})",
        built.cuts, analysis.how
    );
    let core = estimate(
        &model,
        &params,
        &analysis.figure.motion,
        &performance_cuts,
        &EstimateParams::default(),
    )
    .unwrap();
    assert_eq!(core, e, "the panel shows the core's estimate");
    assert_eq!(e.primitives.len(), built.cuts.len());
    let names: Vec<&str> = app.figures.iter().map(|f| f.motion.name.as_str()).collect();
    eprintln!(
        "prototypes {names:?}: weights {:?}, residual {:.4}",
        e.weights, e.residual
    );
    // The panel names the performance and offers its weights.
    h.get_by_label_contains("most like");
    let before = app.editor.project.clone();
    h.get_by_label("Use these weights").click();
    h.run();
    let weights = &h.state().editor.project.weights;
    for q in &e.primitives {
        assert_eq!(weights[q.primitive], q.weights, "primitive {}", q.primitive);
    }
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(
        h.state().editor.project,
        before,
        "one undo restores the weights"
    );
    h.snapshot("analysis_panel");
}
