//! Sweeps: jobs submitted together, created in one transaction with their links.

use serde_json::Value;

use super::jobs::spec_hash;
use super::{Store, StoreError};
use crate::wheel::spec::Scenario;

/// Creates a sweep of `items` (scenario, lug id): each becomes a job (or reuses the job of an
/// identical spec). All or nothing. Returns (sweep id, job ids in order, jobs newly queued).
pub async fn create(
    store: &Store,
    request: &Value,
    items: &[(Scenario, i64)],
) -> Result<(i64, Vec<i64>, usize), StoreError> {
    let mut tx = store.pool().begin().await?;
    let mut ids = Vec::with_capacity(items.len());
    let mut created = 0;
    for (scenario, lug_id) in items {
        let hash = spec_hash(scenario);
        let r = sqlx::query(
            "INSERT OR IGNORE INTO jobs (spec_hash, scenario, lug_id) VALUES (?, ?, ?)",
        )
        .bind(&hash)
        .bind(serde_json::to_string(scenario).expect("scenario serialises"))
        .bind(lug_id)
        .execute(&mut *tx)
        .await?;
        created += r.rows_affected() as usize;
        let id: i64 = sqlx::query_scalar("SELECT id FROM jobs WHERE spec_hash = ?")
            .bind(&hash)
            .fetch_one(&mut *tx)
            .await?;
        ids.push(id);
    }
    let sweep = sqlx::query("INSERT INTO sweeps (request) VALUES (?)")
        .bind(request.to_string())
        .execute(&mut *tx)
        .await?
        .last_insert_rowid();
    for (pos, id) in ids.iter().enumerate() {
        sqlx::query(
            "INSERT OR IGNORE INTO sweep_jobs (sweep_id, job_id, position) VALUES (?, ?, ?)",
        )
        .bind(sweep)
        .bind(id)
        .bind(pos as i64)
        .execute(&mut *tx)
        .await?;
    }
    tx.commit().await?;
    Ok((sweep, ids, created))
}

/// The job ids of sweep `id`, in order; None if there is no such sweep.
pub async fn jobs_of(store: &Store, id: i64) -> Result<Option<Vec<i64>>, StoreError> {
    let exists: Option<i64> = sqlx::query_scalar("SELECT id FROM sweeps WHERE id = ?")
        .bind(id)
        .fetch_optional(store.pool())
        .await?;
    if exists.is_none() {
        return Ok(None);
    }
    Ok(Some(
        sqlx::query_scalar("SELECT job_id FROM sweep_jobs WHERE sweep_id = ? ORDER BY position")
            .bind(id)
            .fetch_all(store.pool())
            .await?,
    ))
}
