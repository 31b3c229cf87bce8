//! Pavings across MPI ranks (cargo feature `mpi`).
//!
//! Every rank parses the same command line and builds the same model. Rank 0 (the lead) runs
//! the paver's loop; each chunk's boxes are cut into slices that the lead hands to the other
//! ranks (the workers) on demand, computing slices itself between messages. A worker's paver
//! call serves slices until the lead sends the run's result, which it then returns, so every
//! rank ends with the same report and exit code. Only rank 0 writes to standard output and to
//! files. See ARCHITECTURE.md (Paver) for why the output is that of a single process.

use gough_core::{
    decode_items, decode_outcomes_into, encode_items_into, ChunkItem, ChunkRunner, Outcome,
    PaveError, PaveRun, PoolRunner, SepFn,
};
use mpi::request::WaitGuard;
use mpi::topology::{Rank, SimpleCommunicator};
use mpi::traits::{Communicator, Destination, Source};
use mpi::Threading;
use std::collections::VecDeque;
use std::io::Write as _;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

/// Lead → worker: `[slice index, boxes…]`.
const TAG_SLICE: i32 = 1;
/// Worker → lead: `[slice index, outcomes…]`.
const TAG_RESULT: i32 = 2;
/// Lead → worker: the run's result ([`PaveRun::encode`]); the worker's serve loop ends.
const TAG_END: i32 = 3;

/// Most slices a worker holds at a time.
const IN_FLIGHT: usize = 32;

/// Slices a worker should hold when `unsent` slices of the chunk are not yet handed out, with
/// `ranks` ranks (guided self-scheduling): deep while much is left, so that a worker does not
/// run dry while the lead is busy; two near the end, so that the chunk ends at about the same
/// time on every rank; one when fewer slices are left than ranks (each worker gets one).
fn depth(unsent: usize, ranks: usize) -> usize {
    if unsent < ranks {
        1
    } else {
        (unsent / (2 * ranks)).clamp(2, IN_FLIGHT)
    }
}

/// Boxes per slice unless `GOUGH_MPI_SLICE` says otherwise. Small: a slice of 16 boxes is a
/// message under 4 KB (Open MPI's eager limit over shared memory, so it goes out without a
/// handshake), and on a 2-core machine 16 measured 2.4x faster than 64.
const DEFAULT_SLICE: usize = 16;

/// The MPI environment of this process, when it was started by an MPI launcher.
pub struct MpiEnv {
    /// Finalises MPI when dropped (at the end of `main`).
    _universe: mpi::environment::Universe,
    rank: Rank,
    size: Rank,
}

static ENV: OnceLock<(Rank, Rank)> = OnceLock::new();
/// Set on the lead once it has a runner, on a worker once it serves: from then on the other
/// ranks may wait for this one, so a failure here must end the whole job.
static ARMED: AtomicBool = AtomicBool::new(false);

/// Whether an MPI launcher (mpirun / mpiexec of Open MPI or MPICH, srun with PMI or PMIx)
/// started this process. A plain `gough ...` does not initialise MPI at all.
fn launched() -> bool {
    ["OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"]
        .iter()
        .any(|v| std::env::var_os(v).is_some())
}

impl MpiEnv {
    /// Initialises MPI when launched by an MPI launcher (once, in `main`).
    pub fn start() -> Option<MpiEnv> {
        if !launched() {
            return None;
        }
        // MPI is called by one thread at a time, not always the main thread (the paver's
        // chunk step runs inside its thread pool).
        let (mut universe, _) = mpi::initialize_with_threading(Threading::Serialized)?;
        let world = universe.world();
        let (rank, size) = (world.rank(), world.size());
        if size > 1 && rank != 0 {
            // A worker sends its results buffered (it goes on with its next slice at once).
            universe.set_buffer_size(BSEND_SLOTS * result_bound(slice_size()));
        }
        let _ = ENV.set((rank, size));
        Some(MpiEnv {
            _universe: universe,
            rank,
            size,
        })
    }

