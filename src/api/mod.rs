//! The HTTP API (axum): JSON in and out, SI units in the field names.
//!
//! * `GET /healthz`
//! * `GET /api/lugs?limit=&after=`, `POST /api/lugs` {name, vertices_m, description?}, `GET /api/lugs/{id}`,
//!   `DELETE /api/lugs/{id}` (a lug no job uses), `GET /api/lugs/{id}/preview.svg`
//! * `POST /api/jobs?dry_run=` {lug_id | lug: {name, vertices_m}, preset?, wheel?, soil?,
//!   contact_model?, duration_s?, seed?, replicates?} → 202 (one job per replicate bed,
//!   `job_ids`; a new inline lug stored with them);
//!   `GET /api/jobs?status=&lug_id=&limit=&after=`, `GET /api/jobs/{id}`, `DELETE /api/jobs/{id}`,
//!   `GET /api/jobs/{id}/result`, `GET /api/jobs/{id}/lug_forces.csv`,
//!   `GET /api/jobs/{id}/plots/{name}.svg`, `GET /api/jobs/{id}/bed_after.svg`
//! * `GET /api/presets`: every preset's full scenario
//! * `GET /api/figures`: the figures (key, label, units, direction) the comparison, the
//!   objectives and the pages use
//! * `GET /api/comparison?condition=|job_id=|preset=&vertical_load_n=&pull_n=[&rank_by=]` as
//!   JSON, CSV or HTML: one condition's lugs compared over their replicate beds (means, 95 %
//!   intervals, groups, ranks, differences from the best), or the list of the conditions the
//!   filters match; `GET /api/comparison/plot.svg?…` its bars with 95 % whiskers
//! * `POST /api/sweeps` {lug_ids, pulls_n, replicates?, …} → 202 {id, job_ids, condition_keys,
//!   queued}; `GET /api/sweeps?limit=&after=`, `GET /api/sweeps/{id}` (jobs with replicate and bed,
//!   counts by status, progress, condition keys, curves), `DELETE /api/sweeps/{id}` (cancels its
//!   queued and running jobs that no other sweep holds)
//! * the studies, one API for every kind ([`studies`]): `POST /api/diagnoses` {measured,
//!   settings?} and `POST /api/optimisations` {scenario?, objective?, pareto?, family?, search?,
//!   confirm_beds?} → 202; `GET /api/{diagnoses,optimisations}?limit=&after=` (each with its
//!   summary and verdict line), `GET …/{id}` (status, progress, simulations, summary, verdict,
//!   the report once done), `DELETE …/{id}`, `GET …/{id}/files/{name}` (`request.json`; a
//!   diagnosis's report.html and report.json, a study's report.html, candidates.csv, study.json,
//!   plots/*.svg); `GET /api/diagnoses/{id}/report.html`; `POST /api/optimisations/{id}/lug`
//!   {name, description?} (the best section stored as a lug); `POST /api/soiltests` {test,
//!   soil, beds?, shear?, bevameter?, repose?, density?} → 202, a virtual soil test with the same
//!   routes (files: report.html, result.json, the test's CSV and plots/*.svg)
//! * `/` the browser form (`static/`, compiled in); `/docs` the guide (`static/docs/*.md`)
//!
//! Bodies are limited to 64 KiB (a diagnosis's to 1 MiB); bad input is a 4xx with
//! `{"error": {"code", "message", "field"}}`. Lists are pages of at most 1,000 rows by id, with a
//! `Link: <…>; rel="next"` header when there may be more. Runs beyond the operator's ceilings
//! ([`crate::wheel::cost::Ceilings`]) are refused at submission.
//! With `LUGDEM_API_TOKEN` set, writes need `Authorization: Bearer <token>`.

pub mod auth;
pub mod cancel;
pub mod comparison;
pub mod diagnoses;
pub mod docs;
pub mod error;
pub mod figures;
pub mod jobs;
pub mod lugs;
pub mod openapi;
pub mod optimisations;
pub mod page;
pub mod presets;
pub mod queue_room;
pub mod serve;
pub mod soiltests;
pub mod static_files;
pub mod studies;
pub mod sweep_cancel;
pub mod sweeps;

use std::sync::Arc;

use axum::extract::DefaultBodyLimit;
use axum::routing::get;
use axum::{Json, Router};
use serde_json::json;
use tokio::sync::Notify;

use crate::store::Store;
use crate::wheel::cost::Ceilings;
use diagnoses::Diagnoses;
use error::ApiError;
use optimisations::Optimisations;
use soiltests::SoilTests;

/// Largest request body (bytes).
pub const BODY_LIMIT: usize = 64 * 1024;
/// Largest body of `POST /api/diagnoses` (a measured data set may hold many force samples).
pub const DIAGNOSIS_BODY_LIMIT: usize = 1024 * 1024;

/// What the handlers share.
#[derive(Clone)]
pub struct AppState {
    /// The store.
    pub store: Store,
    /// Woken when a job is queued.
    pub wake: Arc<Notify>,
    /// Most jobs that may wait in the queue before submissions get 429.
    pub queue_capacity: i64,
    /// When set, writes need `Authorization: Bearer <token>`.
    pub api_token: Option<String>,
    /// The most a submitted run may cost (discs, cells, steps, simulated time, memory); a run
    /// above one is refused with 422 `out_of_range` naming the field that drives it.
    pub ceilings: Ceilings,
}

/// The router.
pub fn app(state: AppState) -> Router {
    Router::new()
        .route("/healthz", get(|| async { Json(json!({"status": "ok"})) }))
        .route("/api/lugs", get(lugs::list).post(lugs::create))
        .route("/api/lugs/{id}", get(lugs::get_one).delete(lugs::delete))
        .route("/api/lugs/{id}/preview.svg", get(lugs::preview))
        .route("/api/jobs", get(jobs::list).post(jobs::create))
        .route("/api/jobs/{id}", get(jobs::get_one).delete(jobs::cancel))
        .route("/api/jobs/{id}/result", get(jobs::result))
        .route("/api/jobs/{id}/lug_forces.csv", get(jobs::lug_forces_csv))
        .route("/api/jobs/{id}/plots/{file}", get(jobs::plot))
        .route("/api/jobs/{id}/bed_after.svg", get(jobs::bed_after))
        .route("/api/presets", get(presets::list))
        .route("/api/figures", get(figures::list))
        .route("/api/comparison", get(comparison::comparison))
        .route("/api/comparison/plot.svg", get(comparison::plot))
        .route(
            "/api/comparison/range",
            axum::routing::post(comparison::range::compare),
        )
        .route("/api/sweeps", get(sweeps::list).post(sweeps::create))
        .route(
            "/api/sweeps/{id}",
            get(sweeps::get_one).delete(sweep_cancel::cancel),
        )
        .merge(studies::routes::<Diagnoses>())
        .merge(studies::routes::<Optimisations>())
        .merge(studies::routes::<SoilTests>())
        .route(
            "/api/optimisations/{id}/lug",
            axum::routing::post(optimisations::save_best),
        )
        .merge(openapi::routes())
        .merge(static_files::routes())
        .merge(docs::routes())
        // every answer is the JSON error shape, the router's own too
        .fallback(|| async { ApiError::not_found("route") })
        .method_not_allowed_fallback(|| async { ApiError::method_not_allowed() })
        .layer(DefaultBodyLimit::max(BODY_LIMIT))
        .layer(tower_http::trace::TraceLayer::new_for_http())
        .layer(axum::middleware::from_fn_with_state(
            state.clone(),
            auth::require_token,
        ))
        .with_state(state)
}
