//! Every edit of a project as one [`Command`], applied through [`Editor::apply`], which checks it,
//! keeps the previous state for undo and clears the redo list: undo and redo give back exactly
//! the earlier states, and tests drive edits the way the GUI does.

use std::collections::VecDeque;

use super::project::{Project, PrototypeEntry};

/// Which end of a primitive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Edge {
    Start,
    End,
}

/// One edit.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// One slider: `prototype`'s weight for `primitive` (`None`: every primitive). With
    /// `convex`, the row's other weights are rescaled so that it sums to 1.
    SetWeight {
        primitive: Option<usize>,
        prototype: usize,
        value: f64,
        convex: bool,
    },
    /// A whole weight row (`None`: for every primitive).
    SetWeights {
        primitive: Option<usize>,
        weights: Vec<f64>,
    },
    /// Moves a boundary of one prototype's primitive; a boundary shared with the neighbour
    /// moves for both.
    MoveBoundary {
        prototype: usize,
        primitive: usize,
        edge: Edge,
        frame: usize,
    },
    /// Replaces one prototype's cuts (e.g. accepting an automatic segmentation).
    SetCuts {
        prototype: usize,
        cuts: Vec<(usize, usize)>,
    },
    /// Splits primitive `index` at each prototype's `frames[p]` into two named primitives.
    SplitPrimitive {
        index: usize,
        frames: Vec<usize>,
        name: String,
    },
    /// Removes a primitive (its frames join the one before, or after for the first).
    DeletePrimitive {
        index: usize,
    },
    RenamePrimitive {
        index: usize,
        name: String,
    },
    SetOrder(Vec<usize>),
    /// Several edits as one undo step (a preset, accepting a segmentation of every prototype).
    Batch(Vec<Command>),
    SetLambda(f64),
    SetAlpha(f64),
    /// Whether bodies are aligned before the morph.
    SetAlign(crate::align::AlignMode),
    /// Whether the feet of bodies are planted during their contacts.
    SetContacts(bool),
    /// Whether a marker figure's rigid edges are kept rigid.
    SetRigidEdges(bool),
    /// The characteristic points of automatic segmentation (`RFIN-RSHO`, ...).
    SetCharacteristicPoints(Vec<String>),
    /// Smoothing and thresholds of key features and segmentation.
    SetSegmentation(crate::segmentation::SegmentationParams),
    /// Adds a prototype (its cuts in the entry). Its weight is 0 in every primitive, or, with
    /// `equal_weights`, every prototype gets an equal share. The first prototype of an empty
    /// project starts it as one primitive, `whole`.
    AddPrototype {
        entry: PrototypeEntry,
        equal_weights: bool,
    },
    /// Removes a prototype; each primitive's weights keep their sum over the rest.
    RemovePrototype {
        index: usize,
    },
    /// Puts another file in a prototype's place (its cuts in the entry), weights unchanged.
    ReplacePrototype {
        index: usize,
        entry: PrototypeEntry,
    },
    /// Replaces the whole project (a first file opened over a demo, a recovered autosave).
    ReplaceProject(Box<Project>),
    /// Whether cyclic prototypes are cut into cycles, and how many the result has.
    SetCycles(crate::cycles::CycleChoice),
    /// Replaces every prototype's cuts, the primitives' names, the weights and the order at
    /// once (cutting whole takes into cycles, or back).
    SetLayout(Box<super::cycle_layout::Layout>),
}

