//! Jobs: DEM runs queued in the database and claimed by the workers under a lease.
//!
//! States: queued → running → done | failed, and queued | running → cancelled; running → queued
//! again when its lease runs out or its worker hands it back. A job's identity is the SHA-256 of
//! its scenario's canonical JSON, so an identical spec is the same job. The claim, the lease and
//! the fencing by attempt are described in [`super::lease`]; a result is written once: `finish`
//! needs the current attempt of a running job, and `results` has `job_id` as its primary key.
//!
//! On PostgreSQL, queueing a job notifies [`super::JOBS_CHANNEL`] in the same transaction, so idle
//! workers wake when it commits.

use serde::Serialize;
use serde_json::Value;
use sha2::{Digest, Sha256};
use sqlx::FromRow;

use super::lease::{
    abandon_sql, claim_sql, fail_sql, fenced, progress_sql, release_sql, renew_sql, Extra,
    LeaseTerms,
};
use super::{on_backend, sql, Dialect, Sql, Store, StoreError};
use crate::wheel::spec::Scenario;

/// A job as the API shows it.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Job {
    /// Row id.
    pub id: i64,
    /// queued | running | done | failed | cancelled.
    pub status: String,
    /// Fraction done, 0 to 1.
    pub progress: f64,
    /// Why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The lug section.
    pub lug_id: i64,
    /// The full scenario.
    #[schema(value_type = Object)]
    pub scenario: Value,
    /// Times (UTC, ISO 8601).
    pub created_at: String,
    /// See `created_at`.
    pub started_at: Option<String>,
    /// See `created_at`.
    pub finished_at: Option<String>,
    /// How many times a worker claimed it (more than 1: a worker died or shut down while running
    /// it).
    pub attempts: i64,
    /// The worker (`host:pid/n`) that claimed it last.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub worker: Option<String>,
}

#[derive(FromRow)]
struct Row {
    id: i64,
    status: String,
    progress: f64,
    error: Option<String>,
    lug_id: i64,
    scenario: String,
    created_at: String,
    started_at: Option<String>,
    finished_at: Option<String>,
    attempt: i64,
    claimed_by: Option<String>,
}

impl TryFrom<Row> for Job {
    type Error = StoreError;
    fn try_from(r: Row) -> Result<Job, StoreError> {
        let scenario = serde_json::from_str(&r.scenario)
            .map_err(|e| StoreError::Corrupt(format!("job {}: scenario: {e}", r.id)))?;
        Ok(Job {
            id: r.id,
            status: r.status,
            progress: r.progress,
            error: r.error,
            lug_id: r.lug_id,
            scenario,
            created_at: r.created_at,
            started_at: r.started_at,
            finished_at: r.finished_at,
            attempts: r.attempt,
            worker: r.claimed_by,
        })
    }
}

/// A job claimed by a worker: the job, and the attempt that fences the worker's writes.
#[derive(Debug, Clone)]
pub struct Claim {
    /// The job, now running.
    pub job: Job,
    /// The holder's token: its writes land only while this is the job's current attempt.
    pub attempt: i64,
}

/// The columns of [`Row`].
macro_rules! columns {
    () => {
        "id, status, progress, error, lug_id, scenario, created_at, started_at, finished_at, \
         attempt, claimed_by"
    };
}

const CLAIM: Sql = claim_sql!("jobs", columns!());
const ABANDON: Sql = abandon_sql!("jobs");
const RENEW: Sql = renew_sql!("jobs");
const RELEASE: Sql = release_sql!("jobs");
const PROGRESS: Sql = progress_sql!("jobs");
const FAIL: Sql = fail_sql!("jobs");

