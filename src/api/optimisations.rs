//! `/api/optimisations`: lug section optimisation studies (issue 15), queued in the store and run
//! by the same workers as jobs and diagnoses; each candidate simulation is an item of
//! `optimisation_sims` that any worker of the cluster claims, so every worker helps one study.
//!
//! The body is the study spec of `lugdem optimise` (scenario, objective, family, search,
//! confirmation; see [`crate::optimise::spec`]), checked completely before it is queued: the
//! spec's own rules (each refusal naming its path: `search.budget`, `family.bounds.height_m`,
//! `scenario.wheel.pull_n`), the service's ceilings for the scenario, and a cap on the
//! simulations the study may run. Once done, the study's report is study.json (schema
//! `lugdem.optimise/1`); its page, candidates.csv and plots are served beside it, and one call
//! stores the best section as a lug.

use axum::extract::rejection::{JsonRejection, PathRejection, QueryRejection};
use axum::extract::{Path, Query, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Deserialize;
use serde_json::Value;

use super::error::ApiError;
use super::jobs::within_service;
use super::lugs::NewLug;
use super::page::{PageQuery, Paged};
use super::AppState;
use crate::optimise::spec::{self, StudySpec};
use crate::optimise::study::StudyResult;
use crate::store::optimisations::OPTIMISATIONS;
use crate::store::studies::{self, Study};
use crate::store::{lugs, StoreError};

/// Most simulations one study may run (search budget, built-ins and confirmation).
pub const MAX_SIMULATIONS: usize = 5_000;

fn refuse(e: spec::StudySpecError) -> ApiError {
    ApiError::invalid("invalid_optimisation", e.message, e.field)
}

/// The checked study, as stored: its scenario within the service's ceilings, its simulations
/// under [`MAX_SIMULATIONS`].
fn checked(body: Value, s: &AppState) -> Result<StudySpec, ApiError> {
    let study = spec::parse(body).map_err(refuse)?;
    spec::check(&study).map_err(refuse)?;
    within_service(&study.scenario, &s.ceilings)
        .map_err(|r| ApiError::invalid(r.code, r.message, Some(format!("scenario.{}", r.field))))?;
    let most = study.config.max_simulations();
    if most > MAX_SIMULATIONS {
        return Err(ApiError::invalid(
            "out_of_range",
            format!(
                "this study may run up to {most} simulations (budget, the built-ins on beds_max \
                 beds, the confirmation); the service takes at most {MAX_SIMULATIONS}"
            ),
            Some("search.budget".into()),
        ));
    }
    Ok(study)
}

fn study_id(p: Result<Path<i64>, PathRejection>) -> Result<i64, ApiError> {
    p.map(|Path(id)| id)
        .map_err(|_| ApiError::not_found("optimisation"))
}

async fn find(s: &AppState, id: i64) -> Result<Study, ApiError> {
    studies::get(&s.store, &OPTIMISATIONS, id)
        .await?
        .ok_or_else(|| ApiError::not_found("optimisation"))
}

/// The scenario and result of a done study (404 while it is not done).
async fn done(s: &AppState, id: i64) -> Result<(StudySpecReport, Value), ApiError> {
    let study = find(s, id).await?;
    let report = study
        .report
        .ok_or_else(|| ApiError::not_found("report (the optimisation is not done)"))?;
    Ok((read_report(id, &report)?, report))
}

/// Reads study.json of study `id` (a NaN was written as `null`).
fn read_report(id: i64, report: &Value) -> Result<StudySpecReport, ApiError> {
    crate::store::null_as_nan::from_str(&report.to_string())
        .map_err(|e| ApiError::from(StoreError::Corrupt(format!("optimisation {id}: {e}"))))
}

/// The parts of study.json the pages are drawn from.
#[derive(Deserialize)]
struct StudySpecReport {
    scenario: crate::wheel::spec::Scenario,
    result: StudyResult,
}

/// `POST /api/optimisations` → 202 {id, status: "queued", progress, …}.
#[utoipa::path(post, path = "/api/optimisations", tag = "optimisations",
    request_body(content = Object, description = "A study spec, as `lugdem optimise` reads it: {scenario, objective, pareto, family, search, confirm_beds}, every key optional"),
    summary = "Queue a lug section optimisation study",
    responses((status = 202, body = Study), (status = 422, body = super::error::ErrorBody), (status = 429, body = super::error::ErrorBody)))]