    /// Whether this is a rank other than 0 (no output).
    pub fn quiet(&self) -> bool {
        self.rank != 0
    }

    /// More than one rank.
    pub fn parallel(&self) -> bool {
        self.size > 1
    }

    /// Ends the whole job with `code` when this rank failed while the others may be waiting
    /// for it (`MPI_Abort`); otherwise returns.
    pub fn abort_if_armed(&self, code: u8) {
        if self.parallel() && ARMED.load(Ordering::SeqCst) {
            let _ = std::io::stderr().flush();
            SimpleCommunicator::world().abort(i32::from(code));
        }
    }
}

/// Whether a paving across ranks has started on this rank (see [`MpiEnv::abort_if_armed`]).
pub fn armed() -> bool {
    ARMED.load(Ordering::SeqCst)
}

/// Boxes per slice: `GOUGH_MPI_SLICE` or [`DEFAULT_SLICE`].
fn slice_size() -> usize {
    std::env::var("GOUGH_MPI_SLICE")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .filter(|&n| n > 0)
        .unwrap_or(DEFAULT_SLICE)
}

/// Results a worker may have in its send buffer at once: it holds at most [`IN_FLIGHT`]
/// slices, and gets a new one only for a result the lead has received.
const BSEND_SLOTS: usize = IN_FLIGHT + 1;

/// Words of a result part, unless one outcome alone is longer: 3.5 KB, under the 4 KB up to
/// which Open MPI sends over shared memory without a handshake. (A longer message would wait,
/// on the lead, until the worker next calls MPI, i.e. until it has separated its next slice.)
const PART_WORDS: usize = 448;

/// Bytes a buffered send may take beyond its message (MPI's bookkeeping; generous).
const PART_OVERHEAD: usize = 1024;

/// Bytes of the largest result of a slice of `slice` boxes in the send buffer: per box its
/// count and known constraints, at most `4 · MAX_DIM + 1` pieces (the two differences and the
/// rest), the pieces of the bisected rest (their count, then each with its bisections) and the
/// volumes; per part (at most one per box) its three header words and [`PART_OVERHEAD`].
fn result_bound(slice: usize) -> usize {
    let boxw = 1 + 2 * gough_core::MAX_DIM;
    let children = 1 + (1 << gough_core::MAX_SPLIT_LEVELS) * (1 + boxw);
    let per_box = 2 + (4 * gough_core::MAX_DIM + 1) * (1 + boxw) + children + 4;
    slice * (per_box * 8 + 3 * 8 + PART_OVERHEAD)
}

/// The result of slice `index` as messages of about [`PART_WORDS`] words, each
/// `[index, separation seconds, outcomes…]` with its outcomes as [`gough_core::encode_outcomes`] writes
/// them (at least one per part; the lead joins the parts in order).
fn result_parts(index: u64, seconds: f64, outs: &[Outcome]) -> Vec<Vec<u64>> {
    let mut parts = Vec::new();
    let mut start = 0;
    while start < outs.len() {
        let mut end = start + 1;
        let mut part = vec![index, seconds.to_bits()];
        let mut body = Vec::new();
        outs[start].encode(&mut body);
        let mut one = Vec::new();
        while end < outs.len() {
            one.clear();
            outs[end].encode(&mut one);
            if part.len() + 1 + body.len() + one.len() > PART_WORDS {
                break;
            }
            body.extend_from_slice(&one);
            end += 1;
        }
        part.push((end - start) as u64);
        part.extend(body);
        parts.push(part);
        start = end;
    }
    parts
}

/// `m` locked, also after a panic elsewhere (the data are trace lines).
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// This rank and the number of ranks (`(0, 1)` without MPI).
pub fn rank_size() -> (Rank, Rank) {
    ENV.get().copied().unwrap_or((0, 1))
}

