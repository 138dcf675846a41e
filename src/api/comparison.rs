//! `GET /api/comparison`: the lug sections side by side under exactly one condition, or the list
//! of conditions to choose from; as JSON, CSV (`?format=csv` or `Accept: text/csv`) or an HTML
//! page (`?format=html` or `Accept: text/html`).
//!
//! Which answer:
//!
//! * `?condition=KEY` (a condition key, [`crate::wheel::condition`]) or `?job_id=N` (the condition
//!   of job N): **the table** of that condition, `{"condition": {…}, "rows": […], "left_out": n}`;
//! * `?preset=&vertical_load_n=&pull_n=` (any of them): the table of the one condition they match;
//!   when they match several conditions, or none, **the list**, `{"conditions": […]}`;
//! * nothing: the list of every condition with a done job.
//!
//! A script tells the two apart by the key (`rows` or `conditions`); in CSV by the header line,
//! where a table's rows carry their `condition_key` and the number left out is in the
//! `x-lugdem-left-out` header. The table holds the latest done job of each lug whose figures are
//! all finite, ranked by tractive efficiency (1 = best; ties by lug id); done jobs with a figure
//! that is not finite are left out and counted. Everything is read from indexed columns
//! ([`crate::store::comparison`]): no result is parsed.

mod render;

use axum::extract::rejection::QueryRejection;
use axum::extract::{Query, State};
use axum::http::{header, HeaderMap, HeaderValue};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::{Deserialize, Serialize};

use super::error::ApiError;
use super::AppState;
use crate::store::comparison::{self as query, ConditionInfo, Filter, Found, Selector};

/// Which condition, and in what format.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
pub struct ComparisonQuery {
    /// A condition key (64 hex digits, as listed in `conditions[].key`): the table of exactly that
    /// condition. Not with the other selectors.
    pub condition: Option<String>,
    /// The condition of this job: its table. Not with the other selectors.
    pub job_id: Option<i64>,
    /// Preset of the jobs (default: any).
    pub preset: Option<String>,
    /// Vertical load (N), matched within 1e-9.
    pub vertical_load_n: Option<f64>,
    /// Pull (N), matched within 1e-9.
    pub pull_n: Option<f64>,
    /// `json` (default), `csv` or `html`.
    pub format: Option<String>,
}

/// One lug's line.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct ComparisonRow {
    /// Rank by tractive efficiency, 1 = best.
    pub rank: usize,
    /// Lug id.
    pub lug_id: i64,
    /// Lug name.
    pub lug: String,
    /// The job the figures come from (the lug's latest done one with finite figures).
    pub job_id: i64,
    /// A single lug's thrust (N).
    pub thrust_n: f64,
    /// Its rolling resistance (N).
    pub rolling_resistance_n: f64,
    /// Its tractive force (N).
    pub tractive_force_n: f64,
    /// Tractive force over thrust.
    pub tractive_efficiency: f64,
    /// Steady slip.
    pub slip: f64,
    /// Steady sinkage (m).
    pub sinkage_m: f64,
}

/// The table of one condition.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct ComparisonTable {
    /// The condition compared.
    pub condition: ConditionInfo,
    /// One line per lug, by rank.
    pub rows: Vec<ComparisonRow>,
    /// Done jobs of the condition left out because a figure is not finite (null in their result).
    pub left_out: i64,
}

/// The conditions to choose from (no selector, or one that matches several or none).
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct ConditionList {
    /// Each condition with a done job (that the filters match), by preset, mode, load and pull.
    pub conditions: Vec<ConditionInfo>,
}

/// The answer: a table or the list.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum ComparisonAnswer {
    /// `{"condition", "rows", "left_out"}`.
    Table(ComparisonTable),
    /// `{"conditions"}`.
    Conditions(ConditionList),
}

/// Compares the lugs run under one condition, or lists the conditions there are.
#[utoipa::path(get, path = "/api/comparison", tag = "comparison", params(ComparisonQuery), summary = "Compare the lugs run under one condition (JSON, CSV or HTML), or list the conditions", responses((status = 200, description = "The table of one condition ({condition, rows, left_out}), or the list of conditions ({conditions}) when no condition is named or the filters match several; CSV or HTML by format or Accept", body = ComparisonAnswer), (status = 404, description = "no job has that condition, or no such job", body = super::error::ErrorBody), (status = 422, body = super::error::ErrorBody)))]
pub async fn comparison(
    State(s): State<AppState>,
    headers: HeaderMap,
    q: Result<Query<ComparisonQuery>, QueryRejection>,
) -> Result<Response, ApiError> {
    let Query(q) = q.map_err(|e| ApiError::invalid("invalid_query", e.body_text(), None))?;
    let format = format_of(&q, &headers)?;
    let answer = answer(&s, &q).await?;
    Ok(match format {
        Format::Csv => {
            let mut resp =
                ([(header::CONTENT_TYPE, "text/csv")], render::csv(&answer)).into_response();
            if let ComparisonAnswer::Table(t) = &answer {
                resp.headers_mut()
                    .insert("x-lugdem-left-out", HeaderValue::from(t.left_out));
            }
            resp
        }
        Format::Html => (
            [(header::CONTENT_TYPE, "text/html; charset=utf-8")],
            render::html(&answer),
        )
            .into_response(),
        Format::Json => Json(answer).into_response(),
    })
}

