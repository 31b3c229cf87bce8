//! A crew of threads mapping the items of a job to outputs, a block of items at a time, while
//! the thread that handed out the job (the lead) does other work; the lead then takes the
//! blocks left. Two slots: the lead reads the outputs of one job while the crew maps the next.
//!
//! Which thread maps a block never changes an output (the map is pure), so the outputs are those
//! of the lead mapping every item itself. With no crew thread the lead does just that, on its
//! own thread: no hand-off to another thread per job.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

/// Items per block: the unit a thread takes.
pub(crate) const BLOCK: usize = 64;

/// How long an idle crew thread polls for the next job before it sleeps.
const POLL: Duration = Duration::from_micros(50);

/// A block of a job: its items and their outputs (`out[i]` for `items[i]`).
#[derive(Debug, Default)]
pub(crate) struct Block<T, O> {
    pub items: Vec<T>,
    pub out: Vec<O>,
}

/// The job being mapped: its slot, blocks, blocks taken and blocks mapped.
#[derive(Debug, Clone, Copy)]
struct Job {
    slot: usize,
    blocks: usize,
    taken: usize,
    mapped: usize,
}

#[derive(Debug, Default)]
struct State {
    job: Option<Job>,
    quit: bool,
    /// A crew thread panicked while mapping a block.
    failed: bool,
}

/// The state a crew shares with its lead.
#[derive(Debug)]
pub(crate) struct Crew<T, O> {
    slots: [Vec<Mutex<Block<T, O>>>; 2],
    state: Mutex<State>,
    /// A job was handed out, or the crew is to quit.
    posted: Condvar,
    /// The last block of the job was mapped, or a crew thread failed.
    finished: Condvar,
    /// Jobs handed out so far (polled by idle crew threads).
    jobs: AtomicU64,
    /// Jobs whose last block was mapped (polled by the waiting lead).
    ends: AtomicU64,
}

/// A job's block `b`, or the reason there is none to take.
enum Take {
    Block(usize, usize),
    Wait,
    Quit,
}

fn lock<X>(m: &Mutex<X>) -> MutexGuard<'_, X> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

impl<T: Send, O: Send + Default> Crew<T, O> {
    /// A crew for jobs of at most `max_items` items.
    pub fn new(max_items: usize) -> Self {
        let blocks = || {
            (0..max_items.div_ceil(BLOCK).max(1))
                .map(|_| {
                    Mutex::new(Block {
                        items: Vec::new(),
                        out: Vec::new(),
                    })
                })
                .collect()
        };
        Self {
            slots: [blocks(), blocks()],
            state: Mutex::new(State::default()),
            posted: Condvar::new(),
            finished: Condvar::new(),
            jobs: AtomicU64::new(0),
            ends: AtomicU64::new(0),
        }
    }

    /// The next block to map, under the state lock; `mapped` marks a block finished first.
    fn take(&self, st: &mut State, mapped: bool) -> Take {
        if mapped {
            if let Some(j) = st.job.as_mut() {
                j.mapped += 1;
                if j.mapped == j.blocks {
                    self.ends.fetch_add(1, Ordering::Release);
                    self.finished.notify_all();
                }
            }
        }
        if st.quit {
            return Take::Quit;
        }
        match st.job.as_mut() {
            Some(j) if j.taken < j.blocks => {
                j.taken += 1;
                Take::Block(j.slot, j.taken - 1)
            }
            _ => Take::Wait,
        }
    }

    fn map(&self, slot: usize, b: usize, f: &(dyn Fn(&T, &mut O) + Sync)) {
        let mut blk = lock(&self.slots[slot][b]);
        let Block { items, out } = &mut *blk;
        for (t, o) in items.iter().zip(out.iter_mut()) {
            f(t, o);
        }
    }

