//! A crew of threads mapping the items of a job to outputs, a block of items at a time (one
//! output per block), while the thread that handed out the job (the lead) does other work; the
//! lead then takes the blocks left. Up to [`DEPTH`] jobs are out at once, and the lead reads
//! the outputs of the last job it waited for meanwhile (one slot of buffers each).
//!
//! Which thread maps a block never changes an output (the map is pure), so the outputs are those
//! of the lead mapping every block itself. With no crew thread the lead does just that, on its
//! own thread: no hand-off to another thread per job.

use std::collections::VecDeque;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

/// The map of a block's items to its output (written into the previous output of the slot).
pub(crate) type Map<'f, T, O> = dyn Fn(&[T], &mut O) + Sync + 'f;

/// Items per block: the unit a thread takes.
pub(crate) const BLOCK: usize = 64;

/// How long an idle crew thread polls for the next job before it sleeps.
const POLL: Duration = Duration::from_micros(50);

/// Jobs that may be out at once: a crew thread done with one goes on with the next while the
/// lead hands out a third.
pub(crate) const DEPTH: usize = 2;

/// Slots: the jobs out and the one being read.
const SLOTS: usize = DEPTH + 1;

/// A block of a job: its items and their output. Aligned to two cache lines, so that the
/// threads filling neighbouring blocks do not write to the same line.
#[derive(Debug, Default)]
#[repr(align(128))]
struct Block<T, O> {
    items: Vec<T>,
    out: O,
}

/// A job out: its slot, blocks, blocks taken and blocks mapped.
#[derive(Debug, Clone, Copy)]
struct Job {
    slot: usize,
    blocks: usize,
    taken: usize,
    mapped: usize,
}

#[derive(Debug, Default)]
struct State {
    /// The jobs out, oldest first.
    jobs: VecDeque<Job>,
    quit: bool,
    /// A crew thread panicked while mapping a block.
    failed: bool,
}

impl State {
    /// Whether the job in `slot` is mapped (or gone).
    fn mapped(&self, slot: usize) -> bool {
        self.jobs
            .iter()
            .find(|j| j.slot == slot)
            .is_none_or(|j| j.mapped == j.blocks)
    }
}

