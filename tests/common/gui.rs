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