/// The chunk runner of a paving on more than one rank (`None` on one rank or without MPI).
pub fn runner() -> Option<Arc<dyn ChunkRunner>> {
    let (rank, size) = rank_size();
    if size <= 1 {
        return None;
    }
    // The lead's failures from here on end the job (the workers may be serving already); a
    // worker's only once it serves (the checks before are the lead's too, so all ranks fail).
    if rank == 0 {
        ARMED.store(true, Ordering::SeqCst);
    }
    let slice = slice_size();
    let die_after = std::env::var("GOUGH_MPI_TEST_DIE_AFTER")
        .ok()
        .and_then(|v| v.parse::<usize>().ok());
    let trace = match std::env::var_os("GOUGH_MPI_TRACE") {
        Some(p) if rank == 0 => match std::fs::File::create(&p) {
            Ok(f) => {
                let mut w = std::io::BufWriter::new(f);
                let _ = writeln!(
                    w,
                    "chunk,slice,rank,boxes,seconds,bytes_sent,bytes_received,compute_seconds,t_sent,encode_seconds,decode_seconds,merge_seconds"
                );
                Some(w)
            }
            Err(e) => {
                eprintln!(
                    "warning: cannot write the trace {}: {e}",
                    std::path::Path::new(&p).display()
                );
                None
            }
        },
        _ => None,
    };
    Some(Arc::new(MpiRunner {
        rank,
        size,
        slice,
        die_after,
        served: AtomicUsize::new(0),
        chunks: AtomicUsize::new(0),
        trace: trace.map(Mutex::new),
        unmerged: Mutex::new(VecDeque::new()),
        merged: Mutex::new(Vec::new()),
        start: Instant::now(),
    }))
}

/// [`ChunkRunner`] over `MPI_COMM_WORLD`: master/worker with self-scheduled slices.
struct MpiRunner {
    rank: Rank,
    size: Rank,
    /// Boxes per slice.
    slice: usize,
    /// Test hook (`GOUGH_MPI_TEST_DIE_AFTER`): a worker aborts after this many slices.
    die_after: Option<usize>,
    /// Slices this worker has served.
    served: AtomicUsize,
    /// Chunks the lead has run.
    chunks: AtomicUsize,
    /// `GOUGH_MPI_TRACE`: one line per slice on the lead.
    trace: Option<Mutex<std::io::BufWriter<std::fs::File>>>,
    /// Trace lines of the chunks separated but not merged yet, and of those merged (with
    /// their merge time) but not written yet: the runner's thread writes them, not the merge.
    unmerged: Mutex<VecDeque<(usize, Vec<SliceTrace>)>>,
    merged: Mutex<Vec<(usize, Vec<SliceTrace>, f64)>>,
    /// Origin of the trace's times.
    start: Instant,
}

impl std::fmt::Debug for MpiRunner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MpiRunner")
            .field("rank", &self.rank)
            .field("size", &self.size)
            .field("slice", &self.slice)
            .finish_non_exhaustive()
    }
}

/// How long a rank waiting for a message polls before it starts to sleep between polls, unless
/// `GOUGH_MPI_SPIN_MS` says otherwise.
const SPIN_MS: u64 = 2;

fn spin() -> Duration {
    static SPIN: OnceLock<Duration> = OnceLock::new();
    *SPIN.get_or_init(|| {
        Duration::from_millis(
            std::env::var("GOUGH_MPI_SPIN_MS")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(SPIN_MS),
        )
    })
}

/// Polls `probe` until it gives a value: busy for [`spin`] (a reply usually comes sooner, and a
/// sleeping process wakes late on a loaded machine), yielding the core to this process's other
/// threads between polls (on the lead, its merge), then with sleeps up to 1 ms (a blocking
/// receive would spin a core for as long as the lead merges and writes, in most MPI
/// libraries).
fn poll<T>(mut probe: impl FnMut() -> Option<T>) -> T {
    let start = Instant::now();
    let mut pause = Duration::from_micros(50);
    loop {
        if let Some(v) = probe() {
            return v;
        }
        if start.elapsed() < spin() {
            std::thread::yield_now();
        } else {
            std::thread::sleep(pause);
            pause = (pause * 2).min(Duration::from_millis(1));
        }
    }
}

