//! Editing in the real app through egui_kittest (issue: editor part 2): weight sliders and
//! boundaries dragged with the pointer, the morph recomputed as the core computes it, undo back
//! to the exact earlier state, automatic segmentation of the demo, and snapshots of the
//! timeline, the weights panel, the δ inspector and the PA-10 view.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::gui::core_result;
use common::gui::{harness, inspect_delta, load};
use eframe::egui;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use hstmm::app::{Demo, HstmmApp};
use hstmm::editor::playback::Sync;

fn result_positions(app: &HstmmApp) -> Vec<f64> {
    let m = &app.session.morph.result.as_ref().expect("a result").motion;
    (0..m.frame_count())
        .flat_map(|f| (0..m.point_count()).flat_map(move |p| m.position(f, p).unwrap()))
        .collect()
}

/// Presses at `from`, moves in steps to `to` and releases there.
fn drag(h: &mut Harness<'static, HstmmApp>, from: egui::Pos2, to: egui::Pos2) {
    h.hover_at(from);
    h.run();
    h.drag_at(from);
    h.run();
    for k in 1..=6 {
        h.hover_at(from + (to - from) * (k as f32 / 6.0));
        h.run();
    }
    h.drop_at(to);
    h.run();
}

#[test]
fn dragging_a_weight_slider_changes_the_result_as_the_core_computes_it_and_undo_restores_it() {
    let mut h = harness();
    let before = h.state().editor.project.clone();
    let before_result = result_positions(h.state());
    let duration = h
        .state()
        .session
        .morph
        .result
        .as_ref()
        .unwrap()
        .motion
        .duration_s();
    let rect = h
        .get_by_role_and_label(egui::accesskit::Role::Slider, "1 walk · walk_sad")
        .rect();
    // From the slider's middle to its right end: the sad weight of "walk" goes to ~1.
    drag(
        &mut h,
        rect.center(),
        egui::pos2(rect.right() + 40.0, rect.center().y),
    );
    let app = h.state();
    let w = &app.editor.project.weights[0];
    assert!(w[0] > 0.9, "the drag moved the weight: {w:?}");
    assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-9, "convex: {w:?}");
    assert_eq!(
        app.editor.project.weights[1], before.weights[1],
        "other rows stay"
    );
    let after = app
        .session
        .morph
        .result
        .as_ref()
        .unwrap()
        .motion
        .duration_s();
    eprintln!("result {duration:.3} s before, {after:.3} s after the drag");
    assert!(
        (after - duration).abs() > 0.01,
        "the duration changed: {after} vs {duration}"
    );
    let core = core_result(app);
    let shown = result_positions(app);
    assert_eq!(core.len(), shown.len());
    let worst = core
        .iter()
        .zip(&shown)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "the result is the core's morph: {worst}");
    // The whole drag is one undo step back to the exact earlier state.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(h.state().editor.project, before);
    assert!(!h.state().editor.can_undo());
    assert_eq!(result_positions(h.state()), before_result);
}

