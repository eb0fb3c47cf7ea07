//! Scheduling a campaign's runs over the worker threads, in SIMD lanes.
//!
//! Every worker integrates a batch of runs side by side
//! ([`engine::run_batch_parking`]), taking the next run of the campaign as
//! soon as one of its lanes frees up. When the campaign has no run left to
//! start, two things would waste the machine: a thread whose batch has
//! emptied idles while another still has several runs in flight, and a
//! batch with few live runs pays for all its lanes. So, once the queue is
//! empty, a batch parks its runs mid-way (every bit of their state) into a
//! shared pool when another thread is idle and it holds two runs or more,
//! or when a narrower batch would hold them; the threads then share the
//! pool out in batches no wider than their share. A parked run goes on
//! exactly as if it had stayed, so none of this changes a single bit of
//! any result: it only keeps both cores busy to the campaign's last run.
//!
//! Runs share lanes only when they share a model kind ([`BatchKind`]: the
//! switches and the field's model), so the runs are queued by kind and a
//! batch draws from one kind's queue and pool. When its kind has nothing
//! left to start while another kind has, a batch parks its runs and the
//! worker goes on to that kind; the parked runs are finished later by a
//! batch of their own kind.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use analysis::io::Provenance;
use analysis::regimes::Settings;
use analysis::runs::RunRow;
use engine::{BatchKind, LaneWidth, ParkedRun, RunInput, Work};
use sampling::{Plan, RunSpec};

use super::pipeline::{compute_row, finish_row};

/// The runs of one model kind still to start.
struct KindQueue {
    ids: Vec<u64>,
    /// The index in `ids` of the next run to start.
    next: AtomicUsize,
}

impl KindQueue {
    fn queued(&self) -> usize {
        self.ids.len().saturating_sub(self.next.load(Ordering::SeqCst))
    }
}

/// The runs of a campaign still to integrate, shared by its workers.
pub struct Schedule {
    scenario: Arc<Plan>,
    /// The runs by model kind, each kind's in campaign order.
    kinds: Vec<KindQueue>,
    widest: LaneWidth,
    threads: usize,
    /// Runs parked mid-way, waiting for a batch of their kind.
    #[allow(clippy::vec_box)] // they come and go as boxes
    pool: Mutex<Vec<(usize, Box<ParkedRun>)>>,
    /// `pool.len()`, kept beside it so that the question every batch asks
    /// after every step (is anything parked?) takes no lock.
    pool_len: AtomicUsize,
    /// Runs in some batch (started or resumed, not yet done or parked).
    live: AtomicUsize,
    /// Workers with nothing to do.
    waiting: AtomicUsize,
    /// The spec and start time of every run started and not yet done.
    specs: Mutex<BTreeMap<u64, (RunSpec, Instant)>>,
    /// Set to stop: no run starts, and the batches drop theirs.
    cancel: Arc<AtomicBool>,
}

