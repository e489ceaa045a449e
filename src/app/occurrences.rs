//! The occurrences of the project's primitives in a recording under analysis
//! (`editor::occurrences`): found in the background when the recording is opened, drawn as a
//! strip of the recording with each occurrence numbered at its place and its confidence, and
//! chosen as the performance that is analysed, or added as a prototype cut at its primitives
//! (one command, with undo).

use std::path::PathBuf;
use std::sync::Arc;

use eframe::egui;

use super::jobs::Job;
use super::panel::Action;
use super::HstmmApp;
use crate::editor::occurrences::{find, Found, Rejected};
use crate::Motion;

/// Height of the strip (points).
const STRIP_PX: f32 = 22.0;

/// What the background search gives: the occurrences, and the stretches found and not kept.
type Outcome = Result<(Vec<Found>, Vec<Rejected>), String>;

/// What a search depends on: the prototypes and their cuts, whether they are laid out in
/// cycles, the characteristic points and the segmentation settings (not λ, the alignment or
/// the feet: spotting does not use them).
#[derive(Debug, Clone, PartialEq)]
struct SearchKey {
    prototypes: Vec<(super::sources::PrototypeKey, Vec<(usize, usize)>)>,
    primitives: usize,
    cyclic: bool,
    points: Vec<String>,
    params: crate::segmentation::SegmentationParams,
}

/// The occurrences in one recording.
pub struct Occurrences {
    /// The recording as opened, whole.
    pub recording: Arc<Motion>,
    pub path: PathBuf,
    /// In time order, or why there are none.
    pub found: Result<Vec<Found>, String>,
    /// Stretches the search found and did not keep, with why.
    pub rejected: Vec<Rejected>,
    /// The one that is the performance analysed (`None`: the whole recording).
    pub chosen: Option<usize>,
    /// The chosen one's frames, to find it again in a new search.
    chosen_frames: Option<(usize, usize)>,
    /// The chosen one, found again by a new search at other frames (not yet sliced again).
    reslice: Option<usize>,
    /// Not searched: the prototypes are cut into gait cycles.
    cyclic: bool,
    /// What the occurrences were (or are being) found with; `None`: not yet searched.
    searched: Option<SearchKey>,
    job: Option<Job<Outcome, ()>>,
    /// The running search's prototypes have changed since it started: its result is dropped
    /// and a new search starts (one search at a time, however fast the cuts are edited).
    superseded: bool,
}

impl Occurrences {
    /// `recording`'s occurrences, not searched yet ([`HstmmApp::refresh_occurrences`] starts
    /// the search, and starts it again whenever the project's primitives change).
    pub fn new(path: PathBuf, recording: Arc<Motion>) -> Self {
        Self {
            recording,
            path,
            found: Err("waiting for the prototypes".into()),
            rejected: Vec::new(),
            chosen: None,
            chosen_frames: None,
            reslice: None,
            cyclic: false,
            searched: None,
            job: None,
            superseded: false,
        }
    }

    /// How many prototypes' templates the occurrences were (or are being) found with; `None`:
    /// not searched yet.
    pub fn searched_prototypes(&self) -> Option<usize> {
        self.searched.as_ref().map(|k| k.prototypes.len())
    }

    /// Marks occurrence `k` as the performance analysed.
    pub fn choose(&mut self, k: usize) {
        self.chosen = Some(k);
        self.chosen_frames = self
            .found
            .as_ref()
            .ok()
            .and_then(|f| f.get(k))
            .map(|o| (o.start, o.end));
    }

    /// Takes a finished search's `outcome`: the chosen occurrence is the new one that covers
    /// most of the one chosen before (none when none covers half of it).
    fn take(&mut self, outcome: Outcome) {
        if std::mem::take(&mut self.superseded) {
            return;
        }
        (self.found, self.rejected) = match outcome {
            Ok((found, rejected)) => (Ok(found), rejected),
            Err(e) => (Err(e), Vec::new()),
        };
        self.chosen = self.chosen_frames.and_then(|(start, end)| {
            let found = self.found.as_ref().ok()?;
            let overlap = |o: &Found| (o.end.min(end) + 1).saturating_sub(o.start.max(start));
            let (k, best) = found.iter().enumerate().max_by_key(|(_, o)| overlap(o))?;
            (2 * overlap(best) > end - start + 1).then_some(k)
        });
        // Found again at other frames: the performance analysed is sliced again from them.
        let moved = self.chosen.and_then(|k| {
            let o = self.found.as_ref().ok()?.get(k)?;
            (self.chosen_frames != Some((o.start, o.end))).then_some(k)
        });
        self.reslice = moved;
        if self.chosen.is_none() {
            self.chosen_frames = None;
        }
    }

