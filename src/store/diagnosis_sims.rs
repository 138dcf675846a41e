//! The simulations of a diagnosis as leased work items, so that every worker of a cluster helps
//! one diagnosis (the coordinator, [`crate::queue::diagnosis_sims`], queues them; any worker claims
//! them).
//!
//! An item is one scenario of one diagnosis: `key` = SHA-256 of the scenario's canonical JSON
//! ([`super::jobs::spec_hash`]), unique within the diagnosis, so queueing a batch again (a resumed
//! diagnosis replays its batches in the same order, `diagnose` being deterministic given its
//! results) leaves the items already done as they are: insert-or-ignore. States, leases and
//! fencing are the jobs' ([`super::lease`]): queued → running (attempt n) → done | failed, back to
//! queued when a lease runs out or a holder hands it back, `cancelled` with its diagnosis.
//!
//! Two claims:
//! * [`claim_key`], by the coordinator: this diagnosis's item of this key, if claimable;
//! * [`claim_next`], by any idle worker: the oldest claimable item of a diagnosis still queued or
//!   running (the items of a failed or cancelled diagnosis are never run).
//!
//! A done item's `result` is its [`SimObservables`] as JSON; a NaN (written as `null`) reads back
//! as NaN ([`super::null_as_nan`]). Whoever ran it, the coordinator uses the value read back from
//! this JSON ([`decode`]), so a resumed diagnosis computes exactly what an uninterrupted one does.

use serde::Serialize;
use sqlx::FromRow;

use super::lease::{work_table, LeaseTerms, WorkTable, MAX_ATTEMPTS};
use super::{on_backend, sql, Dialect, Sql, Store, StoreError};
use crate::diagnosis::SimObservables;
use crate::wheel::spec::Scenario;

/// The leased-work statements of `diagnosis_sims` (renew, progress, release, fail, cancel,
/// abandon; the claims are this module's own).
pub const TABLE: WorkTable = work_table!("diagnosis_sims", "id, attempt");

/// The claimable condition of an item (`$now` the database clock in ms).
macro_rules! claimable {
    () => {
        concat!(
            "(status = 'queued' OR (status = 'running' AND COALESCE(lease_expires_ms, 0) < ",
            now_ms!(),
            "))"
        )
    };
}

/// The `SET` of a claim: `$1` lease (ms), `$2` holder.
macro_rules! claim_set {
    () => {
        concat!(
            "UPDATE diagnosis_sims SET status = 'running', progress = 0, started_at = ",
            now!(),
            ", attempt = attempt + 1, lease_expires_ms = ",
            now_ms!(),
            " + $1, claimed_by = $2"
        )
    };
}

const INSERT: &str =
    "INSERT INTO diagnosis_sims (diagnosis_id, key, scenario) VALUES ($1, $2, $3) \
     ON CONFLICT (diagnosis_id, key) DO NOTHING";

const CLAIM_KEY: Sql = sql!(
    claim_set!(),
    " WHERE diagnosis_id = $3 AND key = $4 AND ",
    claimable!(),
    " RETURNING id, attempt"
);

const CLAIM_NEXT: Sql = sql!(
    claim_set!(),
    " WHERE id = (SELECT id FROM diagnosis_sims WHERE ",
    claimable!(),
    " AND diagnosis_id IN (SELECT id FROM diagnoses WHERE status IN ('queued', 'running')) \
     ORDER BY id LIMIT 1 ",
    skip_locked!(),
    ") RETURNING id, attempt, diagnosis_id, scenario"
);

const STATES: Sql = sql!(
    "SELECT key, status, ",
    claimable!(),
    " AS claimable, attempt, CASE WHEN $2 THEN result END AS result, error \
     FROM diagnosis_sims WHERE diagnosis_id = $1"
);

const FINISH: Sql = sql!(
    "UPDATE diagnosis_sims SET status = 'done', progress = 1, result = $3, \
     lease_expires_ms = NULL, finished_at = ",
    now!(),
    " WHERE id = $1 AND attempt = $2 AND status = 'running'"
);

pub(crate) const CANCEL_OF: Sql = sql!(
    "UPDATE diagnosis_sims SET status = 'cancelled', lease_expires_ms = NULL, finished_at = ",
    now!(),
    " WHERE diagnosis_id = $1 AND status IN ('queued', 'running')"
);

/// The JSON an item's result is stored as.
pub fn encode(obs: &SimObservables) -> String {
    serde_json::to_string(obs).expect("observables serialise")
}