#[test]
fn dragging_a_boundary_moves_the_cut_and_rebuilds_the_morph_and_undo_restores_it() {
    let mut h = harness();
    h.state_mut().playback.sync = Sync::Normalized;
    h.run();
    let before = h.state().editor.project.clone();
    let before_boundaries = h.state().session.morph.boundaries.clone();
    let before_result = result_positions(h.state());
    let frames = before.prototypes[0].frames;
    let (s, e) = before.prototypes[0].cuts[1];
    let rect = h.get_by_label("track walk_sad").rect();
    let x_of = |f: usize| rect.left() + f as f32 / (frames - 1) as f32 * rect.width();
    // Grab the end of "wave" and pull it a good way to the right, without snapping.
    let target = e + (before.prototypes[0].cuts[2].1 - e) / 3;
    let from = egui::pos2(x_of(e), rect.center().y);
    let to = egui::pos2(x_of(target), rect.center().y);
    h.hover_at(from);
    h.run();
    h.drag_at(from);
    h.run();
    h.event(egui::Event::ModifiersChanged(egui::Modifiers::SHIFT));
    for k in 1..=6 {
        h.hover_at(from + (to - from) * (k as f32 / 6.0));
        h.run();
    }
    h.drop_at(to);
    h.event(egui::Event::ModifiersChanged(egui::Modifiers::NONE));
    h.run();
    let cuts = h.state().editor.project.prototypes[0].cuts.clone();
    assert_eq!(cuts[1].0, s, "the start stays");
    assert!(
        cuts[1].1.abs_diff(target) <= 3,
        "the end moved to the pointer: {} vs {target}",
        cuts[1].1
    );
    assert_eq!(cuts[2].0, cuts[1].1, "the shared boundary moved for both");
    // The morph is rebuilt in the background and then shown.
    h.state_mut().wait_for_background();
    h.run();
    assert_ne!(h.state().session.morph.boundaries, before_boundaries);
    let core = core_result(h.state());
    assert_eq!(
        core,
        result_positions(h.state()),
        "the new result is the core's"
    );
    // Undo gives back the earlier model at once (the editor keeps recent models).
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(h.state().editor.project, before);
    assert_eq!(h.state().session.morph.boundaries, before_boundaries);
    assert_eq!(result_positions(h.state()), before_result);
}

#[test]
fn a_boundary_snaps_to_a_key_feature_unless_shift_is_held() {
    let mut h = harness();
    h.state_mut().playback.sync = Sync::Normalized;
    h.run();
    let project = h.state().editor.project.clone();
    let frames = project.prototypes[0].frames;
    let (s, e) = project.prototypes[0].cuts[0];
    let features: Vec<usize> = hstmm::editor::auto_segment::key_feature_frames(
        &h.state().session.figures[0].motion,
        &h.state().characteristic_points(),
        &project.segmentation,
    )
    .unwrap();
    // A key feature inside the first primitive, away from its ends.
    let f = *features
        .iter()
        .find(|&&f| f > s + (e - s) / 4 && f < e - 20)
        .expect("a key feature inside the first primitive");
    let rect = h.get_by_label("track walk_sad").rect();
    let x_of = |f: usize| rect.left() + f as f32 / (frames - 1) as f32 * rect.width();
    // Release 3 points beside the feature: the end lands on it.
    drag(
        &mut h,
        egui::pos2(x_of(e), rect.center().y),
        egui::pos2(x_of(f) + 3.0, rect.center().y),
    );
    assert_eq!(h.state().editor.project.prototypes[0].cuts[0].1, f);
}

#[test]
fn reordering_by_text_and_by_drag_is_one_edit_each() {
    let mut h = harness();
    let names = h.state().editor.project.primitive_names.clone();
    assert_eq!(names, ["walk", "wave", "turn", "walk back"]);
    // Drag the result's first block (walk) behind the second (wave).
    h.state_mut().playback.sync = Sync::Normalized;
    h.run();
    let rect = h.get_by_label("track result").rect();
    let b = h.state().session.morph.boundaries.clone();
    let frames = h
        .state()
        .session
        .morph
        .result
        .as_ref()
        .unwrap()
        .motion
        .frame_count();
    let x_of = |f: usize| rect.left() + f as f32 / (frames - 1) as f32 * rect.width();
    drag(
        &mut h,
        egui::pos2(x_of((b[0] + b[1]) / 2), rect.center().y),
        egui::pos2(x_of((b[1] + 3 * b[2]) / 4), rect.center().y),
    );
    h.state_mut().wait_for_background();
    h.run();
    assert_eq!(h.state().editor.project.order, vec![1, 0, 2, 3]);
    assert_eq!(h.state().session.morph.boundaries.len(), 5);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(h.state().editor.project.order, vec![0, 1, 2, 3]);
    // Typing "IACR" reassembles the handwriting demo's letters.
    load(&mut h, Demo::Handwriting);
    let field = h.get_by_role_and_label(egui::accesskit::Role::TextInput, "Order");
    field.focus();
    h.run();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.get_by_role_and_label(egui::accesskit::Role::TextInput, "Order")
        .type_text("IACR");
    h.key_press(egui::Key::Enter);
    h.run();
    assert_eq!(h.state().editor.project.order, vec![0, 2, 1, 3]);
    h.state_mut().wait_for_background();
    h.run();
    assert!(
        h.state().diagnostics.errors.is_empty(),
        "{:?}",
        h.state().diagnostics.errors
    );
    assert_eq!(h.state().session.morph.boundaries.len(), 5);
}

