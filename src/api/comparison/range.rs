//! `POST /api/comparison/range`: a sweep's lugs compared over its pulls, not at one — ranked by
//! an objective over the range, written as a study's (`POST /api/optimisations`) is: a figure's
//! key for its mean, `{"figure": KEY, "statistic": "worst"}`, `{"net_traction_at_slip": S}`,
//! `{"slip_at_pull_n": P}`; the range a study's `range` too, `{"pulls_n": […], "weights": […]}`,
//! its pulls the sweep's (all of them by default) and its weights a duty cycle.
//!
//! The answer is [`crate::compare::over_range`] of the replicates of the sweep's conditions (as
//! `GET /api/comparison` reads each, so the lugs pair by bed): per lug the objective with its 95 %
//! interval, n, group letters and rank, every pair's paired difference, the verdict, and each
//! lug's curve over the range with its band. Refusals are 422 naming the field (`objective`,
//! `range.pulls_n[2]`, `range.weights`), an unknown sweep 404.

use axum::extract::rejection::JsonRejection;
use axum::extract::State;
use axum::Json;
use serde::{Deserialize, Serialize};

use super::super::error::{object_body, ApiError, Code};
use super::super::AppState;
use crate::compare::over_range::{over_range, RangeComparison};
use crate::optimise::objective::Objective;
use crate::optimise::range::{Conditions, Range};
use crate::store::comparison::replicates;
use crate::store::sweeps::jobs_with_results;
use crate::wheel::condition::condition_key;
use crate::wheel::spec::{Mode, Scenario};

/// Body of `POST /api/comparison/range`.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct RangeRequest {
    /// The sweep whose lugs, pulls and beds are compared.
    pub sweep_id: i64,
    /// What ranks the lugs over the range, as a study's `objective`; default
    /// `tractive_efficiency` (its mean).
    #[serde(default)]
    #[schema(schema_with = crate::api::openapi::schemas::objective)]
    pub objective: Option<Objective>,
    /// The pulls (the sweep's, all by default) and their weights, as a study's `range`.
    #[serde(default)]
    #[schema(schema_with = crate::api::openapi::schemas::range)]
    pub range: Option<Range>,
}

/// The comparison over the range of one sweep.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct RangeAnswer {
    /// The sweep.
    pub sweep_id: i64,
    /// The comparison.
    #[serde(flatten)]
    pub comparison: RangeComparison,
    /// Done jobs of its conditions left out because a figure is not finite.
    pub left_out: i64,
}

/// Compares a sweep's lugs over its pulls by an objective over the range.
#[utoipa::path(post, path = "/api/comparison/range", operation_id = "compare_over_range", tag = "comparison", request_body = RangeRequest,
    summary = "Compare a sweep's lugs over its pulls: an objective's weighted mean or worst case, each pull on the same paired beds",
    responses(
        (status = 200, description = "per lug the objective over the range with its 95 % interval, n, group letters and rank, the paired differences, the verdict and each lug's curve with its band", body = RangeAnswer),
        (status = 404, description = "no such sweep", body = super::super::error::ErrorBody),
        (status = 422, description = "a bad objective, range or weight; `field` names it", body = super::super::error::ErrorBody)))]
pub async fn compare(
    State(s): State<AppState>,
    body: Result<Json<serde_json::Value>, JsonRejection>,
) -> Result<Json<RangeAnswer>, ApiError> {
    let req: RangeRequest = object_body(body)?;
    let jobs = jobs_with_results(&s.store, req.sweep_id)
        .await?
        .ok_or_else(|| ApiError::not_found("sweep"))?;
    let scenarios: Vec<&Scenario> = jobs.iter().map(|(j, _)| &j.scenario).collect();
    let Some(base) = scenarios.first() else {
        return Err(ApiError::not_found("sweep"));
    };
    let objective = req.objective.unwrap_or_default();
    let conditions = conditions(base, &scenarios, req.range.unwrap_or_default())?;
    objective
        .check(&conditions)
        .map_err(|m| invalid(m, "objective"))?;
    let mut keys: Vec<String> = Vec::new();
    for sc in &scenarios {
        let key = condition_key(sc);
        if !keys.contains(&key) && conditions.list.iter().any(|c| c.x == sc.wheel.pull_n) {
            keys.push(key);
        }
    }
    let (mut all, mut left_out) = (Vec::new(), 0);
    for key in &keys {
        let r = replicates(&s.store, key).await?;
        left_out += r.left_out;
        all.extend(r.rows.into_iter().map(|row| row.replicate));
    }
    let comparison = tokio::task::spawn_blocking(move || over_range(&all, &conditions, objective))
        .await
        .map_err(|e| {
            tracing::error!("the comparison over the range failed: {e}");
            ApiError::invalid(
                Code::ComparisonFailed,
                "the comparison over this range could not be computed",
                None,
            )
        })?;
    Ok(Json(RangeAnswer {
        sweep_id: req.sweep_id,
        comparison,
        left_out,
    }))
}

/// The conditions of `range` on the sweep of `scenarios`: its pulls by default, each pull one
/// of the sweep's.
fn conditions(
    base: &Scenario,
    scenarios: &[&Scenario],
    mut range: Range,
) -> Result<Conditions, ApiError> {
    if base.wheel.mode != Mode::Pull {
        return Err(invalid(
            "the sweep runs in slip mode: its conditions are not pulls".into(),
            "sweep_id",
        ));
    }
    if !range.slips.is_empty() {
        return Err(invalid(
            "a sweep's conditions are its pulls".into(),
            "range.slips",
        ));
    }
    if !range.angular_velocities_deg_s.is_empty() {
        return Err(invalid(
            "a sweep runs at one angular velocity: its conditions are its pulls".into(),
            "range.angular_velocities_deg_s",
        ));
    }
    let mut pulls: Vec<f64> = Vec::new();
    for sc in scenarios {
        if !pulls.contains(&sc.wheel.pull_n) {
            pulls.push(sc.wheel.pull_n);
        }
    }
    if range.pulls_n.is_empty() {
        range.pulls_n = pulls.clone();
    }
    if let Some(i) = range.pulls_n.iter().position(|p| !pulls.contains(p)) {
        return Err(invalid(
            format!(
                "{} N is not a pull of the sweep ({})",
                range.pulls_n[i],
                pulls
                    .iter()
                    .map(|p| format!("{p} N"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            &format!("range.pulls_n[{i}]"),
        ));
    }
    Conditions::of(&range, base).map_err(|e| invalid(e.message, &e.field))
}

fn invalid(message: String, field: &str) -> ApiError {
    ApiError::invalid(Code::InvalidField, message, Some(field.into()))
}
