//! Every occurrence in a long recording, in the real app through egui_kittest: three karatekas
//! of other skill levels performing the kata one after another, with rests and the return to
//! the ready stance between them, opened as one performance; the panel lists three
//! occurrences on a strip, one is chosen as the performance that is analysed, another is added
//! as a prototype and undone; a snapshot of the panel, and one with a stretch found and not
//! kept outlined.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::gui::{harness, load};
use eframe::egui;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use hstmm::app::occurrences::row_text;
use hstmm::app::{Demo, HstmmApp};
use hstmm::demo::kata::heian_shodan;
use hstmm::editor::occurrences::Rejected;
use hstmm::estimate::{label, LabelValue, Labels};
use hstmm::Motion;

/// `parts` one after another: before each a rest of `rest_s` holding the last pose and a
/// second's move to the next one's first pose. Returns the recording and each part's frames.
fn session(parts: &[Motion], rest_s: f64) -> (Motion, Vec<(usize, usize)>) {
    let first = &parts[0];
    let n = first.point_count() * 3;
    let fps = first.fps();
    let mut out: Vec<f64> = Vec::new();
    let mut spans = Vec::new();
    let mut last = first.frame(0).to_vec();
    for part in parts {
        let next = part.frame(0);
        for _ in 0..(rest_s * fps) as usize {
            out.extend_from_slice(&last);
        }
        let blend = fps as usize;
        for i in 0..blend {
            let u = (i as f64 + 1.0) / blend as f64;
            let s = u * u * (3.0 - 2.0 * u);
            out.extend((0..n).map(|c| last[c] + s * (next[c] - last[c])));
        }
        let start = out.len() / n;
        out.extend_from_slice(part.positions_m());
        spans.push((start, out.len() / n - 1));
        last = part.frame(part.frame_count() - 1).to_vec();
    }
    for _ in 0..(rest_s * fps) as usize {
        out.extend_from_slice(&last);
    }
    let mut m = Motion::new("session", fps, first.point_names().to_vec(), out, None).unwrap();
    m.up_axis = first.up_axis;
    (m, spans)
}

