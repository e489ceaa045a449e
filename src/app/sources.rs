//! Where each prototype's motion comes from ([`PrototypeKey`]) and the motions read in this run
//! ([`MotionStore`]), below every panel: the loaders, the result and the session use them.

use std::sync::Arc;

use crate::editor::project::PrototypeEntry;
use crate::formats::csv_columns::ColumnMapping;
use crate::formats::LengthUnit;
use crate::Motion;

/// Where a prototype's motion comes from: its file (or demo name), read how.
#[derive(Debug, Clone, PartialEq)]
pub struct PrototypeKey {
    pub path: String,
    pub units: Option<LengthUnit>,
    pub columns: Option<ColumnMapping>,
}

impl PrototypeKey {
    pub fn of(entry: &PrototypeEntry) -> Self {
        Self {
            path: entry.path.clone(),
            units: entry.units,
            columns: entry.columns.clone(),
        }
    }
}

/// Motions read in this run, by where they came from: undo and redo of adding, removing or
/// replacing a prototype bring its figure back without reading the file again.
#[derive(Default)]
pub struct MotionStore {
    motions: Vec<(PrototypeKey, Arc<Motion>)>,
}

impl MotionStore {
    pub fn insert(&mut self, key: PrototypeKey, motion: Arc<Motion>) {
        self.motions.retain(|(k, _)| *k != key);
        self.motions.push((key, motion));
    }

    pub fn get(&self, key: &PrototypeKey) -> Option<Arc<Motion>> {
        self.motions
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, m)| m.clone())
    }

    /// Forgets motions no longer named by `keep` (a new session).
    pub fn retain(&mut self, keep: &[PrototypeKey]) {
        self.motions.retain(|(k, _)| keep.contains(k));
    }
}