/// Waits for a result from any worker; returns its rank.
fn wait_result(world: &SimpleCommunicator) -> Rank {
    poll(|| {
        world
            .any_process()
            .immediate_probe_with_tag(TAG_RESULT)
            .map(|st| st.source_rank())
    })
}

/// Waits for any message from rank 0; returns its tag.
fn wait_lead(world: &SimpleCommunicator) -> i32 {
    poll(|| {
        world
            .process_at_rank(0)
            .immediate_probe()
            .map(|st| st.tag())
    })
}

/// A message that breaks the protocol: this rank ends the job (the run cannot go on, and the
/// other ranks would wait for it).
fn fatal(msg: &str) -> ! {
    eprintln!("error: distributed run: {msg}");
    let _ = std::io::stderr().flush();
    SimpleCommunicator::world().abort(i32::from(crate::exit::FAILURE))
}

/// One trace line of the lead.
struct SliceTrace {
    slice: usize,
    rank: Rank,
    boxes: usize,
    /// From the send to the result's arrival (the lead's own slices: their separation).
    seconds: f64,
    bytes_sent: usize,
    bytes_received: usize,
    /// The separation itself, on the rank that ran it.
    compute_seconds: f64,
    /// When the slice was sent (or started on the lead), since the runner started.
    t_sent: f64,
    /// The lead's time to encode the slice and to post its send (0 for its own slices).
    encode_seconds: f64,
    /// The lead's time to receive and decode the result.
    decode_seconds: f64,
}

impl MpiRunner {
    /// Writes the lines of the chunks merged so far.
    fn write_merged(&self) {
        let done = std::mem::take(&mut *lock(&self.merged));
        for (chunk, lines, seconds) in done {
            self.write_trace(chunk, &lines, Some(seconds));
        }
    }

    /// The lines of `chunk`, with the lead's time to merge it (empty if it was not merged:
    /// the run stopped first).
    fn write_trace(&self, chunk: usize, lines: &[SliceTrace], merge: Option<f64>) {
        let Some(t) = &self.trace else { return };
        let Ok(mut w) = t.lock() else { return };
        let merge = merge.map_or(String::new(), |m| format!("{m:.9}"));
        for l in lines {
            let _ = writeln!(
                w,
                "{chunk},{},{},{},{:.9},{},{},{:.9},{:.9},{:.9},{:.9},{merge}",
                l.slice,
                l.rank,
                l.boxes,
                l.seconds,
                l.bytes_sent,
                l.bytes_received,
                l.compute_seconds,
                l.t_sent,
                l.encode_seconds,
                l.decode_seconds
            );
        }
        let _ = w.flush();
    }
}

impl ChunkRunner for MpiRunner {
    fn separate(
        &self,
        boxes: &[ChunkItem],
        f: &SepFn<'_>,
        out: &mut [Outcome],
    ) -> Result<(), PaveError> {
        self.separate_while(boxes, f, out, &mut || false)
    }

