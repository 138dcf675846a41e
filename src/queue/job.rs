//! A job as a kind of [`Work`]: its cost checked against the worker's ceilings, its bed from the
//! file cache, the store or settling ([`super::beds`]), then the wheel pass on the rayon pool, then
//! result.json and lug_forces.csv stored once.

use std::time::Duration;

use super::worker::{run_one, Outcome, Prepared, Queue, Ran, Work};
use crate::dem::World;
use crate::store::lease::WorkTable;
use crate::store::{jobs, Store, StoreError};
use crate::wheel::cost::Cost;
use crate::wheel::run::RunError;
use crate::wheel::spec::Scenario;

/// The DEM jobs of the `jobs` table.
pub(crate) struct JobWork;

impl Work for JobWork {
    const NAME: &'static str = "job";
    const TABLE: &'static WorkTable = &jobs::TABLE;
    // the run sends at most fifty values (every 2 %)
    const PROGRESS_EVERY: Duration = Duration::ZERO;
    type Claimed = Scenario;
    type Input = (Scenario, World);
    /// result.json and lug_forces.csv.
    type Output = (String, String);

    async fn claim(q: &Queue) -> Result<Option<(i64, i64, Scenario)>, StoreError> {
        Ok(jobs::claim_next(&q.store, &q.lease)
            .await?
            .map(|c| (c.job.id, c.attempt, c.job.scenario)))
    }

    async fn prepare(
        q: &Queue,
        scenario: Scenario,
    ) -> Result<Prepared<(Scenario, World)>, StoreError> {
        // checked again here, before anything is allocated: the row may have been queued by an
        // older version or under higher ceilings, and must not take the process down
        if let Err(e) = q.ceilings.check(&Cost::of(&scenario)) {
            return Ok(Prepared::Refused(format!(
                "refused by this worker's ceilings: {e}"
            )));
        }
        // a job's progress is its run's; settling a bed (once per bed) shows in the logs
        let settling = |f: f64| tracing::debug!("settling the bed: {:.0} %", 100.0 * f);
        match super::beds::obtain(&q.store, &q.cache_dir, &scenario.bed_spec(), &settling).await {
            Ok((world, _)) => Ok(Prepared::Ready((scenario, world))),
            Err(e) => match e.downcast::<StoreError>() {
                // not the job's fault: leave it to its lease, another attempt will run it
                Ok(store) if store.is_unavailable() => Err(store),
                Ok(store) => Ok(Prepared::Refused(format!("preparing the bed: {store}"))),
                Err(e) => Ok(Prepared::Refused(format!("preparing the bed: {e:#}"))),
            },
        }
    }

    fn run(
        (scenario, settled): (Scenario, World),
        progress: &(dyn Fn(f64) + Sync),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Ran<(String, String)> {
        // the whole pass on a rayon thread: its steps' parallel loops then start on the pool they
        // run on, instead of waking a pool thread from outside twice a step (which, on an
        // otherwise idle machine, made a one-thread worker 2.7 times slower per job)
        crate::dem::on_pool(|| {
            let mut last = 0.0;
            let out = crate::wheel::run::run(&scenario, &settled, &mut |f| {
                if f - last >= 0.02 || f >= 1.0 {
                    last = f;
                    progress(f);
                }
                !stop()
            });
            match out {
                Ok(out) => match serde_json::to_string(&out.result) {
                    Ok(json) => {
                        Ran::Done((json, crate::artefacts::csv::lug_forces_csv(&out.result)))
                    }
                    Err(e) => Ran::Failed(format!("writing result.json: {e}")),
                },
                Err(RunError::Cancelled) => Ran::Stopped,
                Err(e) => Ran::Failed(format!("{:#}", anyhow::Error::from(e))),
            }
        })
    }

    async fn finish(
        store: &Store,
        id: i64,
        attempt: i64,
        (json, csv): &(String, String),
    ) -> Result<bool, StoreError> {
        jobs::finish(store, id, attempt, json, csv).await
    }

    fn outcome(id: i64) -> Outcome {
        Outcome::Ran(id)
    }
}

/// Claims the oldest claimable job and runs it to its end.
pub async fn run_next_job(q: &Queue) -> Result<Outcome, StoreError> {
    run_one::<JobWork>(q).await
}