/// How the answer is written.
enum Format {
    Json,
    Csv,
    Html,
}

fn format_of(q: &ComparisonQuery, headers: &HeaderMap) -> Result<Format, ApiError> {
    Ok(match q.format.as_deref() {
        Some("json") => Format::Json,
        Some("csv") => Format::Csv,
        Some("html") => Format::Html,
        Some(other) => {
            return Err(ApiError::invalid(
                "invalid_query",
                format!("unknown format `{other}`: json, csv or html"),
                Some("format".into()),
            ))
        }
        None => {
            let accept = headers
                .get(header::ACCEPT)
                .and_then(|v| v.to_str().ok())
                .unwrap_or("");
            if accept.contains("text/csv") {
                Format::Csv
            } else if accept.contains("text/html") {
                Format::Html
            } else {
                Format::Json
            }
        }
    })
}

/// The table or the list that `q` asks for.
async fn answer(s: &AppState, q: &ComparisonQuery) -> Result<ComparisonAnswer, ApiError> {
    let filter = Filter {
        preset: q.preset.clone(),
        vertical_load_n: q.vertical_load_n,
        pull_n: q.pull_n,
    };
    let given: Vec<&str> = [
        q.condition.as_ref().map(|_| "condition"),
        q.job_id.map(|_| "job_id"),
        q.preset
            .as_ref()
            .map(|_| "preset")
            .or(q.vertical_load_n.map(|_| "vertical_load_n"))
            .or(q.pull_n.map(|_| "pull_n")),
    ]
    .into_iter()
    .flatten()
    .collect();
    if let [_, second, ..] = given.as_slice() {
        return Err(ApiError::invalid(
            "invalid_query",
            "name a condition in one way: `condition`, `job_id`, or the filters \
             `preset`/`vertical_load_n`/`pull_n`",
            Some((*second).into()),
        ));
    }
    let selector = if let Some(key) = &q.condition {
        if !(key.len() == 64 && key.bytes().all(|b| b.is_ascii_hexdigit())) {
            return Err(ApiError::invalid(
                "invalid_query",
                "a condition key is 64 hex digits, as listed in `conditions[].key`",
                Some("condition".into()),
            ));
        }
        Selector::Key(key.to_ascii_lowercase())
    } else if let Some(id) = q.job_id {
        Selector::Job(id)
    } else {
        Selector::Filter(filter)
    };
    Ok(match query::lookup(&s.store, &selector).await? {
        Found::Table(condition, table) => ComparisonAnswer::Table(ComparisonTable {
            condition,
            rows: ranked(table.lines),
            left_out: table.left_out,
        }),
        Found::Conditions(found) => {
            ComparisonAnswer::Conditions(ConditionList { conditions: found })
        }
        Found::UnknownCondition => return Err(ApiError::not_found("condition (no job has it)")),
        Found::NoSuchJob => return Err(ApiError::not_found("job")),
        Found::JobWithoutCondition => {
            return Err(ApiError::invalid(
                "unknown_condition",
                "the job's scenario no longer reads, so its condition is unknown",
                Some("job_id".into()),
            ))
        }
    })
}

/// The lines by tractive efficiency, best first (ties by lug id), numbered from 1. Every figure
/// is finite (the store leaves out the others), so the order is a total one with no NaN in it.
fn ranked(lines: Vec<query::Line>) -> Vec<ComparisonRow> {
    let mut rows: Vec<ComparisonRow> = lines
        .into_iter()
        .map(|l| {
            let [thrust_n, rolling_resistance_n, tractive_force_n, tractive_efficiency, slip, sinkage_m] =
                l.figures;
            ComparisonRow {
                rank: 0,
                lug_id: l.lug_id,
                lug: l.lug,
                job_id: l.job_id,
                thrust_n,
                rolling_resistance_n,
                tractive_force_n,
                tractive_efficiency,
                slip,
                sinkage_m,
            }
        })
        .collect();
    rows.sort_by(|a, b| {
        b.tractive_efficiency
            .total_cmp(&a.tractive_efficiency)
            .then(a.lug_id.cmp(&b.lug_id))
    });
    for (i, r) in rows.iter_mut().enumerate() {
        r.rank = i + 1;
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(lug_id: i64, efficiency: f64) -> query::Line {
        query::Line {
            job_id: 10 + lug_id,
            lug_id,
            lug: format!("type-{lug_id}"),
            figures: [1.0, 0.5, 0.5, efficiency, 0.1, 0.01],
        }
    }

    #[test]
    fn lines_rank_by_tractive_efficiency_best_first_ties_by_lug() {
        let rows = ranked(vec![
            line(1, 0.2),
            line(2, 0.9),
            line(3, -0.4),
            line(4, 0.9),
        ]);
        let got: Vec<(usize, i64)> = rows.iter().map(|r| (r.rank, r.lug_id)).collect();
        assert_eq!(got, [(1, 2), (2, 4), (3, 1), (4, 3)]);
    }
}
