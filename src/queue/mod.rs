//! The workers: jobs are claimed from the store under a lease one at a time per worker and run
//! off the async runtime (a blocking thread, rayon inside), with progress written back and the
//! lease renewed while they run. The same code runs inside `lugdem serve` (its built-in workers)
//! and in `lugdem worker` (a process with no HTTP, on any machine that reaches the database).
//!
//! A worker is a single-step function, [`run_next_job`], with the loop on top ([`worker_loop`]);
//! tests drain the queue by calling the step.
//!
//! A job's life in a worker: claim (attempt n, lease of `lease.duration`) → renew every quarter
//! lease → bed from file, store or settling ([`beds`]) → run → finish with attempt n. If a renewal
//! finds the job no longer this attempt's (cancelled, or the lease ran out and another worker
//! took it) the simulation stops and nothing is written. A worker asked to shut down stops its
//! simulation and hands the job back to the queue at once, instead of leaving it to its lease.

pub mod beds;
pub mod diagnoses;
pub mod wake;

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use tokio::sync::Notify;

use crate::store::jobs::{self, Claim};
use crate::store::lease::LeaseTerms;
use crate::store::{Store, StoreError};
use crate::wheel::spec::Scenario;

/// The lease a worker asks for unless told otherwise (s).
pub const DEFAULT_LEASE_S: f64 = 20.0;

/// What one step of a worker did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// Ran (to done, failed or cancelled) the job of this id, or handed it back.
    Ran(i64),
    /// Ran (to done, failed or cancelled) the diagnosis of this id, or handed it back.
    Diagnosed(i64),
    /// Nothing was queued.
    EmptyQueue,
}

/// Shared by the workers of a process.
#[derive(Clone)]
pub struct Queue {
    /// The store.
    pub store: Store,
    /// Settled-bed cache directory.
    pub cache_dir: PathBuf,
    /// Woken when a job is queued.
    pub wake: Arc<Notify>,
    /// Who this worker is and how long its leases last.
    pub lease: LeaseTerms,
    /// Set to stop: running jobs are handed back, no new job is claimed.
    pub shutdown: Arc<AtomicBool>,
}

impl Queue {
    /// A queue on `store` with the default lease, named after this process.
    pub fn new(store: Store, cache_dir: PathBuf, wake: Arc<Notify>) -> Queue {
        Queue {
            store,
            cache_dir,
            wake,
            lease: LeaseTerms::new(
                crate::store::lease::process_name(),
                Duration::from_secs_f64(DEFAULT_LEASE_S),
            ),
            shutdown: Arc::new(AtomicBool::new(false)),
        }
    }

    /// The same queue for the `n`th worker of this process (its name gets `/n`).
    pub fn worker(&self, n: usize) -> Queue {
        let mut q = self.clone();
        q.lease.holder = format!("{}/{n}", self.lease.holder);
        q
    }
}

/// Retries a store write while the database is unreachable (restarting, say), for up to a minute:
/// a finished simulation's result is worth waiting for.
pub(crate) async fn persist<T, F, Fut>(what: &str, mut write: F) -> Result<T, StoreError>
where
    F: FnMut() -> Fut,
    Fut: std::future::Future<Output = Result<T, StoreError>>,
{
    let mut tries = 0;
    loop {
        match write().await {
            Err(e) if e.is_unavailable() && tries < 30 => {
                tries += 1;
                tracing::warn!("{what}: {e}; retrying");
                tokio::time::sleep(Duration::from_secs(2)).await;
            }
            other => return other,
        }
    }
}

/// Which table a claim is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Work {
    /// A DEM job.
    Job,
    /// A diagnosis.
    Diagnosis,
}

/// Renews the lease of row `id` of `work`'s table until aborted; sets `lost` when the row is no
/// longer this attempt's.
pub(crate) async fn keep_lease(
    store: Store,
    terms: LeaseTerms,
    work: Work,
    id: i64,
    attempt: i64,
    lost: Arc<AtomicBool>,
) {
    loop {
        tokio::time::sleep(terms.renew_every()).await;
        let renewed = match work {
            Work::Job => jobs::renew(&store, id, attempt, &terms).await,
            Work::Diagnosis => crate::store::diagnoses::renew(&store, id, attempt, &terms).await,
        };
        match renewed {
            Ok(true) => {}
            Ok(false) => {
                tracing::warn!(job = id, attempt, "lease lost (cancelled or taken over)");
                lost.store(true, Ordering::Relaxed);
                return;
            }
            Err(e) => tracing::warn!(job = id, "renewing the lease: {e}"),
        }
    }
}