pub async fn create(
    State(s): State<AppState>,
    body: Result<Json<Value>, JsonRejection>,
) -> Result<Response, ApiError> {
    let body: Value = super::error::object_body(body)?;
    let study = checked(body, &s)?;
    if crate::store::lease::queued_count(&s.store, &OPTIMISATIONS.work).await? + 1
        > s.queue_capacity
    {
        let mut r = ApiError::too_busy().into_response();
        r.headers_mut()
            .insert(header::RETRY_AFTER, "30".parse().expect("valid header"));
        return Ok(r);
    }
    let request = serde_json::to_value(&study).expect("study serialises");
    let d = studies::submit(&s.store, &OPTIMISATIONS, &request).await?;
    s.wake.notify_waiters();
    Ok((StatusCode::ACCEPTED, Json(d)).into_response())
}

/// `GET /api/optimisations?limit=&after=`: the studies by id, without reports, a page at a time.
#[utoipa::path(get, path = "/api/optimisations", tag = "optimisations", params(PageQuery),
    summary = "List the optimisation studies (a page at a time), without their reports",
    responses((status = 200, body = [Study], headers(("link" = String, description = "`</api/optimisations?after=N&limit=M>; rel=\"next\"` when the page is full"))),
        (status = 422, body = super::error::ErrorBody)))]
pub async fn list(
    State(s): State<AppState>,
    q: Result<Query<PageQuery>, QueryRejection>,
) -> Result<Paged<Study>, ApiError> {
    let Query(q) = q.map_err(ApiError::from_query)?;
    let page = q.page()?;
    let rows = studies::list(&s.store, &OPTIMISATIONS, page.after, page.limit).await?;
    Ok(Paged::new(rows, page, "/api/optimisations", &[], |d| d.id))
}

/// `GET /api/optimisations/{id}`: status, progress, simulations by state, and study.json once
/// done.
#[utoipa::path(get, path = "/api/optimisations/{id}", tag = "optimisations", params(("id" = i64, Path)),
    summary = "A study's status, progress and simulations, with study.json once done",
    responses((status = 200, body = Study), (status = 404, body = super::error::ErrorBody)))]
pub async fn get_one(
    State(s): State<AppState>,
    p: Result<Path<i64>, PathRejection>,
) -> Result<Json<Study>, ApiError> {
    let id = study_id(p)?;
    Ok(Json(find(&s, id).await?))
}

/// `GET /api/optimisations/{id}/files/{name}`: `report.html`, `candidates.csv`, `study.json` or
/// `plots/<stem>.svg` of a done study, as `lugdem optimise` writes them.
#[utoipa::path(get, path = "/api/optimisations/{id}/files/{name}", tag = "optimisations",
    params(("id" = i64, Path), ("name" = String, Path, description = "report.html, candidates.csv, study.json, or plots/pareto.svg, plots/objective_vs_<parameter>.svg")),
    summary = "A done study's report page, candidates.csv, study.json or a plot",
    responses((status = 200, description = "the file (text/html, text/csv, application/json or image/svg+xml)"), (status = 404, body = super::error::ErrorBody)))]
