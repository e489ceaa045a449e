//! The editor driven through egui_kittest with a real wgpu device (software Vulkan in CI).

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::gui::harness;
use eframe::egui;
use egui_kittest::kittest::Queryable;
use hstmm::app::Demo;

#[test]
fn starts_on_the_demo_and_space_plays() {
    let mut h = harness();
    h.run();
    assert_eq!(h.state().session.figures.len(), 3);
    assert!(
        h.state().session.morph.result.is_some(),
        "the morph of the demo styles is shown"
    );
    assert!(
        h.query_all_by_label("walk_sad").next().is_some(),
        "the prototypes are listed"
    );
    let before = h.state().current_frame(0);
    h.key_press(egui::Key::Space);
    for _ in 0..30 {
        h.step();
    }
    assert!(h.state().playback.playing);
    assert!(
        h.state().current_frame(0) > before,
        "the frame advances while playing"
    );
    h.key_press(egui::Key::Space);
    h.step();
    let paused = h.state().current_frame(0);
    h.key_press(egui::Key::ArrowRight);
    h.step();
    assert_eq!(
        h.state().current_frame(0),
        paused + 1,
        "a step moves one frame"
    );
}

#[test]
fn opening_files_goes_through_one_path_and_errors_are_shown() {
    let dir = tempfile::tempdir().unwrap();
    let broken = dir.path().join("broken.bvh");
    std::fs::write(&broken, "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0\n").unwrap();
    let good = dir.path().join("writer.csv");
    let icar = hstmm::demo::handwriting::icar(hstmm::demo::handwriting::WRITER_A).unwrap();
    hstmm::formats::write_file(&icar.motion, &good).unwrap();
    let mut h = harness();
    h.run();
    h.state_mut().open_paths(std::slice::from_ref(&broken));
    h.state_mut().wait_for_background();
    h.run();
    assert_eq!(h.state().diagnostics.errors.len(), 1);
    // In the menu bar (the newest problem) and in the side panel's list.
    assert_eq!(
        h.query_all_by_label_contains("broken.bvh").count(),
        2,
        "the error is in the window"
    );
    assert_eq!(h.state().session.figures.len(), 3, "the session goes on");
    h.state_mut().open_paths(std::slice::from_ref(&good));
    h.state_mut().wait_for_background();
    h.run();
    assert_eq!(
        h.state().session.figures.len(),
        1,
        "a file replaces the demo"
    );
    assert_eq!(h.state().session.figures[0].motion.point_count(), 10);
    assert_eq!(h.state().state.recent_files.first(), Some(&good));
}

#[test]
fn a_saved_project_reopens_to_the_same_state() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("walks.json");
    let mut h = harness();
    h.run();
    h.state_mut()
        .editor
        .apply(hstmm::editor::command::Command::SetWeight {
            primitive: Some(1),
            prototype: 2,
            value: 0.8,
            convex: true,
        })
        .unwrap();
    h.state_mut().save_project(&path);
    assert!(
        h.state().diagnostics.errors.is_empty(),
        "{:?}",
        h.state().diagnostics.errors
    );
    let saved = h.state().editor.project.clone();
    let mut again = harness();
    again.state_mut().load_demo(Demo::Kata);
    again.state_mut().open_project(&path);
    again.state_mut().wait_for_background();
    again.run();
    assert!(
        again.state().diagnostics.errors.is_empty(),
        "{:?}",
        again.state().diagnostics.errors
    );
    assert_eq!(again.state().editor.project, saved);
    assert_eq!(again.state().session.figures.len(), 3);
    assert_eq!(again.state().session.figures[0].motion.name, "walk_sad");
}

#[test]
fn a_bvh_units_choice_reads_files_in_it_and_the_project_keeps_it() {
    use common::fixtures::person_bvh;
    use hstmm::formats::LengthUnit;
    let dir = tempfile::tempdir().unwrap();
    let files: Vec<_> = ["a.bvh", "b.bvh"]
        .iter()
        .map(|name| {
            let path = dir.path().join(name);
            // A person 1.75 m tall written in centimetres.
            std::fs::write(&path, person_bvh(LengthUnit::Centimetre, 1.0)).unwrap();
            path
        })
        .collect();
    let height = |app: &hstmm::app::HstmmApp, k: usize| {
        let m = &app.session.figures[k].motion;
        let ys: Vec<f64> = (0..m.point_count())
            .filter_map(|p| m.position(0, p))
            .map(|p| p[1])
            .collect();
        ys.iter().cloned().fold(f64::MIN, f64::max) - ys.iter().cloned().fold(f64::MAX, f64::min)
    };
    let mut h = harness();
    h.state_mut().open_paths(&files[..1]);
    h.state_mut().wait_for_background();
    assert!((height(h.state(), 0) - 1.75).abs() < 1e-6, "guessed: cm");
    // Read as inches from now on: the second file joins 2.54 times taller.
    h.state_mut().bvh_units = Some(LengthUnit::Inch);
    h.state_mut().open_paths(&files[1..]);
    h.state_mut().wait_for_background();
    h.run();
    assert!(
        h.state().diagnostics.errors.is_empty(),
        "{:?}",
        h.state().diagnostics.errors
    );
    assert!((height(h.state(), 1) - 1.75 * 2.54).abs() < 1e-6);
    let p = &h.state().editor.project;
    assert_eq!(p.prototypes[0].units, None);
    assert_eq!(p.prototypes[1].units, Some(LengthUnit::Inch));
    let project = dir.path().join("units.json");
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
    assert!((height(again.state(), 0) - 1.75).abs() < 1e-6);
    assert!(
        (height(again.state(), 1) - 1.75 * 2.54).abs() < 1e-6,
        "the project keeps the unit"
    );
}

