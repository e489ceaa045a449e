//! The editor under egui_kittest with a real wgpu device (software Vulkan in CI).

use eframe::egui;
use egui_kittest::Harness;
use hstmm::app::{Demo, HstmmApp, PlotTab};

/// The app on the walking demo with its first result built (the model is built in the
/// background; tests wait for it).
pub fn harness() -> Harness<'static, HstmmApp> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .wgpu()
        .build_eframe(|cc| HstmmApp::new(cc));
    h.state_mut().wait_for_background();
    h.run();
    h
}

/// Switches to `demo` and waits for its result.
pub fn load(h: &mut Harness<'static, HstmmApp>, demo: Demo) {
    h.state_mut().load_demo(demo);
    h.state_mut().wait_for_background();
    h.run();
}

/// Shows the δ inspector for `primitive` and waits for what it needs.
pub fn inspect_delta(h: &mut Harness<'static, HstmmApp>, primitive: usize) {
    h.state_mut().state.show_plot = true;
    h.state_mut().state.plot_tab = PlotTab::Segmentation;
    h.state_mut().session.timeline.selected = primitive;
    h.state_mut().wait_for_background();
    h.run();
}

/// The model the core builds for the app's prototypes, cuts and λ: at the common rate, bodies
/// aligned when the project says so; with the parameters, the aligned prototypes and their
/// placements.
#[allow(dead_code)]
pub fn core_model(
    app: &HstmmApp,
) -> (
    hstmm::hierarchy::HierarchicalModel,
    hstmm::hierarchy::HierarchyParams,
    hstmm::align::Prepared,
) {
    use hstmm::hierarchy::{to_common_rate, HierarchicalModel, HierarchyParams};
    let motions: Vec<_> = app
        .session
        .figures
        .iter()
        .map(|f| f.motion.clone())
        .collect();
    let p = &app.editor.project;
    let cuts: Vec<_> = p.prototypes.iter().map(|e| e.cuts.clone()).collect();
    let mut params = HierarchyParams::default();
    params.correspondence.lambda = p.lambda;
    let (motions, cuts) = to_common_rate(&motions, &cuts).unwrap();
    let prepared = hstmm::align::prepare(motions, p.align);
    let model = HierarchicalModel::build(&prepared.motions, &cuts, &params).unwrap();
    (model, params, prepared)
}

/// The morph the core computes for the app's prototypes, cuts, λ, weights and order
/// ([`core_model`]), finished as the core finishes it (rigid skeleton, planted feet when the
/// project asks, placed where the weighted prototypes start); its positions, frame after frame.
#[allow(dead_code)]
pub fn core_result(app: &HstmmApp) -> Vec<f64> {
    let (model, _, prepared) = core_model(app);
    let p = &app.editor.project;
    let s = model.synthesize(&p.weights, &p.order).unwrap();
    let finishing = hstmm::finish::Finishing::build(&prepared, &model, p.contacts);
    let m = finishing
        .finish(&model, s, &p.weights, &p.order, &prepared.motions[0], None)
        .unwrap()
        .motion;
    let m = &m;
    (0..m.frame_count())
        .flat_map(|f| (0..m.point_count()).flat_map(move |q| m.position(f, q).unwrap()))
        .collect()
}
