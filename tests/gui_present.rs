//! Presentation mode under egui_kittest: F11 enters it, the arrow keys move the big slider and
//! the result changes as the core computes it, a number key applies its preset, Esc leaves.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::gui::core_result;
use common::gui::{harness, load};
use eframe::egui;
use hstmm::app::Demo;
use hstmm::editor::presentation::{Axis, STEP};

fn result_positions(app: &hstmm::app::HstmmApp) -> Vec<f64> {
    let m = &app.session.morph.result.as_ref().expect("a result").motion;
    (0..m.frame_count())
        .flat_map(|f| (0..m.point_count()).flat_map(move |p| m.position(f, p).unwrap()))
        .collect()
}

#[test]
fn keys_drive_the_skill_slider_and_presets_and_esc_leaves() {
    let mut h = harness();
    load(&mut h, Demo::Kata);
    let n = h.state().session.figures.len();
    assert_eq!(n, 7, "seven karatekas");
    h.key_press(egui::Key::F11);
    h.run();
    let start = h
        .state()
        .presentation
        .as_ref()
        .expect("F11 enters presentation mode")
        .axis
        .clone();
    assert_eq!(start.prototypes, (0..7).collect::<Vec<_>>());
    let before = result_positions(h.state());
    // Two presses to the right: the slider moves two steps and every primitive's weights are
    // the axis's there.
    h.key_press(egui::Key::ArrowRight);
    h.run();
    h.key_press(egui::Key::ArrowRight);
    h.run();
    h.state_mut().wait_for_background();
    h.run();
    let axis = h.state().presentation.as_ref().unwrap().axis.clone();
    assert!((axis.position - (start.position + 2.0 * STEP)).abs() < 1e-9);
    let expected = Axis::all(7, 0.0).weights_at(7, axis.position);
    for row in &h.state().editor.project.weights {
        assert_eq!(*row, expected);
    }
    let after = result_positions(h.state());
    assert_ne!(before, after, "the result changed");
    let core = core_result(h.state());
    let worst = after
        .iter()
        .zip(&core)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert_eq!(after.len(), core.len());
    assert!(worst < 1e-9, "the result is the core's: {worst}");
    // Key 4: a beginner who improves with every technique (LC 2).
    h.key_press(egui::Key::Num4);
    h.run();
    h.state_mut().wait_for_background();
    h.run();
    let rows = h.state().editor.project.weights.clone();
    let l = rows.len();
    assert_eq!(l, 20);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(
            *row,
            Axis::all(7, 0.0).weights_at(7, k as f64 / (l - 1) as f64)
        );
    }
    assert_eq!(rows[0][0], 1.0, "the first technique as the white belt");
    assert_eq!(rows[19][6], 1.0, "the last as the black belt");
    let core = core_result(h.state());
    let shown = result_positions(h.state());
    assert!(shown.iter().zip(&core).all(|(a, b)| (a - b).abs() < 1e-9));
    // Beyond the last: the slider says so.
    h.key_press(egui::Key::Num5);
    h.run();
    h.state_mut().wait_for_background();
    h.run();
    assert!(h.state().presentation.as_ref().unwrap().axis.extrapolated());
    assert!(h.state().editor.project.weights[0][6] > 1.0);
    h.key_press(egui::Key::Num2);
    h.state_mut().wait_for_background();
    h.run();
    h.run();
    h.snapshot("presentation");
    h.key_press(egui::Key::Escape);
    h.run();
    assert!(h.state().presentation.is_none(), "Esc leaves");
    // Every step was an edit: undo walks back to before presentation mode.
    while h.state().editor.can_undo() {
        h.state_mut().undo_redo(true);
    }
    assert_eq!(h.state().editor.project.weights[0], vec![1.0 / 7.0; 7]);
}
