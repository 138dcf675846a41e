//! `/api/diagnoses`: sim-to-real gap diagnoses, queued in the store and run by the same workers as
//! jobs.
//!
//! A request is checked completely before it is queued: the data set (schema, values,
//! uncertainties, split), the settings, and every operating point's scenario, within the service's
//! ceilings ([`crate::wheel::cost`]) and measuring window; a refusal names the field
//! (`measured.points[2].slip.sigma`, `settings.evaluations`); arrays where objects are meant and
//! unknown keys are refused at any depth ([`crate::strict_json`]). The names a data set gives
//! (point ids, the names of polygon lugs, the split's lug and withheld ids) follow the lugs' name
//! rule ([`crate::store::lugs::normalise_name`]) and are stored normalised. A diagnosis runs as one
//! queue item whose simulations share the worker's cores.

use axum::extract::rejection::{JsonRejection, PathRejection, QueryRejection};
use axum::extract::{Path, Query, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Deserialize;
use serde_json::{json, Value};

use super::error::ApiError;
use super::jobs::within_service;
use super::page::{PageQuery, Paged};
use super::AppState;
use crate::diagnosis::report_schema::DiagnosisReport;
use crate::diagnosis::{DiagnosisError, MeasuredData, Settings};
use crate::store::diagnoses::{self, Diagnosis};
use crate::store::lugs::normalise_name;
use crate::wheel::cost::Ceilings;

/// Most simulations one diagnosis may plan.
pub const MAX_SIMULATIONS: usize = 5_000;

/// Body of `POST /api/diagnoses`.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NewDiagnosis {
    /// The measured data set (schema `lugdem.measured/1`).
    #[schema(value_type = Object)]
    pub measured: Value,
    /// How to run: candidates, evaluations, seeds, … (defaults: all five candidates, 10
    /// evaluations each, 2 seeds).
    #[serde(default)]
    #[schema(value_type = Option<Object>)]
    pub settings: Option<Value>,
}

fn refuse(e: DiagnosisError, prefix: &str) -> ApiError {
    let field = e.field().map(|f| {
        if f.is_empty() {
            prefix.trim_end_matches('.').to_string()
        } else if f.starts_with("settings.") {
            f
        } else {
            format!("{prefix}{f}")
        }
    });
    ApiError::invalid("invalid_diagnosis", e.to_string(), field)
}

/// Puts the string at `value[key]`, if there is one, through the name rule; 422 on `field`.
fn normalise_at(value: &mut Value, key: &str, field: String) -> Result<(), ApiError> {
    let Some(Value::String(raw)) = value.get_mut(key) else {
        return Ok(());
    };
    *raw = normalise_name(raw)
        .map_err(|e| ApiError::invalid("invalid_diagnosis", e.to_string(), Some(field)))?;
    Ok(())
}

/// The names a measured data set gives, normalised in place before it is read (so that the
/// split's ids and lug match the points' as stored): each point's `id` (an empty one is filled in
/// later), the `name` of each polygon `lug` (the baseline's too), the split's `lug` and
/// `withheld` ids.
fn normalise_names(measured: &mut Value) -> Result<(), ApiError> {
    if let Some(lug) = measured.get_mut("baseline").and_then(|b| b.get_mut("lug")) {
        normalise_at(lug, "name", "measured.baseline.lug.name".into())?;
    }
    if let Some(Value::Array(points)) = measured.get_mut("points") {
        for (i, p) in points.iter_mut().enumerate() {
            if p.get("id").and_then(Value::as_str) != Some("") {
                normalise_at(p, "id", format!("measured.points[{i}].id"))?;
            }
            if let Some(lug) = p.get_mut("lug") {
                normalise_at(lug, "name", format!("measured.points[{i}].lug.name"))?;
            }
        }
    }
    if let Some(split) = measured.get_mut("split") {
        normalise_at(split, "lug", "measured.split.lug".into())?;
        if let Some(Value::Array(ids)) = split.get_mut("withheld") {
            for (j, id) in ids.iter_mut().enumerate() {
                if let Value::String(raw) = id {
                    *raw = normalise_name(raw).map_err(|e| {
                        ApiError::invalid(
                            "invalid_diagnosis",
                            e.to_string(),
                            Some(format!("measured.split.withheld[{j}]")),
                        )
                    })?;
                }
            }
        }
    }
    Ok(())
}