/// An item's result from its stored JSON (`null` as NaN).
pub fn decode(json: &str) -> Result<SimObservables, StoreError> {
    super::null_as_nan::from_str(json)
        .map_err(|e| StoreError::Corrupt(format!("diagnosis simulation result: {e}")))
}

/// The item key of `scenario`.
pub fn key_of(scenario: &Scenario) -> String {
    super::jobs::spec_hash(scenario)
}

/// Queues the scenarios of one batch of diagnosis `diagnosis_id`, (key, scenario JSON) each, in
/// one transaction; keys already there (done, running, queued) are left as they are. On
/// PostgreSQL the workers are notified on commit.
pub async fn insert_batch(
    store: &Store,
    diagnosis_id: i64,
    items: &[(String, String)],
) -> Result<(), StoreError> {
    let notify = store.dialect() == Dialect::Postgres;
    on_backend!(store, pool => {
        let mut tx = pool.begin().await?;
        for (key, scenario) in items {
            sqlx::query(INSERT)
                .bind(diagnosis_id)
                .bind(key)
                .bind(scenario)
                .execute(&mut *tx)
                .await?;
        }
        if notify {
            sqlx::query(super::jobs::NOTIFY).execute(&mut *tx).await?;
        }
        tx.commit().await?;
    });
    Ok(())
}

/// Where an item is, as its coordinator reads it.
#[derive(Debug, Clone, PartialEq)]
pub enum ItemState {
    /// Done, with its result when it was asked for.
    Done(Option<SimObservables>),
    /// Failed (or abandoned), with its message.
    Failed(String),
    /// Queued, or running under a lease that ran out: the coordinator may claim it.
    Claimable,
    /// Running under a live lease (another worker's, or one of this coordinator's threads').
    Held,
    /// Cancelled with its diagnosis.
    Cancelled,
}

#[derive(FromRow)]
struct StateRow {
    key: String,
    status: String,
    claimable: bool,
    attempt: i64,
    result: Option<String>,
    error: Option<String>,
}

/// Every item of diagnosis `diagnosis_id`: (key, state, attempt); the results of done items with
/// `with_results` (a coordinator polling its items reads each result once, [`result`]).
pub async fn states(
    store: &Store,
    diagnosis_id: i64,
    with_results: bool,
) -> Result<Vec<(String, ItemState, i64)>, StoreError> {
    let sql = STATES.pick(store);
    let rows: Vec<StateRow> = on_backend!(store, pool => {
        sqlx::query_as(sql).bind(diagnosis_id).bind(with_results).fetch_all(pool).await?
    });
    rows.into_iter()
        .map(|r| {
            let state = match (r.status.as_str(), r.result) {
                ("done", Some(json)) => ItemState::Done(Some(decode(&json)?)),
                ("done", None) => ItemState::Done(None),
                ("failed", _) => ItemState::Failed(r.error.unwrap_or_default()),
                ("cancelled", _) => ItemState::Cancelled,
                _ if r.claimable => ItemState::Claimable,
                _ => ItemState::Held,
            };
            Ok((r.key, state, r.attempt))
        })
        .collect()
}

/// The result of the done item `key` of diagnosis `diagnosis_id` (None: not done).
pub async fn result(
    store: &Store,
    diagnosis_id: i64,
    key: &str,
) -> Result<Option<SimObservables>, StoreError> {
    let json: Option<Option<String>> = on_backend!(store, pool => {
        sqlx::query_scalar(
            "SELECT result FROM diagnosis_sims \
             WHERE diagnosis_id = $1 AND key = $2 AND status = 'done'",
        )
        .bind(diagnosis_id)
        .bind(key)
        .fetch_optional(pool)
        .await?
    });
    match json {
        None => Ok(None),
        Some(Some(j)) => decode(&j).map(Some),
        Some(None) => Err(StoreError::Corrupt(format!(
            "diagnosis {diagnosis_id}: simulation {key} done without a result"
        ))),
    }
}

/// Fails the items abandoned [`MAX_ATTEMPTS`] times (their holders died each time).
async fn abandon(store: &Store) -> Result<(), StoreError> {
    let (sql, message) = (TABLE.abandon.pick(store), super::lease::abandoned_message());
    on_backend!(store, pool => {
        sqlx::query(sql).bind(MAX_ATTEMPTS).bind(&message).execute(pool).await?;
    });
    Ok(())
}