    fn separate_while(
        &self,
        boxes: &[ChunkItem],
        f: &SepFn<'_>,
        out: &mut [Outcome],
        idle: &mut dyn FnMut() -> bool,
    ) -> Result<(), PaveError> {
        // Whether `idle` may still have work.
        let mut idling = true;
        if self.trace.is_some() {
            self.write_merged();
        }
        let world = SimpleCommunicator::world();
        let slices: Vec<&[ChunkItem]> = boxes.chunks(self.slice).collect();
        // Each slice's outcomes, and how many of them have come back.
        let mut results: Vec<&mut [Outcome]> = out.chunks_mut(self.slice).collect();
        let mut filled = vec![0usize; slices.len()];
        // Each slice's message, encoded when it is first sent (the lead's own slices are not),
        // and the lead's time to encode it and to post its send (for the trace).
        let msgs: Vec<std::cell::OnceCell<Vec<u64>>> =
            vec![std::cell::OnceCell::new(); slices.len()];
        let encode_s: Vec<std::cell::Cell<f64>> = vec![std::cell::Cell::new(0.0); slices.len()];
        // Per slice, the bytes of its result's parts and the lead's time to receive them.
        let mut received = vec![0usize; slices.len()];
        let mut decoded = vec![0.0f64; slices.len()];
        let mut trace: Vec<SliceTrace> = Vec::new();
        // Per worker, the slices it holds in the order sent (a worker answers in that order):
        // index and when sent.
        let mut held: Vec<VecDeque<(usize, Instant)>> = vec![VecDeque::new(); self.size as usize];
        mpi::request::scope(|scope| {
            // Sends do not wait for the worker (it may be sending a result at the same time);
            // each completes once the worker has the slice, at the latest when it answers.
            let mut sends = Vec::new();
            let mut send = |w: Rank, i: usize, held: &mut Vec<VecDeque<(usize, Instant)>>| {
                let t = Instant::now();
                let msg = msgs[i].get_or_init(|| {
                    let mut m = vec![i as u64];
                    encode_items_into(slices[i], &mut m);
                    m
                });
                sends.push(WaitGuard::from(
                    world
                        .process_at_rank(w)
                        .immediate_send_with_tag(scope, &msg[..], TAG_SLICE),
                ));
                held[w as usize].push_back((i, Instant::now()));
                encode_s[i].set(t.elapsed().as_secs_f64());
            };
            let mut next = 0;
            let mut outstanding = 0;
            let ranks = self.size as usize;
            // A worker is given slices up to `cap` (at most its `depth`), so that it finds the
            // next one waiting when it sends a result.
            let mut fill = |w: Rank,
                            cap: usize,
                            next: &mut usize,
                            outstanding: &mut usize,
                            held: &mut Vec<VecDeque<(usize, Instant)>>| {
                while *next < slices.len()
                    && held[w as usize].len() < cap.min(depth(slices.len() - *next, ranks))
                {
                    send(w, *next, held);
                    *next += 1;
                    *outstanding += 1;
                }
            };
            // At the start, in rounds of one slice per worker (with few slices for many
            // workers, each gets one); then up to its depth after each of its results.
            for cap in 1..=IN_FLIGHT {
                for w in 1..self.size {
                    fill(w, cap, &mut next, &mut outstanding, &mut held);
                }
            }
            while outstanding > 0 || next < slices.len() {
                // A result that has come back, without waiting while there is work here: the
                // caller's (a step of its merge), else slices left.
                let from = if outstanding == 0 {
                    None
                } else if idling || next < slices.len() {
                    world
                        .any_process()
                        .immediate_probe_with_tag(TAG_RESULT)
                        .map(|st| st.source_rank())
                } else {
                    Some(wait_result(&world))
                };
                let Some(w) = from else {
                    if idling {
                        idling = idle();
                        continue;
                    }
                    // Nothing back yet: the lead separates a slice itself.
                    let t = Instant::now();
                    for (b, o) in slices[next].iter().zip(results[next].iter_mut()) {
                        f(b, o);
                    }
                    if self.trace.is_some() {
                        let seconds = t.elapsed().as_secs_f64();
                        trace.push(SliceTrace {
                            slice: next,
                            rank: 0,
                            boxes: slices[next].len(),
                            seconds,
                            bytes_sent: 0,
                            bytes_received: 0,
                            compute_seconds: seconds,
                            t_sent: t.duration_since(self.start).as_secs_f64(),
                            encode_seconds: 0.0,
                            decode_seconds: 0.0,
                        });
                    }
                    next += 1;
                    continue;
                };
                let t_receive = Instant::now();
                let (msg, _) = world
                    .process_at_rank(w)
                    .receive_vec_with_tag::<u64>(TAG_RESULT);
                // A part of the result of the oldest slice this worker holds.
                let Some(&(index, sent)) = held.get(w as usize).and_then(VecDeque::front) else {
                    fatal(&format!("unexpected result from rank {w}"));
                };
                let rest = &mut results[index][filled[index]..];
                match (msg.len() >= 2 && msg[0] == index as u64)
                    .then(|| decode_outcomes_into(&msg[2..], rest))
                {
                    Some(Ok(n)) if n > 0 => filled[index] += n,
                    _ => fatal(&format!("rank {w} did not return slice {index}")),
                }
                received[index] += msg.len() * 8;
                decoded[index] += t_receive.elapsed().as_secs_f64();
                if filled[index] < slices[index].len() {
                    continue;
                }
                held[w as usize].pop_front();
                outstanding -= 1;
                if self.trace.is_some() {
                    trace.push(SliceTrace {
                        slice: index,
                        rank: w,
                        boxes: slices[index].len(),
                        seconds: sent.elapsed().as_secs_f64(),
                        bytes_sent: msgs[index].get().map_or(0, Vec::len) * 8,
                        bytes_received: received[index],
                        compute_seconds: f64::from_bits(msg[1]),
                        t_sent: sent.duration_since(self.start).as_secs_f64(),
                        encode_seconds: encode_s[index].get(),
                        decode_seconds: decoded[index],
                    });
                }
                fill(w, IN_FLIGHT, &mut next, &mut outstanding, &mut held);
            }
            // Every send has completed (each slice came back); the guards only check.
            drop(sends);
        });
        if self.trace.is_some() {
            let chunk = self.chunks.fetch_add(1, Ordering::Relaxed);
            lock(&self.unmerged).push_back((chunk, trace));
        }
        Ok(())
    }

