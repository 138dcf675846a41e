//! Diagnoses: sim-to-real gap diagnoses queued in the database and claimed by the same workers as
//! jobs, under the same lease and fencing ([`super::lease`]). The report is written once: `finish`
//! needs the current attempt of a running diagnosis and sets the report and `done` in one
//! statement.

use serde::Serialize;
use serde_json::Value;
use sqlx::FromRow;

use super::jobs::status_of;
use super::lease::{fenced, work_table, Extra, LeaseTerms, WorkTable};
use super::status::Status;
use super::{on_backend, sql, Dialect, Sql, Store, StoreError};

/// A diagnosis as the API shows it.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Diagnosis {
    /// Row id.
    pub id: i64,
    /// Where it is in its life.
    pub status: Status,
    /// Fraction of the planned simulations done, 0 to 1.
    pub progress: f64,
    /// Why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Times (UTC, ISO 8601).
    pub created_at: String,
    /// See `created_at`.
    pub started_at: Option<String>,
    /// See `created_at`.
    pub finished_at: Option<String>,
    /// Claims so far.
    pub attempts: i64,
    /// Its simulations on the shared queue, by state (`GET /api/diagnoses/{id}` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub simulations: Option<super::diagnosis_sims::SimCounts>,
    /// The report (schema `lugdem.diagnosis/1`) once done.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Object)]
    pub report: Option<Value>,
}

#[derive(FromRow)]
struct Row {
    id: i64,
    status: String,
    progress: f64,
    error: Option<String>,
    report: Option<String>,
    created_at: String,
    started_at: Option<String>,
    finished_at: Option<String>,
    attempt: i64,
    request: String,
}

impl Row {
    fn into_diagnosis(self) -> Result<(Diagnosis, String), StoreError> {
        let report = self
            .report
            .map(|r| {
                serde_json::from_str(&r)
                    .map_err(|e| StoreError::Corrupt(format!("diagnosis {}: report: {e}", self.id)))
            })
            .transpose()?;
        Ok((
            Diagnosis {
                id: self.id,
                status: status_of(&format!("diagnosis {}", self.id), &self.status)?,
                progress: self.progress,
                error: self.error,
                created_at: self.created_at,
                started_at: self.started_at,
                finished_at: self.finished_at,
                attempts: self.attempt,
                simulations: None,
                report,
            },
            self.request,
        ))
    }
}

/// The columns of [`Row`].
macro_rules! columns {
    () => {
        "id, status, progress, error, report, created_at, started_at, finished_at, attempt, request"
    };
}

/// The leased-work statements of `diagnoses` (see [`super::lease`]).
pub const TABLE: WorkTable = work_table!("diagnoses", columns!());

/// Queues a diagnosis of `request` (JSON {measured, settings}, already validated).
pub async fn submit(store: &Store, request: &Value) -> Result<Diagnosis, StoreError> {
    let json = request.to_string();
    let notify = store.dialect() == Dialect::Postgres;
    let row: Row = on_backend!(store, pool => {
        let mut tx = pool.begin().await?;
        let row: Row = sqlx::query_as(concat!(
            "INSERT INTO diagnoses (request) VALUES ($1) RETURNING ",
            columns!()
        ))
        .bind(&json)
        .fetch_one(&mut *tx)
        .await?;
        if notify {
            sqlx::query(super::jobs::NOTIFY).execute(&mut *tx).await?;
        }
        tx.commit().await?;
        row
    });
    Ok(row.into_diagnosis()?.0)
}

/// The diagnosis of `id`, with the counts of its simulations by state.
pub async fn get(store: &Store, id: i64) -> Result<Option<Diagnosis>, StoreError> {
    let row: Option<Row> = on_backend!(store, pool => {
        sqlx::query_as(concat!("SELECT ", columns!(), " FROM diagnoses WHERE id = $1"))
            .bind(id)
            .fetch_optional(pool)
            .await?
    });
    let Some((mut d, _)) = row.map(Row::into_diagnosis).transpose()? else {
        return Ok(None);
    };
    d.simulations = Some(super::diagnosis_sims::counts(store, id).await?);
    Ok(Some(d))
}

/// At most `limit` diagnoses by id, those after the id `after` (keyset pagination), without
/// their reports.
pub async fn list(
    store: &Store,
    after: Option<i64>,
    limit: i64,
) -> Result<Vec<Diagnosis>, StoreError> {
    let rows: Vec<Row> = on_backend!(store, pool => {
        sqlx::query_as(
            "SELECT id, status, progress, error, NULL AS report, created_at, started_at, \
             finished_at, attempt, '' AS request FROM diagnoses \
             WHERE ($1 IS NULL OR id > $1) ORDER BY id LIMIT $2",
        )
        .bind(after)
        .bind(limit)
        .fetch_all(pool)
        .await?
    });
    rows.into_iter()
        .map(|r| r.into_diagnosis().map(|(d, _)| d))
        .collect()
}

/// A claimed diagnosis: its id, the attempt fencing the worker's writes, and its request.
#[derive(Debug, Clone)]
pub struct Claim {
    /// Row id.
    pub id: i64,
    /// The holder's token.
    pub attempt: i64,
    /// The request as submitted.
    pub request: Value,
}

/// Claims the oldest claimable diagnosis for `terms` (see [`super::lease`]); a claimed row that
/// no longer reads is failed at once, naming why, and its error returned.
pub async fn claim_next(store: &Store, terms: &LeaseTerms) -> Result<Option<Claim>, StoreError> {
    let Some(row) = super::lease::claim::<Row>(store, &TABLE, terms).await? else {
        return Ok(None);
    };
    let (id, attempt) = (row.id, row.attempt);
    let read = row.into_diagnosis().and_then(|(_, request)| {
        serde_json::from_str(&request)
            .map_err(|e| StoreError::Corrupt(format!("diagnosis {id}: request: {e}")))
    });
    match read {
        Ok(request) => Ok(Some(Claim {
            id,
            attempt,
            request,
        })),
        Err(e) => {
            super::lease::fail(store, &TABLE, id, attempt, &format!("unreadable: {e}")).await?;
            Err(e)
        }
    }
}

const FINISH: Sql = sql!(
    "UPDATE diagnoses SET status = 'done', progress = 1, report = $3, lease_expires_ms = NULL, \
     finished_at = ",
    now!(),
    " WHERE id = $1 AND attempt = $2 AND status = 'running'"
);

/// Stores the report and marks the diagnosis done, in one statement, if `attempt` still holds it;
/// otherwise nothing changes (a late worker cannot overwrite the first report).
pub async fn finish(
    store: &Store,
    id: i64,
    attempt: i64,
    report_json: &str,
) -> Result<bool, StoreError> {
    fenced(store, &FINISH, id, attempt, Extra::Text(report_json)).await
}

/// Cancels a queued or running diagnosis and, in the same transaction, its queued and running
/// simulations ([`super::diagnosis_sims`]: a helper running one sees its lease lost and stops);
/// false if the diagnosis had already ended (or does not exist).
pub async fn cancel(store: &Store, id: i64) -> Result<bool, StoreError> {
    let (cancel, items) = (
        TABLE.cancel.pick(store),
        super::diagnosis_sims::CANCEL_OF.pick(store),
    );
    Ok(on_backend!(store, pool => {
        let mut tx = pool.begin().await?;
        let n = sqlx::query(cancel).bind(id).execute(&mut *tx).await?.rows_affected();
        if n == 1 {
            sqlx::query(items).bind(id).execute(&mut *tx).await?;
        }
        tx.commit().await?;
        n == 1
    }))
}
