//! Jobs: DEM runs queued in the database and claimed atomically by the workers.
//!
//! States: queued → running → done | failed, and queued | running → cancelled. A job's identity is
//! the SHA-256 of its scenario's canonical JSON, so an identical spec is the same job. Jobs left
//! `running` by a process that died go back to `queued` when the store's owner calls
//! [`requeue_interrupted`] at start.

use serde::Serialize;
use serde_json::Value;
use sha2::{Digest, Sha256};
use sqlx::FromRow;

use super::{Store, StoreError};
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
        })
    }
}

/// The columns of [`Row`].
macro_rules! columns {
    () => {
        "id, status, progress, error, lug_id, scenario, created_at, started_at, finished_at"
    };
}

/// The current UTC time in SQL.
macro_rules! now {
    () => {
        "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')"
    };
}

/// SHA-256 (hex) of the scenario's canonical JSON: fields in declaration order, no whitespace.
pub fn spec_hash(scenario: &Scenario) -> String {
    let json = serde_json::to_vec(scenario).expect("scenario serialises");
    Sha256::digest(&json)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Queues `scenario` for `lug_id`, or returns the job that already has this spec; the flag says
/// whether a new job was created.
pub async fn submit(
    store: &Store,
    scenario: &Scenario,
    lug_id: i64,
) -> Result<(Job, bool), StoreError> {
    let hash = spec_hash(scenario);
    let json = serde_json::to_string(scenario).expect("scenario serialises");
    let res =
        sqlx::query("INSERT OR IGNORE INTO jobs (spec_hash, scenario, lug_id) VALUES (?, ?, ?)")
            .bind(&hash)
            .bind(&json)
            .bind(lug_id)
            .execute(store.pool())
            .await?;
    let row: Row = sqlx::query_as(concat!(
        "SELECT ",
        columns!(),
        " FROM jobs WHERE spec_hash = ?"
    ))
    .bind(&hash)
    .fetch_one(store.pool())
    .await?;
    Ok((Job::try_from(row)?, res.rows_affected() == 1))
}

/// The job of `id`.
pub async fn get(store: &Store, id: i64) -> Result<Option<Job>, StoreError> {
    let row: Option<Row> =
        sqlx::query_as(concat!("SELECT ", columns!(), " FROM jobs WHERE id = ?"))
            .bind(id)
            .fetch_optional(store.pool())
            .await?;
    row.map(Job::try_from).transpose()
}

/// Jobs, newest first, optionally of one status and one lug.
pub async fn list(
    store: &Store,
    status: Option<&str>,
    lug_id: Option<i64>,
) -> Result<Vec<Job>, StoreError> {
    let rows: Vec<Row> = sqlx::query_as(concat!("SELECT ", columns!(), " FROM jobs WHERE (?1 IS NULL OR status = ?1) AND (?2 IS NULL OR lug_id = ?2) ORDER BY id DESC"))
    .bind(status)
    .bind(lug_id)
    .fetch_all(store.pool())
    .await?;
    rows.into_iter().map(Job::try_from).collect()
}

/// Jobs waiting to run.
pub async fn queued_count(store: &Store) -> Result<i64, StoreError> {
    Ok(
        sqlx::query_scalar("SELECT COUNT(*) FROM jobs WHERE status = 'queued'")
            .fetch_one(store.pool())
            .await?,
    )
}

/// Claims the oldest queued job: one statement, so two workers never get the same job.
pub async fn claim_next(store: &Store) -> Result<Option<Job>, StoreError> {
    let row: Option<Row> = sqlx::query_as(concat!(
        "UPDATE jobs SET status = 'running', progress = 0, started_at = ",
        now!(),
        "
         WHERE id = (SELECT id FROM jobs WHERE status = 'queued' ORDER BY id LIMIT 1)
         RETURNING ",
        columns!()
    ))
    .fetch_optional(store.pool())
    .await?;
    row.map(Job::try_from).transpose()
}

/// Records progress of a running job; returns false if the job is no longer running (cancelled).
pub async fn set_progress(store: &Store, id: i64, progress: f64) -> Result<bool, StoreError> {
    let r = sqlx::query("UPDATE jobs SET progress = ? WHERE id = ? AND status = 'running'")
        .bind(progress.clamp(0.0, 1.0))
        .bind(id)
        .execute(store.pool())
        .await?;
    Ok(r.rows_affected() == 1)
}

/// Stores the result and marks the job done, in one transaction; a job that is no longer running
/// (cancelled meanwhile) keeps its state and gets no result.
pub async fn finish(
    store: &Store,
    id: i64,
    result_json: &str,
    lug_forces_csv: &str,
) -> Result<bool, StoreError> {
    let mut tx = store.pool().begin().await?;
    let r = sqlx::query(concat!(
        "UPDATE jobs SET status = 'done', progress = 1, finished_at = ",
        now!(),
        " WHERE id = ? AND status = 'running'"
    ))
    .bind(id)
    .execute(&mut *tx)
    .await?;
    if r.rows_affected() != 1 {
        tx.rollback().await?;
        return Ok(false);
    }
    sqlx::query("INSERT INTO results (job_id, result, lug_forces_csv) VALUES (?, ?, ?)")
        .bind(id)
        .bind(result_json)
        .bind(lug_forces_csv)
        .execute(&mut *tx)
        .await?;
    tx.commit().await?;
    Ok(true)
}

/// Marks a running job failed with `message`.
pub async fn fail(store: &Store, id: i64, message: &str) -> Result<(), StoreError> {
    sqlx::query(concat!(
        "UPDATE jobs SET status = 'failed', error = ?, finished_at = ",
        now!(),
        " WHERE id = ? AND status = 'running'"
    ))
    .bind(message)
    .bind(id)
    .execute(store.pool())
    .await?;
    Ok(())
}

/// Cancels a queued or running job; returns false if it had already ended.
pub async fn cancel(store: &Store, id: i64) -> Result<bool, StoreError> {
    let r = sqlx::query(concat!(
        "UPDATE jobs SET status = 'cancelled', finished_at = ",
        now!(),
        " WHERE id = ? AND status IN ('queued', 'running')"
    ))
    .bind(id)
    .execute(store.pool())
    .await?;
    Ok(r.rows_affected() == 1)
}

/// Puts jobs left running by a dead process back in the queue; returns how many.
pub async fn requeue_interrupted(store: &Store) -> Result<u64, StoreError> {
    let r = sqlx::query("UPDATE jobs SET status = 'queued', progress = 0, started_at = NULL WHERE status = 'running'")
        .execute(store.pool())
        .await?;
    Ok(r.rows_affected())
}

/// The stored result.json and lug_forces.csv of a done job.
pub async fn result(store: &Store, id: i64) -> Result<Option<(String, String)>, StoreError> {
    Ok(
        sqlx::query_as("SELECT result, lug_forces_csv FROM results WHERE job_id = ?")
            .bind(id)
            .fetch_optional(store.pool())
            .await?,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wheel::spec::preset;

    #[tokio::test]
    async fn identical_specs_are_one_job_and_a_claim_takes_each_job_once() {
        let store = Store::open("sqlite::memory:").await.unwrap();
        let a = preset("quick-standard").unwrap();
        let mut b = a.clone();
        b.wheel.pull_n = 3.0;
        let (ja, new_a) = submit(&store, &a, 1).await.unwrap();
        let (ja2, new_a2) = submit(&store, &a, 1).await.unwrap();
        let (jb, _) = submit(&store, &b, 1).await.unwrap();
        assert!(new_a && !new_a2);
        assert_eq!(ja.id, ja2.id);
        assert_ne!(ja.id, jb.id);
        assert_eq!(queued_count(&store).await.unwrap(), 2);
        let c1 = claim_next(&store).await.unwrap().unwrap();
        let c2 = claim_next(&store).await.unwrap().unwrap();
        assert_eq!((c1.id, c2.id), (ja.id, jb.id), "oldest first");
        assert!(claim_next(&store).await.unwrap().is_none());
        assert!(finish(&store, c1.id, "{}", "csv").await.unwrap());
        assert!(
            !finish(&store, c1.id, "{}", "csv").await.unwrap(),
            "a result is written once"
        );
        assert_eq!(get(&store, c1.id).await.unwrap().unwrap().status, "done");
        assert!(cancel(&store, c2.id).await.unwrap());
        assert!(
            !set_progress(&store, c2.id, 0.5).await.unwrap(),
            "the worker learns of the cancel"
        );
        assert!(!finish(&store, c2.id, "{}", "").await.unwrap());
        assert!(
            result(&store, c2.id).await.unwrap().is_none(),
            "no half-written result"
        );
        assert_eq!(list(&store, Some("done"), None).await.unwrap().len(), 1);
    }

    #[tokio::test]
    async fn jobs_left_running_by_a_dead_process_are_queued_again() {
        let store = Store::open("sqlite::memory:").await.unwrap();
        let (j, _) = submit(&store, &preset("quick-standard").unwrap(), 1)
            .await
            .unwrap();
        claim_next(&store).await.unwrap().unwrap();
        assert_eq!(requeue_interrupted(&store).await.unwrap(), 1);
        assert_eq!(get(&store, j.id).await.unwrap().unwrap().status, "queued");
    }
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
    let rows: Vec<(i64, i64, String, String)> = sqlx::query_as(
        "SELECT j.id, j.lug_id, j.scenario, r.result FROM jobs j JOIN results r ON r.job_id = j.id
         WHERE j.status = 'done' ORDER BY j.id",
    )
    .fetch_all(store.pool())
    .await?;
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
