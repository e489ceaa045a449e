//! Work spread over the machine's cores: one order-keeping parallel map that the synthesis's
//! output segments and batch commands share. Items are handed out one at a time (a slow item
//! does not hold up a chunk of others), and a worker that panics makes the map report `None`
//! instead of taking the caller down.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// The cores to use (at least 1).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// `items` mapped through `f` on up to `threads` threads, in their order; `None` when a worker
/// panicked. One thread (or one item) maps on the caller's thread.
pub fn map<T: Send, R: Send>(
    items: Vec<T>,
    threads: usize,
    f: impl Fn(T) -> R + Sync,
) -> Option<Vec<R>> {
    let n = items.len();
    let threads = threads.min(n).max(1);
    if threads == 1 {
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
        let handles: Vec<_> = (0..threads).map(|_| scope.spawn(work)).collect();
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
}
