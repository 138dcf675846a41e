//! The comparison's query: the latest done job of each lug under one condition, selected in SQL on
//! the indexed condition columns of `jobs` (migrations `0005`/`0003`), so that only the matching
//! jobs' results are read and parsed, each through [`RunResult`].

use super::jobs::parse_result;
use super::{on_backend, Store, StoreError};
use crate::wheel::run::RunResult;

/// The condition compared; None matches any value.
#[derive(Debug, Clone, Default)]
pub struct Condition {
    /// Preset of the jobs.
    pub preset: Option<String>,
    /// Vertical load (N), matched within 1e-9 (relative, or absolute below 1 N).
    pub vertical_load_n: Option<f64>,
    /// Pull (N), matched as the load.
    pub pull_n: Option<f64>,
}

/// A done job with its typed result.
#[derive(Debug, Clone)]
pub struct DoneJob {
    /// Job id.
    pub id: i64,
    /// Lug id.
    pub lug_id: i64,
    /// result.json, typed.
    pub result: RunResult,
}

/// The latest done job of each lug under `condition`, with its result, by lug id. A range
/// (`BETWEEN want - tol AND want + tol`) rather than `abs(…) <= tol`, so the index serves it.
const LATEST_MATCHING: &str = "SELECT j.id, j.lug_id, r.result FROM jobs j \
     JOIN results r ON r.job_id = j.id \
     WHERE j.id IN (SELECT MAX(id) FROM jobs WHERE status = 'done' \
         AND ($1 IS NULL OR preset = $1) \
         AND ($2 IS NULL OR vertical_load_n BETWEEN $2 - $3 AND $2 + $3) \
         AND ($4 IS NULL OR pull_n BETWEEN $4 - $5 AND $4 + $5) \
         GROUP BY lug_id) \
     ORDER BY j.lug_id";

/// How far a value may be from `want` and still match it.
fn tolerance(want: Option<f64>) -> Option<f64> {
    want.map(|w| 1e-9 * w.abs().max(1.0))
}

/// The latest done job of each lug that matches `condition`, by lug id.
pub async fn latest_done(store: &Store, condition: &Condition) -> Result<Vec<DoneJob>, StoreError> {
    let rows: Vec<(i64, i64, String)> = on_backend!(store, pool => {
        sqlx::query_as(LATEST_MATCHING)
            .bind(condition.preset.as_deref())
            .bind(condition.vertical_load_n)
            .bind(tolerance(condition.vertical_load_n))
            .bind(condition.pull_n)
            .bind(tolerance(condition.pull_n))
            .fetch_all(pool)
            .await?
    });
    rows.into_iter()
        .map(|(id, lug_id, json)| {
            Ok(DoneJob {
                id,
                lug_id,
                result: parse_result(id, &json)?,
            })
        })
        .collect()
}