#[test]
fn automatic_segmentation_of_the_demo_finds_its_boundaries() {
    let mut h = harness();
    // The neutral walk is the template; the sad and happy walks are segmented from it.
    h.state_mut().session.segmentation.template = 1;
    let truth: Vec<Vec<(usize, usize)>> = [
        hstmm::demo::walking::SAD,
        hstmm::demo::walking::NEUTRAL,
        hstmm::demo::walking::HAPPY,
    ]
    .iter()
    .map(|s| hstmm::demo::walking::walking_sequence(*s).unwrap().cuts)
    .collect();
    // Spoil the sad walk's cuts first, so that accepting visibly restores them.
    let spoiled: Vec<(usize, usize)> = truth[0]
        .iter()
        .map(|&(s, e)| (s + (e - s) / 6, e - (e - s) / 6))
        .collect();
    h.state_mut()
        .edit(hstmm::editor::command::Command::SetCuts {
            prototype: 0,
            cuts: spoiled,
        });
    h.run();
    segment_automatically(&mut h);
    let app = h.state();
    assert!(app.session.proposals.pending);
    assert_eq!(
        app.session
            .proposals
            .list
            .iter()
            .map(|p| p.prototype)
            .collect::<Vec<_>>(),
        vec![0, 2]
    );
    for proposal in &app.session.proposals.list {
        near_truth(proposal, &truth[proposal.prototype]);
        assert_eq!(proposal.curves.len(), 4, "a δ curve per primitive");
        // With the guessed points (head, hands and feet relative to the pelvis, in the body's
        // frame) every boundary (the middle of any pause between two primitives) is within 5
        // frames (0-4 when measured) and sure.
        for (b, pair) in proposal.cuts.windows(2).enumerate() {
            let found = hstmm::segmentation::boundary_frame(pair[0].1, pair[1].0);
            let truth = truth[proposal.prototype][b + 1].0;
            assert!(found.abs_diff(truth) <= 5, "{found} vs {truth}");
        }
        assert!(
            proposal.boundary_confidences.iter().all(|&c| c >= 0.99),
            "{:?}",
            proposal.boundary_confidences
        );
    }
    // With the points guessed before (hands relative to the shoulders, feet to the pelvis and
    // the pelvis itself, as recorded) some boundaries are less sure: doubtful boundaries are
    // listed (and marked red on the timeline) as the core finds them, at the default
    // threshold, then all of them at 1.
    let former: Vec<String> = ["RFIN-RSHO", "LFIN-LSHO", "RTOE-LASI", "LTOE-LASI", "LASI"]
        .map(String::from)
        .to_vec();
    h.get_by_label("compared in the body's frame");
    // A point the figures do not have: the panel says so.
    h.state_mut()
        .edit(hstmm::editor::command::Command::SetCharacteristicPoints(
            vec!["RFIN-Nose".into()],
        ));
    h.run();
    h.get_by_label_contains("no point named \"RFIN-Nose\"");
    h.state_mut()
        .edit(hstmm::editor::command::Command::SetCharacteristicPoints(
            former,
        ));
    h.run();
    h.get_by_label("compared as recorded");
    segment_automatically(&mut h);
    let names = ["walk_sad", "walk_neutral", "walk_happy"];
    let listed = |app: &hstmm::app::HstmmApp, threshold: f64| -> Vec<String> {
        let primitives = &app.editor.project.primitive_names;
        app.session
            .proposals
            .list
            .iter()
            .flat_map(|p| {
                p.doubtful_boundaries(threshold)
                    .into_iter()
                    .map(move |b| b.describe(names[p.prototype], primitives))
            })
            .collect()
    };
    let default = hstmm::editor::auto_segment::DOUBTFUL_CONFIDENCE;
    let doubtful = listed(h.state(), default);
    eprintln!("doubtful at {default}: {doubtful:?}");
    for text in &doubtful {
        h.get_by_label(text);
    }
    if doubtful.is_empty() {
        h.get_by_label("no doubtful boundaries");
    }
    h.state_mut().state.segmentation.doubtful_below = 1.0;
    h.run();
    let all = listed(h.state(), 1.0);
    let unsure: usize = h
        .state()
        .session
        .proposals
        .list
        .iter()
        .map(|p| {
            assert_eq!(
                p.boundary_confidences.len(),
                3,
                "three boundaries a proposal"
            );
            p.boundary_confidences.iter().filter(|&&c| c < 1.0).count()
        })
        .sum();
    assert!(!all.is_empty());
    assert_eq!(all.len(), unsure, "every boundary not fully sure: {all:?}");
    for text in &all {
        h.get_by_label(text).scroll_to_me();
    }
    h.run();
    h.snapshot("doubtful_boundaries");
    // Clicking a listed boundary shows it (the playback cursor at its frame in its prototype),
    // "show" beside "else at" its alternative.
    let (first, prototype) = {
        let p = &h.state().session.proposals.list;
        let q = p
            .iter()
            .find(|q| !q.doubtful_boundaries(1.0).is_empty())
            .unwrap();
        (q.doubtful_boundaries(1.0)[0], q.prototype)
    };
    let at_cursor = |h: &Harness<'_, hstmm::app::HstmmApp>| {
        let m = &h.state().session.figures[prototype].motion;
        h.state().playback.frame_of(m.frame_count(), m.fps())
    };
    h.get_by_label(&all[0]).click();
    h.run();
    assert!(
        at_cursor(&h).abs_diff(first.frame) <= 1,
        "{} vs {first:?}",
        at_cursor(&h)
    );
    let other = first.alternative.expect("an alternative");
    h.get_all_by_label("show").next().unwrap().click();
    h.run();
    assert!(
        at_cursor(&h).abs_diff(other) <= 1,
        "{} vs {other}",
        at_cursor(&h)
    );
    // "use" moves the proposed boundary to its alternative before accepting; its old place
    // becomes the alternative, so a second click would move it back.
    let cuts_of = |h: &Harness<'_, hstmm::app::HstmmApp>| {
        h.state()
            .session
            .proposals
            .list
            .iter()
            .find(|q| q.prototype == prototype)
            .unwrap()
            .clone()
    };
    let before = cuts_of(&h);
    assert!(before.alternative_fits(first.after).is_ok());
    h.get_all_by_label("use").next().unwrap().click();
    h.run();
    let moved = cuts_of(&h);
    let now = moved.doubtful_boundaries(1.0)[0];
    assert_eq!((now.after, now.frame), (first.after, other));
    assert_eq!(now.alternative, Some(first.frame));
    assert_eq!(moved.cuts[first.after].1, other);
    assert_eq!(moved.cuts[first.after + 1].0, other);
    for (l, (a, b)) in before.cuts.iter().zip(&moved.cuts).enumerate() {
        if l != first.after && l != first.after + 1 {
            assert_eq!(a, b, "only the two primitives beside it change");
        }
    }
    h.state_mut().state.segmentation.doubtful_below = default;
    h.run();
    h.get_by_label("Accept").click_accesskit();
    h.run();
    let accepted = h.state().editor.project.clone();
    assert_eq!(
        accepted.prototypes[0].cuts,
        h.state().session.proposals.list[0].cuts
    );
    assert_eq!(
        accepted.prototypes[2].cuts,
        h.state().session.proposals.list[1].cuts
    );
    // The δ inspector shows the chosen primitive's curve.
    inspect_delta(&mut h, 1);
    assert!(h.query_by_label("δ of wave").is_some());
    assert!(h.query_by_label("best match").is_some());
    h.snapshot("delta_inspector");
}

