//! The column mapping of a CSV in another layout than the documented one: which columns are
//! the time (or a fixed rate), which are x, y and z of which point, and the unit. It starts
//! from [`ColumnMapping::suggest`]; Open reads the file again through it, and the mapping is
//! kept with the prototype in the project.

use eframe::egui;

use super::loading::{Purpose, Request};
use super::HstmmApp;
use crate::formats::csv_columns::{ColumnMapping, PointColumns, TimeSource};
use crate::formats::LengthUnit;

/// How the time is given, as the dialog offers it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TimeMode {
    Seconds,
    Milliseconds,
    Clock,
    Rate,
}

/// One point's row: its name and the indices of its x, y and (optional) z columns.
#[derive(Debug, Clone)]
struct PointRow {
    name: String,
    columns: [usize; 2],
    z: Option<usize>,
}

/// A CSV waiting for its mapping.
pub struct MappingDialog {
    purpose: Purpose,
    request: Request,
    headers: Vec<String>,
    /// Why the documented layout did not fit.
    error: String,
    time: TimeMode,
    /// Seconds/milliseconds column, or minutes, seconds, hundredths.
    time_columns: [usize; 3],
    fps: f64,
    points: Vec<PointRow>,
    /// An index into [`LengthUnit::ALL`], or `None` for `metres_per_unit`.
    unit: Option<usize>,
    metres_per_unit: f64,
}

impl MappingDialog {
    fn new(purpose: Purpose, request: Request, headers: Vec<String>, error: String) -> Self {
        let index = |name: &str| headers.iter().position(|h| h == name).unwrap_or(0);
        let suggested = ColumnMapping::suggest(&headers);
        let (time, time_columns, fps) = match suggested.as_ref().map(|m| &m.time) {
            Some(TimeSource::Seconds { column }) => {
                (TimeMode::Seconds, [index(column), 0, 0], 30.0)
            }
            Some(TimeSource::Milliseconds { column }) => {
                (TimeMode::Milliseconds, [index(column), 0, 0], 30.0)
            }
            Some(TimeSource::MinSecHundredths {
                minutes,
                seconds,
                hundredths,
            }) => (
                TimeMode::Clock,
                [index(minutes), index(seconds), index(hundredths)],
                30.0,
            ),
            Some(TimeSource::Rate { fps }) => (TimeMode::Rate, [0; 3], *fps),
            None => (TimeMode::Rate, [0; 3], 30.0),
        };
        let points = match &suggested {
            Some(m) => m
                .points
                .iter()
                .map(|p| PointRow {
                    name: p.name.clone(),
                    columns: [index(&p.x), index(&p.y)],
                    z: p.z.as_deref().map(index),
                })
                .collect(),
            None => vec![PointRow {
                name: "point".into(),
                columns: [0, 1.min(headers.len().saturating_sub(1))],
                z: None,
            }],
        };
        Self {
            purpose,
            request,
            headers,
            error,
            time,
            time_columns,
            fps,
            points,
            unit: Some(LengthUnit::ALL.len() - 1),
            metres_per_unit: 1.0,
        }
    }

    /// The mapping the dialog shows.
    fn mapping(&self) -> ColumnMapping {
        let name = |i: usize| self.headers.get(i).cloned().unwrap_or_default();
        let [a, b, c] = self.time_columns;
        let time = match self.time {
            TimeMode::Seconds => TimeSource::Seconds { column: name(a) },
            TimeMode::Milliseconds => TimeSource::Milliseconds { column: name(a) },
            TimeMode::Clock => TimeSource::MinSecHundredths {
                minutes: name(a),
                seconds: name(b),
                hundredths: name(c),
            },
            TimeMode::Rate => TimeSource::Rate { fps: self.fps },
        };
        ColumnMapping {
            time,
            points: self
                .points
                .iter()
                .map(|p| PointColumns {
                    name: p.name.clone(),
                    x: name(p.columns[0]),
                    y: name(p.columns[1]),
                    z: p.z.map(name),
                })
                .collect(),
            metres_per_unit: match self.unit {
                Some(u) => LengthUnit::ALL[u].metres(),
                None => self.metres_per_unit,
            },
        }
    }

