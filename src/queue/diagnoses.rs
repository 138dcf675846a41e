//! A worker's diagnosis: claimed under a lease like a job, run on a blocking thread (its
//! simulations in parallel on the rayon pool, their beds from the file cache, the store or
//! settling, as for jobs: [`super::beds`]), with progress written back, the lease renewed, and the
//! report written once, fenced by the attempt.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use serde::Deserialize;
use serde_json::Value;

use crate::diagnosis::{diagnose, DemSimulator, DiagnosisError, MeasuredData, Settings};
use crate::store::diagnoses::{self, Claim};
use crate::store::StoreError;
use crate::wheel::spec::Scenario;

use super::{keep_lease, persist, Outcome, Queue, Work};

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

/// Claims the oldest claimable diagnosis and runs it to its end.
pub async fn run_next_diagnosis(q: &Queue) -> Result<Outcome, StoreError> {
    if q.shutdown.load(Ordering::Relaxed) {
        return Ok(Outcome::EmptyQueue);
    }
    let Some(Claim {
        id,
        attempt,
        request,
    }) = diagnoses::claim_next(&q.store, &q.lease).await?
    else {
        return Ok(Outcome::EmptyQueue);
    };
    let lost = Arc::new(AtomicBool::new(false));
    let keeper = tokio::spawn(keep_lease(
        q.store.clone(),
        q.lease.clone(),
        Work::Diagnosis,
        id,
        attempt,
        lost.clone(),
    ));
    let result = run_claimed(q, id, attempt, request, lost).await;
    keeper.abort();
    result.map(|()| Outcome::Diagnosed(id))
}

async fn run_claimed(
    q: &Queue,
    id: i64,
    attempt: i64,
    request: Value,
    lost: Arc<AtomicBool>,
) -> Result<(), StoreError> {
    let store = &q.store;
    let request: Request = match serde_json::from_value(request) {
        Ok(r) => r,
        Err(e) => {
            diagnoses::fail(
                store,
                id,
                attempt,
                &format!("stored request unreadable: {e}"),
            )
            .await?;
            return Ok(());
        }
    };
    // at most one progress write a second
    let (progress_tx, writer) = super::progress_writer(
        store,
        Work::Diagnosis,
        id,
        attempt,
        lost.clone(),
        std::time::Duration::from_secs(1),
    );
    let handle = tokio::runtime::Handle::current();
    let (bed_store, cache) = (store.clone(), q.cache_dir.clone());
    let (sim_lost, shutdown) = (lost.clone(), q.shutdown.clone());
    let outcome = tokio::task::spawn_blocking(move || {
        // beds are fetched in the simulator's `prepare`, on this blocking thread, never on the
        // rayon threads that the settling of a bed (here or in a job next door) needs
        let sim = DemSimulator::new(move |sc: &Scenario| {
            handle
                .block_on(super::beds::obtain(&bed_store, &cache, &sc.bed_spec()))
                .map(|(w, _)| w)
                .map_err(|e| format!("{e:#}"))
        });
        let stop = || sim_lost.load(Ordering::Relaxed) || shutdown.load(Ordering::Relaxed);
        let report = diagnose(
            &request.measured,
            &request.settings,
            &sim,
            &|f| {
                let _ = progress_tx.send(f);
            },
            &stop,
        )?;
        Ok::<_, DiagnosisError>(serde_json::to_string(&report).expect("report serialises"))
    })
    .await;
    writer.abort();
    match outcome {
        Ok(Ok(json)) => {
            let written = persist("writing the report", || {
                diagnoses::finish(store, id, attempt, &json)
            })
            .await?;
            if !written {
                tracing::warn!(
                    diagnosis = id,
                    attempt,
                    "report not written: no longer this attempt's"
                );
            }
        }
        Ok(Err(DiagnosisError::Cancelled)) => {
            if !lost.load(Ordering::Relaxed) {
                // stopped by the shutdown: hand it back for another worker
                diagnoses::release(store, id, attempt).await?;
            }
        }
        Ok(Err(e)) => {
            let message = e.to_string();
            persist("writing the failure", || {
                diagnoses::fail(store, id, attempt, &message)
            })
            .await?;
        }
        Err(join) => {
            tracing::error!(diagnosis = id, "diagnosis thread panicked: {join}");
            diagnoses::fail(store, id, attempt, "internal error while diagnosing").await?;
        }
    }
    Ok(())
}
