//! Work the editor runs off the UI thread (building the model when cuts change, automatic
//! segmentation), each a thread with a progress counter whose result the frame loop polls; the
//! old result stays on screen until the new one is there.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{channel, Receiver, TryRecvError};
use std::sync::Arc;

/// One piece of background work producing a `T`, for what `K` names.
pub struct Job<T, K = String> {
    receiver: Receiver<T>,
    progress: Arc<AtomicUsize>,
    /// Steps `progress` counts up to.
    pub total: usize,
    /// What the job is for (the model's key, the template's name): a newer request with another
    /// key supersedes it.
    pub key: K,
}

impl<T: Send + 'static, K> Job<T, K> {
    /// Runs `work` on its own thread; it counts its finished steps in the counter it gets.
    pub fn spawn(
        key: K,
        total: usize,
        work: impl FnOnce(&AtomicUsize) -> T + Send + 'static,
    ) -> Self {
        let (sender, receiver) = channel();
        let progress = Arc::new(AtomicUsize::new(0));
        let counter = progress.clone();
        std::thread::spawn(move || {
            // The receiver may be gone (the job was superseded): the result is dropped.
            let _ = sender.send(work(&counter));
        });
        Self {
            receiver,
            progress,
            total,
            key,
        }
    }

    /// The result when it is ready; `Some(None)` when the thread died without one.
    pub fn poll(&self) -> Option<Option<T>> {
        match self.receiver.try_recv() {
            Ok(t) => Some(Some(t)),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => Some(None),
        }
    }

    /// Takes the job out of `slot` once it has finished: its key and its result (`None` when the
    /// thread died without one). Leaves a running job where it is.
    pub fn take_finished(slot: &mut Option<Self>) -> Option<(K, Option<T>)> {
        let outcome = slot.as_ref()?.poll()?;
        let job = slot.take()?;
        Some((job.key, outcome))
    }

    /// Blocks until the result is there (tests, scripted runs).
    pub fn wait(&self) -> Option<T> {
        self.receiver.recv().ok()
    }

    /// Finished fraction in [0, 1].
    pub fn fraction(&self) -> f32 {
        let done = self.progress.load(Ordering::Relaxed);
        (done as f64 / self.total.max(1) as f64).min(1.0) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_job_reports_progress_and_its_result() {
        let job = Job::spawn("k".to_string(), 4, |p| {
            for _ in 0..4 {
                p.fetch_add(1, Ordering::Relaxed);
            }
            42
        });
        assert_eq!(job.wait(), Some(42));
        assert_eq!(job.fraction(), 1.0);
        let dead: Job<i32> = Job::spawn("d".to_string(), 1, |_| panic!("worker failed"));
        // Waiting ends when the thread has unwound (however long printing its backtrace takes
        // on a loaded machine: a polling loop with a time budget failed in CI); then polling
        // reports it died without a result.
        assert_eq!(dead.wait(), None);
        assert_eq!(
            dead.poll(),
            Some(None),
            "a thread that died reports no result"
        );
    }
}
