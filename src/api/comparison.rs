//! `GET /api/comparison`: the lug sections under exactly one condition compared over their
//! replicate beds — per lug the mean and 95 % interval of each figure, groups of lugs the data
//! cannot tell apart, a rank only where a difference is significant, the difference from the best
//! — or the list of conditions to choose from; as JSON, CSV (`?format=csv` or `Accept: text/csv`)
//! or an HTML page (`?format=html` or `Accept: text/html`). `GET /api/comparison/plot.svg`: the
//! lugs' bars of T, R and F with their 95 % whiskers.
//!
//! Which answer:
//!
//! * `?condition=KEY` (a condition key, [`crate::wheel::condition`]) or `?job_id=N` (the condition
//!   of job N): **the table** of that condition, `{"condition": {…}, "verdict", "rank_by",
//!   "alpha", "rows": […], "pairs": […], "pairing": {…}|null, "left_out": n}`, the verdict a
//!   sentence that says what the rows mean;
//! * `?preset=&vertical_load_n=&pull_n=` (any of them): the table of the one condition they match;
//!   when they match several conditions, or none, **the list**, `{"conditions": […]}`;
//! * nothing: the list of every condition with a done job.
//!
//! `&rank_by=FIGURE` (a figure's key, as `GET /api/figures` lists them: `tractive_efficiency` — the
//! default —, `thrust_n`, `slip`, …) picks the figure that sets the rows' order, `group`, `rank`
//! and `difference_from_best`; each row's `figures` holds every figure's estimate (mean, ci95, n,
//! group letters) whatever it is.
//!
//! A script tells the two answers apart by the key (`rows` or `conditions`); in CSV by the header
//! line: a table is exactly `comparison.csv` ([`crate::compare::comparison_csv`]), with the
//! condition's key in the `x-lugdem-condition` header and the number left out in
//! `x-lugdem-left-out`.
//!
//! The rows are [`crate::compare::compare`] of the condition's replicates
//! ([`crate::store::comparison::lookup_replicates`]): its done jobs with finite figures, one per
//! (lug, bed seed), the latest. Each row adds what the store knows and the statistics do not: the
//! lug's id and the jobs (with their bed seeds) it was computed from. `left_out` counts the done
//! jobs of the condition whose figures are not all finite; a replicate whose wheel did not hold
//! the pull is in its row's `job_ids` but counted in its `not_held`, not in the means. The
//! statistics, the CSV, the page and the chart are computed off the async runtime
//! (`spawn_blocking`); the store is read from indexed columns on one connection.

mod html;
pub mod range;
mod render;

use std::collections::BTreeMap;

use axum::extract::rejection::QueryRejection;
use axum::extract::{Query, State};
use axum::http::{header, HeaderMap, HeaderValue};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::{Deserialize, Serialize};

use super::error::{ApiError, Code};
use super::AppState;
use crate::compare::{self, Comparison, PairDifference, PairingGain, Replicate};
use crate::figures::Figure;
use crate::store::comparison::{self as query, ConditionInfo, Filter, Found, Replicates, Selector};

/// Which condition, in what format, ranked by what.
#[derive(Debug, Default, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct ComparisonQuery {
    /// A condition key (64 hex digits, as listed in `conditions[].key`): the table of exactly that
    /// condition. Not with the other selectors.
    #[param(pattern = "^[0-9A-Fa-f]{64}$")]
    pub condition: Option<String>,
    /// The condition of this job: its table. Not with the other selectors.
    pub job_id: Option<i64>,
    /// Preset of the jobs (default: any): matched exactly against the jobs' presets, so a name
    /// no job has lists no condition.
    pub preset: Option<String>,
    /// Vertical load (N), matched within 1e-9.
    pub vertical_load_n: Option<f64>,
    /// Pull (N), matched within 1e-9.
    pub pull_n: Option<f64>,
    /// The figure that orders the rows and sets `group`, `rank` and `difference_from_best`: a
    /// figure's key (`GET /api/figures`), `tractive_efficiency` by default.
    #[param(value_type = Option<Figure>)]
    pub rank_by: Option<String>,
    /// `json` (default), `csv` or `html`; without it, `Accept: text/csv` or `text/html` picks
    /// the format.
    #[param(schema_with = super::openapi::schemas::comparison_format)]
    pub format: Option<String>,
}

