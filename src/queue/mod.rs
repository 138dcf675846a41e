//! The worker pool: jobs are claimed from the store one at a time per worker and run off the async
//! runtime (a blocking thread, rayon inside), with progress written back while they run.
//!
//! A worker is a single-step function, [`run_next_job`], with the loop on top ([`worker_loop`]);
//! tests drain the queue by calling the step.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use tokio::sync::Notify;

use crate::store::{jobs, Store, StoreError};
use crate::wheel::spec::Scenario;

/// What one step of a worker did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// Ran (to done, failed or cancelled) the job of this id.
    Ran(i64),
    /// Nothing was queued.
    EmptyQueue,
}

/// Shared by the workers.
#[derive(Clone)]
pub struct Queue {
    /// The store.
    pub store: Store,
    /// Settled-bed cache directory.
    pub cache_dir: PathBuf,
    /// Woken when a job is queued.
    pub wake: Arc<Notify>,
}

/// Claims the oldest queued job and runs it to its end.
pub async fn run_next_job(q: &Queue) -> Result<Outcome, StoreError> {
    let Some(job) = jobs::claim_next(&q.store).await? else {
        return Ok(Outcome::EmptyQueue);
    };
    let id = job.id;
    let scenario: Scenario = match serde_json::from_value(job.scenario) {
        Ok(s) => s,
        Err(e) => {
            jobs::fail(&q.store, id, &format!("stored scenario unreadable: {e}")).await?;
            return Ok(Outcome::Ran(id));
        }
    };
    // Progress flows from the simulation thread through a watch channel to an async task that
    // writes it and learns of cancellation; no blocking call into the runtime from the simulation.
    let (progress_tx, mut progress_rx) = tokio::sync::watch::channel(0.0f64);
    let stop = Arc::new(AtomicBool::new(false));
    let writer = {
        let (store, stop) = (q.store.clone(), stop.clone());
        tokio::spawn(async move {
            while progress_rx.changed().await.is_ok() {
                let f = *progress_rx.borrow_and_update();
                match jobs::set_progress(&store, id, f).await {
                    Ok(true) => {}
                    Ok(false) => stop.store(true, Ordering::Relaxed),
                    Err(e) => tracing::warn!(job = id, "writing progress: {e}"),
                }
            }
        })
    };
    let cache = q.cache_dir.clone();
    let sim_stop = stop.clone();
    let outcome = tokio::task::spawn_blocking(move || {
        let settled = crate::bedfile::cached(&scenario.bed_spec(), &cache)?;
        let mut last = 0.0;
        let out = crate::wheel::run::run(&scenario, &settled, &mut |f| {
            if f - last >= 0.02 || f >= 1.0 {
                last = f;
                if progress_tx.send(f).is_err() {
                    return false; // the server is shutting down
                }
            }
            !sim_stop.load(Ordering::Relaxed)
        })?;
        let json = serde_json::to_string(&out.result)?;
        Ok::<_, anyhow::Error>((json, crate::output::csv::lug_forces_csv(&out)))
    })
    .await;
    let _ = writer.await;
    match outcome {
        Ok(Ok((json, csv))) => {
            jobs::finish(&q.store, id, &json, &csv).await?;
        }
        Ok(Err(e)) => {
            let cancelled = matches!(
                e.downcast_ref::<crate::wheel::run::RunError>(),
                Some(crate::wheel::run::RunError::Cancelled)
            );
            if !cancelled {
                jobs::fail(&q.store, id, &format!("{e:#}")).await?;
            }
        }
        Err(join) => {
            tracing::error!(job = id, "simulation thread panicked: {join}");
            jobs::fail(&q.store, id, "internal error while simulating").await?;
        }
    }
    Ok(Outcome::Ran(id))
}

/// Runs jobs until the process ends, sleeping on `wake` (or 1 s) when the queue is empty.
pub async fn worker_loop(q: Queue) {
    loop {
        match run_next_job(&q).await {
            Ok(Outcome::Ran(id)) => tracing::info!(job = id, "job ended"),
            Ok(Outcome::EmptyQueue) => {
                let _ = tokio::time::timeout(Duration::from_secs(1), q.wake.notified()).await;
            }
            Err(e) => {
                tracing::error!("worker: {e}");
                tokio::time::sleep(Duration::from_secs(1)).await;
            }
        }
    }
}
