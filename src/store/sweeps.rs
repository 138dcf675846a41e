//! Sweeps: jobs submitted together, created in one transaction with their links.

use serde_json::Value;

use super::jobs::NOTIFY;
use super::jobs::{bind_insert, columns, parse_result, spec_hash, Condition, Job, Row, INSERT};
use super::status::Status;
use super::{on_backend, Dialect, Store, StoreError};
use crate::wheel::run::RunResult;
use crate::wheel::spec::Scenario;

/// Creates a sweep of `items` (scenario, lug id): each becomes a job (or reuses the job of an
/// identical spec). All or nothing. Returns (sweep id, job ids in order, jobs newly queued).
pub async fn create(
    store: &Store,
    request: &Value,
    items: &[(Scenario, i64)],
) -> Result<(i64, Vec<i64>, usize), StoreError> {
    let notify = store.dialect() == Dialect::Postgres;
    let request = request.to_string();
    Ok(on_backend!(store, pool => {
        let mut tx = pool.begin().await?;
        let mut ids = Vec::with_capacity(items.len());
        let mut created = 0;
        for (scenario, lug_id) in items {
            let hash = spec_hash(scenario);
            let r = bind_insert!(&hash, scenario, lug_id)
                .execute(&mut *tx)
                .await?;
            created += r.rows_affected() as usize;
            let id: i64 = sqlx::query_scalar("SELECT id FROM jobs WHERE spec_hash = $1")
                .bind(&hash)
                .fetch_one(&mut *tx)
                .await?;
            ids.push(id);
        }
        let sweep: i64 = sqlx::query_scalar("INSERT INTO sweeps (request) VALUES ($1) RETURNING id")
            .bind(&request)
            .fetch_one(&mut *tx)
            .await?;
        for (pos, id) in ids.iter().enumerate() {
            sqlx::query(
                "INSERT INTO sweep_jobs (sweep_id, job_id, position) VALUES ($1, $2, $3) \
                 ON CONFLICT DO NOTHING",
            )
            .bind(sweep)
            .bind(id)
            .bind(pos as i64)
            .execute(&mut *tx)
            .await?;
        }
        if created > 0 && notify {
            sqlx::query(NOTIFY).execute(&mut *tx).await?;
        }
        tx.commit().await?;
        (sweep, ids, created)
    }))
}

/// The job ids of sweep `id`, in order; None if there is no such sweep.
pub async fn jobs_of(store: &Store, id: i64) -> Result<Option<Vec<i64>>, StoreError> {
    Ok(on_backend!(store, pool => {
        let exists: Option<i64> = sqlx::query_scalar("SELECT id FROM sweeps WHERE id = $1")
            .bind(id)
            .fetch_optional(pool)
            .await?;
        match exists {
            None => None,
            Some(_) => Some(
                sqlx::query_scalar(
                    "SELECT job_id FROM sweep_jobs WHERE sweep_id = $1 ORDER BY position",
                )
                .bind(id)
                .fetch_all(pool)
                .await?,
            ),
        }
    }))
}

/// The typed jobs of sweep `id`, in order, each with its typed result when done; None if there is
/// no such sweep.
pub async fn jobs_with_results(
    store: &Store,
    id: i64,
) -> Result<Option<Vec<(Job, Option<RunResult>)>>, StoreError> {
    let Some(ids) = jobs_of(store, id).await? else {
        return Ok(None);
    };
    let rows: Vec<Row> = on_backend!(store, pool => {
        sqlx::query_as(concat!(
            "SELECT ",
            columns!(),
            " FROM jobs j JOIN sweep_jobs s ON s.job_id = j.id WHERE s.sweep_id = $1 \
             ORDER BY s.position"
        ))
        .bind(id)
        .fetch_all(pool)
        .await?
    });
    let results: Vec<(i64, String)> = on_backend!(store, pool => {
        sqlx::query_as(
            "SELECT r.job_id, r.result FROM results r JOIN sweep_jobs s ON s.job_id = r.job_id \
             WHERE s.sweep_id = $1",
        )
        .bind(id)
        .fetch_all(pool)
        .await?
    });
    let mut results: std::collections::HashMap<i64, String> = results.into_iter().collect();
    debug_assert_eq!(rows.len(), ids.len());
    rows.into_iter()
        .map(|row| {
            let job = Job::try_from(row)?;
            let result = match (job.status, results.remove(&job.id)) {
                (Status::Done, Some(json)) => Some(parse_result(job.id, &json)?),
                _ => None,
            };
            Ok((job, result))
        })
        .collect::<Result<Vec<_>, StoreError>>()
        .map(Some)
}
