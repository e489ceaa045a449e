//! How the timeline's tracks are drawn: frame ↔ x scales, clipped painters, primitive blocks
//! with their weight bars, time ticks, and the colours tracks and plots share.

use eframe::egui;

/// Height of one track (points).
pub(super) const TRACK_H: f32 = 22.0;
/// Width of the track labels (points).
pub(super) const LABEL_W: f32 = 120.0;
/// How near (points) a press must be to grab a boundary; snapping reach.
pub(super) const GRAB_PX: f32 = 6.0;
pub(super) const SNAP_PX: f32 = 10.0;

/// The colour of doubtful proposed boundaries (timeline, inspector list).
pub const DOUBTFUL_COLOR: egui::Color32 = egui::Color32::from_rgb(235, 60, 60);

/// Colours of the contacts of a result's legs (timeline strips, trajectory plot).
pub const CONTACT_COLORS: [egui::Color32; 2] = [
    egui::Color32::from_rgb(40, 170, 230),
    egui::Color32::from_rgb(230, 120, 40),
];

/// The colour of primitive `l` (hues around the circle).
pub fn primitive_color(l: usize, dark: bool) -> egui::Color32 {
    let hue = (l as f32 * 0.618_034) % 1.0;
    let hsva = egui::ecolor::Hsva::new(hue, 0.45, if dark { 0.55 } else { 0.85 }, 1.0);
    egui::Color32::from(hsva)
}

/// Frame ↔ x of one track.
#[derive(Debug, Clone, Copy)]
pub(super) struct Scale {
    pub left: f32,
    pub width: f32,
    /// Frames the track's full width stands for.
    pub span_frames: f64,
}

impl Scale {
    pub fn x(&self, frame: f64) -> f32 {
        self.left + (frame / self.span_frames.max(1.0)) as f32 * self.width
    }
    pub fn frame(&self, x: f32) -> f64 {
        ((x - self.left) / self.width.max(1.0)) as f64 * self.span_frames
    }
}

/// A painter clipped to a track, with the track's outline drawn. No background: the blocks
/// cover the track and the panel colour shows in gaps (every shaded pixel counts on a software
/// renderer).
pub(super) fn track_painter(ui: &egui::Ui, rect: egui::Rect) -> egui::Painter {
    let painter = ui.painter_at(rect);
    painter.rect_stroke(
        rect,
        2.0,
        egui::Stroke::new(1.0, ui.visuals().widgets.noninteractive.bg_stroke.color),
        egui::StrokeKind::Inside,
    );
    painter
}

/// Height of a primitive's coloured bar at the bottom of its block (points): the name sits
/// above it on the panel's colour. A thin bar rather than a filled block, because every shaded
/// pixel counts on a software renderer and a timeline of 8 tracks × 20 blocks is a fifth of the
/// window.
const BAR_H: f32 = 6.0;

/// One primitive's block: its bar, its start edge, its name (when it fits) and, when chosen, an
/// outline.
pub(super) fn paint_block(
    ui: &egui::Ui,
    painter: &egui::Painter,
    block: egui::Rect,
    name: &str,
    fill: egui::Color32,
    selected: bool,
) {
    let block = block.shrink2(egui::vec2(0.5, 1.0));
    let bar = egui::Rect::from_x_y_ranges(block.x_range(), block.bottom() - BAR_H..=block.bottom());
    painter.rect_filled(bar, 1.0, fill);
    painter.rect_filled(
        egui::Rect::from_x_y_ranges(block.left()..=block.left() + 1.5, block.y_range()),
        0.0,
        fill,
    );
    if selected {
        painter.rect_stroke(
            block,
            2.0,
            egui::Stroke::new(1.5, ui.visuals().strong_text_color()),
            egui::StrokeKind::Inside,
        );
    }
    if block.width() > 14.0 {
        painter.text(
            egui::pos2(block.center().x, (block.top() + bar.top()) / 2.0),
            egui::Align2::CENTER_CENTER,
            name,
            egui::FontId::proportional(11.0),
            ui.visuals().strong_text_color(),
        );
    }
}

/// Thin vertical marks at `xs` as one mesh: one quad per pixel column, no anti-aliasing
/// (hundreds of key features cost a few triangles each, not a feathered line each).
pub(super) fn ticks(
    xs: impl Iterator<Item = f32>,
    y: std::ops::RangeInclusive<f32>,
    color: egui::Color32,
) -> egui::Shape {
    let mut columns: Vec<i32> = xs.map(|x| x.round() as i32).collect();
    columns.sort_unstable();
    columns.dedup();
    let mut mesh = egui::Mesh::default();
    for x in columns {
        let r = egui::Rect::from_x_y_ranges(x as f32 - 0.5..=x as f32 + 0.5, y.clone());
        mesh.add_colored_rect(r, color);
    }
    egui::Shape::mesh(mesh)
}