/// "learn from each other": the sad and happy walks, segmented from the neutral one, are
/// segmented again with each other's sure primitives helping; the boundaries stay right, and
/// each says whom it learned from. The learning's settings show under the switch.
#[test]
fn automatic_segmentation_can_learn_from_the_other_prototypes() {
    let mut h = harness();
    h.state_mut().session.segmentation.template = 1;
    let truth: Vec<Vec<(usize, usize)>> = [hstmm::demo::walking::SAD, hstmm::demo::walking::HAPPY]
        .iter()
        .map(|s| hstmm::demo::walking::walking_sequence(*s).unwrap().cuts)
        .collect();
    h.run();
    let spin = egui::accesskit::Role::SpinButton;
    assert!(h
        .query_by_role_and_label(spin, "examples per primitive")
        .is_none());
    h.get_by_label("learn from each other").click_accesskit();
    h.run();
    assert!(h.state().state.segmentation.learn);
    h.get_by_role_and_label(spin, "examples per primitive")
        .set_value_accesskit(2.0);
    h.get_by_role_and_label(spin, "examples sure from")
        .set_value_accesskit(0.4);
    h.run();
    let p = h.state().state.segmentation.learn_params;
    assert_eq!((p.sets, p.min_confidence), (2, 0.4));
    segment_automatically(&mut h);
    let app = h.state();
    assert_eq!(app.session.proposals.list.len(), 2);
    for (proposal, truth) in app.session.proposals.list.iter().zip(&truth) {
        near_truth(proposal, truth);
        // Sad (0) learned from happy (2) and happy from sad; never from itself or the template.
        let other = 2 - proposal.prototype;
        assert_eq!(proposal.learned_from, Some(vec![other]));
    }
    let lines: Vec<String> = h
        .query_all_by_role(egui::accesskit::Role::Label)
        .filter_map(|n| n.value())
        .filter(|v| v.contains("learned from"))
        .collect();
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert!(lines[0].starts_with("walk_sad: 4 primitives"), "{lines:?}");
    assert!(lines[0].ends_with("learned from walk_happy"), "{lines:?}");
    assert!(lines[1].ends_with("learned from walk_sad"), "{lines:?}");
    h.get_by_role_and_label(spin, "examples per primitive")
        .scroll_to_me();
    h.run();
    h.snapshot("learning_from_each_other");
    // How the researcher learns and judges is kept: through a new session, and through the
    // storage to the next run.
    let chosen = h.state().state.segmentation;
    h.state_mut().load_demo(Demo::Walking);
    h.state_mut().wait_for_background();
    h.run();
    assert_eq!(h.state().state.segmentation, chosen);
    let mut storage = MemoryStorage::default();
    eframe::App::save(h.state_mut(), &mut storage);
    let stored: hstmm::app::UiState = eframe::get_value(&storage, eframe::APP_KEY).unwrap();
    let next = HstmmApp::headless(stored);
    assert_eq!(next.state.segmentation, chosen);
    // Out-of-range stored choices (edited by hand) start as the defaults.
    let mut bad = next.state.clone();
    bad.segmentation.doubtful_below = f64::NAN;
    bad.segmentation.learn_params.sets = 0;
    let reset = HstmmApp::headless(bad).state.segmentation;
    let defaults = hstmm::app::SegmentationChoices::default();
    assert_eq!(reset.doubtful_below, defaults.doubtful_below);
    assert_eq!(reset.learn_params, defaults.learn_params);
    assert!(reset.learn, "the switch itself was fine");
}

