//! `GET /api/comparison?preset=&vertical_load_n=&pull_n=`: the lug sections side by side under one
//! condition (the latest done job of each lug that matches), ranked by tractive efficiency; as JSON,
//! CSV (`?format=csv` or `Accept: text/csv`) or an HTML page (`?format=html` or `Accept: text/html`).
//!
//! The matching is the store's ([`crate::store::comparison`]): one query on the jobs' indexed
//! condition columns, reading only the results it picks, each typed.

use std::fmt::Write as _;

use axum::extract::rejection::QueryRejection;
use axum::extract::{Query, State};
use axum::http::{header, HeaderMap};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::{Deserialize, Serialize};

use super::error::ApiError;
use super::AppState;
use crate::store::comparison::{self as query, Condition};
use crate::store::lugs;

/// The condition compared.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
pub struct ComparisonQuery {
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
    /// The job the figures come from.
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

/// The handler.
#[utoipa::path(get, path = "/api/comparison", tag = "comparison", params(ComparisonQuery), responses((status = 200, description = "JSON rows ranked by tractive efficiency; CSV or HTML by format or Accept", body = [ComparisonRow]), (status = 422, body = super::error::ErrorBody)))]
pub async fn comparison(
    State(s): State<AppState>,
    headers: HeaderMap,
    q: Result<Query<ComparisonQuery>, QueryRejection>,
) -> Result<Response, ApiError> {
    let Query(q) = q.map_err(|e| ApiError::invalid("invalid_query", e.body_text(), None))?;
    let format = match q.format.as_deref() {
        Some(f @ ("json" | "csv" | "html")) => f.to_string(),
        Some(other) => {
            return Err(ApiError::invalid(
                "invalid_query",
                format!("unknown format `{other}`"),
                Some("format".into()),
            ))
        }
        None => {
            let accept = headers
                .get(header::ACCEPT)
                .and_then(|v| v.to_str().ok())
                .unwrap_or("");
            if accept.contains("text/csv") {
                "csv".into()
            } else if accept.contains("text/html") {
                "html".into()
            } else {
                "json".into()
            }
        }
    };
    let names: std::collections::HashMap<i64, String> = lugs::list(&s.store)
        .await?
        .into_iter()
        .map(|l| (l.id, l.name))
        .collect();
    let condition = Condition {
        preset: q.preset.clone(),
        vertical_load_n: q.vertical_load_n,
        pull_n: q.pull_n,
    };
    let mut rows: Vec<ComparisonRow> = query::latest_done(&s.store, &condition)
        .await?
        .into_iter()
        .map(|j| {
            let r = &j.result;
            ComparisonRow {
                rank: 0,
                lug_id: j.lug_id,
                lug: names.get(&j.lug_id).cloned().unwrap_or_default(),
                job_id: j.id,
                thrust_n: r.lug.thrust_n,
                rolling_resistance_n: r.lug.rolling_resistance_n,
                tractive_force_n: r.lug.tractive_force_n,
                tractive_efficiency: r.lug.tractive_efficiency,
                slip: r.slip,
                sinkage_m: r.sinkage_m,
            }
        })
        .collect();
    rows.sort_by(|a, b| b.tractive_efficiency.total_cmp(&a.tractive_efficiency));
    for (i, r) in rows.iter_mut().enumerate() {
        r.rank = i + 1;
    }
    Ok(match format.as_str() {
        "csv" => ([(header::CONTENT_TYPE, "text/csv")], to_csv(&rows)).into_response(),
        "html" => (
            [(header::CONTENT_TYPE, "text/html; charset=utf-8")],
            to_html(&rows, &q),
        )
            .into_response(),
        _ => Json(rows).into_response(),
    })
}

fn to_csv(rows: &[ComparisonRow]) -> String {
    let mut s = String::from(
        "rank,lug_id,lug,job_id,thrust_n,rolling_resistance_n,tractive_force_n,tractive_efficiency,slip,sinkage_m\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{}",
            r.rank,
            r.lug_id,
            r.lug.replace([',', '\n'], " "),
            r.job_id,
            r.thrust_n,
            r.rolling_resistance_n,
            r.tractive_force_n,
            r.tractive_efficiency,
            r.slip,
            r.sinkage_m
        );
    }
    s
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn to_html(rows: &[ComparisonRow], q: &ComparisonQuery) -> String {
    let cond = format!(
        "preset {}, vertical load {}, pull {}",
        q.preset.as_deref().unwrap_or("any"),
        q.vertical_load_n.map_or("any".into(), |v| format!("{v} N")),
        q.pull_n.map_or("any".into(), |v| format!("{v} N"))
    );
    let mut s = format!(
        "<!doctype html><html><head><meta charset=\"utf-8\"><title>lug comparison</title></head><body>\
         <h1>Lug sections compared</h1><p>{}</p><table border=\"1\" cellpadding=\"4\"><thead><tr>\
         <th>rank</th><th>lug</th><th>section</th><th>thrust T (N)</th><th>rolling resistance R (N)</th>\
         <th>tractive force F (N)</th><th>F/T</th><th>slip</th><th>sinkage (mm)</th></tr></thead><tbody>",
        escape(&cond)
    );
    for r in rows {
        let _ = write!(
            s,
            "<tr><td>{}</td><td>{}</td><td><img src=\"/api/lugs/{}/preview.svg\" width=\"160\" alt=\"\"></td>\
             <td>{:.3}</td><td>{:.3}</td><td>{:.3}</td><td>{:.0}%</td><td>{:.3}</td><td>{:.1}</td></tr>",
            r.rank,
            escape(&r.lug),
            r.lug_id,
            r.thrust_n,
            r.rolling_resistance_n,
            r.tractive_force_n,
            100.0 * r.tractive_efficiency,
            r.slip,
            r.sinkage_m * 1e3
        );
    }
    s.push_str("</tbody></table></body></html>");
    s
}
