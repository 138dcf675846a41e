//! `/api/sweeps`: lug sections × pulls as one request; its jobs run on the same queue, and the
//! sweep reports each job's status and, as they finish, the pull–slip and sinkage–pull curves. A
//! job whose wheel could not hold its pull is done, not failed: its point says `pull_held: false`,
//! and each curve gives the largest pull its lug held.

use axum::extract::rejection::{JsonRejection, PathRejection};
use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use super::error::ApiError;
use super::jobs::{api_field, lug_spec, queue_full, scenario_for, RunFields};
use super::AppState;
use crate::store::{sweeps, Status};
use crate::wheel::sweep;

/// Most jobs one sweep may create.
pub const MAX_SWEEP_JOBS: usize = 100;

/// Body of `POST /api/sweeps`.
#[derive(Debug, Deserialize, Serialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NewSweep {
    /// Lug sections.
    pub lug_ids: Vec<i64>,
    /// Pulls (N).
    pub pulls_n: Vec<f64>,
    /// As for a job.
    #[serde(default)]
    pub preset: Option<String>,
    /// As for a job.
    #[serde(default)]
    #[schema(value_type = Option<Object>)]
    pub wheel: Option<Value>,
    /// As for a job.
    #[serde(default)]
    #[schema(value_type = Option<Object>)]
    pub soil: Option<Value>,
    /// As for a job.
    #[serde(default)]
    pub contact_model: Option<String>,
    /// As for a job.
    #[serde(default)]
    pub duration_s: Option<f64>,
    /// As for a job.
    #[serde(default)]
    pub seed: Option<u64>,
}

/// `POST /api/sweeps` → 202 {id, job_ids}.
#[utoipa::path(post, path = "/api/sweeps", request_body = NewSweep, tag = "sweeps", responses((status = 202, description = "{id, job_ids}", body = Object), (status = 422, body = super::error::ErrorBody), (status = 429, body = super::error::ErrorBody)))]
pub async fn create(
    State(s): State<AppState>,
    body: Result<Json<serde_json::Value>, JsonRejection>,
) -> Result<Response, ApiError> {
    let new: NewSweep = super::error::object_body(body)?;
    if new.lug_ids.is_empty() {
        return Err(ApiError::invalid(
            "invalid_field",
            "give at least one lug",
            Some("lug_ids".into()),
        ));
    }
    if new.pulls_n.is_empty() {
        return Err(ApiError::invalid(
            "invalid_field",
            "give at least one pull",
            Some("pulls_n".into()),
        ));
    }
    let count = new.lug_ids.len() * new.pulls_n.len();
    if count > MAX_SWEEP_JOBS {
        return Err(ApiError::invalid(
            "out_of_range",
            format!("a sweep may have at most {MAX_SWEEP_JOBS} jobs, this one has {count}"),
            Some("pulls_n".into()),
        ));
    }
    // the base: the first lug with the run options, checked against the service's limits; every
    // point keeps its soil, run and wheel but for the pull, so the limits hold for each
    let fields = RunFields {
        preset: new.preset.as_deref(),
        wheel: new.wheel.as_ref(),
        soil: new.soil.as_ref(),
        contact_model: new.contact_model.as_deref(),
        duration_s: new.duration_s,
        seed: new.seed,
        pull_n: Some(new.pulls_n[0]),
    };
    let base = scenario_for(&s, new.lug_ids[0], &fields, "lug_ids[0]").await?;
    let mut items = Vec::with_capacity(count);
    for (li, &lug_id) in new.lug_ids.iter().enumerate() {
        let lug_field = format!("lug_ids[{li}]");
        let lug = lug_spec(&s, lug_id, &lug_field).await?;
        // one lug at a time, so that an error names the lug it comes from
        let points =
            sweep::points(&base, std::slice::from_ref(&lug), &new.pulls_n).map_err(|e| {
                let field = e.field().map(|f| match f.as_str() {
                    "wheel.pull_n" => "pulls_n".to_string(),
                    f if f == "lug" || f.starts_with("lug.") => lug_field.clone(),
                    _ => api_field(f.to_string()),
                });
                ApiError::invalid("invalid_spec", e.to_string(), field)
            })?;
        items.extend(points.into_iter().map(|p| (p.scenario, lug_id)));
    }
    if let Some(r) = queue_full(&s, count as i64).await? {
        return Ok(r);
    }
    let request = serde_json::to_value(&new).expect("request serialises");
    let (id, job_ids, created) = sweeps::create(&s.store, &request, &items).await?;
    if created > 0 {
        s.wake.notify_waiters();
    }
    Ok((
        StatusCode::ACCEPTED,
        Json(json!({"id": id, "job_ids": job_ids})),
    )
        .into_response())
}

/// One point of a curve.
#[derive(Debug, Serialize)]
struct CurvePoint {
    pull_n: f64,
    slip: f64,
    sinkage_m: f64,
    /// False when the wheel was dragged back: slip and sinkage are then those of the short pass.
    pull_held: bool,
    job_id: i64,
}

/// `GET /api/sweeps/{id}`: each job's status, and per lug the pull–slip and sinkage–pull points of
/// the finished ones (sorted by pull, each with `pull_held`), with the largest pull the lug held
/// and the smallest it did not (`null` when none) among them.
#[utoipa::path(get, path = "/api/sweeps/{id}", tag = "sweeps", params(("id" = i64, Path)), responses((status = 200, description = "jobs, done, total, curves", body = Object), (status = 404, body = super::error::ErrorBody)))]
pub async fn get_one(
    State(s): State<AppState>,
    p: Result<Path<i64>, PathRejection>,
) -> Result<Json<Value>, ApiError> {
    let Path(id) = p.map_err(|_| ApiError::not_found("sweep"))?;
    let jobs = sweeps::jobs_with_results(&s.store, id)
        .await?
        .ok_or_else(|| ApiError::not_found("sweep"))?;
    let mut list = Vec::with_capacity(jobs.len());
    let mut curves: std::collections::BTreeMap<i64, Vec<CurvePoint>> = Default::default();
    let mut done = 0;
    for (job, result) in &jobs {
        let pull = job.scenario.wheel.pull_n;
        list.push(json!({"id": job.id, "lug_id": job.lug_id, "pull_n": pull, "status": job.status, "progress": job.progress, "error": job.error}));
        if job.status == Status::Done {
            done += 1;
        }
        if let Some(r) = result {
            curves.entry(job.lug_id).or_default().push(CurvePoint {
                pull_n: pull,
                slip: r.slip,
                sinkage_m: r.sinkage_m,
                pull_held: r.pull_held,
                job_id: job.id,
            });
        }
    }
    let curves: Vec<Value> = curves
        .into_iter()
        .map(|(lug_id, mut pts)| {
            pts.sort_by(|a, b| a.pull_n.total_cmp(&b.pull_n));
            let largest_held = pts.iter().rev().find(|p| p.pull_held).map(|p| p.pull_n);
            let smallest_not_held = pts.iter().find(|p| !p.pull_held).map(|p| p.pull_n);
            json!({
                "lug_id": lug_id,
                "points": pts,
                "largest_pull_held_n": largest_held,
                "smallest_pull_not_held_n": smallest_not_held,
            })
        })
        .collect();
    Ok(Json(
        json!({"id": id, "jobs": list, "done": done, "total": jobs.len(), "curves": curves}),
    ))
}
