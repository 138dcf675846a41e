//! The OpenAPI document, at `/api/openapi.json`, and a Swagger UI (vendored, works offline) at
//! `/api/docs`: the operations written on their handlers (`#[utoipa::path]`), those of each kind
//! of study, built from its [`super::studies::StudyApi`] ([`super::studies::doc`]), and what
//! every operation of a kind can answer beside its handler's own answers ([`common`]: the token's
//! 401, a body's 400/408/413/415, the store's 503, `Retry-After`). Every operation has an id of
//! its own (a client generator names its methods after them), every response a description.
//!
//! The document is the contract: it validates (openapi-spec-validator), and
//! `tests/contract/run.py` holds the service to it with Schemathesis (property-based requests
//! generated from it, every answer checked against it).

pub mod common;
pub mod links;
pub mod schemas;

use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Router;
use utoipa::OpenApi;
use utoipa_swagger_ui::SwaggerUi;

use super::diagnoses::Diagnoses;
use super::error::ApiError;
use super::optimisations::Optimisations;
use super::soiltests::SoilTests;
use super::studies::doc::paths;
use super::AppState;

/// The API description.
#[derive(OpenApi)]
#[openapi(
    info(
        title = "lugdem",
        description = "Lug cross-section design exploration with a 2D DEM soil model"
    ),
    paths(
        super::lugs::list,
        super::lugs::create,
        super::lugs::get_one,
        super::lugs::preview,
        super::lugs::delete,
        super::jobs::create,
        super::jobs::list,
        super::jobs::get_one,
        super::jobs::cancel,
        super::jobs::result,
        super::jobs::lug_forces_csv,
        super::jobs::plot,
        super::jobs::bed_after,
        super::presets::list,
        super::figures::list,
        super::sweeps::create,
        super::sweeps::list,
        super::sweeps::get_one,
        super::sweep_cancel::cancel,
        super::comparison::comparison,
        super::comparison::plot,
        super::comparison::range::compare,
        super::optimisations::save_best,
    ),
    components(schemas(
        crate::store::lugs::Lug,
        crate::store::jobs::Job,
        super::lugs::NewLug,
        super::jobs::NewJob,
        super::jobs::JobView,
        super::jobs::CreatedJobs,
        super::jobs::DryRun,
        super::presets::PresetScenario,
        super::sweeps::NewSweep,
        super::sweeps::CreatedSweep,
        super::sweeps::SweepView,
        super::sweeps::SweepJob,
        super::sweeps::SweepSummary,
        super::sweep_cancel::CancelledSweep,
        crate::store::sweeps::StatusCounts,
        super::comparison::LugRow,
        super::comparison::range::RangeRequest,
        super::comparison::range::RangeAnswer,
        crate::compare::over_range::RangeComparison,
        crate::compare::over_range::LugCurve,
        crate::compare::ComparisonRow,
        crate::compare::Estimate,
        crate::figures::Entry,
        crate::figures::Figure,
        super::diagnoses::NewDiagnosis,
        crate::store::studies::Study,
        super::optimisations::SaveBest,
        super::jobs::JobsAnswer,
        super::error::ErrorBody,
        super::error::ErrorDetail,
        super::error::Code,
    ))
)]
pub struct ApiDoc;

/// The whole document: [`ApiDoc`], the operations of every kind of study, and the answers every
/// operation of a kind shares ([`common::complete`]).
pub fn document() -> utoipa::openapi::OpenApi {
    let mut doc = ApiDoc::openapi();
    doc.paths.merge(paths::<Diagnoses>());
    doc.paths.merge(paths::<Optimisations>());
    doc.paths.merge(paths::<SoilTests>());
    let components = doc.components.get_or_insert_with(Default::default);
    components
        .schemas
        .insert("NewOptimisation".into(), schemas::new_optimisation().into());
    components
        .schemas
        .insert("NewSoilTest".into(), schemas::new_soil_test().into());
    common::complete(&mut doc);
    doc
}

/// [`document`] as served, with the links from a created row to the operations that read it
/// ([`links`]) and the unsigned formats spelled as the OpenAPI format registry spells them.
pub fn document_json() -> serde_json::Value {
    let mut doc = serde_json::to_value(document()).expect("the document serialises");
    links::add(&mut doc);
    registry_formats(&mut doc);
    doc
}

/// utoipa 5.5 writes `KnownFormat::UInt64` kebab-cased, `u-int64`, which no reader knows: every
/// `format` of `v` spelled so becomes the registry's `uint64` (and `uint8`, `uint16`, `uint32`).
fn registry_formats(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(map) => {
            for (key, value) in map.iter_mut() {
                match (key.as_str(), value.as_str()) {
                    ("format", Some(f)) if f.starts_with("u-int") => {
                        *value = serde_json::Value::String(f.replacen("u-int", "uint", 1));
                    }
                    _ => registry_formats(value),
                }
            }
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(registry_formats),
        _ => {}
    }
}

/// `/api/openapi.json` and `/api/docs`. The Swagger UI's router answers a file it does not have
/// (`/api/docs/nonexistent`) with an empty 404: that becomes the JSON error every other unknown
/// path gets.
pub fn routes() -> Router<AppState> {
    let ui: Router<AppState> = SwaggerUi::new("/api/docs")
        .external_url_unchecked("/api/openapi.json", document_json())
        .into();
    ui.layer(axum::middleware::map_response(json_not_found))
}