/// Spawns the task writing the progress that the simulation sends on the returned channel into
/// row `id` of `work`'s table, at most once per `min_interval`; it sets `lost` when the row is no
/// longer this attempt's, and ends when the sender is dropped.
pub(crate) fn progress_writer(
    store: &Store,
    work: Work,
    id: i64,
    attempt: i64,
    lost: Arc<AtomicBool>,
    min_interval: Duration,
) -> (tokio::sync::watch::Sender<f64>, tokio::task::JoinHandle<()>) {
    let (tx, mut rx) = tokio::sync::watch::channel(0.0f64);
    let store = store.clone();
    let writer = tokio::spawn(async move {
        while rx.changed().await.is_ok() {
            let f = *rx.borrow_and_update();
            let written = match work {
                Work::Job => jobs::set_progress(&store, id, attempt, f).await,
                Work::Diagnosis => {
                    crate::store::diagnoses::set_progress(&store, id, attempt, f).await
                }
            };
            match written {
                Ok(true) => {}
                Ok(false) => lost.store(true, Ordering::Relaxed),
                Err(e) => tracing::warn!(?work, id, "writing progress: {e}"),
            }
            if !min_interval.is_zero() {
                tokio::time::sleep(min_interval).await;
            }
        }
    });
    (tx, writer)
}

/// Whether `holder` (`host:pid/n`, of this `host`) names a process that no longer exists.
fn holder_is_dead(host: &str, holder: &str) -> bool {
    let pid = holder
        .get(host.len() + 1..)
        .unwrap_or("")
        .split('/')
        .next()
        .unwrap_or("");
    !pid.parse::<u32>().is_ok_and(|p| {
        p == std::process::id() || std::path::Path::new(&format!("/proc/{p}")).exists()
    })
}

/// Claims the oldest claimable job and runs it to its end.
pub async fn run_next_job(q: &Queue) -> Result<Outcome, StoreError> {
    if q.shutdown.load(Ordering::Relaxed) {
        return Ok(Outcome::EmptyQueue);
    }
    let Some(Claim { job, attempt }) = jobs::claim_next(&q.store, &q.lease).await? else {
        return Ok(Outcome::EmptyQueue);
    };
    let id = job.id;
    let lost = Arc::new(AtomicBool::new(false));
    let keeper = tokio::spawn(keep_lease(
        q.store.clone(),
        q.lease.clone(),
        Work::Job,
        id,
        attempt,
        lost.clone(),
    ));
    let result = run_claimed(q, id, attempt, job.scenario, lost).await;
    keeper.abort();
    result.map(|()| Outcome::Ran(id))
}