/// Which condition the chart is of, ranked by what (the selectors of [`ComparisonQuery`]).
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct PlotQuery {
    /// A condition key (64 hex digits). Not with the other selectors.
    #[param(pattern = "^[0-9A-Fa-f]{64}$")]
    pub condition: Option<String>,
    /// The condition of this job. Not with the other selectors.
    pub job_id: Option<i64>,
    /// Preset of the jobs; with the load and pull they must match exactly one condition.
    pub preset: Option<String>,
    /// Vertical load (N), matched within 1e-9.
    pub vertical_load_n: Option<f64>,
    /// Pull (N), matched within 1e-9.
    pub pull_n: Option<f64>,
    /// The figure whose group letters label the lugs (default `tractive_efficiency`).
    #[param(value_type = Option<Figure>)]
    pub rank_by: Option<String>,
}

impl From<PlotQuery> for ComparisonQuery {
    fn from(q: PlotQuery) -> ComparisonQuery {
        ComparisonQuery {
            condition: q.condition,
            job_id: q.job_id,
            preset: q.preset,
            vertical_load_n: q.vertical_load_n,
            pull_n: q.pull_n,
            rank_by: q.rank_by,
            format: None,
        }
    }
}

/// One lug's row: the statistics of its replicates, with its id and the jobs they come from.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct LugRow {
    /// The statistics (the `comparison.csv` columns and the rank, groups and differences).
    #[serde(flatten)]
    pub stats: compare::ComparisonRow,
    /// The lug's id.
    pub lug_id: i64,
    /// The jobs of its replicates, one per bed, in the order of `bed_seeds` (those whose wheel did
    /// not hold the pull too, counted in `not_held`).
    pub job_ids: Vec<i64>,
    /// Their bed seeds (`run.seed`), ascending: replicate k of every lug of a sweep shares one.
    pub bed_seeds: Vec<u64>,
}

/// The comparison of one condition.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct ComparisonTable {
    /// The condition compared.
    pub condition: ConditionInfo,
    /// What the rows say, in a sentence a designer acts on: the best lug with its interval and n,
    /// those that cannot be told from it and how many more beds would settle it, those below it,
    /// the runs apart ([`crate::compare::verdict`]).
    pub verdict: String,
    /// The figure that sets the order, `group`, `rank` and `difference_from_best`.
    pub rank_by: Figure,
    /// Family-wise significance level per figure (Holm over the condition's pairs of lugs).
    pub alpha: f64,
    /// One row per lug, best first by the `rank_by` mean.
    pub rows: Vec<LugRow>,
    /// Every pair of lugs for every figure: `a` − `b`, `a` ranked above `b`.
    pub pairs: Vec<PairDifference>,
    /// How much pairing on common beds shrank the scatter of the differences; null when no pair
    /// of lugs shares 3 beds.
    pub pairing: Option<PairingGain>,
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
    /// `{"condition", "rank_by", "alpha", "rows", "pairs", "pairing", "left_out"}`.
    Table(Box<ComparisonTable>),
    /// `{"conditions"}`.
    Conditions(ConditionList),
}

/// A condition's comparison as computed, before it is written in one format or another.
pub(crate) struct Computed {
    /// The condition.
    pub condition: ConditionInfo,
    /// The statistics, rows by lug name.
    pub comparison: Comparison,
    /// Per lug name: its id, and its replicates' (job id, bed seed) by seed.
    pub ids: BTreeMap<String, (i64, Vec<(i64, u64)>)>,
    /// Done jobs left out (not finite).
    pub left_out: i64,
}

impl Computed {
    /// The statistics of `replicates` of `condition`, ranked by `rank_by`.
    fn of(condition: ConditionInfo, replicates: Replicates, rank_by: Figure) -> Computed {
        let mut ids: BTreeMap<String, (i64, Vec<(i64, u64)>)> = BTreeMap::new();
        let samples: Vec<Replicate> = replicates
            .rows
            .into_iter()
            .map(|r| {
                ids.entry(r.replicate.lug.clone())
                    .or_insert_with(|| (r.lug_id, Vec::new()))
                    .1
                    .push((r.job_id, r.replicate.bed_seed));
                r.replicate
            })
            .collect();
        for (_, beds) in ids.values_mut() {
            beds.sort_by_key(|b| b.1);
        }
        Computed {
            condition,
            comparison: compare::compare(&samples, rank_by),
            ids,
            left_out: replicates.left_out,
        }
    }

    /// The lug id of a row's lug (0 when the store did not name it, which cannot happen: every
    /// row comes from a replicate).
    pub fn lug_id(&self, lug: &str) -> i64 {
        self.ids.get(lug).map_or(0, |i| i.0)
    }