#[test]
fn a_long_recording_lists_its_occurrences_and_one_becomes_the_performance() {
    let mut h = harness();
    load(&mut h, Demo::Kata);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.trc");
    let parts: Vec<Motion> = [4.5, 2.5, 6.0]
        .iter()
        .map(|&level| heian_shodan(level).unwrap().motion)
        .collect();
    let (recording, truth) = session(&parts, 1.5);
    hstmm::formats::write_file(&recording, &path).unwrap();
    h.state_mut().analyse_performance(&path);
    h.state_mut().wait_for_analysis();
    h.run();
    let app = h.state();
    let analysis = app.session.analysis.as_ref().expect("under analysis");
    let occurrences = &analysis.occurrences;
    let found = occurrences.found.clone().expect("occurrences");
    eprintln!(
        "found {:?}, true {truth:?}",
        found
            .iter()
            .map(|o| (o.start, o.end, o.confidence))
            .collect::<Vec<_>>()
    );
    assert_eq!(found.len(), 3);
    let fps = occurrences.recording.fps();
    let primitives = app.editor.project.primitive_names.len();
    for (o, &(s, e)) in found.iter().zip(&truth) {
        let overlap = (o.end.min(e) + 1).saturating_sub(o.start.max(s));
        assert!(2 * overlap >= e - s, "{o:?} against {s}..{e}");
        assert!(!o.partial);
        assert_eq!(o.cuts.len(), primitives);
    }
    h.get_by_label_contains("Occurrences in the recording");
    // The second is chosen as the performance.
    let second = row_text(1, &found[1], fps, primitives);
    h.get_by_label(&second).scroll_to_me();
    h.run();
    h.get_by_label(&second).click();
    // The click is taken in one frame; the analysis then runs in the background.
    h.step();
    h.state_mut().wait_for_analysis();
    h.run();
    let app = h.state();
    let analysis = app.session.analysis.as_ref().unwrap();
    assert_eq!(analysis.occurrences.chosen, Some(1));
    let (a, b) =
        hstmm::editor::occurrences::stretch(&found[1], recording.frame_count(), recording.fps());
    assert_eq!(analysis.figure.motion.frame_count(), b - a);
    let estimate = analysis
        .outcome
        .as_ref()
        .expect("the occurrence is analysed");
    // The second karateka is of level 2.5: the occurrence alone is placed there.
    let levels = (1..=7).map(f64::from).collect();
    let (level, _) = label(&Labels::Numeric(levels), &estimate.weights);
    let LabelValue::Number(level) = level else {
        panic!("numeric labels give numbers");
    };
    eprintln!(
        "occurrence 2 estimated at {:?}: level {level:.2}",
        estimate.weights
    );
    assert!((level - 2.5).abs() < 0.2, "level {level}");
    // The third is added as a prototype cut at its primitives, in one undo step.
    let before = app.editor.project.clone();
    h.get_all_by_label("Add as prototype")
        .nth(2)
        .unwrap()
        .click();
    // Taken in one frame; the model and the search then run in the background.
    h.step();
    let after = &h.state().editor.project;
    assert_eq!(after.prototypes.len(), before.prototypes.len() + 1);
    let added = after.prototypes.last().unwrap();
    assert_eq!(added.cuts, found[2].cuts);
    assert_eq!(added.path, path.to_string_lossy());
    // The prototypes changed: the recording is searched again with the added one's templates
    // too, and the occurrence analysed is still the one chosen.
    let searched = |h: &Harness<'_, HstmmApp>| {
        let analysis = h.state().session.analysis.as_ref().unwrap();
        let o = &analysis.occurrences;
        // The performance analysed is the chosen occurrence as this search found it.
        if let (Ok(found), Some(k)) = (&o.found, o.chosen) {
            let r = &o.recording;
            let (a, b) = hstmm::editor::occurrences::stretch(&found[k], r.frame_count(), r.fps());
            assert_eq!(
                analysis.figure.motion.frame_count(),
                b - a,
                "{:?}",
                found[k]
            );
        }
        let found = o.found.as_ref().map(Vec::len).map_err(String::clone);
        (o.searched_prototypes(), found, o.chosen)
    };
    h.state_mut().wait_for_background();
    h.state_mut().wait_for_analysis();
    h.run();
    let n = before.prototypes.len();
    assert_eq!(searched(&h), (Some(n + 1), Ok(3), Some(1)));
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.step();
    assert_eq!(h.state().editor.project, before, "one undo removes it");
    h.state_mut().wait_for_background();
    h.state_mut().wait_for_analysis();
    h.run();
    assert_eq!(searched(&h), (Some(n), Ok(3), Some(1)));
    // Redo, undo and redo again while the first of those searches runs: it is overtaken, then
    // current again, and its result is kept (one search at a time).
    for shift in [true, false, true] {
        let modifiers = egui::Modifiers {
            shift,
            ..egui::Modifiers::COMMAND
        };
        h.key_press_modifiers(modifiers, egui::Key::Z);
        h.step();
    }
    h.state_mut().wait_for_background();
    h.state_mut().wait_for_analysis();
    h.run();
    assert_eq!(searched(&h), (Some(n + 1), Ok(3), Some(1)));
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.step();
    h.state_mut().wait_for_background();
    h.state_mut().wait_for_analysis();
    h.run();
    assert_eq!(searched(&h), (Some(n), Ok(3), Some(1)));
    h.get_by_label(&second).scroll_to_me();
    h.run();
    h.snapshot("occurrences_panel");
    // A stretch a search found and did not keep (spotting's `dropped`; none in this session)
    // is outlined on the strip, counted in the header, and says why on hover.
    let rest = (found[0].end + 1, found[1].start - 1);
    h.state_mut()
        .session
        .analysis
        .as_mut()
        .unwrap()
        .occurrences
        .rejected
        .push(Rejected {
            start: rest.0,
            end: rest.1,
            why: "performs 1 of the template's 5 primitives, at least 3 needed".into(),
        });
    h.run();
    h.get_by_label_contains("(1 more found and not kept, outlined)");
    h.snapshot("occurrences_panel_rejected");
}