    fn merged(&self, seconds: f64) {
        if self.trace.is_some() {
            if let Some((chunk, lines)) = lock(&self.unmerged).pop_front() {
                lock(&self.merged).push((chunk, lines, seconds));
            }
        }
    }

    fn serves(&self) -> bool {
        self.rank != 0
    }

    fn serve(&self, f: &SepFn<'_>) -> Result<PaveRun, PaveError> {
        ARMED.store(true, Ordering::SeqCst);
        let world = SimpleCommunicator::world();
        let lead = world.process_at_rank(0);
        // Outcome buffers, reused slice after slice.
        let mut outs: Vec<Outcome> = Vec::new();
        loop {
            let tag = wait_lead(&world);
            let (msg, _) = lead.receive_vec_with_tag::<u64>(tag);
            match tag {
                TAG_SLICE => {
                    let (&index, rest) = msg
                        .split_first()
                        .ok_or_else(|| PaveError::Runner("empty slice message".into()))?;
                    let boxes = decode_items(rest)?;
                    let t = Instant::now();
                    outs.resize_with(boxes.len(), Outcome::default);
                    PoolRunner.separate(&boxes, f, &mut outs)?;
                    let compute = t.elapsed().as_secs_f64();
                    let served = self.served.fetch_add(1, Ordering::Relaxed) + 1;
                    if self.die_after.is_some_and(|k| served > k) {
                        // Test hook: this rank dies in the middle of a run.
                        std::process::abort();
                    }
                    let parts = result_parts(index, compute, &outs);
                    let bytes: usize = parts.iter().map(|p| p.len() * 8 + PART_OVERHEAD).sum();
                    let buffered = bytes <= result_bound(self.slice);
                    for p in &parts {
                        if buffered {
                            lead.buffered_send_with_tag(&p[..], TAG_RESULT);
                        } else {
                            lead.send_with_tag(&p[..], TAG_RESULT);
                        }
                    }
                }
                TAG_END => return Ok(PaveRun::decode(&msg)?),
                t => return Err(PaveError::Runner(format!("unexpected message tag {t}"))),
            }
        }
    }