    /// The JSON answer.
    fn table(self) -> ComparisonTable {
        let Computed {
            condition,
            comparison,
            ids,
            left_out,
        } = self;
        let rows = comparison
            .rows
            .into_iter()
            .map(|stats| {
                let (lug_id, beds) = ids.get(&stats.lug).cloned().unwrap_or_default();
                LugRow {
                    stats,
                    lug_id,
                    job_ids: beds.iter().map(|b| b.0).collect(),
                    bed_seeds: beds.iter().map(|b| b.1).collect(),
                }
            })
            .collect();
        let verdict = comparison.verdicts.first().map_or_else(
            || compare::verdict::condition(&[], comparison.rank_by),
            |v| v.verdict.clone(),
        );
        ComparisonTable {
            condition,
            verdict,
            rank_by: comparison.rank_by,
            alpha: comparison.alpha,
            rows,
            pairs: comparison.pairs,
            pairing: comparison.pairing,
            left_out,
        }
    }

    /// The bars of T, R and F with their 95 % whiskers, or a notice when there is no row to draw.
    pub fn chart(&self) -> String {
        let c = &self.comparison;
        c.rows
            .first()
            .and_then(|r| {
                crate::artefacts::comparison::condition_chart(c, r.vertical_load_n, r.pull_n)
            })
            .unwrap_or_else(|| {
                crate::render::plot::notice_svg(
                    &self.condition.description,
                    "no done job with finite figures under this condition yet",
                )
            })
    }
}

/// What the store found for a query: a condition's replicates, or the list.
enum Asked {
    Table(ConditionInfo, Replicates),
    Conditions(Vec<ConditionInfo>),
}

/// Compares the lugs run under one condition over their replicate beds, or lists the conditions.
#[utoipa::path(get, path = "/api/comparison", operation_id = "get_comparison", tag = "comparison", params(ComparisonQuery),
    summary = "Compare the lugs of one condition over replicate beds: means, 95 % intervals, groups and ranks (JSON, CSV or HTML), or list the conditions",
    responses(
        (status = 200, description = "The comparison of one condition ({condition, rank_by, alpha, rows, pairs, pairing, left_out}), or the list of conditions ({conditions}) when no condition is named or the filters match several or none; as JSON, as CSV (a table: exactly comparison.csv's columns, the key in `x-lugdem-condition`; the list: one line per condition) or as an HTML page, by `format` or `Accept`",
            content(
                (ComparisonAnswer = "application/json"),
                (String = "text/csv"),
                (String = "text/html")
            ),
            headers(
                ("x-lugdem-condition" = String, description = "CSV of a table: the condition's key"),
                ("x-lugdem-left-out" = i64, description = "CSV of a table: the done jobs left out (a figure not finite)")
            )),
        (status = 404, description = "no job has that condition, or no such job", body = super::error::ErrorBody),
        (status = 422, description = "a bad selector, rank_by or format", body = super::error::ErrorBody)))]
pub async fn comparison(
    State(s): State<AppState>,
    headers: HeaderMap,
    q: Result<Query<ComparisonQuery>, QueryRejection>,
) -> Result<Response, ApiError> {
    let Query(q) = q.map_err(ApiError::from_query)?;
    let format = format_of(&q, &headers)?;
    let rank_by = rank_by_of(&q)?;
    let asked = ask(&s, &q).await?;
    let (condition, replicates) = match asked {
        Asked::Conditions(conditions) => {
            let list = ComparisonAnswer::Conditions(ConditionList { conditions });
            return Ok(match format {
                Format::Csv => typed("text/csv", render::list_csv(&list)),
                Format::Html => typed("text/html; charset=utf-8", render::list_html(&list)),
                Format::Json => Json(list).into_response(),
            });
        }
        Asked::Table(condition, replicates) => (condition, replicates),
    };
    let answer = blocking(move || {
        let computed = Computed::of(condition, replicates, rank_by);
        let key = computed.condition.key.clone();
        let left_out = computed.left_out;
        let body = match format {
            Format::Csv => Body::Text(compare::comparison_csv(&computed.comparison)),
            Format::Html => Body::Text(html::page(&computed)),
            Format::Json => Body::Json(Box::new(computed.table())),
        };
        (key, left_out, body)
    })
    .await?;
    let (key, left_out, body) = answer;
    let mut resp = match (format, body) {
        (_, Body::Json(t)) => Json(ComparisonAnswer::Table(t)).into_response(),
        (Format::Csv, Body::Text(t)) => typed("text/csv", t),
        (_, Body::Text(t)) => typed("text/html; charset=utf-8", t),
    };
    if let Format::Csv = format {
        let h = resp.headers_mut();
        h.insert("x-lugdem-left-out", HeaderValue::from(left_out));
        if let Ok(v) = HeaderValue::from_str(&key) {
            h.insert("x-lugdem-condition", v);
        }
    }
    Ok(resp)
}