/// Refuses a candidate that serde would read loosely: `CandidateSpec` is an untagged enum, whose
/// struct variant serde reads from an array by position and with unknown keys ignored, beyond
/// the reach of [`crate::strict_json`]. A candidate is a name or `{"effect", "form"?}`.
fn check_candidates(settings: &Value) -> Result<(), ApiError> {
    let Some(Value::Array(candidates)) = settings.get("candidates") else {
        return Ok(());
    };
    for (i, c) in candidates.iter().enumerate() {
        let at = format!("settings.candidates[{i}]");
        let refused = match c {
            Value::String(_) => None,
            Value::Object(o) => o
                .keys()
                .find(|k| !matches!(k.as_str(), "effect" | "form"))
                .map(|k| {
                    (
                        format!("{at}.{k}"),
                        format!("unknown field `{k}`, expected `effect` or `form`"),
                    )
                }),
            other => Some((
                at,
                format!(
                    "a candidate is an effect's name or {{\"effect\", \"form\"}}, not {}",
                    crate::strict_json::kind(other)
                ),
            )),
        };
        if let Some((field, message)) = refused {
            return Err(ApiError::invalid("invalid_diagnosis", message, Some(field)));
        }
    }
    Ok(())
}

/// The checked request, as stored: every point's scenario within the service's `ceilings`.
fn checked(new: NewDiagnosis, ceilings: &Ceilings) -> Result<Value, ApiError> {
    let mut measured = new.measured;
    normalise_names(&mut measured)?;
    let measured = MeasuredData::from_value(measured).map_err(|e| refuse(e, "measured."))?;
    let settings: Settings = match new.settings {
        None => Settings::default(),
        Some(v) => {
            check_candidates(&v)?;
            crate::strict_json::from_value(v).map_err(|e| {
                ApiError::invalid(
                    "invalid_diagnosis",
                    e.message(),
                    Some(match e.field() {
                        Some(f) => format!("settings.{f}"),
                        None => "settings".to_string(),
                    }),
                )
            })?
        }
    };
    settings.validate().map_err(|e| refuse(e, ""))?;
    for (i, p) in measured.points.iter().enumerate() {
        let at = format!("points[{i}]");
        let sc = p
            .scenario(&measured.baseline, &at)
            .map_err(|e| refuse(e, "measured."))?;
        within_service(&sc, ceilings).map_err(|r| {
            ApiError::invalid(
                r.code,
                r.message,
                Some(format!("measured.{at}: {}", r.field)),
            )
        })?;
    }
    // the most it can run: a point whose simulated mean is noisier than its data gets seeds up
    // to `max_seeds`; the next tests add two models at up to `next_test_points` points
    let planned = settings.seed_cap()
        * (measured.points.len()
            + settings.candidates.len() * settings.evaluations * measured.points.len())
        + crate::diagnosis::diagnose::next_test::planned(&settings);
    if planned > MAX_SIMULATIONS {
        return Err(ApiError::invalid(
            "out_of_range",
            format!(
                "this diagnosis would plan up to {planned} simulations; the service takes at most \
                 {MAX_SIMULATIONS} (fewer points, candidates, evaluations, seeds or \
                 next_test_points)"
            ),
            Some("settings.evaluations".into()),
        ));
    }
    Ok(json!({"measured": measured, "settings": settings}))
}

fn diagnosis_id(p: Result<Path<i64>, PathRejection>) -> Result<i64, ApiError> {
    p.map(|Path(id)| id)
        .map_err(|_| ApiError::not_found("diagnosis"))
}

async fn find(s: &AppState, id: i64) -> Result<Diagnosis, ApiError> {
    diagnoses::get(&s.store, id)
        .await?
        .ok_or_else(|| ApiError::not_found("diagnosis"))
}

/// `POST /api/diagnoses` → 202 {id, status: "queued", progress, …}.
#[utoipa::path(post, path = "/api/diagnoses", request_body = NewDiagnosis, tag = "diagnoses",
    summary = "Queue a sim-to-real gap diagnosis of a measured data set",
    responses((status = 202, body = Diagnosis), (status = 422, body = super::error::ErrorBody), (status = 429, body = super::error::ErrorBody)))]