    /// Draws the dialog; `Some(true)` to open with the mapping, `Some(false)` to give up.
    fn ui(&mut self, ui: &mut egui::Ui) -> Option<bool> {
        ui.label(format!("{}", self.request.path.display()));
        ui.colored_label(ui.visuals().warn_fg_color, &self.error);
        ui.separator();
        let headers = self.headers.clone();
        // Each combo box has its own id and a short label.
        let column = |ui: &mut egui::Ui, id: &str, value: &mut usize| {
            let label = id.split(' ').next().unwrap_or(id);
            egui::ComboBox::new(id, label)
                .selected_text(headers.get(*value).map_or("?", String::as_str))
                .show_ui(ui, |ui| {
                    for (i, h) in headers.iter().enumerate() {
                        ui.selectable_value(value, i, h);
                    }
                });
        };
        ui.horizontal(|ui| {
            egui::ComboBox::new("time mode", "time")
                .selected_text(match self.time {
                    TimeMode::Seconds => "seconds column",
                    TimeMode::Milliseconds => "milliseconds column",
                    TimeMode::Clock => "minutes, seconds, hundredths",
                    TimeMode::Rate => "fixed rate",
                })
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut self.time, TimeMode::Seconds, "seconds column");
                    ui.selectable_value(
                        &mut self.time,
                        TimeMode::Milliseconds,
                        "milliseconds column",
                    );
                    ui.selectable_value(
                        &mut self.time,
                        TimeMode::Clock,
                        "minutes, seconds, hundredths",
                    );
                    ui.selectable_value(&mut self.time, TimeMode::Rate, "fixed rate");
                });
            match self.time {
                TimeMode::Seconds | TimeMode::Milliseconds => {
                    column(ui, "column", &mut self.time_columns[0])
                }
                TimeMode::Clock => {
                    let [a, b, c] = &mut self.time_columns;
                    column(ui, "minutes", a);
                    column(ui, "seconds", b);
                    column(ui, "hundredths", c);
                }
                TimeMode::Rate => {
                    let label = ui.label("rate");
                    ui.add(
                        egui::DragValue::new(&mut self.fps)
                            .range(0.1..=100_000.0)
                            .suffix(" Hz"),
                    )
                    .labelled_by(label.id);
                }
            }
        });
        let mut remove = None;
        for (k, p) in self.points.iter_mut().enumerate() {
            ui.horizontal(|ui| {
                let label = ui.label("point");
                ui.add(egui::TextEdit::singleline(&mut p.name).desired_width(80.0))
                    .labelled_by(label.id);
                column(ui, &format!("x of {k}"), &mut p.columns[0]);
                column(ui, &format!("y of {k}"), &mut p.columns[1]);
                let mut has_z = p.z.is_some();
                if ui.checkbox(&mut has_z, "z").changed() {
                    p.z = has_z.then_some(0);
                }
                if let Some(z) = p.z.as_mut() {
                    column(ui, &format!("z of {k}"), z);
                }
                if ui
                    .small_button("Remove")
                    .on_hover_text("Remove this point")
                    .clicked()
                {
                    remove = Some(k);
                }
            });
        }
        if let Some(k) = remove.filter(|_| self.points.len() > 1) {
            self.points.remove(k);
        }
        if ui.button("Add point").clicked() {
            self.points.push(PointRow {
                name: format!("point{}", self.points.len() + 1),
                columns: [0, 1.min(self.headers.len().saturating_sub(1))],
                z: None,
            });
        }
        ui.horizontal(|ui| {
            let text = match self.unit {
                Some(u) => LengthUnit::ALL[u].name().to_string(),
                None => "metres per unit".into(),
            };
            egui::ComboBox::new("units", "units")
                .selected_text(text)
                .show_ui(ui, |ui| {
                    for (i, u) in LengthUnit::ALL.iter().enumerate() {
                        ui.selectable_value(&mut self.unit, Some(i), u.name());
                    }
                    ui.selectable_value(&mut self.unit, None, "metres per unit");
                });
            if self.unit.is_none() {
                let label = ui.label("metres per unit");
                ui.add(
                    egui::DragValue::new(&mut self.metres_per_unit)
                        .range(1e-9..=1e6)
                        .speed(0.0001),
                )
                .labelled_by(label.id);
            }
        });
        ui.label(
            egui::RichText::new(format!("--columns \"{}\"", self.mapping().to_text())).monospace(),
        )
        .on_hover_text("The same mapping on the command line");
        ui.separator();
        let mut choice = None;
        ui.horizontal(|ui| {
            if ui.button("Open").clicked() {
                choice = Some(true);
            }
            if ui.button("Cancel").clicked() {
                choice = Some(false);
            }
        });
        choice
    }
}

impl HstmmApp {
    /// Asks for the column mapping of a CSV the documented reader refused for its layout.
    pub(super) fn ask_for_mapping(
        &mut self,
        purpose: Purpose,
        request: Request,
        headers: Vec<String>,
        error: String,
    ) {
        if self.mapping.is_some() {
            // One dialog at a time: the later file says why it was not opened.
            self.diagnostics.errors.push(error);
            return;
        }
        self.mapping = Some(MappingDialog::new(purpose, request, headers, error));
    }

    /// The mapping dialog's current text form (tests), if one is open.
    pub fn pending_mapping(&self) -> Option<String> {
        self.mapping.as_ref().map(|d| d.mapping().to_text())
    }

    /// Opens the pending CSV through its mapping (the dialog's Open).
    pub fn accept_mapping(&mut self) {
        if let Some(dialog) = self.mapping.take() {
            let mapping = dialog.mapping();
            let request = Request {
                columns: Some(mapping),
                ..dialog.request
            };
            self.load(dialog.purpose, request);
        }
    }

    /// The dialog, while a CSV waits for its mapping.
    pub(super) fn mapping_window(&mut self, ctx: &egui::Context) {
        let Some(dialog) = self.mapping.as_mut() else {
            return;
        };
        let mut choice = None;
        egui::Window::new("CSV column mapping")
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, egui::vec2(0.0, 0.0))
            .show(ctx, |ui| choice = dialog.ui(ui));
        match choice {
            Some(true) => self.accept_mapping(),
            Some(false) => {
                if let Some(d) = self.mapping.take() {
                    self.diagnostics.errors.push(d.error);
                }
            }
            None => {}
        }
    }
}