#[test]
fn viewport_snapshot_of_the_demo() {
    let mut h = harness();
    h.run();
    h.snapshot("demo_viewport");
}

#[test]
fn handwriting_demo_shows_the_arm_writing_the_morph() {
    let mut h = harness();
    h.state_mut().load_demo(Demo::Handwriting);
    h.state_mut().wait_for_background();
    h.run();
    let app = h.state();
    assert_eq!(app.session.figures.len(), 2);
    let robot = app.session.morph.robot.as_ref().expect("the PA-10 figure");
    let result = app.session.morph.result.as_ref().unwrap();
    assert_eq!(robot.motion.frame_count(), result.motion.frame_count());
    // The flange moves over the board as far as the scaled word: a few decimetres.
    let flange = robot.motion.point_index("PA10_FLANGE").unwrap();
    let xs: Vec<f64> = (0..robot.motion.frame_count())
        .map(|f| robot.motion.position(f, flange).unwrap()[1])
        .collect();
    let span =
        xs.iter().cloned().fold(f64::MIN, f64::max) - xs.iter().cloned().fold(f64::MAX, f64::min);
    assert!(span > 0.1 && span < 0.5, "{span}");
    h.state_mut().playback.seek(5.0);
    h.run();
    h.snapshot("handwriting_viewport");
}

#[test]
fn a_weight_edit_changes_the_result_and_undo_restores_it_exactly() {
    let mut h = harness();
    h.run();
    let before = h.state().editor.project.clone();
    let duration = h
        .state()
        .session
        .morph
        .result
        .as_ref()
        .unwrap()
        .motion
        .duration_s();
    // All primitives to the sad style (the slowest): the result gets longer.
    for p in 0..4 {
        h.state_mut()
            .edit(hstmm::editor::command::Command::SetWeight {
                primitive: Some(p),
                prototype: 0,
                value: 1.0,
                convex: true,
            });
    }
    h.run();
    let slow = h
        .state()
        .session
        .morph
        .result
        .as_ref()
        .unwrap()
        .motion
        .duration_s();
    assert!(slow > duration + 0.5, "{slow} vs {duration}");
    // The slider of the first primitive's sad weight is there and moves with the keyboard.
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, "1 walk · walk_sad");
    slider.focus();
    h.run();
    h.key_press(egui::Key::ArrowLeft);
    h.run();
    let moved = h.state().editor.project.weights[0][0];
    assert!(moved < 1.0, "the slider changed the weight: {moved}");
    // Undo everything: the exact earlier state and result.
    while h.state().editor.can_undo() {
        h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
        h.run();
    }
    assert_eq!(h.state().editor.project, before);
    assert_eq!(
        h.state()
            .session
            .morph
            .result
            .as_ref()
            .unwrap()
            .motion
            .duration_s(),
        duration
    );
    // One slider per primitive and prototype, and the transport's speed and time.
    assert_eq!(
        h.query_all_by_role(egui::accesskit::Role::Slider).count(),
        4 * 3 + 2
    );
}

#[test]
fn trajectory_plot_shows_every_figure_with_boundaries() {
    let mut h = harness();
    h.state_mut().state.show_plot = true;
    h.run();
    // One legend entry per figure, plus the boundaries and the cursor.
    for name in [
        "walk_sad",
        "walk_neutral",
        "walk_happy",
        "result",
        "result boundaries",
        "now",
    ] {
        assert!(
            h.query_all_by_label(name).next().is_some(),
            "{name} missing from the plot"
        );
    }
    assert_eq!(
        h.state().session.morph.boundaries.len(),
        5,
        "four primitives: five boundaries"
    );
    h.snapshot("trajectory_plot");
}

/// On a software adapter the editor paints egui's shapes with its own cheaper shader; the
/// picture is egui's own, up to rounding in the font texture's filtering.
#[test]
fn the_soft_painter_draws_what_egui_draws() {
    let mut h = harness();
    common::gui::load(&mut h, Demo::Kata);
    assert!(h.state().soft_painting(), "lavapipe is a software adapter");
    h.run();
    let soft = h.render().unwrap();
    h.state_mut().stop_soft_painting();
    h.run();
    let egui_own = h.render().unwrap();
    assert_eq!(soft.dimensions(), egui_own.dimensions());
    let (mut differing, mut worst) = (0usize, 0u8);
    for (a, b) in soft.as_raw().chunks(4).zip(egui_own.as_raw().chunks(4)) {
        let d = a
            .iter()
            .zip(b)
            .map(|(x, y)| x.abs_diff(*y))
            .max()
            .unwrap_or(0);
        worst = worst.max(d);
        differing += usize::from(d > 8);
    }
    let pixels = soft.as_raw().len() / 4;
    eprintln!("{differing} of {pixels} pixels differ by more than 8 levels; at most {worst}");
    assert!(
        differing * 1000 < pixels,
        "{differing} of {pixels} pixels differ"
    );
}

/// On opening each demo, the figure in focus (the result) as it stands fills at least half the
/// viewport's height (measured from the camera and its box), and F frames all of them.
#[test]
fn figures_fill_half_the_viewport_when_a_demo_opens() {
    let mut h = harness();
    for demo in Demo::ALL {
        common::gui::load(&mut h, demo);
        h.run();
        let (each, together) = h.state().figure_heights_on_screen();
        let result = *each.last().unwrap();
        eprintln!("{demo:?}: the result {result:.2}, together {together:.2}, each {each:.2?}");
        assert!(
            result >= 0.5,
            "{demo:?}: the result fills {result:.2} of the height"
        );
        h.state_mut().frame_all();
        let (all, together) = h.state().figure_heights_on_screen();
        eprintln!("{demo:?} after F: together {together:.2}, each {all:.2?}");
        assert!(together > 0.0 && all.len() == each.len());
    }
}
