//! Work spread over the machine's cores on scoped standard threads: the photon simulation's
//! batches. The real-time renderer's crate keeps no thread pool of its own (an embedding host
//! usually has one); the offline renderers use rayon behind the `offline` feature.

use std::sync::atomic::{AtomicUsize, Ordering};

/// `f(0), f(1), ..., f(count - 1)`, in that order, computed on up to one thread per core. Each
/// thread takes the next index when it is done with one, so uneven items balance. A panic in
/// `f` is raised again on the calling thread.
pub fn map_indices<T: Send>(count: usize, f: &(dyn Fn(usize) -> T + Sync)) -> Vec<T> {
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, count.max(1));
    let next = AtomicUsize::new(0);
    let mut slots: Vec<Option<T>> = (0..count).map(|_| None).collect();
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                scope.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        if i >= count {
                            return done;
                        }
                        done.push((i, f(i)));
                    }
                })
            })
            .collect();
        for handle in handles {
            match handle.join() {
                Ok(done) => {
                    for (i, value) in done {
                        slots[i] = Some(value);
                    }
                }
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
    });
    slots
        .into_iter()
        .map(|v| v.expect("every index was taken by a worker"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::map_indices;

    #[test]
    fn keeps_the_order_of_the_indices() {
        let squares = map_indices(1000, &|i| i * i);
        assert_eq!(squares.len(), 1000);
        assert!(squares.iter().enumerate().all(|(i, &s)| s == i * i));
        assert!(map_indices(0, &|i| i).is_empty());
    }

    #[test]
    #[should_panic(expected = "item 7")]
    fn a_worker_panic_reaches_the_caller() {
        map_indices(16, &|i| {
            assert!(i != 7, "item 7");
            i
        });
    }
}
