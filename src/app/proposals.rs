//! Automatic segmentation's run as the panels see it: the job, its proposals and whether they
//! await accept or reject (the view holds it; the inspector draws it).

use super::jobs::Job;
use crate::editor::auto_segment::Proposal;

/// What a segmentation run gives: a proposal or an error per prototype, or why it could not
/// start.
pub type SegmentOutcome = Result<Vec<Result<Proposal, String>>, String>;

/// Automatic segmentation's run: the job, its proposals, and whether they await accept/reject.
#[derive(Default)]
pub struct Proposals {
    pub(super) job: Option<Job<SegmentOutcome>>,
    pub list: Vec<Proposal>,
    pub pending: bool,
}