    /// The chosen occurrence when a new search found it at other frames (once): the
    /// performance analysed is then sliced again ([`HstmmApp::analyse_occurrence`]).
    pub fn take_reslice(&mut self) -> Option<usize> {
        self.reslice.take()
    }

    /// Takes the finished search; `wait`: blocks until it is (tests, scripted runs).
    pub fn update(&mut self, wait: bool) {
        if wait {
            if let Some(job) = self.job.take() {
                self.take(
                    job.wait()
                        .unwrap_or_else(|| Err("the search stopped".into())),
                );
            }
        }
        if let Some(((), outcome)) = Job::take_finished(&mut self.job) {
            self.take(outcome.unwrap_or_else(|| Err("the search stopped".into())));
        }
    }

    /// The strip and the list, with the actions on each occurrence.
    pub fn ui(&self, ui: &mut egui::Ui, primitives: usize) -> Option<Action> {
        let found = match &self.found {
            Ok(found) => found,
            Err(message) => {
                ui.horizontal(|ui| {
                    if self.job.is_some() {
                        ui.spinner();
                        ui.ctx()
                            .request_repaint_after(std::time::Duration::from_millis(100));
                    }
                    let label = ui.label(format!("Occurrences: {message}"));
                    if self.cyclic {
                        label.on_hover_text(
                            "Prototypes cut into gait cycles are no sequence a recording \
                             repeats: the whole recording is analysed cycle by cycle, however \
                             many steps it takes",
                        );
                    }
                });
                return None;
            }
        };
        let fps = self.recording.fps();
        let rejected = match self.rejected.len() {
            0 => String::new(),
            n => format!(" ({n} more found and not kept, outlined)"),
        };
        ui.label(format!(
            "Occurrences in the recording ({:.1} s): {}{rejected}",
            self.recording.duration_s(),
            found.len()
        ))
        .on_hover_text(format!(
            "Every performance of the prototypes' primitives in order (segmentation::spotting), \
             numbered in time; confidence: how much cheaper it is than time nothing explains. \
             Found with the templates of {} prototypes as they are cut; searched again when \
             they change. A stretch outlined on the strip was found and not kept (hover it for \
             why)",
            self.searched_prototypes().unwrap_or(0)
        ));
        let mut action = self.strip(ui, found);
        for (k, o) in found.iter().enumerate() {
            ui.horizontal(|ui| {
                let chosen = self.chosen == Some(k);
                let text = row_text(k, o, fps, primitives);
                if ui
                    .selectable_label(chosen, text)
                    .on_hover_text("Analyse this occurrence as the performance")
                    .clicked()
                {
                    action = Some(Action::AnalyseOccurrence(k));
                }
                if !o.partial
                    && ui
                        .small_button("Add as prototype")
                        .on_hover_text("A prototype cut at this occurrence's primitives (undo)")
                        .clicked()
                {
                    action = Some(Action::AddOccurrence(k));
                }
            });
        }
        action
    }