/// Why an edit was refused (the project is unchanged).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EditError {
    #[error("there is no {what} {index}")]
    NoSuch { what: &'static str, index: usize },
    #[error("{what}")]
    Invalid { what: String },
    #[error(transparent)]
    Project(#[from] super::project::InvalidProject),
}

/// A project with its edit history.
#[derive(Debug, Clone, PartialEq)]
pub struct Editor {
    pub project: Project,
    undo: VecDeque<Project>,
    redo: Vec<Project>,
    /// Whether there are changes since the last save.
    pub dirty: bool,
    /// Edits since the last save: new undo steps, undos and redos (a gesture counts once).
    pub edits: usize,
    /// The continuous gesture (a slider or pad drag) the last edit belonged to: its edits
    /// are one undo step.
    gesture: Option<u64>,
}

/// Most undo steps kept.
const HISTORY: usize = 500;

impl Editor {
    pub fn new(project: Project) -> Self {
        Self {
            project,
            undo: VecDeque::new(),
            redo: Vec::new(),
            dirty: false,
            edits: 0,
            gesture: None,
        }
    }

    /// The project was saved: nothing is unsaved any more.
    pub fn mark_saved(&mut self) {
        self.dirty = false;
        self.edits = 0;
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// Applies `command`; on error nothing changes.
    pub fn apply(&mut self, command: Command) -> Result<(), EditError> {
        self.gesture = None;
        self.apply_in_gesture(command, None)
    }

    /// Applies `command` as part of the continuous gesture `gesture` (e.g. the id of a slider
    /// being dragged): every edit of one gesture is one undo step, undone to the state before
    /// it began. `None` is an edit of its own.
    pub fn apply_in_gesture(
        &mut self,
        command: Command,
        gesture: Option<u64>,
    ) -> Result<(), EditError> {
        let next = applied(&self.project, command)?;
        if next == self.project {
            return Ok(());
        }
        let continuing = gesture.is_some() && gesture == self.gesture && self.can_undo();
        self.gesture = gesture;
        if continuing {
            self.project = next;
            self.redo.clear();
            self.dirty = true;
            return Ok(());
        }
        self.undo
            .push_back(std::mem::replace(&mut self.project, next));
        if self.undo.len() > HISTORY {
            self.undo.pop_front();
        }
        self.redo.clear();
        self.dirty = true;
        self.edits += 1;
        Ok(())
    }

    /// Ends the current gesture (the pointer was released): the next edit is a new step.
    pub fn end_gesture(&mut self) {
        self.gesture = None;
    }

    pub fn undo(&mut self) -> bool {
        self.gesture = None;
        match self.undo.pop_back() {
            Some(previous) => {
                self.redo
                    .push(std::mem::replace(&mut self.project, previous));
                self.dirty = true;
                self.edits += 1;
                true
            }
            None => false,
        }
    }

    pub fn redo(&mut self) -> bool {
        self.gesture = None;
        match self.redo.pop() {
            Some(next) => {
                self.undo
                    .push_back(std::mem::replace(&mut self.project, next));
                self.dirty = true;
                self.edits += 1;
                true
            }
            None => false,
        }
    }
}

/// `project` with `command` applied and checked (to show an edit, such as a boundary being
/// dragged, before it is made).
pub fn applied(project: &Project, command: Command) -> Result<Project, EditError> {
    let mut next = project.clone();
    apply_to(&mut next, command)?;
    next.validate()?;
    Ok(next)
}

fn rows(project: &Project, primitive: Option<usize>) -> Result<Vec<usize>, EditError> {
    match primitive {
        Some(i) if i < project.weights.len() => Ok(vec![i]),
        Some(i) => Err(EditError::NoSuch {
            what: "primitive",
            index: i,
        }),
        None => Ok((0..project.weights.len()).collect()),
    }
}

/// `row[k] = value`, the others rescaled (in proportion, or equally if they were all 0) so that
/// the row sums to 1.
fn set_convex(row: &mut [f64], k: usize, value: f64) {
    row[k] = value;
    let rest: f64 = row
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != k)
        .map(|(_, w)| w)
        .sum();
    let target = 1.0 - value;
    let others = row.len() - 1;
    for (i, w) in row.iter_mut().enumerate() {
        if i == k {
            continue;
        }
        *w = if rest.abs() > 1e-12 {
            *w * target / rest
        } else {
            target / others.max(1) as f64
        };
    }
}

fn apply_to(p: &mut Project, command: Command) -> Result<(), EditError> {
    let invalid = |what: String| EditError::Invalid { what };
    // Cycles are cut at the left foot's touchdowns and play in their order.
    let by_hand = matches!(
        command,
        Command::MoveBoundary { .. }
            | Command::SplitPrimitive { .. }
            | Command::DeletePrimitive { .. }
            | Command::SetOrder(_)
    );
    if by_hand && super::cycle_layout::is_cycle_layout(p) {
        return Err(invalid(
            "the walks are cut into their cycles: choose Cycles: off to cut and order by hand"
                .into(),
        ));
    }
    match command {
        Command::SetWeight {
            primitive,
            prototype,
            value,
            convex,
        } => {
            if !value.is_finite() {
                return Err(invalid(format!("weight {value} is not finite")));
            }
            for r in rows(p, primitive)? {
                let row = &mut p.weights[r];
                if prototype >= row.len() {
                    return Err(EditError::NoSuch {
                        what: "prototype",
                        index: prototype,
                    });
                }
                if convex && row.len() > 1 {
                    set_convex(row, prototype, value);
                } else {
                    row[prototype] = value;
                }
            }
        }
        Command::Batch(commands) => {
            for c in commands {
                apply_to(p, c)?;
            }
        }
        Command::SetWeights { primitive, weights } => {
            for r in rows(p, primitive)? {
                p.weights[r] = weights.clone();
            }
        }
        Command::MoveBoundary {
            prototype,
            primitive,
            edge,
            frame,
        } => {
            let cuts = &mut p
                .prototypes
                .get_mut(prototype)
                .ok_or(EditError::NoSuch {
                    what: "prototype",
                    index: prototype,
                })?
                .cuts;
            let (s, e) = *cuts.get(primitive).ok_or(EditError::NoSuch {
                what: "primitive",
                index: primitive,
            })?;
            match edge {
                Edge::Start => {
                    if primitive > 0 && cuts[primitive - 1].1 == s {
                        if frame <= cuts[primitive - 1].0 {
                            return Err(invalid(format!(
                                "frame {frame} would empty primitive {}",
                                primitive - 1
                            )));
                        }
                        cuts[primitive - 1].1 = frame;
                    }
                    cuts[primitive].0 = frame;
                }
                Edge::End => {
                    if primitive + 1 < cuts.len() && cuts[primitive + 1].0 == e {
                        if frame >= cuts[primitive + 1].1 {
                            return Err(invalid(format!(
                                "frame {frame} would empty primitive {}",
                                primitive + 1
                            )));
                        }
                        cuts[primitive + 1].0 = frame;
                    }
                    cuts[primitive].1 = frame;
                }
            }
        }
        Command::SetCuts { prototype, cuts } => {
            let entry = p.prototypes.get_mut(prototype).ok_or(EditError::NoSuch {
                what: "prototype",
                index: prototype,
            })?;
            entry.cuts = cuts;
        }
        Command::SplitPrimitive {
            index,
            frames,
            name,
        } => {
            if index >= p.primitive_names.len() {
                return Err(EditError::NoSuch {
                    what: "primitive",
                    index,
                });
            }
            if frames.len() != p.prototypes.len() {
                return Err(invalid(format!(
                    "{} split frames for {} prototypes",
                    frames.len(),
                    p.prototypes.len()
                )));
            }
            for (entry, &f) in p.prototypes.iter_mut().zip(&frames) {
                let (s, e) = entry.cuts[index];
                if f <= s || f >= e {
                    return Err(invalid(format!(
                        "{}: split frame {f} is not inside {s}..{e}",
                        entry.path
                    )));
                }
                entry.cuts[index] = (s, f);
                entry.cuts.insert(index + 1, (f, e));
            }
            p.primitive_names.insert(index + 1, name);
            let row = p.weights[index].clone();
            p.weights.insert(index + 1, row);
            for o in p.order.iter_mut() {
                if *o > index {
                    *o += 1;
                }
            }
            if let Some(pos) = p.order.iter().position(|&o| o == index) {
                p.order.insert(pos + 1, index + 1);
            }
        }
        Command::DeletePrimitive { index } => {
            let l = p.primitive_names.len();
            if index >= l || l < 2 {
                return Err(EditError::NoSuch {
                    what: "primitive",
                    index,
                });
            }
            for entry in p.prototypes.iter_mut() {
                let (s, e) = entry.cuts.remove(index);
                if index > 0 {
                    entry.cuts[index - 1].1 = entry.cuts[index - 1].1.max(e);
                } else {
                    entry.cuts[0].0 = entry.cuts[0].0.min(s);
                }
            }
            p.primitive_names.remove(index);
            p.weights.remove(index);
            p.order.retain(|&o| o != index);
            for o in p.order.iter_mut() {
                if *o > index {
                    *o -= 1;
                }
            }
        }
        Command::RenamePrimitive { index, name } => {
            *p.primitive_names.get_mut(index).ok_or(EditError::NoSuch {
                what: "primitive",
                index,
            })? = name;
        }
        Command::SetOrder(order) => p.order = order,
        Command::SetCycles(choice) => p.cycles = choice,
        Command::SetLayout(layout) => {
            if layout.cuts.len() != p.prototypes.len() {
                return Err(invalid(format!(
                    "a layout of {} prototypes for {}",
                    layout.cuts.len(),
                    p.prototypes.len()
                )));
            }
            for (entry, cuts) in p.prototypes.iter_mut().zip(layout.cuts) {
                entry.cuts = cuts;
            }
            p.primitive_names = layout.names;
            p.weights = layout.weights;
            p.order = layout.order;
        }
        Command::SetLambda(lambda) => p.lambda = lambda,
        Command::SetAlpha(alpha) => p.alpha = alpha,
        Command::SetAlign(align) => p.align = align,
        Command::SetContacts(contacts) => p.contacts = contacts,
        Command::SetRigidEdges(rigid) => p.rigid_edges = rigid,
        Command::SetCharacteristicPoints(points) => p.characteristic_points = points,
        Command::SetSegmentation(params) => p.segmentation = params,
        Command::AddPrototype {
            entry,
            equal_weights,
        } => {
            if p.primitive_names.is_empty() {
                p.primitive_names.push("whole".into());
                p.order = vec![0];
                p.weights = vec![vec![1.0; p.prototypes.len()]];
            }
            p.prototypes.push(entry);
            let n = p.prototypes.len();
            for row in p.weights.iter_mut() {
                if equal_weights {
                    // Equal weights (presets build commands; commands do not use presets).
                    *row = vec![1.0 / n as f64; n];
                } else {
                    row.push(0.0);
                }
            }
        }
        Command::RemovePrototype { index } => {
            if index >= p.prototypes.len() {
                return Err(EditError::NoSuch {
                    what: "prototype",
                    index,
                });
            }
            if p.prototypes.len() == 1 {
                return Err(invalid("the last prototype cannot be removed".into()));
            }
            p.prototypes.remove(index);
            for row in p.weights.iter_mut() {
                let sum: f64 = row.iter().sum();
                row.remove(index);
                let rest: f64 = row.iter().sum();
                let n = row.len() as f64;
                for w in row.iter_mut() {
                    *w = if rest.abs() > 1e-12 {
                        *w * sum / rest
                    } else {
                        sum / n
                    };
                }
            }
        }
        Command::ReplacePrototype { index, entry } => {
            *p.prototypes.get_mut(index).ok_or(EditError::NoSuch {
                what: "prototype",
                index,
            })? = entry;
        }
        Command::ReplaceProject(project) => *p = *project,
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::editor::project::PrototypeEntry;

    fn editor() -> Editor {
        let entry = |f: usize| PrototypeEntry {
            path: format!("p{f}.trc"),
            cuts: vec![(0, 10 + f), (10 + f, 30), (30, 50)],
            frames: 60,
            units: None,
            columns: None,
        };
        Editor::new(Project::new(
            vec![entry(0), entry(2), entry(4)],
            vec!["a".into(), "b".into(), "c".into()],
        ))
    }

    #[test]
    fn a_drag_is_one_undo_step() {
        let mut e = editor();
        let before = e.project.clone();
        for v in [0.1, 0.2, 0.3, 0.4] {
            let c = Command::SetWeight {
                primitive: Some(0),
                prototype: 1,
                value: v,
                convex: true,
            };
            e.apply_in_gesture(c, Some(7)).unwrap();
        }
        assert!((e.project.weights[0][1] - 0.4).abs() < 1e-12);
        e.end_gesture();
        let after_drag = e.project.clone();
        e.apply_in_gesture(
            Command::SetWeight {
                primitive: Some(0),
                prototype: 1,
                value: 0.9,
                convex: true,
            },
            Some(7),
        )
        .unwrap();
        assert!(e.undo());
        assert_eq!(e.project, after_drag, "a second drag is a step of its own");
        assert!(e.undo());
        assert_eq!(e.project, before, "the whole first drag undoes at once");
        assert!(!e.can_undo());
    }

    #[test]
    fn a_batch_is_one_undo_step_and_all_or_nothing() {
        let mut e = editor();
        let before = e.project.clone();
        let bad = Command::Batch(vec![
            Command::RenamePrimitive {
                index: 0,
                name: "x".into(),
            },
            Command::RenamePrimitive {
                index: 9,
                name: "y".into(),
            },
        ]);
        assert!(e.apply(bad).is_err());
        assert_eq!(e.project, before, "a failing batch changes nothing");
        e.apply(Command::Batch(vec![
            Command::SetCuts {
                prototype: 0,
                cuts: vec![(0, 12), (12, 31), (31, 50)],
            },
            Command::SetCuts {
                prototype: 1,
                cuts: vec![(0, 14), (14, 29), (29, 50)],
            },
        ]))
        .unwrap();
        assert_eq!(e.project.prototypes[1].cuts[1], (14, 29));
        assert!(e.undo());
        assert_eq!(e.project, before, "one undo takes back the whole batch");
    }

    #[test]
    fn convex_slider_rescales_the_row_and_undo_redo_are_exact() {
        let mut e = editor();
        let before = e.project.clone();
        e.apply(Command::SetWeight {
            primitive: Some(1),
            prototype: 0,
            value: 0.7,
            convex: true,
        })
        .unwrap();
        let row = &e.project.weights[1];
        assert!(
            (row.iter().sum::<f64>() - 1.0).abs() < 1e-12
                && row[0] == 0.7
                && (row[1] - 0.15).abs() < 1e-12
        );
        assert_eq!(e.project.weights[0], before.weights[0]);
        e.apply(Command::SetWeight {
            primitive: None,
            prototype: 2,
            value: 1.5,
            convex: false,
        })
        .unwrap();
        assert!(e.project.weights.iter().all(|r| r[2] == 1.5));
        let after = e.project.clone();
        assert!(e.undo() && e.undo());
        assert_eq!(e.project, before);
        assert!(!e.undo());
        assert!(e.redo() && e.redo());
        assert_eq!(e.project, after);
    }

    #[test]
    fn boundaries_move_together_and_bad_edits_change_nothing() {
        let mut e = editor();
        e.apply(Command::MoveBoundary {
            prototype: 1,
            primitive: 1,
            edge: Edge::Start,
            frame: 15,
        })
        .unwrap();
        assert_eq!(&e.project.prototypes[1].cuts[..2], &[(0, 15), (15, 30)]);
        let snapshot = e.project.clone();
        for bad in [
            Command::MoveBoundary {
                prototype: 1,
                primitive: 1,
                edge: Edge::End,
                frame: 70,
            },
            Command::MoveBoundary {
                prototype: 1,
                primitive: 1,
                edge: Edge::Start,
                frame: 0,
            },
            Command::SetWeight {
                primitive: Some(9),
                prototype: 0,
                value: 0.5,
                convex: true,
            },
            Command::SetWeight {
                primitive: Some(0),
                prototype: 0,
                value: f64::NAN,
                convex: false,
            },
            Command::SetOrder(vec![0, 7]),
            Command::SetAlpha(0.0),
            Command::SetWeights {
                primitive: None,
                weights: vec![1.0],
            },
        ] {
            assert!(e.apply(bad.clone()).is_err(), "{bad:?}");
            assert_eq!(e.project, snapshot);
        }
    }

    #[test]
    fn split_delete_rename_and_reorder() {
        let mut e = editor();
        e.apply(Command::SplitPrimitive {
            index: 1,
            frames: vec![20, 21, 22],
            name: "b2".into(),
        })
        .unwrap();
        assert_eq!(e.project.primitive_names, ["a", "b", "b2", "c"]);
        assert_eq!(e.project.order, [0, 1, 2, 3]);
        assert_eq!(&e.project.prototypes[0].cuts[1..3], &[(10, 20), (20, 30)]);
        e.apply(Command::DeletePrimitive { index: 0 }).unwrap();
        assert_eq!(e.project.primitive_names, ["b", "b2", "c"]);
        assert_eq!(e.project.prototypes[0].cuts[0], (0, 20));
        e.apply(Command::RenamePrimitive {
            index: 2,
            name: "turn".into(),
        })
        .unwrap();
        e.apply(Command::SetOrder(vec![2, 0, 0, 1])).unwrap();
        assert_eq!(e.project.order, [2, 0, 0, 1]);
        while e.undo() {}
        assert_eq!(e.project, editor().project);
    }

    #[test]
    fn prototypes_are_added_removed_and_replaced_with_undo() {
        let mut e = editor();
        let before = e.project.clone();
        let entry = PrototypeEntry {
            path: "p9.trc".into(),
            cuts: vec![(0, 5), (5, 20), (20, 40)],
            frames: 41,
            units: None,
            columns: None,
        };
        e.apply(Command::AddPrototype {
            entry: entry.clone(),
            equal_weights: false,
        })
        .unwrap();
        assert_eq!(e.project.prototypes.len(), 4);
        assert!(e
            .project
            .weights
            .iter()
            .all(|r| r.len() == 4 && r[3] == 0.0));
        // Weights keep their sum over the rest.
        e.apply(Command::SetWeights {
            primitive: None,
            weights: vec![0.5, 0.25, 0.0, 0.25],
        })
        .unwrap();
        e.apply(Command::RemovePrototype { index: 0 }).unwrap();
        for row in &e.project.weights {
            assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{row:?}");
            assert!((row[0] - 0.5).abs() < 1e-12 && (row[2] - 0.5).abs() < 1e-12);
        }
        let bad = PrototypeEntry {
            cuts: vec![(0, 5)],
            ..entry.clone()
        };
        assert!(e
            .apply(Command::ReplacePrototype {
                index: 0,
                entry: bad
            })
            .is_err());
        e.apply(Command::ReplacePrototype { index: 0, entry })
            .unwrap();
        assert_eq!(e.project.prototypes[0].path, "p9.trc");
        while e.undo() {}
        assert_eq!(e.project, before);
        // An empty project: the first prototype starts one primitive, equal weights.
        let mut empty = Editor::new(Project::new(Vec::new(), Vec::new()));
        for k in 0..2 {
            let entry = PrototypeEntry {
                path: format!("q{k}.trc"),
                cuts: vec![(0, 30)],
                frames: 31,
                units: None,
                columns: None,
            };
            empty
                .apply(Command::AddPrototype {
                    entry,
                    equal_weights: true,
                })
                .unwrap();
        }
        assert_eq!(empty.project.primitive_names, ["whole"]);
        assert_eq!(empty.project.weights, [vec![0.5, 0.5]]);
        assert!(empty.apply(Command::RemovePrototype { index: 5 }).is_err());
        empty.apply(Command::RemovePrototype { index: 0 }).unwrap();
        assert!(empty.apply(Command::RemovePrototype { index: 0 }).is_err());
    }
}
