//! Runs many independent jobs on a few threads, with a progress bar on a
//! terminal (plain lines otherwise). Shared by `sweep` and `bench-policies`.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// `f` over every item on `jobs` threads; results in item order.
/// `describe` names an item for the plain progress lines.
pub fn parallel_map<T: Sync, R: Send>(
    items: &[T],
    jobs: usize,
    describe: impl Fn(&T) -> String + Sync,
    f: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(items.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} runs · {elapsed} elapsed · ETA {eta}")
                .expect("valid template"),
        );
        b
    });
    // Plain lines: about twenty over the whole job, so a log stays readable.
    let every = (items.len() / 20).max(1);
    let next = AtomicUsize::new(0);
    let done: Mutex<Vec<(usize, R)>> = Mutex::new(Vec::with_capacity(items.len()));
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some(item) = items.get(i) else { break };
                let r = f(item);
                let mut d = done.lock().expect("no panics while holding the lock");
                d.push((i, r));
                let n = d.len();
                drop(d);
                match &bar {
                    Some(b) => b.inc(1),
                    None if n.is_multiple_of(every) || n == items.len() => {
                        eprintln!("[{n}/{}] {}", items.len(), describe(item))
                    }
                    None => {}
                }
            });
        }
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let mut done = done.into_inner().expect("workers are done");
    done.sort_by_key(|(i, _)| *i);
    done.into_iter().map(|(_, r)| r).collect()
}