/// The state a crew shares with its lead.
#[derive(Debug)]
pub(crate) struct Crew<T, O> {
    slots: [Vec<Mutex<Block<T, O>>>; SLOTS],
    state: Mutex<State>,
    /// A job was handed out, or the crew is to quit.
    posted: Condvar,
    /// The last block of a job was mapped, or a crew thread failed.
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
        let blocks = |_| {
            (0..max_items.div_ceil(BLOCK).max(1))
                .map(|_| {
                    Mutex::new(Block {
                        items: Vec::new(),
                        out: O::default(),
                    })
                })
                .collect()
        };
        Self {
            slots: std::array::from_fn(blocks),
            state: Mutex::new(State::default()),
            posted: Condvar::new(),
            finished: Condvar::new(),
            jobs: AtomicU64::new(0),
            ends: AtomicU64::new(0),
        }
    }

    /// The next block to map, under the state lock, from the oldest job with blocks left (or
    /// from the job in slot `only`); `mapped` marks a block of the job in that slot finished
    /// first.
    fn take(&self, st: &mut State, mapped: Option<usize>, only: Option<usize>) -> Take {
        if let Some(j) = mapped.and_then(|s| st.jobs.iter_mut().find(|j| j.slot == s)) {
            j.mapped += 1;
            if j.mapped == j.blocks {
                self.ends.fetch_add(1, Ordering::Release);
                self.finished.notify_all();
            }
        }
        if st.quit {
            return Take::Quit;
        }
        let open = st
            .jobs
            .iter_mut()
            .filter(|j| only.is_none_or(|s| s == j.slot))
            .find(|j| j.taken < j.blocks);
        match open {
            Some(j) => {
                j.taken += 1;
                Take::Block(j.slot, j.taken - 1)
            }
            None => Take::Wait,
        }
    }

    fn map(&self, slot: usize, b: usize, f: &Map<'_, T, O>) {
        let mut blk = lock(&self.slots[slot][b]);
        let Block { items, out } = &mut *blk;
        f(items, out);
    }

    /// A crew thread: maps the blocks of the jobs handed out until the lead quits.
    pub fn serve(&self, f: &Map<'_, T, O>) {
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
        let mut mapped = None;
        loop {
            let mut st = lock(&self.state);
            match self.take(&mut st, mapped.take(), None) {
                Take::Block(slot, b) => {
                    drop(st);
                    self.map(slot, b, f);
                    mapped = Some(slot);
                }
                Take::Quit => return,
                Take::Wait => {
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
    /// Jobs handed out so far.
    posted: usize,
    /// The slots of the jobs out, oldest first.
    out: VecDeque<usize>,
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
            posted: 0,
            out: VecDeque::with_capacity(DEPTH),
            ready: None,
        }
    }

    /// Jobs out (handed out, not yet waited for).
    pub fn out(&self) -> usize {
        self.out.len()
    }

    /// Hands out a job of `len` items (at most the crew's `max_items`): `fill(lo, hi, v)`
    /// appends items `lo..hi` to `v` (an item may take several `T`s; a block is [`BLOCK`]
    /// items). Panics if [`DEPTH`] jobs are out.
    pub fn post(&mut self, len: usize, fill: &mut dyn FnMut(usize, usize, &mut Vec<T>)) {
        assert!(self.out.len() < DEPTH, "{DEPTH} crew jobs are already out");
        // Slots in turn: with at most DEPTH jobs out, not one out nor the one being read.
        let slot = self.posted % SLOTS;
        self.posted += 1;
        let blocks = len.div_ceil(BLOCK);
        for b in 0..blocks {
            let mut blk = lock(&self.crew.slots[slot][b]);
            let (lo, hi) = (b * BLOCK, ((b + 1) * BLOCK).min(len));
            blk.items.clear();
            fill(lo, hi, &mut blk.items);
        }
        {
            // Counted under the lock, so that a crew thread checking the count before it
            // sleeps cannot miss the notification.
            let mut st = lock(&self.crew.state);
            st.jobs.push_back(Job {
                slot,
                blocks,
                taken: 0,
                mapped: 0,
            });
            self.crew.jobs.fetch_add(1, Ordering::Release);
        }
        self.crew.posted.notify_all();
        self.out.push_back(slot);
    }

    /// Maps with `f` the blocks of the oldest job out that no crew thread took, waits for the
    /// others, and makes the job's outputs the ready ones. Panics if no job is out.
    pub fn wait(&mut self, f: &Map<'_, T, O>) -> Result<(), Failed> {
        let slot = self.out.pop_front().expect("no crew job is out");
        let crew = self.crew;
        let mut mapped = None;
        let mut st = loop {
            let mut st = lock(&crew.state);
            if st.failed {
                return Err(Failed);
            }
            match crew.take(&mut st, mapped.take(), Some(slot)) {
                Take::Block(s, b) => {
                    drop(st);
                    crew.map(s, b, f);
                    mapped = Some(s);
                }
                Take::Quit | Take::Wait => break st,
            }
        };
        // The blocks still being mapped are short: poll before sleeping.
        while !st.failed && !st.mapped(slot) {
            let end = crew.ends.load(Ordering::Acquire);
            drop(st);
            let t = Instant::now();
            while crew.ends.load(Ordering::Acquire) == end && t.elapsed() < POLL {
                std::hint::spin_loop();
            }
            st = lock(&crew.state);
            if !st.failed && !st.mapped(slot) && crew.ends.load(Ordering::Acquire) == end {
                st = crew
                    .finished
                    .wait(st)
                    .unwrap_or_else(PoisonError::into_inner);
            }
        }
        if st.failed {
            return Err(Failed);
        }
        let at = st.jobs.iter().position(|j| j.slot == slot);
        let blocks = at.and_then(|i| st.jobs.remove(i)).map_or(0, |j| j.blocks);
        self.ready = Some((slot, blocks));
        Ok(())
    }

    /// `g(items, output)` for each block of the ready job, in order.
    pub fn read(&self, g: &mut dyn FnMut(&[T], &O)) {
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

    fn square(items: &[u64], out: &mut Vec<u64>) {
        out.clear();
        out.extend(items.iter().map(|t| t * t + 1));
    }

    fn run(threads: usize, jobs: &[usize]) -> Vec<Vec<u64>> {
        let crew = Crew::<u64, Vec<u64>>::new(1000);
        let mut seen = Vec::new();
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| crew.serve(&square));
            }
            let mut lead = Lead::new(&crew);
            let mut base = 0u64;
            for &len in jobs {
                lead.post(len, &mut |lo, hi, v| {
                    v.extend((lo..hi).map(|i| base + i as u64))
                });
                lead.wait(&square).unwrap();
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
        let crew = Crew::<u64, Vec<u64>>::new(256);
        std::thread::scope(|s| {
            s.spawn(|| crew.serve(&square));
            let mut lead = Lead::new(&crew);
            lead.post(200, &mut |lo, hi, v| v.extend(lo as u64..hi as u64));
            lead.wait(&square).unwrap();
            lead.post(100, &mut |lo, hi, v| {
                v.extend(1000 + lo as u64..1000 + hi as u64)
            });
            let mut n = 0;
            lead.read(&mut |items, out| {
                n += items.len();
                assert!(items
                    .iter()
                    .zip(out)
                    .all(|(t, o)| *o == t * t + 1 && *t < 200));
            });
            assert_eq!(n, 200);
            assert_eq!(lead.out(), 1);
            lead.wait(&square).unwrap();
            let mut m = 0;
            lead.read(&mut |items, _| m += items.iter().filter(|&&t| t >= 1000).count());
            assert_eq!(m, 100);
        });
    }

    #[test]
    fn jobs_out_together_come_back_in_order() {
        let crew = Crew::<u64, Vec<u64>>::new(640);
        std::thread::scope(|s| {
            for _ in 0..2 {
                s.spawn(|| crew.serve(&square));
            }
            let mut lead = Lead::new(&crew);
            let fill = |k: u64| {
                move |lo: usize, hi: usize, v: &mut Vec<u64>| {
                    v.extend((lo as u64..hi as u64).map(|i| k * 1000 + i));
                }
            };
            let lens = [640, 1, 300, 639, 64, 65, 200];
            lead.post(lens[0], &mut fill(0));
            lead.post(lens[1], &mut fill(1));
            for k in 0..lens.len() {
                assert_eq!(lead.out(), DEPTH.min(lens.len() - k));
                lead.wait(&square).unwrap();
                if k + DEPTH < lens.len() {
                    lead.post(lens[k + DEPTH], &mut fill((k + DEPTH) as u64));
                }
                let mut got = Vec::new();
                lead.read(&mut |items, out| {
                    assert!(items.iter().zip(out).all(|(t, o)| *o == t * t + 1));
                    got.extend_from_slice(items);
                });
                let want: Vec<u64> = (0..lens[k] as u64).map(|i| k as u64 * 1000 + i).collect();
                assert_eq!(got, want, "job {k}");
            }
        });
    }

    #[test]
    fn a_panicking_map_fails_the_wait() {
        let crew = Crew::<u64, Vec<u64>>::new(4096);
        let f = |items: &[u64], out: &mut Vec<u64>| {
            assert!(!items.contains(&4000), "boom");
            square(items, out);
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
