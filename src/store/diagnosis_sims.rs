//! The simulations of a diagnosis as leased work items (`diagnosis_sims`), so that every worker of
//! a cluster helps one diagnosis: the statements of [`super::sims`] on this table, with each
//! done item's result read as [`SimObservables`].
//!
//! A done item's `result` is its [`SimObservables`] as JSON; a NaN (written as `null`) reads back
//! as NaN ([`super::null_as_nan`]). Whoever ran it, the coordinator uses the value read back from
//! this JSON ([`decode`]), so a resumed diagnosis computes exactly what an uninterrupted one does.

use super::lease::{LeaseTerms, WorkTable};
use super::sims::{self, sim_table, SimTable};
use super::{Store, StoreError};
use crate::diagnosis::SimObservables;

pub use super::sims::{key_of, Claim, SimCounts};

/// The statements of `diagnosis_sims`.
pub const SIMS: SimTable = sim_table!("diagnosis_sims", "diagnosis_id", "diagnoses", "diagnosis");

/// The leased-work statements of `diagnosis_sims` (renew, progress, release, fail, cancel,
/// abandon; the claims are [`super::sims`]'s).
pub const TABLE: WorkTable = SIMS.work;

/// Where an item is, its result read as observables.
pub type ItemState = sims::ItemState<SimObservables>;

/// The JSON an item's result is stored as.
pub fn encode(obs: &SimObservables) -> String {
    serde_json::to_string(obs).expect("observables serialise")
}

/// An item's result from its stored JSON (`null` as NaN).
pub fn decode(json: &str) -> Result<SimObservables, StoreError> {
    super::null_as_nan::from_str(json)
        .map_err(|e| StoreError::Corrupt(format!("diagnosis simulation result: {e}")))
}

/// Queues one batch of diagnosis `diagnosis_id` ([`sims::insert_batch`]).
pub async fn insert_batch(
    store: &Store,
    diagnosis_id: i64,
    items: &[(String, String)],
) -> Result<(), StoreError> {
    sims::insert_batch(store, &SIMS, diagnosis_id, items).await
}

/// Every item of diagnosis `diagnosis_id` ([`sims::states`]), results decoded.
pub async fn states(
    store: &Store,
    diagnosis_id: i64,
    with_results: bool,
) -> Result<Vec<(String, ItemState, i64)>, StoreError> {
    sims::states(store, &SIMS, diagnosis_id, with_results)
        .await?
        .into_iter()
        .map(|(key, state, attempt)| Ok((key, state.try_map(|json| decode(&json))?, attempt)))
        .collect()
}

/// Claims the oldest claimable item of any queued or running diagnosis ([`sims::claim_next`]).
pub async fn claim_next(store: &Store, terms: &LeaseTerms) -> Result<Option<Claim>, StoreError> {
    sims::claim_next(store, &SIMS, terms).await
}

/// Stores an item's result ([`sims::finish`]).
pub async fn finish(
    store: &Store,
    id: i64,
    attempt: i64,
    result_json: &str,
) -> Result<bool, StoreError> {
    sims::finish(store, &SIMS, id, attempt, result_json).await
}

/// The [`SimCounts`] of diagnosis `diagnosis_id`.
pub async fn counts(store: &Store, diagnosis_id: i64) -> Result<SimCounts, StoreError> {
    sims::counts(store, &SIMS, diagnosis_id).await
}

/// The done items of diagnosis `diagnosis_id` by the worker that ran them.
pub async fn done_by_holder(
    store: &Store,
    diagnosis_id: i64,
) -> Result<Vec<(String, i64)>, StoreError> {
    sims::done_by_holder(store, &SIMS, diagnosis_id).await
}