    fn finish(&self, result: &PaveRun) -> Result<(), PaveError> {
        self.write_merged();
        // Chunks separated ahead but never merged (a budget or a stop ended the run).
        let unmerged: Vec<_> = lock(&self.unmerged).drain(..).collect();
        for (chunk, lines) in unmerged {
            self.write_trace(chunk, &lines, None);
        }
        let world = SimpleCommunicator::world();
        let msg = result.encode();
        for w in 1..self.size {
            world.process_at_rank(w).send_with_tag(&msg[..], TAG_END);
        }
        Ok(())
    }
}

/// The ranks of a distributed MSFS search: every rank runs the same search, and these are
/// collective calls on the world communicator, made by all ranks at the same points (see
/// [`gough_core::ball::Exchange`]).
#[derive(Debug)]
pub struct WorldExchange {
    /// Test hook (`GOUGH_MPI_TEST_DIE_AFTER`): rank 1 aborts after this many exchanges.
    die_after: Option<usize>,
    /// Exchanges so far.
    done: AtomicUsize,
    /// `GOUGH_MPI_TRACE`: on rank 0, one line per exchange.
    trace: Option<Mutex<std::io::BufWriter<std::fs::File>>>,
    /// When the last exchange ended (the time since is the rank's own work).
    last: Mutex<Instant>,
}

impl gough_core::ball::Exchange for WorldExchange {
    fn rank(&self) -> usize {
        usize::try_from(rank_size().0).unwrap_or(0)
    }

    fn size(&self) -> usize {
        usize::try_from(rank_size().1).unwrap_or(1)
    }

    fn all_gather(&self, mine: Vec<u8>) -> Vec<Vec<u8>> {
        use mpi::datatype::PartitionMut;
        use mpi::traits::CommunicatorCollectives;
        let world = SimpleCommunicator::world();
        let done = self.done.fetch_add(1, Ordering::SeqCst) + 1;
        if world.rank() == 1 && self.die_after.is_some_and(|k| done > k) {
            // Test hook: this rank dies in the middle of a search.
            std::process::abort();
        }
        let n = usize::try_from(world.size()).unwrap_or(1);
        let entered = Instant::now();
        let Ok(len) = mpi::Count::try_from(mine.len()) else {
            fatal("an MSFS message is larger than MPI can send at once");
        };
        let mut lens: Vec<mpi::Count> = vec![0; n];
        world.all_gather_into(&len, &mut lens[..]);
        let mut displs: Vec<mpi::Count> = Vec::with_capacity(n);
        let mut total: mpi::Count = 0;
        for &l in &lens {
            displs.push(total);
            total = total
                .checked_add(l)
                .unwrap_or_else(|| fatal("the MSFS messages of all ranks are too large"));
        }
        let mut buf = vec![0u8; usize::try_from(total).unwrap_or(0)];
        {
            let mut part = PartitionMut::new(&mut buf[..], &lens[..], &displs[..]);
            world.all_gather_varcount_into(&mine[..], &mut part);
        }
        if let Some(t) = &self.trace {
            let mut last = self
                .last
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            let work = entered.duration_since(*last).as_secs_f64();
            let wait = entered.elapsed().as_secs_f64();
            *last = Instant::now();
            let sizes: Vec<String> = lens.iter().map(ToString::to_string).collect();
            let mut w = t.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            let _ = writeln!(w, "{done},{work},{wait},{}", sizes.join(" "));
        }
        lens.iter()
            .zip(&displs)
            .map(|(&l, &d)| {
                let (d, l) = (
                    usize::try_from(d).unwrap_or(0),
                    usize::try_from(l).unwrap_or(0),
                );
                buf[d..d + l].to_vec()
            })
            .collect()
    }