/// An empty 404 as the JSON 404 (a 404 with a body of its own is left as it is).
async fn json_not_found(r: Response) -> Response {
    use http_body::Body as _;
    if r.status() == StatusCode::NOT_FOUND && r.body().size_hint().exact() == Some(0) {
        ApiError::not_found("file of the API's docs").into_response()
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    /// A client generator names a method after each operation id: two operations of one id
    /// collide (the document had `list` six times).
    #[test]
    fn every_operation_has_an_id_of_its_own() {
        let doc = super::document_json();
        let mut seen: BTreeMap<String, String> = BTreeMap::new();
        for (path, item) in doc["paths"].as_object().unwrap() {
            for (method, op) in item.as_object().unwrap() {
                let id = op["operationId"].as_str().unwrap_or_default().to_string();
                assert!(!id.is_empty(), "{method} {path} has no operation id");
                let here = format!("{method} {path}");
                if let Some(before) = seen.insert(id.clone(), here.clone()) {
                    panic!("`{id}` is the id of {before} and of {here}");
                }
            }
        }
        // how many routes there are is the integration test's (`every_route_of_the_api…`)
        assert!(seen.len() > 30, "{seen:?}");
        assert_eq!(seen["create_diagnosis"], "post /api/diagnoses");
        assert_eq!(
            seen["get_optimisation_file"],
            "get /api/optimisations/{id}/files/{name}"
        );
    }

    /// Every operation of the document, with its path and method.
    fn operations() -> Vec<(String, String, serde_json::Value)> {
        let doc = super::document_json();
        let mut all = Vec::new();
        for (path, item) in doc["paths"].as_object().unwrap() {
            for (method, op) in item.as_object().unwrap() {
                all.push((path.clone(), method.clone(), op.clone()));
            }
        }
        all
    }

    /// A generated client sends a path parameter in the path: one the path does not name could
    /// never be sent (the comparison's seven filters were documented so), and a query parameter
    /// is declared in the query.
    #[test]
    fn every_path_parameter_is_in_its_path_and_the_rest_in_the_query() {
        for (path, method, op) in operations() {
            for p in op["parameters"].as_array().into_iter().flatten() {
                let name = p["name"].as_str().unwrap();
                match p["in"].as_str().unwrap() {
                    "path" => assert!(
                        path.contains(&format!("{{{name}}}")),
                        "{method} {path}: `{name}` is not in the path"
                    ),
                    "query" => assert!(
                        p["required"] != true,
                        "{method} {path}: `{name}` is optional"
                    ),
                    other => panic!("{method} {path}: `{name}` in {other}"),
                }
            }
        }
    }

    /// A client generator documents each answer by its description: none is empty.
    #[test]
    fn every_response_has_a_description() {
        let mut count = 0;
        for (path, method, op) in operations() {
            for (status, r) in op["responses"].as_object().unwrap() {
                let d = r["description"].as_str().unwrap_or_default();
                assert!(!d.trim().is_empty(), "{method} {path} {status}");
                count += 1;
            }
        }
        assert!(count > 4 * 33, "{count} responses for 33 operations");
    }

    /// A u64 (a seed, a bed seed, a replicate) is `uint64`, as the format registry spells it, and
    /// no format is utoipa's `u-int64`.
    #[test]
    fn unsigned_integers_have_the_registrys_formats() {
        let doc = super::document_json();
        let text = doc.to_string();
        assert!(!text.contains("\"u-int"), "a kebab-cased format is left");
        let schemas = &doc["components"]["schemas"];
        assert_eq!(
            schemas["SweepJob"]["properties"]["bed_seed"]["format"],
            "uint64"
        );
        assert_eq!(schemas["NewJob"]["properties"]["seed"]["format"], "uint64");
    }

    /// Every write declares the bearer scheme (optional: a server without a token takes writes
    /// as they come) and its 401 with `WWW-Authenticate`; every body its 400, 408, 413 and 415;
    /// every 429 its `Retry-After`.
    #[test]
    fn every_write_declares_the_token_and_every_body_its_refusals() {
        let doc = super::document_json();
        assert_eq!(
            doc["components"]["securitySchemes"]["bearer"],
            serde_json::json!({"type": "http", "scheme": "bearer"})
        );
        for (path, method, op) in operations() {
            let r = &op["responses"];
            if method == "post" || method == "delete" {
                assert_eq!(
                    op["security"],
                    serde_json::json!([{"bearer": []}, {}]),
                    "{method} {path}"
                );
                assert!(
                    r["401"]["headers"]["WWW-Authenticate"].is_object(),
                    "{method} {path}"
                );
            }
            if op.get("requestBody").is_some() {
                for status in ["400", "408", "413", "415", "422"] {
                    assert!(r[status].is_object(), "{method} {path} {status}");
                }
            }
            if r.get("429").is_some() {
                assert!(
                    r["429"]["headers"]["Retry-After"].is_object(),
                    "{method} {path}"
                );
            }
        }
    }
}