/// The chart of one condition's comparison.
#[utoipa::path(get, path = "/api/comparison/plot.svg", operation_id = "get_comparison_plot_svg", tag = "comparison", params(PlotQuery),
    summary = "Bar chart of one condition's lugs: thrust, rolling resistance and tractive force with 95 % whiskers and group letters",
    responses(
        (status = 200, description = "SVG: per lug T, R and F with their 95 % intervals, the lugs labelled with their group letters by rank_by and n (a notice when no done job has finite figures yet)", content_type = "image/svg+xml", body = String),
        (status = 404, description = "no job has that condition, no such job, or the filters match no condition", body = super::error::ErrorBody),
        (status = 422, description = "no single condition named (none, or filters matching several), or a bad selector or rank_by", body = super::error::ErrorBody)))]
pub async fn plot(
    State(s): State<AppState>,
    q: Result<Query<PlotQuery>, QueryRejection>,
) -> Result<Response, ApiError> {
    let Query(q) = q.map_err(ApiError::from_query)?;
    let q = ComparisonQuery::from(q);
    let rank_by = rank_by_of(&q)?;
    let (condition, replicates) = match ask(&s, &q).await? {
        Asked::Table(condition, replicates) => (condition, replicates),
        Asked::Conditions(found) if found.is_empty() && !filter_of(&q).is_empty() => {
            return Err(ApiError::not_found("condition (the filters match none)"))
        }
        Asked::Conditions(found) => {
            return Err(ApiError::invalid(
                Code::ConditionRequired,
                format!(
                    "the chart is of one condition: name it by `condition` (or `job_id`, or \
                     filters matching one); {} conditions match",
                    found.len()
                ),
                Some("condition".into()),
            ))
        }
    };
    let svg = blocking(move || Computed::of(condition, replicates, rank_by).chart()).await?;
    Ok(typed("image/svg+xml", svg))
}

/// A computed body: the JSON table, or text already written.
enum Body {
    Json(Box<ComparisonTable>),
    Text(String),
}

/// `f` on the blocking pool (statistics and rendering are CPU work, kept off the runtime). A
/// panic there is a bug, logged, and answered as the job plots answer theirs (a JSON error, not a
/// dropped connection).
async fn blocking<T: Send + 'static>(
    f: impl FnOnce() -> T + Send + 'static,
) -> Result<T, ApiError> {
    tokio::task::spawn_blocking(f).await.map_err(|e| {
        tracing::error!("the comparison failed: {e}");
        ApiError::invalid(
            Code::ComparisonFailed,
            "the comparison of this condition could not be computed",
            None,
        )
    })
}

fn typed(content_type: &'static str, body: String) -> Response {
    ([(header::CONTENT_TYPE, content_type)], body).into_response()
}

/// How the answer is written.
#[derive(Clone, Copy)]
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
                Code::InvalidQuery,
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

/// The figure asked to rank by; tractive efficiency when none is given.
fn rank_by_of(q: &ComparisonQuery) -> Result<Figure, ApiError> {
    match q.rank_by.as_deref() {
        None => Ok(Figure::TractiveEfficiency),
        Some(name) => Figure::parse(name).ok_or_else(|| {
            ApiError::invalid(
                Code::InvalidQuery,
                format!("unknown rank_by `{name}`: one of {}", Figure::keys()),
                Some("rank_by".into()),
            )
        }),
    }
}

fn filter_of(q: &ComparisonQuery) -> Filter {
    Filter {
        preset: q.preset.clone(),
        vertical_load_n: q.vertical_load_n,
        pull_n: q.pull_n,
    }
}