pub async fn file(
    State(s): State<AppState>,
    p: Result<Path<(i64, String)>, PathRejection>,
) -> Result<Response, ApiError> {
    let (id, name) = p
        .map(|Path(x)| x)
        .map_err(|_| ApiError::not_found("optimisation"))?;
    let (read, report) = done(&s, id).await?;
    let title = crate::artefacts::optimise::title(&read.scenario, read.result.config.objective);
    let text = crate::artefacts::optimise::study_file(
        &read.result,
        &report,
        read.scenario.wheel.rim_radius_m,
        &title,
        &name,
    )
    .map_err(|e| ApiError::from(StoreError::Corrupt(format!("optimisation {id}: {e:#}"))))?
    .ok_or_else(|| ApiError::not_found("file"))?;
    let kind = match name.rsplit('.').next() {
        Some("html") => "text/html; charset=utf-8",
        Some("csv") => "text/csv; charset=utf-8",
        Some("json") => "application/json",
        _ => "image/svg+xml",
    };
    Ok(([(header::CONTENT_TYPE, kind)], text).into_response())
}

/// Body of `POST /api/optimisations/{id}/lug`.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SaveBest {
    /// The new lug's name (the lugs' name rule).
    pub name: String,
    /// Free text, up to 1,000 characters (default: which study and objective it came from).
    #[serde(default)]
    pub description: Option<String>,
}

/// `POST /api/optimisations/{id}/lug` → 201 with the stored lug: the study's best section, under
/// the name given, ready for jobs and sweeps (409 when the study is not done or found no best, or
/// the name is taken).
#[utoipa::path(post, path = "/api/optimisations/{id}/lug", tag = "optimisations", params(("id" = i64, Path)),
    request_body = SaveBest,
    summary = "Store a done study's best section as a lug",
    responses((status = 201, body = lugs::Lug), (status = 404, body = super::error::ErrorBody), (status = 409, body = super::error::ErrorBody), (status = 422, body = super::error::ErrorBody)))]
pub async fn save_best(
    State(s): State<AppState>,
    p: Result<Path<i64>, PathRejection>,
    body: Result<Json<Value>, JsonRejection>,
) -> Result<(StatusCode, Json<lugs::Lug>), ApiError> {
    let id = study_id(p)?;
    let req: SaveBest = super::error::object_body(body)?;
    let study = find(&s, id).await?;
    let Some(report) = study.report else {
        return Err(ApiError::conflict(
            format!(
                "optimisation {id} is {}: only a done study has a best section",
                study.status
            ),
            None,
        ));
    };
    let read = read_report(id, &report)?;
    let (Some(vertices), Some(best)) = (&read.result.best_vertices_m, &read.result.best) else {
        return Err(ApiError::conflict(
            format!("optimisation {id} found no best section (no candidate survived)"),
            None,
        ));
    };
    let description = req.description.unwrap_or_else(|| {
        format!(
            "best section ({best}) of optimisation study {id}, objective {}",
            read.result.config.objective.key()
        )
    });
    let new = NewLug {
        name: req.name,
        vertices_m: vertices.clone(),
        description,
    };
    let shape = super::lugs::checked(&new, "")?;
    let lug = lugs::insert(&s.store, &shape, &new.description).await?;
    Ok((StatusCode::CREATED, Json(lug)))
}

/// `DELETE /api/optimisations/{id}`: cancels a queued or running study and its simulations.
#[utoipa::path(delete, path = "/api/optimisations/{id}", tag = "optimisations",
    summary = "Cancel a queued or running optimisation study", params(("id" = i64, Path)),
    responses((status = 200, body = Study), (status = 404, body = super::error::ErrorBody), (status = 409, body = super::error::ErrorBody)))]
pub async fn cancel(
    State(s): State<AppState>,
    p: Result<Path<i64>, PathRejection>,
) -> Result<Json<Study>, ApiError> {
    let id = study_id(p)?;
    let d = find(&s, id).await?;
    if !studies::cancel(&s.store, &OPTIMISATIONS, id).await? {
        return Err(ApiError::conflict(
            format!("optimisation {id} has already ended ({})", d.status),
            None,
        ));
    }
    Ok(Json(find(&s, id).await?))
}