    /// The recording as a bar, each occurrence a box at its frames with its number; a click
    /// on one chooses it.
    fn strip(&self, ui: &mut egui::Ui, found: &[Found]) -> Option<Action> {
        let width = ui.available_width().max(50.0);
        let (rect, response) =
            ui.allocate_exact_size(egui::vec2(width, STRIP_PX), egui::Sense::click());
        let painter = ui.painter_at(rect);
        let visuals = ui.visuals();
        painter.rect_filled(rect, 2.0, visuals.extreme_bg_color);
        let frames = self.recording.frame_count().max(1) as f32;
        let x_of = |frame: usize| rect.left() + rect.width() * frame as f32 / frames;
        // Frames `start..=end` as a box `inset` points inside the strip, at least 2 wide.
        let span = |start: usize, end: usize, inset: f32| {
            egui::Rect::from_min_max(
                egui::pos2(x_of(start), rect.top() + inset),
                egui::pos2(x_of(end + 1).max(x_of(start) + 2.0), rect.bottom() - inset),
            )
        };
        let mut boxes = Vec::new();
        for (k, o) in found.iter().enumerate() {
            let r = span(o.start, o.end, 2.0);
            // Surer occurrences are drawn more opaque.
            let alpha = (80.0 + 175.0 * o.confidence.clamp(0.0, 1.0)) as u8;
            let fill = if self.chosen == Some(k) {
                egui::Color32::from_rgba_unmultiplied(255, 190, 60, alpha)
            } else {
                egui::Color32::from_rgba_unmultiplied(90, 160, 255, alpha)
            };
            painter.rect_filled(r, 2.0, fill);
            painter.text(
                r.center(),
                egui::Align2::CENTER_CENTER,
                format!("{}", k + 1),
                egui::FontId::proportional(12.0),
                visuals.strong_text_color(),
            );
            boxes.push(r);
        }
        // Stretches found and not kept: outlined, with why on hover.
        let mut hovered_why = None;
        for o in &self.rejected {
            let r = span(o.start, o.end, 4.0);
            painter.rect_stroke(
                r,
                2.0,
                egui::Stroke::new(1.0, visuals.weak_text_color()),
                egui::StrokeKind::Inside,
            );
            if response
                .hover_pos()
                .is_some_and(|p| r.x_range().contains(p.x))
            {
                hovered_why = Some(format!(
                    "Frames {}-{}: found and not kept, {}",
                    o.start, o.end, o.why
                ));
            }
        }
        let response = match hovered_why {
            Some(why) => response.on_hover_text(why),
            None => response,
        };
        let clicked = response
            .interact_pointer_pos()
            .filter(|_| response.clicked())?;
        boxes
            .iter()
            .position(|r| r.x_range().contains(clicked.x))
            .map(Action::AnalyseOccurrence)
    }
}

/// Occurrence `k`'s row in the list: its number, its time, its confidence and whether it is
/// partial.
pub fn row_text(k: usize, o: &Found, fps: f64, primitives: usize) -> String {
    format!(
        "{}  {:.1}-{:.1} s  confidence {:.2}{}",
        k + 1,
        o.start as f64 / fps,
        o.end as f64 / fps,
        o.confidence,
        if o.partial {
            format!("  partial ({} of {primitives})", o.cuts.len())
        } else {
            String::new()
        }
    )
}

impl HstmmApp {
    /// What a search for occurrences would be made with now.
    fn occurrence_key(&self) -> SearchKey {
        let p = &self.editor.project;
        SearchKey {
            prototypes: self.sources_and_cuts(),
            primitives: p.primitive_names.len(),
            cyclic: crate::editor::cycle_layout::is_cycle_layout(p),
            points: p.characteristic_points.clone(),
            params: p.segmentation,
        }
    }

    /// Searches the recording under analysis for occurrences of the prototypes' primitives,
    /// in the background, unless it was searched (or is being searched) with them as they are:
    /// after an edit of the prototypes, their cuts or their layout in cycles, the strip shows
    /// what the new ones find.
    pub(super) fn refresh_occurrences(&mut self) {
        if self.session.analysis.is_none() {
            return;
        }
        let key = self.occurrence_key();
        let Some(occurrences) = self.session.analysis.as_mut().map(|a| &mut a.occurrences) else {
            return;
        };
        // The one running (or done) is for the prototypes as they are, even if they changed
        // and changed back while it ran.
        let current = occurrences.searched.as_ref() == Some(&key);
        if current || occurrences.job.is_some() {
            // One search at a time: an overtaken one's result is dropped, then a new one starts.
            occurrences.superseded = !current && occurrences.job.is_some();
            return;
        }
        let occurrences = &*occurrences;
        let p = &self.editor.project;
        let (motions, cuts) = super::result::prototypes_and_cuts(&self.session.figures, p);
        let points = match (p.characteristic_points.is_empty(), motions.first()) {
            (true, Some(first)) => crate::editor::auto_segment::default_points(first),
            _ => p.characteristic_points.clone(),
        };
        let params = p.segmentation;
        let whole = occurrences.recording.clone();
        // Prototypes cut into gait cycles hold as many cycles as they were walked: their
        // sequence (lead-in, cycles, lead-out) is no movement a recording repeats, and a
        // walk of any number of steps is analysed cycle by cycle instead.
        let too_few = motions.is_empty() || key.primitives < 2;
        let cyclic = !too_few && key.cyclic;
        let (found, job) = if too_few {
            (
                Err("a model of two or more primitives is needed".into()),
                None,
            )
        } else if cyclic {
            (Err("not searched (prototypes in cycles)".into()), None)
        } else {
            let job = Job::spawn((), 1, move |progress| {
                let found = find(&motions, &cuts, &points, &whole, &params);
                progress.store(1, std::sync::atomic::Ordering::Relaxed);
                found
            });
            (Err("finding the occurrences…".into()), Some(job))
        };
        let Some(occurrences) = self.session.analysis.as_mut().map(|a| &mut a.occurrences) else {
            return;
        };
        occurrences.found = found;
        occurrences.rejected = Vec::new();
        occurrences.chosen = None;
        occurrences.cyclic = cyclic;
        occurrences.searched = Some(key);
        occurrences.job = job;
    }

