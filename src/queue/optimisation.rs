//! An optimisation study as a kind of [`Work`]: its candidate simulations queued as items of
//! `optimisation_sims` and run by this worker's rayon pool and by every idle worker of the
//! cluster ([`super::sims::QueueEvaluator`]), their beds from the file cache, the store or
//! settling, as for jobs; study.json stored once as its report. A study claimed again (its
//! worker died or shut down) replays its search, which is deterministic given its results, and
//! reads the simulations already done instead of running them.
//!
//! Progress is the fraction of the most simulations the study can run
//! ([`crate::optimise::study::StudyConfig::max_simulations`]) that have ended; a study that stops
//! early (its budget not spent, the race decided) jumps to 1 when it ends.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde_json::Value;
use tokio::sync::Notify;

use super::sims::{QueueEvaluator, QueueRunner};
use super::worker::{run_one, Outcome, Prepared, Queue, Ran, Work};
use crate::optimise::spec::StudySpec;
use crate::optimise::study;
use crate::store::lease::{LeaseTerms, WorkTable};
use crate::store::optimisations::OPTIMISATIONS;
use crate::store::{studies, Store, StoreError};

/// The run's input: the study, and where its beds come from.
pub(crate) struct Input {
    id: i64,
    spec: StudySpec,
    store: Store,
    cache_dir: PathBuf,
    runtime: tokio::runtime::Handle,
    lease: LeaseTerms,
    wake: Arc<Notify>,
}

/// The studies of the `optimisations` table.
pub(crate) struct OptimisationWork;

impl Work for OptimisationWork {
    const NAME: &'static str = "optimisation";
    const TABLE: &'static WorkTable = &OPTIMISATIONS.work;
    // its simulations end often, from many threads: at most one write a second
    const PROGRESS_EVERY: Duration = Duration::from_secs(1);
    /// Its id and its request.
    type Claimed = (i64, Value);
    type Input = Input;
    /// study.json.
    type Output = String;

    async fn claim(q: &Queue) -> Result<Option<(i64, i64, (i64, Value))>, StoreError> {
        Ok(studies::claim_next(&q.store, &OPTIMISATIONS, &q.lease)
            .await?
            .map(|c| (c.id, c.attempt, (c.id, c.request))))
    }

    async fn prepare(
        q: &Queue,
        (id, request): (i64, Value),
    ) -> Result<Prepared<Input>, StoreError> {
        Ok(match serde_json::from_value(request) {
            Ok(spec) => Prepared::Ready(Input {
                id,
                spec,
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
            spec,
            store,
            cache_dir,
            runtime,
            lease,
            wake,
        } = input;
        let started = Instant::now();
        let most = spec.config.max_simulations().max(1) as f64;
        let done = |n: usize| progress((n as f64 / most).min(0.99));
        // beds are fetched and other workers' simulations waited for on this blocking thread,
        // never on the rayon threads (see super::sims)
        let runner = QueueRunner::new(store, id, cache_dir, runtime, lease, wake);
        let evaluator = QueueEvaluator::new(runner, &spec.scenario, &done, stop);
        let result = study::run(&evaluator, &spec.config);
        if stop() {
            // the evaluator failed every open job once stopped: the result is not the study's
            return Ran::Stopped;
        }
        let json = crate::artefacts::optimise::study_json(
            &spec.scenario,
            &result,
            None,
            started.elapsed().as_secs_f64(),
        );
        Ran::Done(json.to_string())
    }

    async fn finish(
        store: &Store,
        id: i64,
        attempt: i64,
        report: &String,
    ) -> Result<bool, StoreError> {
        studies::finish(store, &OPTIMISATIONS, id, attempt, report).await
    }

    fn outcome(id: i64) -> Outcome {
        Outcome::Optimised(id)
    }
}

/// Claims the oldest claimable optimisation study and runs it to its end.
pub async fn run_next_optimisation(q: &Queue) -> Result<Outcome, StoreError> {
    run_one::<OptimisationWork>(q).await
}