/// SHA-256 (hex) of the scenario's canonical JSON: fields in declaration order, no whitespace.
pub fn spec_hash(scenario: &Scenario) -> String {
    let json = serde_json::to_vec(scenario).expect("scenario serialises");
    Sha256::digest(&json)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Inserts a job unless its spec (`$1`) exists: `$1` spec hash, `$2` scenario JSON, `$3` lug id.
/// (`WHERE NOT EXISTS` first, so that a repeated spec does not use up an id of PostgreSQL's
/// sequence; `ON CONFLICT` for two submitters racing.)
pub(crate) const INSERT: &str = "INSERT INTO jobs (spec_hash, scenario, lug_id) \
     SELECT $1, $2, $3 WHERE NOT EXISTS (SELECT 1 FROM jobs WHERE spec_hash = $1) \
     ON CONFLICT DO NOTHING";
/// Wakes the workers listening on PostgreSQL (delivered when the transaction commits).
pub(crate) const NOTIFY: &str = "SELECT pg_notify('lugdem_jobs', '')";

/// Queues `scenario` for `lug_id`, or returns the job that already has this spec; the flag says
/// whether a new job was created.
pub async fn submit(
    store: &Store,
    scenario: &Scenario,
    lug_id: i64,
) -> Result<(Job, bool), StoreError> {
    let hash = spec_hash(scenario);
    let json = serde_json::to_string(scenario).expect("scenario serialises");
    let notify = store.dialect() == Dialect::Postgres;
    let (row, created) = on_backend!(store, pool => {
        let mut tx = pool.begin().await?;
        let res = sqlx::query(INSERT)
            .bind(&hash)
            .bind(&json)
            .bind(lug_id)
            .execute(&mut *tx)
            .await?;
        let created = res.rows_affected() == 1;
        if created && notify {
            sqlx::query(NOTIFY).execute(&mut *tx).await?;
        }
        let row: Row = sqlx::query_as(concat!(
            "SELECT ",
            columns!(),
            " FROM jobs WHERE spec_hash = $1"
        ))
        .bind(&hash)
        .fetch_one(&mut *tx)
        .await?;
        tx.commit().await?;
        (row, created)
    });
    Ok((Job::try_from(row)?, created))
}

/// The job of `id`.
pub async fn get(store: &Store, id: i64) -> Result<Option<Job>, StoreError> {
    let row: Option<Row> = on_backend!(store, pool => {
        sqlx::query_as(concat!("SELECT ", columns!(), " FROM jobs WHERE id = $1"))
            .bind(id)
            .fetch_optional(pool)
            .await?
    });
    row.map(Job::try_from).transpose()
}

/// Jobs, newest first, optionally of one status and one lug.
pub async fn list(
    store: &Store,
    status: Option<&str>,
    lug_id: Option<i64>,
) -> Result<Vec<Job>, StoreError> {
    let rows: Vec<Row> = on_backend!(store, pool => {
        sqlx::query_as(concat!(
            "SELECT ",
            columns!(),
            " FROM jobs WHERE ($1 IS NULL OR status = $1) AND ($2 IS NULL OR lug_id = $2) \
             ORDER BY id DESC"
        ))
        .bind(status)
        .bind(lug_id)
        .fetch_all(pool)
        .await?
    });
    rows.into_iter().map(Job::try_from).collect()
}

/// Jobs waiting to run.
pub async fn queued_count(store: &Store) -> Result<i64, StoreError> {
    Ok(on_backend!(store, pool => {
        sqlx::query_scalar("SELECT COUNT(*) FROM jobs WHERE status = 'queued'")
            .fetch_one(pool)
            .await?
    }))
}

/// Claims the oldest claimable job (queued, or running with an expired lease) for `terms`; first
/// fails the jobs abandoned [`super::lease::MAX_ATTEMPTS`] times.
pub async fn claim_next(store: &Store, terms: &LeaseTerms) -> Result<Option<Claim>, StoreError> {
    let row: Option<Row> = super::lease::claim(store, &ABANDON, &CLAIM, terms).await?;
    row.map(|r| {
        let attempt = r.attempt;
        Ok(Claim {
            job: Job::try_from(r)?,
            attempt,
        })
    })
    .transpose()
}

/// Extends the lease of `attempt` on job `id`; false if the job is no longer this attempt's
/// (cancelled, or its lease ran out and another worker claimed it).
pub async fn renew(
    store: &Store,
    id: i64,
    attempt: i64,
    terms: &LeaseTerms,
) -> Result<bool, StoreError> {
    fenced(store, &RENEW, id, attempt, Extra::Millis(terms.millis())).await
}

/// Records progress of a running job; false if the job is no longer this attempt's.
pub async fn set_progress(
    store: &Store,
    id: i64,
    attempt: i64,
    progress: f64,
) -> Result<bool, StoreError> {
    let f = progress.clamp(0.0, 1.0);
    fenced(store, &PROGRESS, id, attempt, Extra::Fraction(f)).await
}

/// Hands a running job back to the queue (its worker is shutting down); false if it was no longer
/// this attempt's.
pub async fn release(store: &Store, id: i64, attempt: i64) -> Result<bool, StoreError> {
    fenced(store, &RELEASE, id, attempt, Extra::None).await
}

/// The running jobs claimed by holders whose name starts with `prefix` (`host:`): (id, attempt,
/// holder).
pub async fn running_by(
    store: &Store,
    prefix: &str,
) -> Result<Vec<(i64, i64, String)>, StoreError> {
    let pattern = format!("{}%", prefix.replace(['%', '_'], ""));
    Ok(on_backend!(store, pool => {
        sqlx::query_as(
            "SELECT id, attempt, claimed_by FROM jobs WHERE status = 'running' \
             AND claimed_by LIKE $1 ORDER BY id",
        )
        .bind(&pattern)
        .fetch_all(pool)
        .await?
    }))
}

const FINISH: Sql = sql!(
    "UPDATE jobs SET status = 'done', progress = 1, lease_expires_ms = NULL, finished_at = ",
    now!(),
    " WHERE id = $1 AND attempt = $2 AND status = 'running'"
);

/// Stores the result and marks the job done, in one transaction, if `attempt` still holds the
/// job. Otherwise (cancelled meanwhile, or a slow worker whose lease was taken over; or the job
/// is already done) nothing changes: the first result stays, and no second one is written.
pub async fn finish(
    store: &Store,
    id: i64,
    attempt: i64,
    result_json: &str,
    lug_forces_csv: &str,
) -> Result<bool, StoreError> {
    let finish = FINISH.pick(store);
    Ok(on_backend!(store, pool => {
        let mut tx = pool.begin().await?;
        let r = sqlx::query(finish)
            .bind(id)
            .bind(attempt)
            .execute(&mut *tx)
            .await?;
        if r.rows_affected() != 1 {
            tx.rollback().await?;
            false
        } else {
            let r = sqlx::query(
                "INSERT INTO results (job_id, result, lug_forces_csv) VALUES ($1, $2, $3) \
                 ON CONFLICT (job_id) DO NOTHING",
            )
            .bind(id)
            .bind(result_json)
            .bind(lug_forces_csv)
            .execute(&mut *tx)
            .await?;
            if r.rows_affected() != 1 {
                // a result row without a done job: only a foreign write makes one; keep it
                tx.rollback().await?;
                return Err(StoreError::Corrupt(format!("job {id} already has a result")));
            }
            tx.commit().await?;
            true
        }
    }))
}

/// Marks job `id` failed with `message`, if `attempt` still holds it.
pub async fn fail(store: &Store, id: i64, attempt: i64, message: &str) -> Result<bool, StoreError> {
    fenced(store, &FAIL, id, attempt, Extra::Text(message)).await
}

const CANCEL: Sql = sql!(
    "UPDATE jobs SET status = 'cancelled', lease_expires_ms = NULL, finished_at = ",
    now!(),
    " WHERE id = $1 AND status IN ('queued', 'running')"
);

/// Cancels a queued or running job; returns false if it had already ended.
pub async fn cancel(store: &Store, id: i64) -> Result<bool, StoreError> {
    let cancel = CANCEL.pick(store);
    Ok(on_backend!(store, pool => {
        sqlx::query(cancel).bind(id).execute(pool).await?.rows_affected() == 1
    }))
}

/// The stored result.json and lug_forces.csv of a done job.
pub async fn result(store: &Store, id: i64) -> Result<Option<(String, String)>, StoreError> {
    Ok(on_backend!(store, pool => {
        sqlx::query_as("SELECT result, lug_forces_csv FROM results WHERE job_id = $1")
            .bind(id)
            .fetch_optional(pool)
            .await?
    }))
}

/// A finished job with its result, for comparisons.
#[derive(Debug, Clone)]
pub struct DoneJob {
    /// Job id.
    pub id: i64,
    /// Lug id.
    pub lug_id: i64,
    /// The scenario.
    pub scenario: Value,
    /// result.json.
    pub result: Value,
}

/// Every done job with its result, oldest first.
pub async fn done_with_results(store: &Store) -> Result<Vec<DoneJob>, StoreError> {
    let rows: Vec<(i64, i64, String, String)> = on_backend!(store, pool => {
        sqlx::query_as(
            "SELECT j.id, j.lug_id, j.scenario, r.result FROM jobs j JOIN results r ON r.job_id = j.id
             WHERE j.status = 'done' ORDER BY j.id",
        )
        .fetch_all(pool)
        .await?
    });
    rows.into_iter()
        .map(|(id, lug_id, s, r)| {
            let parse = |t: &str| {
                serde_json::from_str(t).map_err(|e| StoreError::Corrupt(format!("job {id}: {e}")))
            };
            Ok(DoneJob {
                id,
                lug_id,
                scenario: parse(&s)?,
                result: parse(&r)?,
            })
        })
        .collect()
}
