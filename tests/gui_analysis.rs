//! "Analyse performance" in the real app through egui_kittest: a generated karateka half way
//! between two skill levels opened as a performance is cut with the prototypes' templates (the
//! cuts refined by synthesis), placed half way and shows the core's estimate; "Use these
//! weights" sets exactly those weights in one undo step; a snapshot of the panel.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::gui::{harness, load};
use eframe::egui;
use egui_kittest::kittest::Queryable;
use hstmm::app::Demo;
use hstmm::demo::kata::heian_shodan;
use hstmm::estimate::{label, segment_and_estimate, EstimateParams, LabelValue, Labels};

#[test]
fn a_performance_is_analysed_and_its_weights_are_used_with_undo() {
    let mut h = harness();
    load(&mut h, Demo::Kata);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("karateka.trc");
    // A karateka half way between the green (level 4) and the blue belt (5).
    let built = heian_shodan(4.5).unwrap();
    hstmm::formats::write_file(&built.motion, &path).unwrap();
    h.state_mut().analyse_performance(&path);
    h.state_mut().wait_for_analysis();
    h.run();
    let app = h.state();
    let analysis = app
        .session
        .analysis
        .as_ref()
        .expect("the performance is under analysis");
    let e = analysis.outcome.as_ref().expect("an estimate").clone();
    // The core's estimate for the same prototypes, cuts and performance cuts.
    let p = &app.editor.project;
    // Bodies aligned as the editor aligns them, the performance with them.
    let (model, params, prepared) = common::gui::core_model(app);
    let performance = prepared
        .alignment
        .performance(&app.session.figures[0].motion, &analysis.figure.motion);
    let points = hstmm::editor::auto_segment::default_points(&app.session.figures[0].motion);
    let originals: Vec<_> = app
        .session
        .figures
        .iter()
        .map(|f| f.motion.clone())
        .collect();
    let original_cuts: Vec<_> = p.prototypes.iter().map(|e| e.cuts.clone()).collect();
    let core = segment_and_estimate(
        &model,
        &params,
        &originals,
        &original_cuts,
        &points,
        hstmm::estimate::Performance {
            as_recorded: &analysis.figure.motion,
            in_model_frame: &performance,
        },
        &p.segmentation,
        &EstimateParams {
            convex: app.weights.convex,
            ..EstimateParams::default()
        },
    )
    .unwrap();
    let off = core
        .cuts
        .iter()
        .zip(&built.cuts)
        .map(|(a, b)| a.0.abs_diff(b.0).max(a.1.abs_diff(b.1)))
        .max()
        .unwrap_or(0);
    eprintln!(
        "cuts {:?} (true {:?}, off by {off} frames; {})",
        core.cuts, built.cuts, analysis.how
    );
    let core = core.estimate;
    assert_eq!(core, e, "the panel shows the core's estimate");
    assert_eq!(e.primitives.len(), built.cuts.len());
    let names: Vec<&str> = app
        .session
        .figures
        .iter()
        .map(|f| f.motion.name.as_str())
        .collect();
    eprintln!(
        "prototypes {names:?}: weights {:?}, residual {:.4}",
        e.weights, e.residual
    );
    // Half way from the green belt (level 4) to the blue (5), cut within a frame or so.
    assert!(off <= 12, "cut {off} frames off");
    let levels = (1..=7).map(f64::from).collect();
    let (level, _) = label(&Labels::Numeric(levels), &e.weights);
    let LabelValue::Number(level) = level else {
        panic!("numeric labels give numbers");
    };
    eprintln!("skill {level:.3}");
    assert!((level - 4.5).abs() < 0.1, "skill {level}");
    assert!(
        e.weights.iter().all(|w| *w >= 0.0),
        "convex sliders, convex estimate: {:?}",
        e.weights
    );
    // The panel names the performance and offers its weights.
    h.get_by_label_contains("most like");
    let before = app.editor.project.clone();
    // With seven karatekas the side panel scrolls.
    h.get_by_label("Use these weights").scroll_to_me();
    h.run();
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