    /// A crew thread: maps the blocks of the jobs handed out until the lead quits.
    pub fn serve(&self, f: &(dyn Fn(&T, &mut O) + Sync)) {
        // Marks the crew failed if `f` panics (the lead then stops waiting).
        struct Alarm<'c, T, O>(&'c Crew<T, O>);
        impl<T, O> Drop for Alarm<'_, T, O> {
            fn drop(&mut self) {
                if std::thread::panicking() {
                    lock(&self.0.state).failed = true;
                    self.0.finished.notify_all();
                }
            }
        }
        let _alarm = Alarm(self);
        let mut mapped = false;
        loop {
            let mut st = lock(&self.state);
            match self.take(&mut st, mapped) {
                Take::Block(slot, b) => {
                    drop(st);
                    self.map(slot, b, f);
                    mapped = true;
                }
                Take::Quit => return,
                Take::Wait => {
                    mapped = false;
                    let seen = self.jobs.load(Ordering::Acquire);
                    drop(st);
                    let t = Instant::now();
                    while self.jobs.load(Ordering::Acquire) == seen && t.elapsed() < POLL {
                        std::hint::spin_loop();
                    }
                    let mut st = lock(&self.state);
                    while self.jobs.load(Ordering::Acquire) == seen && !st.quit {
                        st = self.posted.wait(st).unwrap_or_else(PoisonError::into_inner);
                    }
                }
            }
        }
    }
}

/// The lead's side of a crew: hands out jobs, maps what is left, reads the outputs.
/// Dropping it tells the crew threads to quit.
#[derive(Debug)]
pub(crate) struct Lead<'c, T, O> {
    crew: &'c Crew<T, O>,
    /// The slot of the job handed out and not yet waited for.
    out: Option<usize>,
    /// The slot and blocks of the last job waited for.
    ready: Option<(usize, usize)>,
}

/// The crew threads failed (one panicked).
#[derive(Debug)]
pub(crate) struct Failed;

impl<'c, T: Send, O: Send + Default> Lead<'c, T, O> {
    pub fn new(crew: &'c Crew<T, O>) -> Self {
        Self {
            crew,
            out: None,
            ready: None,
        }
    }

    /// Whether a job is out (handed out, not yet waited for).
    pub fn busy(&self) -> bool {
        self.out.is_some()
    }

    /// Hands out a job of `len` items (at most the crew's `max_items`): `fill(lo, hi, v)`
    /// appends items `lo..hi` to `v`. Panics if a job is out.
    pub fn post(&mut self, len: usize, fill: &mut dyn FnMut(usize, usize, &mut Vec<T>)) {
        assert!(self.out.is_none(), "a crew job is already out");
        // Not the slot being read.
        let slot = match self.ready {
            Some((s, _)) => 1 - s,
            None => 0,
        };
        let blocks = len.div_ceil(BLOCK);
        for b in 0..blocks {
            let mut blk = lock(&self.crew.slots[slot][b]);
            let (lo, hi) = (b * BLOCK, ((b + 1) * BLOCK).min(len));
            blk.items.clear();
            fill(lo, hi, &mut blk.items);
            let n = blk.items.len();
            blk.out.resize_with(n, O::default);
        }
        {
            // Counted under the lock, so that a crew thread checking the count before it
            // sleeps cannot miss the notification.
            let mut st = lock(&self.crew.state);
            st.job = Some(Job {
                slot,
                blocks,
                taken: 0,
                mapped: 0,
            });
            self.crew.jobs.fetch_add(1, Ordering::Release);
        }
        self.crew.posted.notify_all();
        self.out = Some(slot);
    }

    /// Maps with `f` the blocks of the job out that no crew thread took, waits for the others,
    /// and makes the job's outputs the ready ones. Panics if no job is out.
    pub fn wait(&mut self, f: &(dyn Fn(&T, &mut O) + Sync)) -> Result<(), Failed> {
        let slot = self.out.take().expect("no crew job is out");
        let crew = self.crew;
        let mut mapped = false;
        loop {
            let mut st = lock(&crew.state);
            if st.failed {
                return Err(Failed);
            }
            match crew.take(&mut st, mapped) {
                Take::Block(s, b) => {
                    drop(st);
                    crew.map(s, b, f);
                    mapped = true;
                }
                Take::Quit | Take::Wait => {
                    // The blocks still being mapped are short: poll before sleeping.
                    let end = crew.ends.load(Ordering::Acquire);
                    if st.job.is_some_and(|j| j.mapped < j.blocks) {
                        drop(st);
                        let t = Instant::now();
                        while crew.ends.load(Ordering::Acquire) == end && t.elapsed() < POLL {
                            std::hint::spin_loop();
                        }
                        st = lock(&crew.state);
                    }
                    while !st.failed && st.job.is_some_and(|j| j.mapped < j.blocks) {
                        st = crew
                            .finished
                            .wait(st)
                            .unwrap_or_else(PoisonError::into_inner);
                    }
                    if st.failed {
                        return Err(Failed);
                    }
                    let blocks = st.job.take().map_or(0, |j| j.blocks);
                    self.ready = Some((slot, blocks));
                    return Ok(());
                }
            }
        }
    }