    fn any(&self, flag: bool) -> bool {
        use mpi::collective::SystemOperation;
        use mpi::traits::CommunicatorCollectives;
        let world = SimpleCommunicator::world();
        let mine = u8::from(flag);
        let mut out = 0u8;
        world.all_reduce_into(&mine, &mut out, SystemOperation::max());
        out != 0
    }
}

/// The exchange of an MSFS search on more than one rank (`None` on one rank).
pub fn exchange() -> Option<Arc<dyn gough_core::ball::Exchange>> {
    if rank_size().1 <= 1 {
        return None;
    }
    // From here a failing rank must end the whole job (the others wait in collectives).
    ARMED.store(true, Ordering::SeqCst);
    let trace = match std::env::var_os("GOUGH_MPI_TRACE") {
        Some(p) if rank_size().0 == 0 => match std::fs::File::create(&p) {
            Ok(f) => {
                let mut w = std::io::BufWriter::new(f);
                let _ = writeln!(w, "exchange,work_seconds,wait_seconds,bytes_per_rank");
                Some(Mutex::new(w))
            }
            Err(e) => fatal(&format!(
                "cannot create the trace file {}: {e}",
                std::path::Path::new(&p).display()
            )),
        },
        _ => None,
    };
    Some(Arc::new(WorldExchange {
        die_after: std::env::var("GOUGH_MPI_TEST_DIE_AFTER")
            .ok()
            .and_then(|v| v.parse::<usize>().ok()),
        done: AtomicUsize::new(0),
        trace,
        last: Mutex::new(Instant::now()),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An outcome with `pieces` Inner pieces and two children of a 3-D box, as words.
    fn outcome(pieces: usize, seed: f64) -> Outcome {
        let mut w = vec![pieces as u64];
        let put = |w: &mut Vec<u64>, k: f64| {
            w.push(3);
            for i in 0..3 {
                let lo = seed + k + i as f64;
                w.extend([lo.to_bits(), (lo + 0.5).to_bits()]);
            }
        };
        for k in 0..pieces {
            w.push(0);
            put(&mut w, k as f64);
        }
        w.extend([5, 2, 1]);
        put(&mut w, 10.0);
        w.push(1);
        put(&mut w, 11.0);
        w.extend([
            0.0f64.to_bits(),
            1.0f64.to_bits(),
            0.0f64.to_bits(),
            2.0f64.to_bits(),
        ]);
        let (o, used) = Outcome::decode(&w).expect("outcome");
        assert_eq!(used, w.len());
        o
    }

    /// A slice's result cut into parts: each part stays under the eager size unless one
    /// outcome alone is longer, and the parts, decoded one after the other into buffers that
    /// held other outcomes, give the slice's outcomes.
    #[test]
    fn result_parts_join_to_the_slice() {
        let outs: Vec<Outcome> = (0..40)
            .map(|i: u32| outcome(if i == 17 { 25 } else { i as usize % 6 }, f64::from(i)))
            .collect();
        let parts = result_parts(9, 0.25, &outs);
        assert!(parts.len() > 3, "{} parts", parts.len());
        let mut back = vec![outcome(2, -1.0); outs.len()];
        let mut filled = 0;
        for p in &parts {
            assert_eq!((p[0], p[1]), (9, 0.25f64.to_bits()));
            let n = decode_outcomes_into(&p[2..], &mut back[filled..]).expect("part");
            assert!(n >= 1);
            assert!(
                p.len() <= PART_WORDS || n == 1,
                "{} words, {n} outcomes",
                p.len()
            );
            filled += n;
        }
        assert_eq!(filled, outs.len());
        assert_eq!(back, outs);
        assert!(result_parts(1, 0.0, &[]).is_empty());
        let words: usize = parts.iter().map(Vec::len).sum();
        assert!(words * 8 + parts.len() * PART_OVERHEAD <= result_bound(outs.len()));
    }
}
