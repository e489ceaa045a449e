//! Work spread over the machine's cores: one order-keeping parallel map that the synthesis's
//! output segments, batch commands and the analysis by synthesis share, and a join of two jobs
//! (in the segmentation: the coarse pass beside the fine features, the forward pass beside the
//! backward one). Items are handed out one at a time (a
//! slow item does not hold up a chunk of others), and a worker that panics makes the map report
//! `None` instead of taking the caller down. Inside a map's worker, and inside either side of a
//! join, both run on that thread: its siblings already keep the other cores busy.

use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

/// The cores to use (at least 1), asked of the system once.
pub fn cores() -> usize {
    static CORES: OnceLock<usize> = OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

thread_local! {
    /// Whether this thread runs one of [`map`]'s workers or a side of a [`join`], whose
    /// siblings already keep the other cores busy.
    static IN_WORKER: Cell<bool> = const { Cell::new(false) };
}

/// `a` and `b` at once, `b` on another thread, when there is a core for it: not on a one-core
/// machine, nor inside a [`map`] worker (whose siblings keep the other cores busy), where both
/// run on the caller's thread. Maps and joins nested in either side run on that side's thread.
/// A panic in `b` goes on in the caller, as it would have there.
pub fn join<A, B: Send>(a: impl FnOnce() -> A, b: impl FnOnce() -> B + Send) -> (A, B) {
    if cores() < 2 || IN_WORKER.with(Cell::get) {
        let first = a();
        return (first, b());
    }
    // Both sides count as workers while they run: work nested in either stays on its thread.
    std::thread::scope(|scope| {
        let other = scope.spawn(|| as_worker(b));
        let first = as_worker(a);
        match other.join() {
            Ok(second) => (first, second),
            Err(panic) => std::panic::resume_unwind(panic),
        }
    })
}

/// `f` run on this thread marked as a worker, unmarked again afterwards (also when `f` panics).
fn as_worker<A>(f: impl FnOnce() -> A) -> A {
    struct Restore(bool);
    impl Drop for Restore {
        fn drop(&mut self) {
            IN_WORKER.with(|w| w.set(self.0));
        }
    }
    let _restore = Restore(IN_WORKER.with(|w| w.replace(true)));
    f()
}

/// `items` mapped through `f` on up to `threads` threads, in their order; `None` when a worker
/// panicked. One thread (or one item, or a call from inside a worker) maps on the caller's
/// thread.
pub fn map<T: Send, R: Send>(
    items: Vec<T>,
    threads: usize,
    f: impl Fn(T) -> R + Sync,
) -> Option<Vec<R>> {
    let n = items.len();
    let threads = threads.min(n).max(1);
    // Inside another map's worker the other cores are busy already.
    if threads == 1 || IN_WORKER.with(Cell::get) {
        return Some(items.into_iter().map(f).collect());
    }
    let inputs: Vec<Mutex<Option<T>>> = items.into_iter().map(|t| Mutex::new(Some(t))).collect();
    let outputs: Vec<Mutex<Option<R>>> = (0..n).map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let work = || loop {
        let i = next.fetch_add(1, Ordering::Relaxed);
        let Some(slot) = inputs.get(i) else {
            break;
        };
        let Some(item) = slot.lock().ok().and_then(|mut s| s.take()) else {
            continue;
        };
        let result = f(item);
        if let Ok(mut out) = outputs[i].lock() {
            *out = Some(result);
        }
    };
    let all_joined = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|_| scope.spawn(|| as_worker(work)))
            .collect();
        // Joined here, so that a panic comes back as an error rather than through the scope.
        handles.into_iter().all(|h| h.join().is_ok())
    });
    if !all_joined {
        return None;
    }
    outputs
        .into_iter()
        .map(|m| m.into_inner().ok().flatten())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_order_and_reports_a_panicking_worker() {
        let squares = map((0..1000u64).collect(), 4, |x| x * x).unwrap();
        assert_eq!(squares, (0..1000u64).map(|x| x * x).collect::<Vec<_>>());
        assert_eq!(map(Vec::<u8>::new(), 4, |x| x), Some(Vec::new()));
        assert_eq!(map(vec![1, 2], 1, |x| x + 1), Some(vec![2, 3]));
        let failed = map((0..10).collect(), 3, |x: i32| {
            if x == 7 {
                panic!("worker failed on {x}");
            }
            x
        });
        assert_eq!(failed, None);
    }

    #[test]
    fn join_gives_both_results_inside_and_outside_workers() {
        assert_eq!(join(|| 2 + 2, || "four"), (4, "four"));
        let nested = map((0..8u64).collect(), 2, |x| join(|| x, || x * 10)).unwrap();
        assert_eq!(nested, (0..8u64).map(|x| (x, x * 10)).collect::<Vec<_>>());
        let inner = map((0..4u64).collect(), 2, |x| {
            map(vec![x, x + 1], 2, |y| y * y)
        })
        .unwrap();
        assert_eq!(inner[3], Some(vec![9, 16]));
        // A map nested in either side of a join stays on that side's thread, and the caller
        // is a caller again afterwards.
        let on_own_thread = || {
            let me = std::thread::current().id();
            map(vec![0u8; 4], 4, |_| std::thread::current().id() == me)
                .is_some_and(|v| v.iter().all(|&same| same))
        };
        if cores() > 1 {
            assert_eq!(join(on_own_thread, on_own_thread), (true, true));
            assert!(!on_own_thread());
        }
    }
}