pub async fn create(
    State(s): State<AppState>,
    body: Result<Json<serde_json::Value>, JsonRejection>,
) -> Result<Response, ApiError> {
    let new: NewDiagnosis = super::error::object_body(body)?;
    let request = checked(new, &s.ceilings)?;
    if crate::store::lease::queued_count(&s.store, &diagnoses::TABLE).await? + 1 > s.queue_capacity
    {
        let mut r = ApiError::too_busy().into_response();
        r.headers_mut()
            .insert(header::RETRY_AFTER, "30".parse().expect("valid header"));
        return Ok(r);
    }
    let d = diagnoses::submit(&s.store, &request).await?;
    s.wake.notify_waiters();
    Ok((StatusCode::ACCEPTED, Json(d)).into_response())
}

/// `GET /api/diagnoses?limit=&after=`: the diagnoses by id, without reports, a page at a time
/// (see [`super::page`]).
#[utoipa::path(get, path = "/api/diagnoses", tag = "diagnoses", params(PageQuery),
    summary = "List the diagnoses (a page at a time), without their reports",
    responses((status = 200, body = [Diagnosis], headers(("link" = String, description = "`</api/diagnoses?after=N&limit=M>; rel=\"next\"` when the page is full"))),
        (status = 422, body = super::error::ErrorBody)))]
pub async fn list(
    State(s): State<AppState>,
    q: Result<Query<PageQuery>, QueryRejection>,
) -> Result<Paged<Diagnosis>, ApiError> {
    let Query(q) = q.map_err(ApiError::from_query)?;
    let page = q.page()?;
    let rows = diagnoses::list(&s.store, page.after, page.limit).await?;
    Ok(Paged::new(rows, page, "/api/diagnoses", &[], |d| d.id))
}

/// `GET /api/diagnoses/{id}`: status, progress, and the report (schema `lugdem.diagnosis/1`) once
/// done.
#[utoipa::path(get, path = "/api/diagnoses/{id}", tag = "diagnoses", params(("id" = i64, Path)),
    summary = "A diagnosis's status and progress, with its report once done", responses((status = 200, body = Diagnosis), (status = 404, body = super::error::ErrorBody)))]
pub async fn get_one(
    State(s): State<AppState>,
    p: Result<Path<i64>, PathRejection>,
) -> Result<Json<Diagnosis>, ApiError> {
    let id = diagnosis_id(p)?;
    Ok(Json(find(&s, id).await?))
}

/// `GET /api/diagnoses/{id}/report.html`: the report page with its plots.
#[utoipa::path(get, path = "/api/diagnoses/{id}/report.html", tag = "diagnoses",
    summary = "A done diagnosis's report as an HTML page with its plots", params(("id" = i64, Path)), responses((status = 200, content_type = "text/html", body = String), (status = 404, body = super::error::ErrorBody)))]
pub async fn report_html(
    State(s): State<AppState>,
    p: Result<Path<i64>, PathRejection>,
) -> Result<Response, ApiError> {
    let id = diagnosis_id(p)?;
    let d = find(&s, id).await?;
    let report = d
        .report
        .ok_or_else(|| ApiError::not_found("report (the diagnosis is not done)"))?;
    let report: DiagnosisReport = serde_json::from_value(report).map_err(|e| {
        ApiError::from(crate::store::StoreError::Corrupt(format!(
            "diagnosis {id}: {e}"
        )))
    })?;
    let plots = crate::artefacts::diagnosis::plots(&report);
    let page = crate::artefacts::diagnosis::html(&report, &plots);
    Ok(([(header::CONTENT_TYPE, "text/html; charset=utf-8")], page).into_response())
}

/// `DELETE /api/diagnoses/{id}`: cancels a queued or running diagnosis.
#[utoipa::path(delete, path = "/api/diagnoses/{id}", tag = "diagnoses",
    summary = "Cancel a queued or running diagnosis", params(("id" = i64, Path)), responses((status = 200, body = Diagnosis), (status = 404, body = super::error::ErrorBody), (status = 409, body = super::error::ErrorBody)))]
pub async fn cancel(
    State(s): State<AppState>,
    p: Result<Path<i64>, PathRejection>,
) -> Result<Json<Diagnosis>, ApiError> {
    let id = diagnosis_id(p)?;
    let d = find(&s, id).await?;
    if !diagnoses::cancel(&s.store, id).await? {
        return Err(ApiError::conflict(
            format!("diagnosis {id} has already ended ({})", d.status),
            None,
        ));
    }
    Ok(Json(find(&s, id).await?))
}