    /// Makes occurrence `k` of the recording under analysis the performance analysed (its
    /// frames and half a second either side).
    pub fn analyse_occurrence(&mut self, k: usize) {
        let Some(analysis) = self.session.analysis.as_mut() else {
            return;
        };
        let occurrences = &mut analysis.occurrences;
        let Some(o) = occurrences.found.as_ref().ok().and_then(|f| f.get(k)) else {
            return;
        };
        let r = &occurrences.recording;
        let (start, end) = crate::editor::occurrences::stretch(o, r.frame_count(), r.fps());
        match r.slice(start, end) {
            Ok(mut part) => {
                part.name = format!("{} #{} ({start}-{end})", r.name, k + 1);
                occurrences.choose(k);
                analysis.restart(part);
                self.update_analysis();
                self.layout();
            }
            Err(e) => self
                .diagnostics
                .errors
                .push(format!("occurrence {}: {e}", k + 1)),
        }
    }

    /// Adds complete occurrence `k` as a prototype cut at its primitives (one edit, undo).
    pub fn add_occurrence(&mut self, k: usize) {
        let Some(occurrences) = self.session.analysis.as_ref().map(|a| &a.occurrences) else {
            return;
        };
        let Some(o) = occurrences.found.as_ref().ok().and_then(|f| f.get(k)) else {
            return;
        };
        let recording = occurrences.recording.clone();
        let path = occurrences.path.to_string_lossy().into_owned();
        let Some(entry) = crate::editor::occurrences::prototype_entry(
            o,
            &path,
            recording.frame_count(),
            self.bvh_units,
        ) else {
            self.diagnostics.errors.push(format!(
                "occurrence {} is partial: a prototype needs every primitive",
                k + 1
            ));
            return;
        };
        self.motions
            .insert(super::sources::PrototypeKey::of(&entry), recording);
        self.edit(crate::editor::command::Command::AddPrototype {
            entry,
            equal_weights: false,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn found(frames: &[(usize, usize)]) -> Outcome {
        let found = frames
            .iter()
            .map(|&(start, end)| Found {
                start,
                end,
                confidence: 0.5,
                partial: false,
                first_primitive: 0,
                cuts: vec![(start, end)],
            })
            .collect();
        let rejected = vec![Rejected {
            start: 900,
            end: 950,
            why: "performs 1 of the template's 3 primitives".into(),
        }];
        Ok((found, rejected))
    }

    #[test]
    fn a_new_search_keeps_the_chosen_occurrence_and_says_when_it_moved() {
        let recording =
            Motion::new("r", 30.0, vec!["p".into()], vec![0.0; 3 * 1000], None).unwrap();
        let mut o = Occurrences::new(PathBuf::from("r.trc"), Arc::new(recording));
        o.take(found(&[(0, 99), (200, 399), (600, 799)]));
        assert_eq!((o.chosen, o.take_reslice()), (None, None));
        assert_eq!(o.rejected.len(), 1, "the stretch not kept is listed apart");
        o.choose(1);
        // The same frames again: chosen, nothing to slice again.
        o.take(found(&[(0, 99), (200, 399), (600, 799)]));
        assert_eq!((o.chosen, o.take_reslice()), (Some(1), None));
        // One more occurrence before it and its ends moved: still the one covering it, and
        // sliced again once.
        o.take(found(&[(0, 49), (60, 99), (210, 409), (600, 799)]));
        assert_eq!((o.chosen, o.take_reslice()), (Some(2), Some(2)));
        assert_eq!(o.take_reslice(), None);
        o.choose(2);
        // None covers half of it: nothing chosen.
        o.take(found(&[(0, 99), (380, 500)]));
        assert_eq!((o.chosen, o.take_reslice()), (None, None));
        // An overtaken search's result is dropped.
        o.superseded = true;
        o.take(found(&[(210, 409)]));
        assert_eq!(o.found.as_ref().map(Vec::len), Ok(2));
    }
}
