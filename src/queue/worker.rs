//! The one worker skeleton every kind of leased work runs in, and the [`Queue`] its workers share.
//!
//! A kind of work (a job, a study, a study's simulation) is a [`Work`]: its table, how to claim a row and turn it
//! into the run's input, the run itself (blocking, with a progress and a stop callback), and how
//! to store the output. [`run_one`] does the rest, the same for every kind: claim (attempt n) →
//! keep the lease → prepare → write progress → run on a blocking thread → finish with attempt n,
//! or fail, or hand the row back when the worker shuts down, or fail it when the run panicked;
//! writes of an ended run are retried while the database is unreachable ([`persist`]).

use std::future::Future;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use tokio::sync::Notify;

use super::lease_keeper::{keep_lease, ProgressWriter};
use crate::store::lease::{self, LeaseTerms, WorkTable};
use crate::store::{Store, StoreError};
use crate::wheel::cost::Ceilings;

/// The lease a worker asks for unless told otherwise (s).
pub const DEFAULT_LEASE_S: f64 = 20.0;

/// What one step of a worker did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// Ran (to done, failed or cancelled) the job of this id, or handed it back.
    Ran(i64),
    /// Ran (to done, failed or cancelled) the diagnosis of this id, or handed it back.
    Diagnosed(i64),
    /// Ran (to done, failed or cancelled) the optimisation study of this id, or handed it back.
    Optimised(i64),
    /// Ran (to done, failed or cancelled) the study of this id of a kind of the list
    /// ([`super::kinds`]) named here, or handed it back: the outcome of every kind without one of
    /// its own (the diagnoses and optimisations keep theirs above).
    Studied(&'static str, i64),
    /// Ran (to done or failed) the simulation of a study (a row of a kind's simulations table,
    /// `diagnosis_sims`, `optimisation_sims`, …) of this id, or handed it back.
    Simulated(i64),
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
    /// Set to stop: running work is handed back, no new work is claimed.
    pub shutdown: Arc<AtomicBool>,
    /// The most a claimed job may cost; one above them is failed before its bed is prepared
    /// (a row queued by an older version, or by a server with higher ceilings).
    pub ceilings: Ceilings,
}

impl Queue {
    /// A queue on `store` with the default lease and ceilings, named after this process.
    pub fn new(store: Store, cache_dir: PathBuf, wake: Arc<Notify>) -> Queue {
        Queue {
            store,
            cache_dir,
            wake,
            lease: LeaseTerms::new(
                lease::process_name(),
                Duration::from_secs_f64(DEFAULT_LEASE_S),
            ),
            shutdown: Arc::new(AtomicBool::new(false)),
            ceilings: Ceilings::default(),
        }
    }

    /// The same queue for the `n`th worker of this process (its name gets `/n`).
    pub fn worker(&self, n: usize) -> Queue {
        let mut q = self.clone();
        q.lease.holder = format!("{}/{n}", self.lease.holder);
        q
    }
}

/// What preparing a claimed row gave.
pub(crate) enum Prepared<T> {
    /// The run's input.
    Ready(T),
    /// The row cannot run (its input is unusable): it is failed with this message.
    Refused(String),
}

/// How a run ended.
pub(crate) enum Ran<T> {
    /// With its output, to store.
    Done(T),
    /// Stopped by the stop callback (shutdown, or the row lost): nothing is written but, on
    /// shutdown, the hand-back.
    Stopped,
    /// With an error: the row is failed with this message.
    Failed(String),
}

/// A kind of leased work: what it supplies to [`run_one`]. Associated functions rather than
/// methods, as a kind of work has no state of its own (everything is in the [`Queue`] and the row).
pub(crate) trait Work: 'static {
    /// For logs and messages: `job`, `diagnosis`.
    const NAME: &'static str;
    /// Its table's leased statements.
    const TABLE: &'static WorkTable;
    /// Least time between two progress writes (zero: every value the run sends is written, as
    /// it sends few).
    const PROGRESS_EVERY: Duration;
    /// What a claim gives besides id and attempt.
    type Claimed: Send;
    /// What the blocking run needs.
    type Input: Send + 'static;
    /// What the run gives back, to store.
    type Output: Send + Sync + 'static;

    /// Claims the oldest claimable row for `q`: (id, attempt, what the row holds).
    fn claim(
        q: &Queue,
    ) -> impl Future<Output = Result<Option<(i64, i64, Self::Claimed)>, StoreError>> + Send;

    /// Turns the claim into the run's input, on the runtime; an unavailable store is an `Err`
    /// (not the row's fault: it is left to its lease), an unusable input is `Refused`.
    fn prepare(
        q: &Queue,
        claimed: Self::Claimed,
    ) -> impl Future<Output = Result<Prepared<Self::Input>, StoreError>> + Send;

    /// Runs, on a blocking thread: reports progress (0–1) and polls `stop`.
    fn run(
        input: Self::Input,
        progress: &(dyn Fn(f64) + Sync),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Ran<Self::Output>;

    /// Stores the output and ends the row, if `attempt` still holds it.
    fn finish(
        store: &Store,
        id: i64,
        attempt: i64,
        output: &Self::Output,
    ) -> impl Future<Output = Result<bool, StoreError>> + Send;

    /// The outcome of a step that ran row `id`.
    fn outcome(id: i64) -> Outcome;
}

/// Retries a store write while the database is unreachable (restarting, say), for up to a minute:
/// a finished run's result is worth waiting for.
pub(crate) async fn persist<T, F, Fut>(what: &str, mut write: F) -> Result<T, StoreError>
where
    F: FnMut() -> Fut,
    Fut: Future<Output = Result<T, StoreError>>,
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