impl Schedule {
    /// The runs `ids` of `scenario`, for `threads` workers using at most
    /// `widest` lanes; `cancel` stops them (see [`super::RunArgs::cancel`]).
    pub fn new(
        scenario: Arc<Plan>,
        ids: &[u64],
        widest: LaneWidth,
        threads: usize,
        cancel: Arc<AtomicBool>,
    ) -> Self {
        let mut index: HashMap<BatchKind, usize> = HashMap::new();
        let mut kinds: Vec<KindQueue> = Vec::new();
        for &id in ids {
            let kind = scenario.batch_kind(id).expect("in range");
            let k = *index.entry(kind).or_insert_with(|| {
                kinds.push(KindQueue { ids: Vec::new(), next: AtomicUsize::new(0) });
                kinds.len() - 1
            });
            kinds[k].ids.push(id);
        }
        Self {
            scenario,
            kinds,
            widest,
            threads: threads.max(1),
            pool: Mutex::new(Vec::new()),
            pool_len: AtomicUsize::new(0),
            live: AtomicUsize::new(0),
            waiting: AtomicUsize::new(0),
            specs: Mutex::new(BTreeMap::new()),
            cancel,
        }
    }

    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::SeqCst)
    }

    /// Runs still to start, of every kind.
    fn queued(&self) -> usize {
        self.kinds.iter().map(KindQueue::queued).sum()
    }

    /// The kind a new batch takes: the first with runs still to start, else
    /// the one with most runs parked; with the runs of that kind parked.
    fn next_kind(&self) -> Option<(usize, usize)> {
        if let Some(k) = self.kinds.iter().position(|q| q.queued() > 0) {
            return Some((k, 0));
        }
        let pool = self.pool.lock().expect("pool");
        let mut parked = vec![0usize; self.kinds.len()];
        for (k, _) in pool.iter() {
            parked[*k] += 1;
        }
        parked
            .iter()
            .enumerate()
            .filter(|(_, n)| **n > 0)
            .max_by_key(|(k, n)| (**n, usize::MAX - k))
            .map(|(k, n)| (k, *n))
    }

    /// The supported widths up to the widest allowed, narrowest first.
    fn widths(&self) -> Vec<LaneWidth> {
        LaneWidth::supported().into_iter().filter(|w| w.lanes() <= self.widest.lanes()).collect()
    }

    /// One worker: integrates runs until none is left anywhere, sending each
    /// run's row to `tx` as soon as it ends. A panic inside a batch (a
    /// defect: none is known) loses no run: the runs then in it are redone
    /// one by one on the scalar path, which gives the same rows.
    pub fn work(
        &self,
        settings: &Settings,
        dir: Option<(&Path, &Provenance)>,
        tx: &std::sync::mpsc::Sender<(RunRow, f64)>,
    ) {
        let widths = self.widths();
        let stopped = std::sync::atomic::AtomicBool::new(false);
        loop {
            if stopped.load(Ordering::SeqCst) || self.cancelled() {
                return;
            }
            let Some((kind, pooled)) = self.next_kind() else {
                if self.live.load(Ordering::SeqCst) == 0 {
                    return;
                }
                self.waiting.fetch_add(1, Ordering::SeqCst);
                std::thread::sleep(Duration::from_micros(500));
                self.waiting.fetch_sub(1, Ordering::SeqCst);
                continue;
            };
            let queue = &self.kinds[kind];
            // With runs still to start, the widest lanes; with only parked
            // runs, this worker's share of them in the narrowest lanes that
            // hold it.
            let (width, quota) = if queue.queued() > 0 {
                (self.widest, usize::MAX)
            } else {
                let share = pooled.div_ceil(self.threads);
                (*widths.iter().find(|w| w.lanes() >= share).unwrap_or(&self.widest), share)
            };
            let narrower = widths.iter().rev().find(|w| w.lanes() < width.lanes()).map_or(0, |w| w.lanes());
            let mut in_batch: BTreeSet<u64> = BTreeSet::new();
            let batch = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                let in_batch = std::cell::RefCell::new(&mut in_batch);
                let mut resumed = 0usize;
                engine::run_batch_parking(
                    width,
                    &mut || {
                        if stopped.load(Ordering::SeqCst) || self.cancelled() {
                            return None;
                        }
                        if resumed < quota {
                            let mut pool = self.pool.lock().expect("pool");
                            if let Some(at) = pool.iter().rposition(|(k, _)| *k == kind) {
                                let (_, p) = pool.swap_remove(at);
                                // Counted live before it leaves the pool: no
                                // moment where a run is in neither.
                                self.live.fetch_add(1, Ordering::SeqCst);
                                self.pool_len.fetch_sub(1, Ordering::SeqCst);
                                resumed += 1;
                                in_batch.borrow_mut().insert(p.token());
                                return Some(Work::Resume(p));
                            }
                        }
                        loop {
                            self.live.fetch_add(1, Ordering::SeqCst);
                            let Some(&id) = queue.ids.get(queue.next.fetch_add(1, Ordering::SeqCst)) else {
                                self.live.fetch_sub(1, Ordering::SeqCst);
                                return None;
                            };
                            let spec = self.scenario.run(id).expect("in range");
                            match spec.params() {
                                Ok(params) if spec.refused.is_none() => {
                                    let input = RunInput {
                                        params,
                                        initial_state: spec.initial_state,
                                        config: spec.campaign_config(),
                                    };
                                    self.specs.lock().expect("specs").insert(id, (spec, Instant::now()));
                                    in_batch.borrow_mut().insert(id);
                                    return Some(Work::Start(id, input));
                                }
                                _ => {
                                    // Impossible values (every draw re-drawn
                                    // in vain), or refused by the engine's
                                    // constructor: the scalar path makes its
                                    // failed row, and on to the next run.
                                    let row = compute_row(&spec, settings, dir);
                                    self.live.fetch_sub(1, Ordering::SeqCst);
                                    if tx.send(row).is_err() {
                                        stopped.store(true, Ordering::SeqCst);
                                        return None;
                                    }
                                }
                            }
                        }
                    },
                    &mut |id, result| {
                        in_batch.borrow_mut().remove(&id);
                        let (spec, start) = self.specs.lock().expect("specs").remove(&id).expect("started");
                        let row = finish_row(&spec, settings, Ok(result), start, dir);
                        self.live.fetch_sub(1, Ordering::SeqCst);
                        if tx.send(row).is_err() {
                            stopped.store(true, Ordering::SeqCst);
                        }
                    },
                    &mut |live| {
                        // Cancelled: every run leaves its batch at once.
                        if self.cancelled() {
                            return true;
                        }
                        if queue.queued() > 0 {
                            return false;
                        }
                        // This kind has nothing left to start but another
                        // has: free the lanes for it.
                        if self.queued() > 0 {
                            return true;
                        }
                        if self.pool_len.load(Ordering::SeqCst) > 0 {
                            return false;
                        }
                        let idle_thread = self.waiting.load(Ordering::SeqCst) > 0 && live >= 2;
                        idle_thread || live <= narrower
                    },
                    &mut |parked| {
                        in_batch.borrow_mut().remove(&parked.token());
                        if self.cancelled() {
                            // Dropped: a resume computes it again.
                            self.live.fetch_sub(1, Ordering::SeqCst);
                            return;
                        }
                        let mut pool = self.pool.lock().expect("pool");
                        pool.push((kind, parked));
                        self.pool_len.fetch_add(1, Ordering::SeqCst);
                        self.live.fetch_sub(1, Ordering::SeqCst);
                    },
                    // Cancelled: a new run's spin-averaged part stops too.
                    &|| self.cancelled(),
                );
            }));
            if batch.is_err() {
                for id in std::mem::take(&mut in_batch) {
                    let (spec, _) = self.specs.lock().expect("specs").remove(&id).expect("started");
                    let row = compute_row(&spec, settings, dir);
                    self.live.fetch_sub(1, Ordering::SeqCst);
                    if tx.send(row).is_err() {
                        stopped.store(true, Ordering::SeqCst);
                    }
                }
            }
        }
    }
}
