//! Diagnoses: sim-to-real gap diagnoses queued in the database and claimed by the same workers as
//! jobs, under the same lease and fencing ([`super::lease`]): the statements of
//! [`super::studies`] on `diagnoses`, their simulations in `diagnosis_sims`
//! ([`super::diagnosis_sims`]).

use serde_json::Value;

use super::lease::{LeaseTerms, WorkTable};
use super::studies::{self, study_table, StudyTable};
use super::{Store, StoreError};

pub use super::studies::Claim;

/// A diagnosis as the API shows it.
pub type Diagnosis = studies::Study;

/// The statements of `diagnoses`.
pub const DIAGNOSES: StudyTable =
    study_table!("diagnoses", "diagnosis", &super::diagnosis_sims::SIMS);

/// The leased-work statements of `diagnoses` (see [`super::lease`]).
pub const TABLE: WorkTable = DIAGNOSES.work;

/// Queues a diagnosis of `request` (JSON {measured, settings}, already validated).
pub async fn submit(store: &Store, request: &Value) -> Result<Diagnosis, StoreError> {
    studies::submit(store, &DIAGNOSES, request).await
}

/// The diagnosis of `id`, with the counts of its simulations by state.
pub async fn get(store: &Store, id: i64) -> Result<Option<Diagnosis>, StoreError> {
    studies::get(store, &DIAGNOSES, id).await
}

/// At most `limit` diagnoses by id after `after`, without their reports.
pub async fn list(
    store: &Store,
    after: Option<i64>,
    limit: i64,
) -> Result<Vec<Diagnosis>, StoreError> {
    studies::list(store, &DIAGNOSES, after, limit).await
}

/// Claims the oldest claimable diagnosis for `terms`.
pub async fn claim_next(store: &Store, terms: &LeaseTerms) -> Result<Option<Claim>, StoreError> {
    studies::claim_next(store, &DIAGNOSES, terms).await
}

/// Stores the report and marks the diagnosis done, if `attempt` still holds it.
pub async fn finish(
    store: &Store,
    id: i64,
    attempt: i64,
    report_json: &str,
) -> Result<bool, StoreError> {
    studies::finish(store, &DIAGNOSES, id, attempt, report_json).await
}

/// Cancels a queued or running diagnosis and its queued and running simulations, in one
/// transaction; false if it had already ended (or does not exist).
pub async fn cancel(store: &Store, id: i64) -> Result<bool, StoreError> {
    studies::cancel(store, &DIAGNOSES, id).await
}