/// Claims the item `key` of diagnosis `diagnosis_id` for `terms` if it is claimable: (id,
/// attempt). None when it is done, failed, or held under a live lease.
pub async fn claim_key(
    store: &Store,
    terms: &LeaseTerms,
    diagnosis_id: i64,
    key: &str,
) -> Result<Option<(i64, i64)>, StoreError> {
    abandon(store).await?;
    let sql = CLAIM_KEY.pick(store);
    Ok(on_backend!(store, pool => {
        sqlx::query_as(sql)
            .bind(terms.millis())
            .bind(&terms.holder)
            .bind(diagnosis_id)
            .bind(key)
            .fetch_optional(pool)
            .await?
    }))
}

/// An item claimed by a helping worker.
#[derive(Debug, Clone)]
pub struct Claim {
    /// Row id.
    pub id: i64,
    /// The holder's token.
    pub attempt: i64,
    /// Its diagnosis.
    pub diagnosis_id: i64,
    /// What to simulate.
    pub scenario: Scenario,
}

#[derive(FromRow)]
struct ClaimRow {
    id: i64,
    attempt: i64,
    diagnosis_id: i64,
    scenario: String,
}

/// Claims the oldest claimable item of any queued or running diagnosis for `terms`; an item whose
/// scenario no longer reads is failed at once and its error returned.
pub async fn claim_next(store: &Store, terms: &LeaseTerms) -> Result<Option<Claim>, StoreError> {
    abandon(store).await?;
    let sql = CLAIM_NEXT.pick(store);
    let row: Option<ClaimRow> = on_backend!(store, pool => {
        sqlx::query_as(sql)
            .bind(terms.millis())
            .bind(&terms.holder)
            .fetch_optional(pool)
            .await?
    });
    let Some(r) = row else { return Ok(None) };
    match serde_json::from_str(&r.scenario) {
        Ok(scenario) => Ok(Some(Claim {
            id: r.id,
            attempt: r.attempt,
            diagnosis_id: r.diagnosis_id,
            scenario,
        })),
        Err(e) => {
            let e = StoreError::Corrupt(format!("diagnosis simulation {}: scenario: {e}", r.id));
            super::lease::fail(store, &TABLE, r.id, r.attempt, &format!("unreadable: {e}")).await?;
            Err(e)
        }
    }
}

/// Stores the result (JSON from [`encode`]) and marks the item done, if `attempt` still holds it.
pub async fn finish(
    store: &Store,
    id: i64,
    attempt: i64,
    result_json: &str,
) -> Result<bool, StoreError> {
    super::lease::fenced(
        store,
        &FINISH,
        id,
        attempt,
        super::lease::Extra::Text(result_json),
    )
    .await
}

/// How many simulations of a diagnosis are in each state, as `GET /api/diagnoses/{id}` shows.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, utoipa::ToSchema)]
pub struct SimCounts {
    /// Waiting for a worker.
    pub queued: i64,
    /// Claimed by a worker.
    pub running: i64,
    /// With their result.
    pub done: i64,
    /// Failed.
    pub failed: i64,
    /// Cancelled with their diagnosis.
    pub cancelled: i64,
}

/// The [`SimCounts`] of diagnosis `diagnosis_id`.
pub async fn counts(store: &Store, diagnosis_id: i64) -> Result<SimCounts, StoreError> {
    let rows: Vec<(String, i64)> = on_backend!(store, pool => {
        sqlx::query_as(
            "SELECT status, COUNT(*) FROM diagnosis_sims WHERE diagnosis_id = $1 GROUP BY status",
        )
        .bind(diagnosis_id)
        .fetch_all(pool)
        .await?
    });
    let mut c = SimCounts::default();
    for (status, n) in rows {
        match status.as_str() {
            "queued" => c.queued += n,
            "running" => c.running += n,
            "done" => c.done += n,
            "cancelled" => c.cancelled += n,
            _ => c.failed += n,
        }
    }
    Ok(c)
}

/// The done items of diagnosis `diagnosis_id` by the worker that ran them (`claimed_by`).
pub async fn done_by_holder(
    store: &Store,
    diagnosis_id: i64,
) -> Result<Vec<(String, i64)>, StoreError> {
    Ok(on_backend!(store, pool => {
        sqlx::query_as(
            "SELECT COALESCE(claimed_by, ''), COUNT(*) FROM diagnosis_sims \
             WHERE diagnosis_id = $1 AND status = 'done' GROUP BY claimed_by ORDER BY 1",
        )
        .bind(diagnosis_id)
        .fetch_all(pool)
        .await?
    }))
}
