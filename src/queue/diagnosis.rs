//! A diagnosis as a kind of [`Work`]: its simulations queued as items of `diagnosis_sims`, run by
//! this worker's rayon pool and by every idle worker of the cluster
//! ([`super::sims::QueueSimulator`]), their beds from the file cache, the store or
//! settling, as for jobs ([`super::beds`]); the report stored once. A diagnosis claimed again
//! (its worker died or shut down) reads the simulations already done instead of running them.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use serde::Deserialize;
use serde_json::Value;

use tokio::sync::Notify;

use super::sims::QueueSimulator;
use super::worker::{run_one, Outcome, Prepared, Queue, Ran, Work};
use crate::diagnosis::{diagnose, DiagnosisError, MeasuredData, Settings};
use crate::store::lease::{LeaseTerms, WorkTable};
use crate::store::{diagnoses, Store, StoreError};

/// What `POST /api/diagnoses` stores: the data set and the settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Request {
    /// The measured data set.
    pub measured: MeasuredData,
    /// How to run.
    #[serde(default)]
    pub settings: Settings,
}

/// The run's input: the request, and where its beds come from.
pub(crate) struct Input {
    id: i64,
    request: Request,
    store: Store,
    cache_dir: PathBuf,
    runtime: tokio::runtime::Handle,
    lease: LeaseTerms,
    wake: Arc<Notify>,
}

/// The diagnoses of the `diagnoses` table.
pub(crate) struct DiagnosisWork;

impl Work for DiagnosisWork {
    const NAME: &'static str = "diagnosis";
    const TABLE: &'static WorkTable = &diagnoses::TABLE;
    // its simulations report often, from many threads: at most one write a second
    const PROGRESS_EVERY: Duration = Duration::from_secs(1);
    /// Its id and its request.
    type Claimed = (i64, Value);
    type Input = Input;
    /// report.json.
    type Output = String;

    async fn claim(q: &Queue) -> Result<Option<(i64, i64, (i64, Value))>, StoreError> {
        Ok(diagnoses::claim_next(&q.store, &q.lease)
            .await?
            .map(|c| (c.id, c.attempt, (c.id, c.request))))
    }

    async fn prepare(
        q: &Queue,
        (id, request): (i64, Value),
    ) -> Result<Prepared<Input>, StoreError> {
        Ok(match serde_json::from_value(request) {
            Ok(request) => Prepared::Ready(Input {
                id,
                request,
                store: q.store.clone(),
                cache_dir: q.cache_dir.clone(),
                runtime: tokio::runtime::Handle::current(),
                lease: q.lease.clone(),
                wake: q.wake.clone(),
            }),
            Err(e) => Prepared::Refused(format!("stored request unreadable: {e}")),
        })
    }

    fn run(
        input: Input,
        progress: &(dyn Fn(f64) + Sync),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Ran<String> {
        let Input {
            id,
            request,
            store,
            cache_dir,
            runtime,
            lease,
            wake,
        } = input;
        // Beds are fetched and other workers' simulations waited for in the simulator's
        // `prepare`, on this blocking thread, never on the rayon threads that the settling of a
        // bed (here or in a job next door) and the simulations need; so unlike a job, the
        // diagnosis is not moved onto the pool as a whole.
        let sim = QueueSimulator::new(store, id, cache_dir, runtime, lease, wake);
        match diagnose(&request.measured, &request.settings, &sim, progress, stop) {
            Ok(report) => Ran::Done(serde_json::to_string(&report).expect("report serialises")),
            Err(DiagnosisError::Cancelled) => Ran::Stopped,
            Err(e) => Ran::Failed(e.to_string()),
        }
    }

    async fn finish(
        store: &Store,
        id: i64,
        attempt: i64,
        report: &String,
    ) -> Result<bool, StoreError> {
        diagnoses::finish(store, id, attempt, report).await
    }

    fn outcome(id: i64) -> Outcome {
        Outcome::Diagnosed(id)
    }
}

/// Claims the oldest claimable diagnosis and runs it to its end.
pub async fn run_next_diagnosis(q: &Queue) -> Result<Outcome, StoreError> {
    run_one::<DiagnosisWork>(q).await
}