/// Claims the oldest claimable row of `W` and runs it to its end.
pub(crate) async fn run_one<W: Work>(q: &Queue) -> Result<Outcome, StoreError> {
    if q.shutdown.load(Ordering::Relaxed) {
        return Ok(Outcome::EmptyQueue);
    }
    let Some((id, attempt, claimed)) = W::claim(q).await? else {
        return Ok(Outcome::EmptyQueue);
    };
    let lost = Arc::new(AtomicBool::new(false));
    let keeper = tokio::spawn(keep_lease(
        q.store.clone(),
        q.lease.clone(),
        W::TABLE,
        id,
        attempt,
        lost.clone(),
    ));
    let result = run_claimed::<W>(q, id, attempt, claimed, lost).await;
    keeper.abort();
    result.map(|()| W::outcome(id))
}

/// Runs a claimed row of `W` and writes its end (fenced by `attempt`).
async fn run_claimed<W: Work>(
    q: &Queue,
    id: i64,
    attempt: i64,
    claimed: W::Claimed,
    lost: Arc<AtomicBool>,
) -> Result<(), StoreError> {
    let (store, table, name) = (&q.store, W::TABLE, W::NAME);
    let fail = |message: String| async move {
        persist(&format!("writing the {name}'s failure"), || {
            lease::fail(store, table, id, attempt, &message)
        })
        .await
    };
    let input = match W::prepare(q, claimed).await? {
        Prepared::Ready(input) => input,
        Prepared::Refused(message) => {
            fail(message).await?;
            return Ok(());
        }
    };
    let (progress, writer) =
        ProgressWriter::spawn(store, table, id, attempt, lost.clone(), W::PROGRESS_EVERY);
    let (run_lost, shutdown) = (lost.clone(), q.shutdown.clone());
    let ran = tokio::task::spawn_blocking(move || {
        let stop = || run_lost.load(Ordering::Relaxed) || shutdown.load(Ordering::Relaxed);
        W::run(
            input,
            &|f| {
                let _ = progress.send(f);
            },
            &stop,
        )
    })
    .await;
    writer.close().await;
    match ran {
        Ok(Ran::Done(output)) => {
            let written = persist(&format!("writing the {name}'s result"), || {
                W::finish(store, id, attempt, &output)
            })
            .await?;
            if !written {
                tracing::warn!(
                    table = table.name,
                    id,
                    attempt,
                    "result not written: no longer this attempt's"
                );
            }
        }
        Ok(Ran::Stopped) => {
            if !lost.load(Ordering::Relaxed) {
                // stopped by the shutdown: hand it back for another worker
                lease::release(store, table, id, attempt).await?;
            }
        }
        Ok(Ran::Failed(message)) => {
            fail(message).await?;
        }
        Err(join) => {
            tracing::error!(table = table.name, id, "{name} thread panicked: {join}");
            fail(format!("internal error while running the {name}")).await?;
        }
    }
    Ok(())
}

/// One step of a worker: the oldest claimable simulation of a running study, kind by kind in the
/// order of the list ([`super::kinds::STUDIES`]: diagnoses, then optimisations), or else the
/// oldest claimable job, or else the oldest claimable new study, kind by kind in the same order.
///
/// Why a study's simulations first: a running study already holds a worker (its coordinator),
/// which waits for them; helping it ends that work before new work starts, and a worker never
/// takes on a second study while one is short of hands (the cluster's workers then all end up
/// coordinating studies of their own, none helping). Jobs still come before new studies, as
/// before.
pub async fn run_next(q: &Queue) -> Result<Outcome, StoreError> {
    for run_simulation in super::kinds::STUDIES
        .iter()
        .filter_map(|k| k.run_simulation)
    {
        match run_simulation(q).await? {
            Outcome::EmptyQueue => {}
            ran => return Ok(ran),
        }
    }
    match run_one::<super::job::JobWork>(q).await? {
        Outcome::EmptyQueue => {}
        ran => return Ok(ran),
    }
    for kind in &super::kinds::STUDIES {
        match (kind.run_study)(q).await? {
            Outcome::EmptyQueue => {}
            ran => return Ok(ran),
        }
    }
    Ok(Outcome::EmptyQueue)
}

/// Runs jobs and studies until shut down, sleeping on `wake` (or [`super::wake::IDLE_POLL`])
/// when the queue is empty.
///
/// The wake-up is registered before the queue is looked at: `notify_waiters` wakes only the
/// waiters registered when it fires, so a job queued between an empty look and the wait would
/// otherwise sleep until the next idle poll (a lost wake-up, up to [`super::wake::IDLE_POLL`]).
pub async fn worker_loop(q: Queue) {
    while !q.shutdown.load(Ordering::Relaxed) {
        let notified = q.wake.notified();
        tokio::pin!(notified);
        notified.as_mut().enable();
        match run_next(&q).await {
            Ok(Outcome::Ran(id)) => tracing::info!(job = id, "job ended"),
            Ok(Outcome::Diagnosed(id)) => tracing::info!(diagnosis = id, "diagnosis ended"),
            Ok(Outcome::Optimised(id)) => {
                tracing::info!(optimisation = id, "optimisation study ended")
            }
            Ok(Outcome::Studied(kind, id)) => tracing::info!(kind, id, "study ended"),
            Ok(Outcome::Simulated(id)) => {
                tracing::debug!(item = id, "study simulation ended")
            }
            Ok(Outcome::EmptyQueue) => {
                let _ = tokio::time::timeout(super::wake::IDLE_POLL, notified).await;
            }
            Err(e) => {
                tracing::error!("worker {}: {e}", q.lease.holder);
                tokio::time::sleep(Duration::from_secs(1)).await;
            }
        }
    }
}