/// eframe's storage, in memory.
#[derive(Default)]
struct MemoryStorage(std::collections::HashMap<String, String>);

impl eframe::Storage for MemoryStorage {
    fn get_string(&self, key: &str) -> Option<String> {
        self.0.get(key).cloned()
    }

    fn set_string(&mut self, key: &str, value: String) {
        self.0.insert(key.to_string(), value);
    }

    fn remove_string(&mut self, key: &str) {
        self.0.remove(key);
    }

    fn flush(&mut self) {}
}

/// Clicks "Segment automatically" and waits for its proposals, which come without errors.
fn segment_automatically(h: &mut Harness<'_, hstmm::app::HstmmApp>) {
    h.get_by_label("Segment automatically").click_accesskit();
    h.run();
    h.state_mut().wait_for_background();
    h.run();
    let errors = &h.state().diagnostics.errors;
    assert!(errors.is_empty(), "{errors:?}");
}

/// Every proposed primitive within the demo's cross-fades (0.35 s, 42 frames) or a fifth of
/// its duration of the truth.
fn near_truth(proposal: &hstmm::editor::auto_segment::Proposal, truth: &[(usize, usize)]) {
    for (found, truth) in proposal.cuts.iter().zip(truth) {
        let tol = ((truth.1 - truth.0) / 5).max(42);
        assert!(
            found.0.abs_diff(truth.0) <= tol && found.1.abs_diff(truth.1) <= tol,
            "prototype {}: {found:?} vs {truth:?}",
            proposal.prototype
        );
    }
}