    /// `g(items, outputs)` for each block of the ready job, in order.
    pub fn read(&self, g: &mut dyn FnMut(&[T], &[O])) {
        if let Some((slot, blocks)) = self.ready {
            for blk in &self.crew.slots[slot][..blocks] {
                let blk = lock(blk);
                g(&blk.items, &blk.out);
            }
        }
    }
}

impl<T, O> Drop for Lead<'_, T, O> {
    fn drop(&mut self) {
        lock(&self.crew.state).quit = true;
        self.crew.posted.notify_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(threads: usize, jobs: &[usize]) -> Vec<Vec<u64>> {
        let crew = Crew::<u64, u64>::new(1000);
        let f = |t: &u64, o: &mut u64| *o = t * t + 1;
        let mut seen = Vec::new();
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| crew.serve(&f));
            }
            let mut lead = Lead::new(&crew);
            let mut base = 0u64;
            for &len in jobs {
                lead.post(len, &mut |lo, hi, v| {
                    v.extend((lo..hi).map(|i| base + i as u64))
                });
                lead.wait(&f).unwrap();
                let mut got = Vec::new();
                lead.read(&mut |items, out| {
                    assert_eq!(items.len(), out.len());
                    got.extend(items.iter().zip(out).map(|(t, o)| {
                        assert_eq!(*o, t * t + 1);
                        *t
                    }));
                });
                seen.push(got);
                base += 10_000;
            }
        });
        seen
    }

    #[test]
    fn every_item_is_mapped_once_in_order() {
        let jobs = [1, 64, 65, 1000, 0, 7, 999, 128];
        for threads in [0, 1, 3] {
            let seen = run(threads, &jobs);
            for (k, (&len, got)) in jobs.iter().zip(&seen).enumerate() {
                let want: Vec<u64> = (0..len as u64).map(|i| k as u64 * 10_000 + i).collect();
                assert_eq!(got, &want, "threads {threads}, job {k}");
            }
        }
    }

    #[test]
    fn the_ready_job_is_read_while_the_next_is_mapped() {
        let crew = Crew::<u64, u64>::new(256);
        let f = |t: &u64, o: &mut u64| *o = t + 1;
        std::thread::scope(|s| {
            s.spawn(|| crew.serve(&f));
            let mut lead = Lead::new(&crew);
            lead.post(200, &mut |lo, hi, v| v.extend(lo as u64..hi as u64));
            lead.wait(&f).unwrap();
            lead.post(100, &mut |lo, hi, v| {
                v.extend(1000 + lo as u64..1000 + hi as u64)
            });
            let mut n = 0;
            lead.read(&mut |items, out| {
                n += items.len();
                assert!(items.iter().zip(out).all(|(t, o)| *o == t + 1 && *t < 200));
            });
            assert_eq!(n, 200);
            assert!(lead.busy());
            lead.wait(&f).unwrap();
            let mut m = 0;
            lead.read(&mut |items, _| m += items.iter().filter(|&&t| t >= 1000).count());
            assert_eq!(m, 100);
        });
    }

    #[test]
    fn a_panicking_map_fails_the_wait() {
        let crew = Crew::<u64, u64>::new(4096);
        let f = |t: &u64, o: &mut u64| {
            assert!(*t != 4000, "boom");
            *o = *t;
        };
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            std::thread::scope(|s| {
                s.spawn(|| crew.serve(&f));
                let mut lead = Lead::new(&crew);
                lead.post(4096, &mut |lo, hi, v| v.extend(lo as u64..hi as u64));
                // Either thread may meet item 4000: the lead panics itself, or sees the failure.
                let r = lead.wait(&f);
                assert!(r.is_err());
            })
        }));
        assert!(r.is_err(), "the panic reaches the caller");
    }
}