/// The condition's replicates, or the list, that `q` asks for.
async fn ask(s: &AppState, q: &ComparisonQuery) -> Result<Asked, ApiError> {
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
            Code::InvalidQuery,
            "name a condition in one way: `condition`, `job_id`, or the filters \
             `preset`/`vertical_load_n`/`pull_n`",
            Some((*second).into()),
        ));
    }
    let selector = if let Some(key) = &q.condition {
        if !(key.len() == 64 && key.bytes().all(|b| b.is_ascii_hexdigit())) {
            return Err(ApiError::invalid(
                Code::InvalidQuery,
                "a condition key is 64 hex digits, as listed in `conditions[].key`",
                Some("condition".into()),
            ));
        }
        Selector::Key(key.to_ascii_lowercase())
    } else if let Some(id) = q.job_id {
        Selector::Job(id)
    } else {
        Selector::Filter(filter_of(q))
    };
    Ok(match query::lookup_replicates(&s.store, &selector).await? {
        Found::Table(condition, replicates) => Asked::Table(condition, replicates),
        Found::Conditions(found) => Asked::Conditions(found),
        Found::UnknownCondition => return Err(ApiError::not_found("condition (no job has it)")),
        Found::NoSuchJob => return Err(ApiError::not_found("job")),
        Found::JobWithoutCondition => {
            return Err(ApiError::invalid(
                Code::UnknownCondition,
                "the job's scenario no longer reads, so its condition is unknown",
                Some("job_id".into()),
            ))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::store::comparison::ReplicateRow;

    fn condition() -> ConditionInfo {
        ConditionInfo {
            key: "ab".repeat(32),
            description: "quick-linear, pull mode, 40 N load, 7.4 N pull".into(),
            preset: "quick-linear".into(),
            mode: "pull".into(),
            vertical_load_n: 40.0,
            pull_n: Some(7.4),
            slip: None,
            lugs: 2,
            jobs: 4,
            left_out: 0,
        }
    }

    fn replicate(job_id: i64, lug_id: i64, bed_seed: u64, thrust_n: f64) -> ReplicateRow {
        ReplicateRow {
            job_id,
            lug_id,
            replicate: Replicate {
                lug: format!("type-{lug_id}"),
                vertical_load_n: 40.0,
                pull_n: 7.4,
                bed_seed,
                pull_held: true,
                figures: crate::figures::FigureValues::default()
                    .with(Figure::ThrustN, thrust_n)
                    .with(Figure::RollingResistanceN, 1.0)
                    .with(Figure::TractiveForceN, thrust_n - 1.0)
                    .with(Figure::TractiveEfficiency, (thrust_n - 1.0) / thrust_n)
                    .with(Figure::Slip, 0.1)
                    .with(Figure::SinkageM, 0.005),
            },
        }
    }

    #[test]
    fn each_row_carries_its_lug_id_and_its_jobs_in_bed_seed_order() {
        let replicates = Replicates {
            rows: vec![
                replicate(12, 2, 8, 5.0),
                replicate(10, 2, 7, 5.5),
                replicate(11, 1, 7, 9.0),
                replicate(13, 1, 8, 9.4),
            ],
            left_out: 3,
        };
        let t = Computed::of(condition(), replicates, Figure::ThrustN).table();
        let got: Vec<(&str, i64, &[i64], &[u64])> = t
            .rows
            .iter()
            .map(|r| {
                (
                    r.stats.lug.as_str(),
                    r.lug_id,
                    &r.job_ids[..],
                    &r.bed_seeds[..],
                )
            })
            .collect();
        assert_eq!(
            got,
            [
                ("type-1", 1, &[11, 13][..], &[7, 8][..]),
                ("type-2", 2, &[10, 12][..], &[7, 8][..])
            ]
        );
        assert_eq!((t.left_out, t.rank_by), (3, Figure::ThrustN));
        // the row's statistics and the ids sit side by side in one JSON object
        let v = serde_json::to_value(&t.rows[0]).unwrap();
        assert_eq!(v["figures"]["thrust_n"]["mean"], 9.2);
        assert_eq!(v["lug_id"], 1);
        assert_eq!(v["job_ids"], serde_json::json!([11, 13]));
    }

    #[test]
    fn an_unknown_rank_by_names_the_field_and_lists_the_figures() {
        let q = ComparisonQuery {
            rank_by: Some("speed".into()),
            ..Default::default()
        };
        let e = format!("{:?}", rank_by_of(&q).unwrap_err());
        assert!(
            e.contains("rank_by") && e.contains("sinkage_m") && e.contains("power_efficiency"),
            "{e}"
        );
        assert_eq!(
            rank_by_of(&ComparisonQuery::default()).unwrap(),
            Figure::TractiveEfficiency
        );
    }
}