#[test]
fn split_rename_and_delete_go_through_commands() {
    let mut h = harness();
    let before = h.state().editor.project.clone();
    // The cursor into the middle of "wave", then S splits it.
    let (s, e) = before.prototypes[0].cuts[1];
    let fps = h.state().session.figures[0].motion.fps();
    h.state_mut().playback.seek((s + e) as f64 / 2.0 / fps);
    h.run();
    h.key_press(egui::Key::S);
    h.run();
    let names = h.state().editor.project.primitive_names.clone();
    assert_eq!(names, ["walk", "wave", "wave 2", "turn", "walk back"]);
    assert_eq!(h.state().editor.project.order, vec![0, 1, 2, 3, 4]);
    h.state_mut().wait_for_background();
    h.run();
    assert_eq!(h.state().session.morph.boundaries.len(), 6);
    h.state_mut().session.timeline.selected = 2;
    h.key_press(egui::Key::Delete);
    h.run();
    assert_eq!(
        h.state().editor.project.primitive_names,
        before.primitive_names
    );
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(h.state().editor.project, before);
}

#[test]
fn presets_and_the_barycentric_pad_set_weights() {
    let mut h = harness();
    h.get_by_label("Gradient").click();
    h.run();
    let w = h.state().editor.project.weights.clone();
    assert_eq!(w[0], vec![1.0, 0.0, 0.0]);
    assert_eq!(w[3], vec![0.0, 1.0, 0.0]);
    h.get_by_label("All equal").click();
    h.run();
    for row in &h.state().editor.project.weights {
        for &x in row {
            assert!((x - 1.0 / 3.0).abs() < 1e-12);
        }
    }
    // The demo's walkers travel: the panel says how far the result goes against them
    // (7.99 m, 99.8 %, measured).
    let (path_m, ratio) = h.state().session.morph.root_path.unwrap();
    assert!(
        path_m > 7.0 && (ratio - 1.0).abs() < 0.02,
        "{path_m} m, {ratio}"
    );
    h.get_by_label_contains("of the weighted prototypes'");
    h.snapshot("weights_panel");
}

#[test]
fn timeline_snapshot_of_the_kata() {
    let mut h = harness();
    load(&mut h, Demo::Kata);
    h.state_mut().playback.seek(1.5);
    h.run();
    h.snapshot("timeline_kata");
}