/// Runs a claimed job and writes its end (fenced by `attempt`).
async fn run_claimed(
    q: &Queue,
    id: i64,
    attempt: i64,
    scenario: serde_json::Value,
    lost: Arc<AtomicBool>,
) -> Result<(), StoreError> {
    let store = &q.store;
    let scenario: Scenario = match serde_json::from_value(scenario) {
        Ok(s) => s,
        Err(e) => {
            jobs::fail(
                store,
                id,
                attempt,
                &format!("stored scenario unreadable: {e}"),
            )
            .await?;
            return Ok(());
        }
    };
    let settled = match beds::obtain(store, &q.cache_dir, &scenario.bed_spec()).await {
        Ok((world, _)) => world,
        Err(e) => {
            let unavailable = e
                .downcast_ref::<StoreError>()
                .is_some_and(StoreError::is_unavailable);
            if unavailable {
                // not the job's fault: leave it to its lease, another attempt will run it
                return Err(e.downcast::<StoreError>().expect("checked above"));
            }
            jobs::fail(store, id, attempt, &format!("preparing the bed: {e:#}")).await?;
            return Ok(());
        }
    };
    // Progress flows from the simulation thread through a watch channel to an async task that
    // writes it; no blocking call into the runtime from the simulation.
    let (progress_tx, writer) =
        progress_writer(store, Work::Job, id, attempt, lost.clone(), Duration::ZERO);
    let (sim_lost, shutdown) = (lost.clone(), q.shutdown.clone());
    // the whole pass on a rayon thread: its steps' parallel loops then start on the pool they run
    // on, instead of waking a pool thread from outside twice a step (which, on an otherwise idle
    // machine, made a one-thread worker 2.7 times slower per job)
    let outcome = tokio::task::spawn_blocking(move || {
        crate::dem::on_pool(|| {
            let mut last = 0.0;
            let out = crate::wheel::run::run(&scenario, &settled, &mut |f| {
                if f - last >= 0.02 || f >= 1.0 {
                    last = f;
                    if progress_tx.send(f).is_err() {
                        return false; // the process is shutting down
                    }
                }
                !sim_lost.load(Ordering::Relaxed) && !shutdown.load(Ordering::Relaxed)
            })?;
            let json = serde_json::to_string(&out.result)?;
            Ok::<_, anyhow::Error>((json, crate::output::csv::lug_forces_csv(&out.result)))
        })
    })
    .await;
    let _ = writer.await;
    match outcome {
        Ok(Ok((json, csv))) => {
            let written = persist("writing the result", || {
                jobs::finish(store, id, attempt, &json, &csv)
            })
            .await?;
            if !written {
                tracing::warn!(
                    job = id,
                    attempt,
                    "result not written: the job is no longer this attempt's"
                );
            }
        }
        Ok(Err(e)) => {
            let stopped = matches!(
                e.downcast_ref::<crate::wheel::run::RunError>(),
                Some(crate::wheel::run::RunError::Cancelled)
            );
            if stopped && !lost.load(Ordering::Relaxed) {
                // stopped by the shutdown: hand the job back for another worker
                jobs::release(store, id, attempt).await?;
            } else if !stopped {
                let message = format!("{e:#}");
                persist("writing the failure", || {
                    jobs::fail(store, id, attempt, &message)
                })
                .await?;
            }
        }
        Err(join) => {
            tracing::error!(job = id, "simulation thread panicked: {join}");
            jobs::fail(store, id, attempt, "internal error while simulating").await?;
        }
    }
    Ok(())
}

/// Hands back the running jobs of dead processes of this machine (a server or worker that
/// crashed and is being started again), so they run now rather than when their leases run out.
/// A holder counts as dead when it names this host and its pid has no `/proc` entry; where there
/// is no `/proc`, nothing is handed back and leases do the work. Returns how many.
pub async fn reclaim_orphans_of_this_host(store: &Store) -> Result<u64, StoreError> {
    if !std::path::Path::new("/proc/self").exists() {
        return Ok(0);
    }
    let me = crate::store::lease::process_name();
    let host = me.rsplit_once(':').map_or(me.as_str(), |(h, _)| h);
    let mut n = 0;
    for (id, attempt, holder) in jobs::running_by(store, &format!("{host}:")).await? {
        if holder_is_dead(host, &holder) && jobs::release(store, id, attempt).await? {
            tracing::warn!(job = id, "{holder} died while running it: queued again");
            n += 1;
        }
    }
    let diagnoses = crate::store::diagnoses::running_by(store, &format!("{host}:")).await?;
    for (id, attempt, holder) in diagnoses {
        if holder_is_dead(host, &holder)
            && crate::store::diagnoses::release(store, id, attempt).await?
        {
            tracing::warn!(
                diagnosis = id,
                "{holder} died while running it: queued again"
            );
            n += 1;
        }
    }
    Ok(n)
}

/// One step of a worker: the oldest claimable job, or else the oldest claimable diagnosis.
pub async fn run_next(q: &Queue) -> Result<Outcome, StoreError> {
    match run_next_job(q).await? {
        Outcome::EmptyQueue => diagnoses::run_next_diagnosis(q).await,
        ran => Ok(ran),
    }
}

/// Runs jobs and diagnoses until shut down, sleeping on `wake` (or [`wake::IDLE_POLL`]) when the queue is empty.
pub async fn worker_loop(q: Queue) {
    while !q.shutdown.load(Ordering::Relaxed) {
        match run_next(&q).await {
            Ok(Outcome::Ran(id)) => tracing::info!(job = id, "job ended"),
            Ok(Outcome::Diagnosed(id)) => tracing::info!(diagnosis = id, "diagnosis ended"),
            Ok(Outcome::EmptyQueue) => {
                let _ = tokio::time::timeout(wake::IDLE_POLL, q.wake.notified()).await;
            }
            Err(e) => {
                tracing::error!("worker {}: {e}", q.lease.holder);
                tokio::time::sleep(Duration::from_secs(1)).await;
            }
        }
    }
}