#[test]
fn the_arm_writes_the_morph_and_alpha_changes_the_fig16_series() {
    let mut h = harness();
    load(&mut h, Demo::Handwriting);
    let first = h
        .state()
        .session
        .morph
        .retargeting
        .clone()
        .expect("the arm's retargeting");
    assert!(first.limits_ok);
    assert!(first.unreachable.is_empty());
    assert!(h.query_by_label("joint velocity").is_some());
    assert!(h.query_by_label("elbow error").is_some());
    // α up by the slider's text field: smoother joints, larger elbow error (Fig. 16).
    h.state_mut()
        .edit(hstmm::editor::command::Command::SetAlpha(2.0));
    h.run();
    let second = h.state().session.morph.retargeting.clone().unwrap();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let max = |v: &[f64]| v.iter().cloned().fold(0.0, f64::max);
    assert!(
        max(&second.joint_velocity) < max(&first.joint_velocity),
        "larger α moves the joints less"
    );
    assert!(
        mean(&second.elbow_error) > mean(&first.elbow_error),
        "and follows the elbow less"
    );
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "α");
    // The result has the pen state of the writing: its trace is drawn, pen-up travel is not.
    let pen = h
        .state()
        .session
        .morph
        .result
        .as_ref()
        .unwrap()
        .motion
        .pen_down()
        .unwrap()
        .to_vec();
    assert!(pen.iter().any(|&d| d) && pen.iter().any(|&d| !d));
    h.state_mut()
        .edit(hstmm::editor::command::Command::SetAlpha(0.1));
    h.state_mut().playback.seek(6.0);
    h.run();
    h.snapshot("pa10_view");
}

#[test]
fn exaggerated_weights_show_where_the_time_guard_fires() {
    let mut h = harness();
    // Free weights far outside [0, 1]: the morph's time would run backwards in places.
    for l in 0..4 {
        h.state_mut()
            .edit(hstmm::editor::command::Command::SetWeights {
                primitive: Some(l),
                weights: vec![4.0, -3.0, 0.0],
            });
    }
    h.run();
    let guards = h.state().session.morph.guards.clone();
    assert!(!guards.is_empty(), "the guard fired");
    assert!(
        h.query_all_by_label_contains("Time held back")
            .next()
            .is_some(),
        "and the weights panel says where"
    );
    // Back to convex weights: no warning.
    h.get_by_label("All equal").click();
    h.run();
    assert!(h.state().session.morph.guards.is_empty());
    assert!(h
        .query_all_by_label_contains("Time held back")
        .next()
        .is_none());
}

/// The alignment's settings are in the segmentation panel's Settings, and an edit there is one
/// undoable edit of the project like any other.
#[test]
fn an_alignment_setting_is_edited_in_the_panel_and_undone() {
    let mut h = harness();
    let before = h.state().editor.project.clone();
    h.get_by_label("Settings").click_accesskit();
    h.run();
    let warp = h.get_by_role_and_label(egui::accesskit::Role::SpinButton, "warp penalty");
    warp.focus();
    h.run();
    h.key_press(egui::Key::ArrowUp);
    h.run();
    let after = &h.state().editor.project.segmentation.refine;
    assert!(
        after.warp_penalty > before.segmentation.refine.warp_penalty,
        "{} -> {}",
        before.segmentation.refine.warp_penalty,
        after.warp_penalty
    );
    h.get_by_role_and_label(egui::accesskit::Role::SpinButton, "max speed-up");
    h.key_press(egui::Key::Escape);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(h.state().editor.project, before);
    // Adapting the templates is switched off and back on by undo.
    assert!(before.segmentation.refine.adapt);
    h.get_by_role_and_label(egui::accesskit::Role::CheckBox, "adapt templates")
        .click_accesskit();
    h.run();
    assert!(!h.state().editor.project.segmentation.refine.adapt);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(h.state().editor.project, before);
}
