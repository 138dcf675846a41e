//! The HTTP API through the router (no socket), on each backend (in-memory SQLite, and a fresh
//! PostgreSQL database when `LUGDEM_TEST_POSTGRES_URL` is set): every endpoint so far, bad input
//! of each kind, deduplication, cancellation and the queue limit.

use axum::http::StatusCode;
use lugdem::queue::{run_next, run_next_job, Outcome};
use serde_json::{json, Value};

use crate::helpers::{spawn_app, spawn_app_with_token};
use crate::{each_backend, sqlite_only};

const WEDGE: &str = r#"{"name": "wedge", "vertices_m": [[-0.005, 0], [0.005, 0], [0, 0.02]]}"#;

each_backend!(
    health_and_the_four_builtin_lugs_exist_from_the_first_start,
    |url| async move {
        let t = spawn_app(url, 100).await;
        let (s, v, _) = t.call("GET", "/healthz", None).await;
        assert_eq!((s, v), (StatusCode::OK, json!({"status": "ok"})));
        let (s, v, _) = t.call("GET", "/api/lugs", None).await;
        assert_eq!(s, StatusCode::OK);
        let names: Vec<&str> = v
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l["name"].as_str().unwrap())
            .collect();
        assert_eq!(names, ["type-1", "type-2", "type-3", "type-4"]);
    }
);

each_backend!(
    a_designer_stores_a_lug_and_bad_lugs_are_refused_with_the_field,
    |url| async move {
        let t = spawn_app(url, 100).await;
        let (s, v, _) = t.call("POST", "/api/lugs", Some(WEDGE)).await;
        assert_eq!(s, StatusCode::CREATED);
        assert_eq!(v["id"], 5);
        let (s, v, _) = t.call("GET", "/api/lugs/5", None).await;
        assert_eq!((s, v["name"].as_str()), (StatusCode::OK, Some("wedge")));
        let (s, v, _) = t.call("POST", "/api/lugs", Some(WEDGE)).await;
        assert_eq!(
            (s, v["error"]["code"].as_str()),
            (StatusCode::CONFLICT, Some("conflict"))
        );

        let cases = [
            (
                r#"{"name": "bow", "vertices_m": [[0,0],[0.01,0.01],[0.01,0],[0,0.01]]}"#,
                StatusCode::UNPROCESSABLE_ENTITY,
                "invalid_lug",
                Some("vertices_m[0]"),
            ),
            (
                r#"{"name": "tall", "vertices_m": [[0,0],[0.01,0],[0,0.2]]}"#,
                StatusCode::UNPROCESSABLE_ENTITY,
                "invalid_lug",
                Some("vertices_m[2]"),
            ),
            (
                r#"{"name": "x", "vertices_m": [[0,0],[0.01,0],[0,0.01]], "colour": "red"}"#,
                StatusCode::UNPROCESSABLE_ENTITY,
                "invalid_field",
                Some("colour"),
            ),
            (
                r#"{"name": "x", "vertices_m": "many"}"#,
                StatusCode::UNPROCESSABLE_ENTITY,
                "invalid_field",
                None,
            ),
            (
                r#"{"name": "x", "#,
                StatusCode::BAD_REQUEST,
                "malformed_json",
                None,
            ),
            (
                r#"{"name": "", "vertices_m": [[0,0],[0.01,0],[0,0.01]]}"#,
                StatusCode::UNPROCESSABLE_ENTITY,
                "invalid_field",
                Some("name"),
            ),
        ];
        for (body, status, code, field) in cases {
            let (s, v, text) = t.call("POST", "/api/lugs", Some(body)).await;
            assert_eq!(s, status, "{body}: {text}");
            assert_eq!(v["error"]["code"], code, "{body}: {text}");
            if let Some(f) = field {
                assert_eq!(v["error"]["field"], f, "{body}: {text}");
            }
        }
        let big = format!(r#"{{"name": "{}", "vertices_m": []}}"#, "x".repeat(100_000));
        let (s, _, _) = t.call("POST", "/api/lugs", Some(&big)).await;
        assert_eq!(s, StatusCode::PAYLOAD_TOO_LARGE);
        let (s, _, _) = t.call("GET", "/api/lugs/99", None).await;
        assert_eq!(s, StatusCode::NOT_FOUND);
        let (s, v, _) = t.call("GET", "/api/lugs/nope", None).await;
        assert_eq!(
            (s, v["error"]["code"].as_str()),
            (StatusCode::NOT_FOUND, Some("not_found"))
        );
        let (_, v, _) = t.call("GET", "/api/lugs", None).await;
        assert_eq!(
            v.as_array().unwrap().len(),
            5,
            "no half-written rows from the refused requests"
        );
    }
);

each_backend!(
    a_script_submits_a_job_a_worker_runs_it_and_an_identical_spec_returns_it,
    |url| async move {
        let t = spawn_app(url, 100).await;
        let body = r#"{"lug_id": 1, "wheel": {"pull_n": 5}, "duration_s": 0.4}"#;
        let (s, v, text) = t.call("POST", "/api/jobs", Some(body)).await;
        assert_eq!(s, StatusCode::ACCEPTED, "{text}");
        assert_eq!(v["status"], "queued");
        let id = v["id"].as_i64().unwrap();
        assert_eq!(run_next_job(&t.queue).await.unwrap(), Outcome::Ran(id));
        assert_eq!(run_next_job(&t.queue).await.unwrap(), Outcome::EmptyQueue);
        let (s, v, _) = t.call("GET", &format!("/api/jobs/{id}"), None).await;
        assert_eq!((s, v["status"].as_str()), (StatusCode::OK, Some("done")));
        assert_eq!(v["progress"], 1.0);
        assert!(v["result"]["slip"].is_number() && v["result"]["lug"]["thrust_n"].is_number());
        let (s, v2, _) = t.call("POST", "/api/jobs", Some(body)).await;
        assert_eq!(s, StatusCode::OK, "an identical spec is not run again");
        assert_eq!(
            (v2["id"].as_i64(), v2["status"].as_str()),
            (Some(id), Some("done"))
        );
        assert_eq!(v2["result"], v["result"]);
        let (s, _, csv) = t
            .call("GET", &format!("/api/jobs/{id}/lug_forces.csv"), None)
            .await;
        assert_eq!(s, StatusCode::OK);
        assert!(csv.starts_with("angle_deg,"));
        let (s, _, svg) = t
            .call(
                "GET",
                &format!("/api/jobs/{id}/plots/lug_forces_world.svg"),
                None,
            )
            .await;
        assert_eq!(s, StatusCode::OK);
        assert!(svg.starts_with("<svg"), "{}", &svg[..svg.len().min(200)]);
        let (s, _, _) = t
            .call("GET", &format!("/api/jobs/{id}/plots/nonsense.svg"), None)
            .await;
        assert_eq!(s, StatusCode::NOT_FOUND);
        let (s, r, _) = t.call("GET", &format!("/api/jobs/{id}/result"), None).await;
        assert_eq!(
            (s, r["schema"].as_str()),
            (StatusCode::OK, Some("lugdem.run/1"))
        );
        let (_, list, _) = t.call("GET", "/api/jobs?status=done&lug_id=1", None).await;
        assert_eq!(list.as_array().unwrap().len(), 1);
        let (s, _, _) = t.call("DELETE", &format!("/api/jobs/{id}"), None).await;
        assert_eq!(
            s,
            StatusCode::CONFLICT,
            "a finished job cannot be cancelled"
        );
    }
);

each_backend!(
    bad_jobs_are_refused_with_the_field_and_a_cancelled_job_never_runs,
    |url| async move {
        let t = spawn_app(url, 2).await;
        let cases = [
            (r#"{"lug_id": 99}"#, "unknown_lug", "lug_id"),
            (
                r#"{"lug_id": 1, "duration_s": 30}"#,
                "out_of_range",
                "duration_s",
            ),
            (
                r#"{"lug_id": 1, "duration_s": -1}"#,
                "invalid_spec",
                "duration_s",
            ),
            (
                r#"{"lug_id": 1, "wheel": {"vertical_load_n": -5}}"#,
                "invalid_spec",
                "wheel.vertical_load_n",
            ),
            (
                r#"{"lug_id": 1, "soil": {"disc_count": 50000}}"#,
                "out_of_range",
                "soil.disc_count",
            ),
            (
                r#"{"lug_id": 1, "contact_model": "sticky"}"#,
                "invalid_spec",
                "contact_model",
            ),
            (
                r#"{"lug_id": 1, "preset": "seed-clay"}"#,
                "invalid_spec",
                "preset",
            ),
            (r#"{"lug_id": "one"}"#, "invalid_field", "lug_id"),
        ];
        for (body, code, field) in cases {
            let (s, v, text) = t.call("POST", "/api/jobs", Some(body)).await;
            assert!(s.is_client_error(), "{body}: {s} {text}");
            assert_eq!(v["error"]["code"], code, "{body}: {text}");
            assert_eq!(v["error"]["field"], field, "{body}: {text}");
        }
        let (_, a, _) = t
            .call("POST", "/api/jobs", Some(r#"{"lug_id": 1, "seed": 1}"#))
            .await;
        let (_, _, _) = t
            .call("POST", "/api/jobs", Some(r#"{"lug_id": 1, "seed": 2}"#))
            .await;
        let (s, v, _) = t
            .call("POST", "/api/jobs", Some(r#"{"lug_id": 1, "seed": 3}"#))
            .await;
        assert_eq!(
            (s, v["error"]["code"].as_str()),
            (StatusCode::TOO_MANY_REQUESTS, Some("queue_full"))
        );
        let id = a["id"].as_i64().unwrap();
        let (s, v, _) = t.call("DELETE", &format!("/api/jobs/{id}"), None).await;
        assert_eq!(
            (s, v["status"].as_str()),
            (StatusCode::OK, Some("cancelled"))
        );
        // the worker skips it and takes the next
        let next = run_next_job(&t.queue).await.unwrap();
        assert_ne!(next, Outcome::Ran(id));
        let (_, v, _) = t.call("GET", &format!("/api/jobs/{id}"), None).await;
        assert_eq!(v["status"], "cancelled");
        let (s, _, _) = t.call("GET", "/api/jobs?status=sleeping", None).await;
        assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY);
    }
);

each_backend!(
    with_a_token_set_writes_need_it_and_reads_stay_open,
    |url| async move {
        let t = spawn_app_with_token(url, 100, Some("s3cret")).await;
        let (s, v, _) = t.call("POST", "/api/lugs", Some(WEDGE)).await;
        assert_eq!(
            (s, v["error"]["code"].as_str()),
            (StatusCode::UNAUTHORIZED, Some("unauthorized"))
        );
        let (s, _, _) = t
            .call_with("POST", "/api/lugs", Some(WEDGE), Some("Bearer wrong"))
            .await;
        assert_eq!(s, StatusCode::UNAUTHORIZED);
        let (s, _, _) = t
            .call_with("POST", "/api/lugs", Some(WEDGE), Some("Bearer s3cret"))
            .await;
        assert_eq!(s, StatusCode::CREATED);
        let (s, _, _) = t.call("GET", "/api/lugs", None).await;
        assert_eq!(s, StatusCode::OK);
        let (s, _, _) = t.call("DELETE", "/api/jobs/1", None).await;
        assert_eq!(s, StatusCode::UNAUTHORIZED);
    }
);

each_backend!(
    a_lug_preview_is_an_svg_of_the_section_on_the_rim,
    |url| async move {
        let t = spawn_app(url, 100).await;
        let (s, _, svg) = t.call("GET", "/api/lugs/1/preview.svg", None).await;
        assert_eq!(s, StatusCode::OK);
        assert!(svg.starts_with("<svg") && svg.contains("type-1"));
        let (s, _, _) = t.call("GET", "/api/lugs/42/preview.svg", None).await;
        assert_eq!(s, StatusCode::NOT_FOUND);
    }
);

each_backend!(
    the_comparison_ranks_lugs_by_tractive_efficiency_under_one_condition_as_json_csv_and_html,
    |url| async move {
        let t = spawn_app(url, 100).await;
        for lug in [1, 3] {
            let body =
                format!(r#"{{"lug_id": {lug}, "wheel": {{"pull_n": 5}}, "duration_s": 0.4}}"#);
            let (s, _, text) = t.call("POST", "/api/jobs", Some(&body)).await;
            assert_eq!(s, StatusCode::ACCEPTED, "{text}");
        }
        // another condition, which must not appear
        t.call(
            "POST",
            "/api/jobs",
            Some(r#"{"lug_id": 2, "wheel": {"pull_n": 3}, "duration_s": 0.4}"#),
        )
        .await;
        while run_next_job(&t.queue).await.unwrap() != Outcome::EmptyQueue {}
        let (s, v, text) = t
            .call(
                "GET",
                "/api/comparison?preset=quick-standard&pull_n=5",
                None,
            )
            .await;
        assert_eq!(s, StatusCode::OK, "{text}");
        // the filters match exactly one condition: its table
        let rows = v["rows"].as_array().unwrap();
        assert_eq!(rows.len(), 2);
        assert!(
            rows[0]["figures"]["tractive_efficiency"]["mean"].as_f64()
                >= rows[1]["figures"]["tractive_efficiency"]["mean"].as_f64()
        );
        // one bed each: best first, but no interval and no rank (n < 2)
        assert_eq!(
            (
                rows[0]["rank"].is_null(),
                rows[0]["figures"]["thrust_n"]["ci95"].is_null()
            ),
            (true, true)
        );
        let lugs: Vec<&str> = rows.iter().map(|r| r["lug"].as_str().unwrap()).collect();
        assert!(lugs.contains(&"type-1") && lugs.contains(&"type-3"));
        let (s, _, csv) = t
            .call("GET", "/api/comparison?pull_n=5&format=csv", None)
            .await;
        assert_eq!(s, StatusCode::OK);
        assert_eq!(csv.lines().count(), 3);
        assert!(csv.starts_with(&lugdem::compare::csv_header().join(",")));
        let (s, _, html) = t
            .call("GET", "/api/comparison?pull_n=5&format=html", None)
            .await;
        assert_eq!(s, StatusCode::OK);
        assert_eq!(html.matches("preview.svg").count(), 2);
        let (s, _, _) = t.call("GET", "/api/comparison?format=pdf", None).await;
        assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY);
    }
);

each_backend!(
    a_sweep_queues_lugs_times_pulls_and_reports_the_pull_slip_curves_as_jobs_finish,
    |url| async move {
        let t = spawn_app(url, 100).await;
        let body = r#"{"lug_ids": [1, 2], "pulls_n": [2, 6], "duration_s": 0.35}"#;
        let (s, v, text) = t.call("POST", "/api/sweeps", Some(body)).await;
        assert_eq!(s, StatusCode::ACCEPTED, "{text}");
        let id = v["id"].as_i64().unwrap();
        assert_eq!(v["job_ids"].as_array().unwrap().len(), 4);
        let (_, v, _) = t.call("GET", &format!("/api/sweeps/{id}"), None).await;
        assert_eq!(
            (v["done"].as_i64(), v["total"].as_i64()),
            (Some(0), Some(4))
        );
        while run_next_job(&t.queue).await.unwrap() != Outcome::EmptyQueue {}
        let (_, v, _) = t.call("GET", &format!("/api/sweeps/{id}"), None).await;
        assert_eq!(v["done"], 4);
        let curves = v["curves"].as_array().unwrap();
        assert_eq!(curves.len(), 2);
        let pulls: Vec<f64> = curves[0]["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["pull_n"].as_f64().unwrap())
            .collect();
        assert_eq!(pulls, [2.0, 6.0]);
        comparison_over_the_sweep_s_pulls(&t, id, &v).await;
        // bad sweeps leave nothing behind
        for (body, field) in [
            (r#"{"lug_ids": [1, 99], "pulls_n": [2]}"#, "lug_ids[1]"),
            (r#"{"lug_ids": [], "pulls_n": [2]}"#, "lug_ids"),
            (
                r#"{"lug_ids": [1], "pulls_n": [2], "wheel": {"pul": 1}}"#,
                "wheel.pul",
            ),
        ] {
            let (s, v, text) = t.call("POST", "/api/sweeps", Some(body)).await;
            assert!(s.is_client_error(), "{body}: {text}");
            assert_eq!(v["error"]["field"], field, "{body}: {text}");
        }
        let (_, all, _) = t.call("GET", "/api/jobs", None).await;
        assert_eq!(
            all.as_array().unwrap().len(),
            4,
            "no job from the refused sweeps"
        );
        let (s, _, _) = t.call("GET", "/api/sweeps/77", None).await;
        assert_eq!(s, StatusCode::NOT_FOUND);
    }
);

each_backend!(
    a_cancelled_sweep_stops_its_own_queued_jobs_and_leaves_a_job_another_sweep_shares,
    |url| async move {
        let t = spawn_app(url, 100).await;
        // sweep A: lugs 1 and 2 at 2 N; sweep B: lug 1 at 2 N (A's job: one spec, one job) and 6 N
        let (s, a, text) = t
            .call(
                "POST",
                "/api/sweeps",
                Some(r#"{"lug_ids": [1, 2], "pulls_n": [2], "duration_s": 0.35}"#),
            )
            .await;
        assert_eq!(s, StatusCode::ACCEPTED, "{text}");
        let (s, b, text) = t
            .call(
                "POST",
                "/api/sweeps",
                Some(r#"{"lug_ids": [1], "pulls_n": [2, 6], "duration_s": 0.35}"#),
            )
            .await;
        assert_eq!(s, StatusCode::ACCEPTED, "{text}");
        let ids = |v: &Value| -> Vec<i64> {
            v["job_ids"]
                .as_array()
                .unwrap()
                .iter()
                .map(|j| j.as_i64().unwrap())
                .collect()
        };
        let (ja, jb) = (ids(&a), ids(&b));
        assert_eq!(ja[0], jb[0], "the shared spec is one job");
        let a_id = a["id"].as_i64().unwrap();
        let (s, v, text) = t.call("DELETE", &format!("/api/sweeps/{a_id}"), None).await;
        assert_eq!(s, StatusCode::OK, "{text}");
        assert_eq!(v["cancelled_job_ids"], json!([ja[1]]), "{text}");
        assert_eq!(v["shared_job_ids"], json!([ja[0]]), "{text}");
        assert_eq!(v["sweep"]["counts"]["cancelled"], 1, "{text}");
        assert_eq!(v["sweep"]["counts"]["queued"], 1, "{text}");
        // the workers run B's two jobs, never A's own
        let mut ran = 0;
        while run_next_job(&t.queue).await.unwrap() != Outcome::EmptyQueue {
            ran += 1;
        }
        assert_eq!(ran, 2);
        let (_, v, _) = t.call("GET", &format!("/api/jobs/{}", ja[1]), None).await;
        assert_eq!(v["status"], "cancelled");
        let (_, v, _) = t
            .call("GET", &format!("/api/sweeps/{}", b["id"]), None)
            .await;
        assert_eq!(v["done"], 2);
        // nothing left to cancel: 409; no such sweep: 404
        let (s, v, text) = t.call("DELETE", &format!("/api/sweeps/{a_id}"), None).await;
        assert_eq!(s, StatusCode::CONFLICT, "{text}");
        assert!(v["error"]["message"]
            .as_str()
            .unwrap()
            .contains("every job has ended"));
        for uri in ["/api/sweeps/77", "/api/sweeps/abc"] {
            let (s, _, _) = t.call("DELETE", uri, None).await;
            assert_eq!(s, StatusCode::NOT_FOUND, "{uri}");
        }
    }
);

each_backend!(
    the_openapi_document_describes_every_endpoint_and_the_docs_page_is_served,
    |url| async move {
        let t = spawn_app(url, 100).await;
        let (s, v, _) = t.call("GET", "/api/openapi.json", None).await;
        assert_eq!(s, StatusCode::OK);
        let paths = v["paths"].as_object().unwrap();
        for p in [
            "/api/lugs",
            "/api/lugs/{id}",
            "/api/lugs/{id}/preview.svg",
            "/api/jobs",
            "/api/jobs/{id}",
            "/api/jobs/{id}/result",
            "/api/jobs/{id}/lug_forces.csv",
            "/api/jobs/{id}/plots/{file}",
            "/api/sweeps",
            "/api/sweeps/{id}",
            "/api/comparison",
            "/api/figures",
            "/api/diagnoses",
            "/api/diagnoses/{id}",
            "/api/diagnoses/{id}/report.html",
        ] {
            assert!(
                paths.contains_key(p),
                "{p} missing from the OpenAPI document"
            );
        }
        assert!(v["components"]["schemas"]["ErrorBody"].is_object());
        let (s, _, html) = t.call("GET", "/api/docs/", None).await;
        assert_eq!(s, StatusCode::OK);
        assert!(html.to_lowercase().contains("swagger"));
    }
);

each_backend!(
    the_browser_form_is_served_and_nothing_outside_static_is,
    |url| async move {
        let t = spawn_app(url, 100).await;
        let (s, _, html) = t.call("GET", "/", None).await;
        assert_eq!(s, StatusCode::OK);
        assert!(html.contains("<canvas id=\"canvas\"") && html.contains("/static/app.js"));
        let (s, _, js) = t.call("GET", "/static/app.js", None).await;
        assert_eq!(s, StatusCode::OK);
        assert!(js.contains("function validate"));
        for path in [
            "/static/../Cargo.toml",
            "/static/%2e%2e/Cargo.toml",
            "/static/secret",
            "/Cargo.toml",
        ] {
            let (s, _, _) = t.call("GET", path, None).await;
            assert_eq!(s, StatusCode::NOT_FOUND, "{path}");
        }
    }
);

each_backend!(
    a_job_whose_simulation_fails_is_marked_failed_with_its_message_and_the_worker_goes_on,
    |url| async move {
        let t = spawn_app(url, 100).await;
        // valid as a spec, but its bed cannot settle in the 0.05 s it is given: the simulation
        // fails (a wheel that cannot hold its pull is a result now, not a failure)
        let bad = r#"{"lug_id": 1, "soil": {"settle": {"min_time_s": 0.01, "max_time_s": 0.05}}, "duration_s": 0.35}"#;
        let (s, v, text) = t.call("POST", "/api/jobs", Some(bad)).await;
        assert_eq!(s, StatusCode::ACCEPTED, "{text}");
        let bad_id = v["id"].as_i64().unwrap();
        let (_, v, _) = t
            .call(
                "POST",
                "/api/jobs",
                Some(r#"{"lug_id": 2, "duration_s": 0.35}"#),
            )
            .await;
        let good_id = v["id"].as_i64().unwrap();
        assert_eq!(run_next_job(&t.queue).await.unwrap(), Outcome::Ran(bad_id));
        assert_eq!(run_next_job(&t.queue).await.unwrap(), Outcome::Ran(good_id));
        let (_, v, _) = t.call("GET", &format!("/api/jobs/{bad_id}"), None).await;
        assert_eq!(v["status"], "failed");
        assert!(
            v["error"].as_str().unwrap().contains("did not settle"),
            "{}",
            v["error"]
        );
        assert!(v.get("result").is_none());
        let (_, v, _) = t.call("GET", &format!("/api/jobs/{good_id}"), None).await;
        assert_eq!(v["status"], "done");
    }
);

/// A measured data set on the quick bed: three pulls, slip and sinkage, the middle one calibrating.
/// Issue 27: a comparison ranked lugs at one pull only. `POST /api/comparison/range` ranks the
/// sweep's lugs by the optimiser's objective over its pulls: the weighted mean of each lug's F/T
/// over 2 and 6 N (weights 1 and 3) is the hand computation from the single-condition tables to
/// within 1e-12, its curve has both pulls, and a bad objective, pull or weight is refused by its
/// field.
async fn comparison_over_the_sweep_s_pulls(t: &crate::helpers::TestApp, id: i64, sweep: &Value) {
    let eta = |table: &Value, lug: &str| {
        table["rows"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["lug"] == lug)
            .and_then(|r| r["figures"]["tractive_efficiency"]["mean"].as_f64())
    };
    let mut at = Vec::new();
    for key in sweep["condition_keys"].as_array().unwrap() {
        let (_, table, _) = t
            .call(
                "GET",
                &format!("/api/comparison?condition={}", key.as_str().unwrap()),
                None,
            )
            .await;
        at.push(table);
    }
    let body = format!(
        r#"{{"sweep_id": {id}, "objective": {{"figure": "tractive_efficiency", "statistic": "mean"}},
            "range": {{"pulls_n": [2, 6], "weights": [1, 3]}}}}"#
    );
    let (s, v, text) = t
        .call("POST", "/api/comparison/range", Some(body.as_str()))
        .await;
    assert_eq!(s, StatusCode::OK, "{text}");
    assert_eq!(v["sweep_id"], id);
    let rows = v["comparison"]["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2, "{text}");
    for r in rows {
        let lug = r["lug"].as_str().unwrap();
        // a lug not held at a pull has no value over the range either
        let want = eta(&at[0], lug)
            .zip(eta(&at[1], lug))
            .map(|(a, b)| (a + 3.0 * b) / 4.0);
        let got = r["figures"]["tractive_efficiency"]["mean"].as_f64();
        assert_eq!(got.is_some(), want.is_some(), "{lug}: {text}");
        if let (Some(got), Some(want)) = (got, want) {
            assert!((got - want).abs() < 1e-12, "{lug}: {got} against {want}");
        }
        // one bed each: no interval
        assert!(r["figures"]["tractive_efficiency"]["ci95"].is_null());
    }
    assert!(
        v["verdicts"][0]
            .as_str()
            .unwrap()
            .starts_with("Over 2 pulls, 2 N–6 N (weighted), by tractive efficiency: "),
        "{text}"
    );
    let curve = &v["curves"][0]["curve"]["points"];
    assert_eq!(curve.as_array().unwrap().len(), 2, "{text}");
    for (body, field) in [
        (
            format!(r#"{{"sweep_id": {id}, "objective": "speed"}}"#),
            "objective",
        ),
        (
            format!(r#"{{"sweep_id": {id}, "range": {{"pulls_n": [2, 7]}}}}"#),
            "range.pulls_n[1]",
        ),
        (
            format!(r#"{{"sweep_id": {id}, "range": {{"weights": [1]}}}}"#),
            "range.weights",
        ),
        (
            format!(r#"{{"sweep_id": {id}, "objective": "net_traction_n"}}"#),
            "objective",
        ),
    ] {
        let (s, v, text) = t
            .call("POST", "/api/comparison/range", Some(body.as_str()))
            .await;
        assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY, "{body}: {text}");
        assert_eq!(v["error"]["field"], field, "{body}: {text}");
    }
    let (s, _, _) = t
        .call(
            "POST",
            "/api/comparison/range",
            Some(r#"{"sweep_id": 999}"#),
        )
        .await;
    assert_eq!(s, StatusCode::NOT_FOUND);
}

fn measured(sinkage_m: f64) -> Value {
    let points: Vec<Value> = [4.0, 10.0, 16.0]
        .iter()
        .map(|p| {
            json!({
                "vertical_load_n": 40.0, "pull_n": p,
                "slip": {"value": 0.02 * p}, "sinkage_m": {"value": sinkage_m}
            })
        })
        .collect();
    json!({
        "schema": "lugdem.measured/1",
        "description": "three pulls",
        "baseline": {"preset": "quick-standard", "run": {"duration_s": 0.6}},
        "points": points
    })
}

// its PostgreSQL twin: diagnosis_queue's stories run a diagnosis's SQL on both backends
sqlite_only!(
    a_script_submits_a_diagnosis_a_worker_runs_it_and_reads_where_the_gap_lies,
    |url| async move {
        let t = spawn_app(url, 100).await;
        // a rut ten times deeper than the model makes: the gap is in the sinkage
        let body = json!({
            "measured": measured(0.08),
            "settings": {"candidates": ["wheel_friction"], "evaluations": 3, "seeds": 2}
        });
        let (s, v, text) = t
            .call("POST", "/api/diagnoses", Some(&body.to_string()))
            .await;
        assert_eq!(s, StatusCode::ACCEPTED, "{text}");
        assert_eq!(v["status"], "queued");
        let id = v["id"].as_i64().unwrap();
        // the same workers run jobs and diagnoses; with no job queued, the step takes the diagnosis
        assert_eq!(run_next(&t.queue).await.unwrap(), Outcome::Diagnosed(id));
        assert_eq!(run_next(&t.queue).await.unwrap(), Outcome::EmptyQueue);
        let (s, v, text) = t.call("GET", &format!("/api/diagnoses/{id}"), None).await;
        assert_eq!(s, StatusCode::OK);
        assert_eq!(v["status"], "done", "{text}");
        assert_eq!(v["progress"], 1.0);
        let r = &v["report"];
        assert_eq!(r["schema"], "lugdem.diagnosis/1");
        assert!(r["baseline_gap"].as_f64().unwrap() > r["noise_gap"].as_f64().unwrap());
        assert_eq!(
            r["breakdown"][0]["observable"], "sinkage",
            "{}",
            r["breakdown"]
        );
        assert_eq!(r["candidates"][0]["effect"], "wheel_friction");
        assert_eq!(r["candidates"][0]["evaluations"], 3);
        assert!(r["verdict"]["reason"].as_str().unwrap().len() > 10);
        let (s, _, html) = t
            .call("GET", &format!("/api/diagnoses/{id}/report.html"), None)
            .await;
        assert_eq!(s, StatusCode::OK);
        assert!(html.contains("Sim-to-real gap diagnosis") && html.contains("<svg"));
        let (s, v, _) = t.call("GET", "/api/diagnoses", None).await;
        assert_eq!(s, StatusCode::OK);
        assert_eq!(v[0]["id"], id);
        assert!(v[0].get("report").is_none(), "the list leaves reports out");
    }
);

each_backend!(
    bad_diagnoses_are_refused_with_the_field_and_a_cancelled_one_never_runs,
    |url| async move {
        let t = spawn_app(url, 100).await;
        let refused = |body: Value, field: &'static str| {
            let t = &t;
            async move {
                let (s, v, text) = t
                    .call("POST", "/api/diagnoses", Some(&body.to_string()))
                    .await;
                assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY, "{text}");
                assert_eq!(v["error"]["field"], field, "{text}");
            }
        };
        let mut m = measured(0.01);
        m["points"][1]["slip"]["sigma"] = json!(-1.0);
        refused(json!({"measured": m}), "measured.points[1].slip.sigma").await;
        let mut m = measured(0.01);
        m["points"][2]["sinkge_m"] = json!({"value": 0.01});
        refused(json!({"measured": m}), "measured.points[2].sinkge_m").await;
        refused(
            json!({"measured": measured(0.01), "settings": {"evaluations": 0}}),
            "settings.evaluations",
        )
        .await;
        refused(
            json!({"measured": measured(0.01), "settings": {"candidates": ["gravity"]}}),
            "settings.candidates[0]",
        )
        .await;
        let mut m = measured(0.01);
        m["points"][0]["conditions"] = json!({"wheel": {"frction": 1.0}});
        refused(json!({"measured": m}), "measured.points[0]: wheel.frction").await;
        let mut m = measured(0.01);
        m["baseline"]["run"]["duration_s"] = json!(60.0);
        refused(json!({"measured": m}), "measured.points[0]: run.duration_s").await;
        let (s, _, _) = t.call("GET", "/api/diagnoses/999", None).await;
        assert_eq!(s, StatusCode::NOT_FOUND);

        let body = json!({"measured": measured(0.01)});
        let (s, v, _) = t
            .call("POST", "/api/diagnoses", Some(&body.to_string()))
            .await;
        assert_eq!(s, StatusCode::ACCEPTED);
        let id = v["id"].as_i64().unwrap();
        let (s, v, _) = t
            .call("DELETE", &format!("/api/diagnoses/{id}"), None)
            .await;
        assert_eq!(s, StatusCode::OK);
        assert_eq!(v["status"], "cancelled");
        let (s, _, _) = t
            .call("DELETE", &format!("/api/diagnoses/{id}"), None)
            .await;
        assert_eq!(s, StatusCode::CONFLICT);
        assert_eq!(run_next(&t.queue).await.unwrap(), Outcome::EmptyQueue);
        let (s, _, _) = t
            .call("GET", &format!("/api/diagnoses/{id}/report.html"), None)
            .await;
        assert_eq!(s, StatusCode::NOT_FOUND);
    }
);

/// A client reading any error gets the JSON error shape: the router's own 404 and 405, and a 413
/// that states the limit; a body that is an array where an object is meant is refused instead of
/// being read positionally (`[1]` as `{"lug_id": 1}`), and creates nothing.
#[tokio::test]
async fn every_error_is_json_and_a_positional_array_body_is_refused_not_read() {
    let t = spawn_app("sqlite::memory:", 100).await;
    let shape = |v: &Value| {
        v["error"]["code"]
            .as_str()
            .map(str::to_string)
            .zip(v["error"]["message"].as_str().map(str::to_string))
    };
    let (s, v, text) = t.call("GET", "/api/no-such-thing", None).await;
    assert_eq!(s, StatusCode::NOT_FOUND, "{text}");
    assert_eq!(
        shape(&v).map(|(c, _)| c).as_deref(),
        Some("not_found"),
        "{text}"
    );
    let (s, v, text) = t.call("PUT", "/api/lugs", Some("{}")).await;
    assert_eq!(s, StatusCode::METHOD_NOT_ALLOWED, "{text}");
    assert_eq!(
        shape(&v).map(|(c, _)| c).as_deref(),
        Some("method_not_allowed"),
        "{text}"
    );
    let big = format!(r#"{{"name": "{}", "vertices_m": []}}"#, "x".repeat(100_000));
    let (s, v, text) = t.call("POST", "/api/lugs", Some(&big)).await;
    assert_eq!(s, StatusCode::PAYLOAD_TOO_LARGE);
    let (code, message) = shape(&v).unwrap_or_else(|| panic!("not the error shape: {text}"));
    assert_eq!(code, "body_too_large");
    assert!(message.contains("64 KiB"), "{message}");
    for (path, body) in [
        ("/api/jobs", "[1]"),
        ("/api/lugs", r#"["w", [[0, 0], [0.01, 0], [0, 0.02]]]"#),
        ("/api/sweeps", "[[1], [7.4]]"),
        ("/api/diagnoses", "[]"),
        ("/api/jobs", "7"),
    ] {
        let (s, v, text) = t.call("POST", path, Some(body)).await;
        assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY, "{path} {body}: {text}");
        assert_eq!(v["error"]["code"], "invalid_body", "{path} {body}: {text}");
    }
    let (_, v, _) = t.call("GET", "/api/jobs", None).await;
    assert_eq!(
        v.as_array().map(Vec::len),
        Some(0),
        "no job from a refused body"
    );
    let (_, v, _) = t.call("GET", "/api/lugs", None).await;
    assert_eq!(
        v.as_array().map(Vec::len),
        Some(4),
        "no lug from a refused body"
    );
}

/// A done job of `lug_id` for `scenario`, stored through the store as a worker writes it, with the
/// recorded quick-standard result.json (its inputs replaced) changed by `edit`.
pub(crate) async fn stored_done(
    t: &crate::helpers::TestApp,
    scenario: &lugdem::wheel::spec::Scenario,
    lug_id: i64,
    edit: impl FnOnce(&mut Value),
) -> i64 {
    use lugdem::store::{jobs, lease::LeaseTerms};
    let store = &t.state.store;
    // the built-in lug of that id (1–4) in the scenario, as the API puts it there
    let scenario = &scenario
        .modified(|s| s.lug = lugdem::wheel::spec::LugSpec::Builtin(format!("type-{lug_id}")))
        .unwrap();
    let text = std::fs::read_to_string("tests/fixtures/golden/quick-standard.result.json").unwrap();
    let mut result: Value = serde_json::from_str(&text).unwrap();
    result["inputs"] = serde_json::to_value(scenario).unwrap();
    edit(&mut result);
    let (job, _) = jobs::submit(store, scenario, lug_id).await.unwrap();
    let terms = LeaseTerms::new("test", std::time::Duration::from_secs(60));
    let claim = jobs::claim_next(store, &terms).await.unwrap().unwrap();
    assert_eq!(claim.job.id, job.id);
    assert!(jobs::finish(
        store,
        job.id,
        claim.attempt,
        &result.to_string(),
        "angle_deg\n"
    )
    .await
    .unwrap());
    job.id
}

fn quick_standard(
    change: impl FnOnce(&mut lugdem::wheel::spec::ScenarioSpec),
) -> lugdem::wheel::spec::Scenario {
    lugdem::wheel::spec::preset("quick-standard")
        .unwrap()
        .modified(change)
        .unwrap()
}

each_backend!(
    issue_11_a_stored_nan_result_plots_six_svgs_and_is_left_out_of_a_comparison_that_ranks_the_others,
    |url| async move {
        // a run that ended done with NaN means (stored as null) broke its plots with a 500 and
        // ranked first in the comparison
        let t = spawn_app(url, 100).await;
        let s = quick_standard(|s| s.wheel.pull_n = 5.0);
        let good_1 = stored_done(&t, &s, 1, |r| r["lug"]["tractive_efficiency"] = 0.4.into()).await;
        let nan = stored_done(&t, &s, 2, |r| {
            for key in ["slip", "sinkage_m", "slip_std"] {
                r[key] = Value::Null;
            }
            r["lug"]["tractive_efficiency"] = Value::Null;
            r["lug"]["thrust_n"] = Value::Null;
            for sample in r["time_series"].as_array_mut().unwrap() {
                sample["slip"] = Value::Null;
                sample["sinkage_m"] = Value::Null;
            }
            for bin in r["lug_forces"].as_array_mut().unwrap() {
                bin["thrust_n"] = Value::Null;
            }
        })
        .await;
        let good_3 = stored_done(&t, &s, 3, |r| r["lug"]["tractive_efficiency"] = 0.7.into()).await;

        for plot in ["lug_forces_world", "lug_forces_wheel", "lug_thrust", "slip", "sinkage", "forces"] {
            let (st, _, svg) = t
                .call("GET", &format!("/api/jobs/{nan}/plots/{plot}.svg"), None)
                .await;
            assert_eq!(st, StatusCode::OK, "{plot}: {svg}");
            assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{plot}");
        }
        let (st, _, svg) = t.call("GET", &format!("/api/jobs/{nan}/plots/slip.svg"), None).await;
        assert!(st == StatusCode::OK && svg.contains("no finite data"), "{svg}");
        let (st, _, _) = t.call("GET", &format!("/api/jobs/{nan}/plots/nonsense.svg"), None).await;
        assert_eq!(st, StatusCode::NOT_FOUND);
        // the job itself reads, its NaN figures shown as null
        let (st, v, text) = t.call("GET", &format!("/api/jobs/{nan}"), None).await;
        assert_eq!(st, StatusCode::OK, "{text}");
        assert!(v["result"]["slip"].is_null() && v["result"]["lug"]["rolling_resistance_n"].is_f64());

        let (st, v, text) = t.call("GET", &format!("/api/comparison?job_id={nan}"), None).await;
        assert_eq!(st, StatusCode::OK, "{text}");
        let ranked: Vec<Value> = v["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["job_ids"].clone())
            .collect();
        assert_eq!(ranked, [json!([good_3]), json!([good_1])], "{text}");
        assert_eq!(v["left_out"], 1, "{text}");
        let key = lugdem::wheel::condition::condition_key(&s);
        assert_eq!(v["condition"]["key"], key.as_str());
        assert_eq!(
            v["condition"]["description"],
            "quick-standard, pull mode, 40 N load, 5 N pull"
        );
        assert_eq!((v["condition"]["lugs"].as_i64(), v["condition"]["jobs"].as_i64()), (Some(3), Some(3)));
        assert!(v["condition"]["slip"].is_null() && v["condition"]["pull_n"] == 5.0);
        let (_, _, csv) = t
            .call("GET", &format!("/api/comparison?condition={key}&format=csv"), None)
            .await;
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3, "{csv}");
        assert!(lines[1].starts_with("type-3,40,5,1,"), "{csv}");
        let (_, _, html) = t
            .call("GET", &format!("/api/comparison?condition={key}&format=html"), None)
            .await;
        assert!(html.contains("Condition: quick-standard, pull mode, 40 N load, 5 N pull"), "{html}");
        assert!(html.contains("1 done job left out"), "{html}");
        assert_eq!(html.matches("preview.svg").count(), 2);
    }
);

each_backend!(
    two_jobs_of_one_lug_at_different_soil_widths_are_two_conditions_listed_not_mixed,
    |url| async move {
        let t = spawn_app(url, 100).await;
        let narrow = quick_standard(|_| {});
        let wide = quick_standard(|s| s.soil.width_m = 0.8);
        stored_done(&t, &narrow, 1, |_| {}).await;
        stored_done(&t, &wide, 1, |_| {}).await;
        for query in [
            "",
            "?preset=quick-standard",
            "?pull_n=7.4&vertical_load_n=40",
        ] {
            let (st, v, text) = t
                .call("GET", &format!("/api/comparison{query}"), None)
                .await;
            assert_eq!(st, StatusCode::OK, "{query}: {text}");
            assert!(
                v.get("rows").is_none(),
                "{query}: a table mixing two conditions: {text}"
            );
            let listed = v["conditions"].as_array().unwrap();
            assert_eq!(listed.len(), 2, "{query}: {text}");
            for c in listed {
                assert_eq!((c["lugs"].as_i64(), c["jobs"].as_i64()), (Some(1), Some(1)));
                assert_eq!(c["key"].as_str().unwrap().len(), 64);
            }
            let descriptions: Vec<&str> = listed
                .iter()
                .map(|c| c["description"].as_str().unwrap())
                .collect();
            assert!(
                descriptions.contains(&"quick-standard, pull mode, 40 N load, 7.4 N pull")
                    && descriptions.contains(
                        &"quick-standard, pull mode, 40 N load, 7.4 N pull; soil.width_m = 0.8"
                    ),
                "{descriptions:?}"
            );
        }
        let wide_key = lugdem::wheel::condition::condition_key(&wide);
        let (_, v, _) = t
            .call(
                "GET",
                &format!("/api/comparison?condition={wide_key}"),
                None,
            )
            .await;
        assert_eq!(v["rows"].as_array().map(Vec::len), Some(1));
        let (_, _, csv) = t.call("GET", "/api/comparison?format=csv", None).await;
        assert!(
            csv.starts_with(
                "condition_key,description,preset,mode,vertical_load_n,pull_n,slip,lugs,jobs\n"
            ),
            "{csv}"
        );
        assert_eq!(csv.lines().count(), 3);
        let (_, _, html) = t.call("GET", "/api/comparison?format=html", None).await;
        assert_eq!(
            html.matches("<a href=\"/api/comparison?condition=").count(),
            2,
            "{html}"
        );
        // a preset that matches nothing: an empty list, not an error
        let (st, v, _) = t
            .call("GET", "/api/comparison?preset=seed-linear", None)
            .await;
        assert_eq!(
            (st, v["conditions"].as_array().map(Vec::len)),
            (StatusCode::OK, Some(0))
        );

        // naming a condition badly
        let unknown = "0".repeat(64);
        for (query, status, field) in [
            (
                "condition=abc".to_string(),
                StatusCode::UNPROCESSABLE_ENTITY,
                Some("condition"),
            ),
            (
                format!("condition={wide_key}&pull_n=7.4"),
                StatusCode::UNPROCESSABLE_ENTITY,
                Some("pull_n"),
            ),
            (
                format!("job_id=1&condition={wide_key}"),
                StatusCode::UNPROCESSABLE_ENTITY,
                Some("job_id"),
            ),
            (format!("condition={unknown}"), StatusCode::NOT_FOUND, None),
            ("job_id=999".to_string(), StatusCode::NOT_FOUND, None),
        ] {
            let (st, v, text) = t
                .call("GET", &format!("/api/comparison?{query}"), None)
                .await;
            assert_eq!(st, status, "{query}: {text}");
            assert!(v["error"]["code"].is_string(), "{query}: {text}");
            if let Some(f) = field {
                assert_eq!(v["error"]["field"], f, "{query}: {text}");
            }
        }
        // both answers are in the OpenAPI document
        let (_, doc, _) = t.call("GET", "/api/openapi.json", None).await;
        for schema in [
            "ComparisonAnswer",
            "ComparisonTable",
            "ConditionList",
            "ConditionInfo",
        ] {
            assert!(doc["components"]["schemas"][schema].is_object(), "{schema}");
        }
    }
);

each_backend!(
    replicate_jobs_of_one_scenario_on_other_seeds_share_one_condition,
    |url| async move {
        let t = spawn_app(url, 100).await;
        let s = quick_standard(|s| s.wheel.pull_n = 3.0);
        let mut ids = Vec::new();
        for seed in 0..3 {
            ids.push(stored_done(&t, &s.with_seed(s.run.seed + seed), 1, |_| {}).await);
        }
        ids.push(stored_done(&t, &s, 2, |_| {}).await);
        let (_, v, text) = t.call("GET", "/api/comparison", None).await;
        let listed = v["conditions"].as_array().unwrap();
        assert_eq!(listed.len(), 1, "{text}");
        assert_eq!(
            (listed[0]["lugs"].as_i64(), listed[0]["jobs"].as_i64()),
            (Some(2), Some(4))
        );
        let key = listed[0]["key"].as_str().unwrap().to_string();
        for id in &ids {
            let (_, v, text) = t
                .call("GET", &format!("/api/comparison?job_id={id}"), None)
                .await;
            assert_eq!(v["condition"]["key"], key.as_str(), "job {id}: {text}");
        }
        // the filters match this one condition: its table, lug 1 by its latest replicate
        let (_, v, text) = t
            .call(
                "GET",
                "/api/comparison?preset=quick-standard&pull_n=3",
                None,
            )
            .await;
        let jobs: Vec<(i64, Value)> = v["rows"]
            .as_array()
            .unwrap_or_else(|| panic!("{text}"))
            .iter()
            .map(|r| (r["lug_id"].as_i64().unwrap(), r["job_ids"].clone()))
            .collect();
        let mut by_lug = jobs.clone();
        by_lug.sort_by_key(|j| j.0);
        // lug 1 by its three beds, lug 2 by its one
        assert_eq!(
            by_lug,
            [(1, json!(ids[..3])), (2, json!([ids[3]]))],
            "{text}"
        );
    }
);
/// Issue 11, parts 6–8 and 10's lists: objects only and unknown keys refused at any depth, the
/// name rule, and paginated lists.
mod hardening {
    use axum::body::Body;
    use axum::http::{HeaderMap, Request};
    use http_body_util::BodyExt;
    use lugdem::api::app;
    use tower::ServiceExt;

    use super::*;
    use crate::helpers::TestApp;

    /// (status, headers, JSON body) of a GET through the router.
    async fn get(t: &TestApp, uri: &str) -> (StatusCode, HeaderMap, Value) {
        let req = Request::get(uri).body(Body::empty()).unwrap();
        let resp = app(t.state.clone()).oneshot(req).await.unwrap();
        let (parts, body) = resp.into_parts();
        let bytes = body.collect().await.unwrap().to_bytes();
        let v = serde_json::from_slice(&bytes).unwrap_or(Value::Null);
        (parts.status, parts.headers, v)
    }

    fn ids(v: &Value) -> Vec<i64> {
        v.as_array()
            .unwrap_or_else(|| panic!("not an array: {v}"))
            .iter()
            .map(|r| r["id"].as_i64().unwrap())
            .collect()
    }

    /// The target of a `Link: <…>; rel="next"` header, if any.
    fn next(h: &HeaderMap) -> Option<String> {
        let link = h.get("link")?.to_str().unwrap();
        assert!(link.ends_with(r#">; rel="next""#), "{link}");
        Some(link[1..link.find('>').unwrap()].to_string())
    }

    each_backend!(
        arrays_where_objects_are_meant_and_unknown_keys_are_refused_at_any_depth,
        |url| async move {
            let t = spawn_app(url, 100).await;
            let positional_slip = {
                let mut m = measured(0.01);
                m["points"][0]["slip"] = json!([0.08, 0.02]);
                m
            };
            let typo = {
                let mut m = measured(0.01);
                m["uncertainty"] = json!({"slipp": 0.01});
                m
            };
            let cases: Vec<(&str, String, &str, Option<&str>)> = vec![
                ("/api/jobs", "[1]".into(), "invalid_body", None),
                (
                    "/api/jobs",
                    r#"{"lug_id": 1, "wheel": [8, 6]}"#.into(),
                    "invalid_spec",
                    Some("wheel"),
                ),
                (
                    "/api/diagnoses",
                    json!({"measured": measured(0.01), "settings": []}).to_string(),
                    "invalid_diagnosis",
                    Some("settings"),
                ),
                (
                    "/api/diagnoses",
                    json!({"measured": positional_slip}).to_string(),
                    "invalid_diagnosis",
                    Some("measured.points[0].slip"),
                ),
                (
                    "/api/diagnoses",
                    json!({"measured": measured(0.01), "settings": {"evaluationz": 3}}).to_string(),
                    "invalid_diagnosis",
                    Some("settings.evaluationz"),
                ),
                (
                    "/api/diagnoses",
                    json!({"measured": typo}).to_string(),
                    "invalid_diagnosis",
                    Some("measured.uncertainty.slipp"),
                ),
                (
                    "/api/diagnoses",
                    json!({"measured": measured(0.01),
                           "settings": {"candidates": [{"effect": "wheel_friction", "from": 1}]}})
                    .to_string(),
                    "invalid_diagnosis",
                    Some("settings.candidates[0].from"),
                ),
                (
                    "/api/diagnoses",
                    json!({"measured": measured(0.01),
                           "settings": {"candidates": [["depth_profile", "exponential"]]}})
                    .to_string(),
                    "invalid_diagnosis",
                    Some("settings.candidates[0]"),
                ),
                (
                    "/api/sweeps",
                    r#"{"lug_ids": {"first": 1}, "pulls_n": [2]}"#.into(),
                    "invalid_field",
                    Some("lug_ids"),
                ),
                (
                    "/api/lugs",
                    r#"{"name": "w", "vertices_m": {"0": [0, 0]}}"#.into(),
                    "invalid_field",
                    Some("vertices_m"),
                ),
            ];
            for (path, body, code, field) in cases {
                let (s, v, text) = t.call("POST", path, Some(&body)).await;
                assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY, "{path} {body}: {text}");
                assert_eq!(v["error"]["code"], code, "{path} {body}: {text}");
                assert_eq!(v["error"]["field"].as_str(), field, "{path} {body}: {text}");
            }
            let (_, jobs, _) = t.call("GET", "/api/jobs", None).await;
            let (_, diagnoses, _) = t.call("GET", "/api/diagnoses", None).await;
            assert_eq!((jobs, diagnoses), (json!([]), json!([])), "nothing queued");
        }
    );

    each_backend!(
        lug_names_are_normalised_refused_with_the_character_and_unique_regardless_of_case,
        |url| async move {
            let t = spawn_app(url, 100).await;
            let lug = |name: &str| {
                json!({"name": name, "vertices_m": [[-0.005, 0], [0.005, 0], [0, 0.02]]})
                    .to_string()
            };
            for (name, code_point, at) in [
                ("a\u{0}b", "U+0000", "character 2"),
                ("wedge\u{200B}", "U+200B", "character 6"),
                ("\u{202E}1-epyt", "U+202E", "character 1"),
                ("\u{1B}[31mred", "U+001B", "character 1"),
            ] {
                let (s, v, text) = t.call("POST", "/api/lugs", Some(&lug(name))).await;
                assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY, "{name:?}: {text}");
                assert_eq!(v["error"]["field"], "name", "{text}");
                let message = v["error"]["message"].as_str().unwrap();
                assert!(
                    message.contains(code_point) && message.contains(at),
                    "{name:?}: {message}"
                );
            }
            let (s, v, text) = t.call("POST", "/api/lugs", Some(&lug("TYPE-1"))).await;
            assert_eq!(s, StatusCode::CONFLICT, "{text}");
            assert_eq!(v["error"]["field"], "name");
            assert!(
                text.contains("`type-1`"),
                "names the lug it clashes with: {text}"
            );

            // composed, trimmed; then the decomposed spelling in capitals is the same name
            let (s, v, text) = t
                .call("POST", "/api/lugs", Some(&lug("  Caf\u{e9} ")))
                .await;
            assert_eq!(s, StatusCode::CREATED, "{text}");
            assert_eq!(v["name"], "Caf\u{e9}");
            let (s, v, text) = t.call("POST", "/api/lugs", Some(&lug("CAFE\u{301}"))).await;
            assert_eq!(s, StatusCode::CONFLICT, "{text}");
            assert_eq!(v["error"]["field"], "name");
            let (_, all, _) = t.call("GET", "/api/lugs", None).await;
            let names: Vec<&str> = all
                .as_array()
                .unwrap()
                .iter()
                .map(|l| l["name"].as_str().unwrap())
                .collect();
            // (PostgreSQL spends an id on each refused insert: names, not ids)
            assert_eq!(
                names,
                ["type-1", "type-2", "type-3", "type-4", "Caf\u{e9}"],
                "only the one new lug"
            );

            // a diagnosis's names follow the rule too, by their path
            let mut m = measured(0.01);
            m["points"][1]["id"] = json!("p\u{2066}2");
            let body = json!({ "measured": m }).to_string();
            let (s, v, text) = t.call("POST", "/api/diagnoses", Some(&body)).await;
            assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY, "{text}");
            assert_eq!(v["error"]["field"], "measured.points[1].id", "{text}");
        }
    );

    each_backend!(
        a_client_pages_through_a_list_by_its_next_links,
        |url| async move {
            let t = spawn_app(url, 100).await;
            let (s, _, text) = t.call("POST", "/api/lugs", Some(WEDGE)).await;
            assert_eq!(s, StatusCode::CREATED, "{text}");
            // five lugs (the four built-ins and the wedge), two a page
            let mut uri = "/api/lugs?limit=2".to_string();
            let mut pages = Vec::new();
            let mut links = Vec::new();
            loop {
                let (s, h, v) = get(&t, &uri).await;
                assert_eq!(s, StatusCode::OK, "{uri}: {v}");
                pages.push(ids(&v));
                match next(&h) {
                    Some(n) => {
                        links.push(n.clone());
                        uri = n;
                    }
                    None => break,
                }
            }
            assert_eq!(pages, [vec![1, 2], vec![3, 4], vec![5]]);
            assert_eq!(
                links,
                ["/api/lugs?after=2&limit=2", "/api/lugs?after=4&limit=2"]
            );
            let (_, h, v) = get(&t, "/api/lugs").await;
            assert_eq!((ids(&v).len(), next(&h)), (5, None), "all by default");

            // jobs: the link keeps the filters
            for seed in 1..=3 {
                let body = format!(r#"{{"lug_id": 1, "seed": {seed}}}"#);
                let (s, _, text) = t.call("POST", "/api/jobs", Some(&body)).await;
                assert_eq!(s, StatusCode::ACCEPTED, "{text}");
            }
            let body = r#"{"lug_id": 2, "seed": 1}"#;
            assert_eq!(
                t.call("POST", "/api/jobs", Some(body)).await.0,
                StatusCode::ACCEPTED
            );
            let (_, h, v) = get(&t, "/api/jobs?lug_id=1&limit=2").await;
            assert_eq!(ids(&v), [1, 2]);
            let n = next(&h).unwrap();
            assert_eq!(n, "/api/jobs?lug_id=1&after=2&limit=2");
            let (_, h, v) = get(&t, &n).await;
            assert_eq!((ids(&v), next(&h)), (vec![3], None));
            let (_, _, v) = get(&t, "/api/jobs?status=queued&after=1").await;
            assert_eq!(ids(&v), [2, 3, 4]);
            let (_, h, v) = get(&t, "/api/diagnoses?limit=1").await;
            assert_eq!((v, next(&h)), (json!([]), None));

            for (uri, field) in [
                ("/api/lugs?limit=0", "limit"),
                ("/api/lugs?limit=1001", "limit"),
                ("/api/jobs?limit=1001", "limit"),
                ("/api/diagnoses?limit=0", "limit"),
                ("/api/jobs?limit=ten", "limit"),
                ("/api/lugs?after=last", "after"),
                ("/api/lugs?page=2", "page"),
            ] {
                let (s, _, v) = get(&t, uri).await;
                assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY, "{uri}: {v}");
                assert_eq!(v["error"]["field"], field, "{uri}: {v}");
            }
        }
    );

    /// The lug names of a database written before the name rule: case twins and a non-ASCII
    /// name that SQLite's `lower()` cannot key.
    #[tokio::test]
    async fn the_name_key_migration_keeps_the_oldest_of_case_twins_and_keys_unicode_names() {
        let dir = tempfile::tempdir().unwrap();
        let url = format!("sqlite:{}", dir.path().join("old.db").display());
        {
            let old = tempfile::tempdir().unwrap();
            let mut files: Vec<_> = std::fs::read_dir("migrations/sqlite")
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| !p.to_string_lossy().contains("0006_"))
                .collect();
            files.sort();
            for f in &files {
                std::fs::copy(f, old.path().join(f.file_name().unwrap())).unwrap();
            }
            let migrator = sqlx::migrate::Migrator::new(old.path()).await.unwrap();
            let opts: sqlx::sqlite::SqliteConnectOptions = url.parse().unwrap();
            let pool = sqlx::SqlitePool::connect_with(opts.create_if_missing(true))
                .await
                .unwrap();
            migrator.run(&pool).await.unwrap();
            let v = "[[-0.005, 0], [0.005, 0], [0, 0.02]]";
            for name in ["Wedge", "wedge", "\u{c9}t\u{c9}"] {
                sqlx::query("INSERT INTO lugs (name, vertices_m) VALUES ($1, $2)")
                    .bind(name)
                    .bind(v)
                    .execute(&pool)
                    .await
                    .unwrap();
            }
            pool.close().await;
        }
        let t = spawn_app(&url, 100).await;
        let keys: Vec<(String, String)> =
            sqlx::query_as("SELECT name, name_key FROM lugs WHERE id <= 3 ORDER BY id")
                .fetch_all(&sqlx::SqlitePool::connect(&url).await.unwrap())
                .await
                .unwrap();
        assert_eq!(
            keys,
            [
                ("Wedge".to_string(), "wedge".to_string()),
                ("wedge".to_string(), "wedge#2".to_string()),
                ("\u{c9}t\u{c9}".to_string(), "\u{e9}t\u{e9}".to_string()),
            ]
        );
        let lug = |name: &str| {
            json!({"name": name, "vertices_m": [[-0.005, 0], [0.005, 0], [0, 0.02]]}).to_string()
        };
        for name in ["WEDGE", "\u{e9}t\u{e9}"] {
            let (s, _, text) = t.call("POST", "/api/lugs", Some(&lug(name))).await;
            assert_eq!(s, StatusCode::CONFLICT, "{name}: {text}");
        }
        let (_, all, _) = t.call("GET", "/api/lugs", None).await;
        assert_eq!(ids(&all).len(), 7, "three old lugs and the four built-ins");
    }
}

/// Issue 11: each of the issue's reproductions (absurd physics, unbounded work) is refused with a
/// 422 naming its field before anything is queued, and the ceilings are the operator's: a server
/// started with a low `--max-discs` refuses a preset that it accepted with the defaults.
#[tokio::test]
async fn issue_11_absurd_or_unbounded_runs_are_refused_by_field_and_the_operator_sets_the_ceilings()
{
    let t = spawn_app("sqlite::memory:", 100).await;
    // a 1 µm section is a valid polygon on its own; it is refused against a bed's discs
    let micro =
        r#"{"name": "micro", "vertices_m": [[-5e-7, 0], [5e-7, 0], [5e-7, 1e-6], [-5e-7, 1e-6]]}"#;
    let (s, v, text) = t.call("POST", "/api/lugs", Some(micro)).await;
    assert_eq!(s, StatusCode::CREATED, "{text}");
    let micro_id = v["id"].as_i64().unwrap();
    let cases = [
        (
            r#"{"lug_id": 1, "preset": "quick-preliminary", "soil": {"width_m": 1e7}}"#.to_string(),
            "soil.width_m",
        ),
        (
            r#"{"lug_id": 1, "wheel": {"angular_velocity_deg_s": 1e-9}}"#.into(),
            "wheel.angular_velocity_deg_s",
        ),
        (format!(r#"{{"lug_id": {micro_id}}}"#), "lug_id"),
        (
            r#"{"lug_id": 1, "soil": {"gravity_m_s2": 0}}"#.into(),
            "soil.gravity_m_s2",
        ),
        (
            r#"{"lug_id": 1, "wheel": {"vertical_load_n": 0}}"#.into(),
            "wheel.vertical_load_n",
        ),
        (
            r#"{"lug_id": 1, "wheel": {"pull_n": -3}}"#.into(),
            "wheel.pull_n",
        ),
        (r#"{"lug_id": 1, "duration_s": 1e-9}"#.into(), "duration_s"),
        (
            r#"{"lug_id": 1, "wheel": {"slip": -1}}"#.into(),
            "wheel.slip",
        ),
        // the service's own: a measuring window of one lug passage (0.3 s covers 0.89)
        (r#"{"lug_id": 1, "duration_s": 0.3}"#.into(), "duration_s"),
        // the time step, checked at submission with the wheel's and the soil's ζ = 9
        (
            r#"{"lug_id": 1, "soil": {"contact": {"damping_ratio": 9}}}"#.into(),
            "run.time_step_s",
        ),
    ];
    for (body, field) in &cases {
        let (s, v, text) = t.call("POST", "/api/jobs", Some(body)).await;
        assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY, "{body}: {text}");
        assert_eq!(v["error"]["field"], *field, "{body}: {text}");
    }
    let (_, v, _) = t.call("GET", "/api/jobs", None).await;
    assert_eq!(v, json!([]), "nothing was queued");

    // the ceilings of a real server: its defaults, then a low --max-discs (quick-standard: 1,500)
    let cache = tempfile::tempdir().unwrap();
    let preset = r#"{"lug_id": 1, "preset": "quick-standard"}"#;
    let start = |extra: &[&str]| {
        let port = crate::helpers::free_port();
        let addr = format!("127.0.0.1:{port}");
        let mut args = vec!["serve", "--database", "sqlite::memory:", "--addr", &addr];
        args.extend_from_slice(&["--workers", "0"]);
        args.extend_from_slice(extra);
        let proc = crate::helpers::spawn(&args, cache.path(), None, &[]);
        crate::helpers::wait_until(
            "`lugdem serve` answers /healthz",
            std::time::Duration::from_secs(30),
            std::time::Duration::from_millis(50),
            || crate::helpers::http(port, "GET", "/healthz", None),
        );
        (proc, port)
    };
    let (server, port) = start(&[]);
    let (s, v) = crate::helpers::http(port, "POST", "/api/jobs", Some(preset)).unwrap();
    assert_eq!(s, 202, "{v}");
    drop(server);
    let (_server, port) = start(&["--max-discs", "1000"]);
    let (s, v) = crate::helpers::http(port, "POST", "/api/jobs", Some(preset)).unwrap();
    assert_eq!(s, 422, "{v}");
    assert_eq!(v["error"]["code"], "out_of_range", "{v}");
    assert_eq!(v["error"]["field"], "soil.disc_count", "{v}");
    let message = v["error"]["message"].as_str().unwrap();
    assert!(
        message.contains("estimate is 1500") && message.contains("ceiling of 1000"),
        "{message}"
    );
}

/// A job queued under higher ceilings (or by an older version) is failed by a worker with lower
/// ones, with the cost message, instead of being run.
#[tokio::test]
async fn a_worker_fails_a_job_above_its_own_ceilings_with_the_cost_message() {
    let mut t = spawn_app("sqlite::memory:", 100).await;
    let (s, v, text) = t
        .call(
            "POST",
            "/api/jobs",
            Some(r#"{"lug_id": 1, "duration_s": 0.35}"#),
        )
        .await;
    assert_eq!(s, StatusCode::ACCEPTED, "{text}");
    let id = v["id"].as_i64().unwrap();
    t.queue.ceilings.max_discs = 1000;
    assert_eq!(run_next_job(&t.queue).await.unwrap(), Outcome::Ran(id));
    let (_, v, _) = t.call("GET", &format!("/api/jobs/{id}"), None).await;
    assert_eq!(v["status"], "failed", "{v}");
    let error = v["error"].as_str().unwrap();
    assert!(
        error.contains("worker's ceilings")
            && error.contains("soil.disc_count")
            && error.contains("ceiling of 1000"),
        "{error}"
    );
}

/// Replicates and the sweeps' list (issue 12): a job or sweep on several soil beds, its progress,
/// and the summaries of the OpenAPI document.
mod replicates {
    use axum::body::Body;
    use axum::http::{HeaderMap, Request};
    use http_body_util::BodyExt;
    use lugdem::api::app;
    use tower::ServiceExt;

    use super::*;
    use crate::helpers::TestApp;

    /// (status, `Link` header, JSON body) of a GET through the router.
    async fn get_linked(t: &TestApp, uri: &str) -> (StatusCode, Option<String>, Value) {
        let req = Request::get(uri).body(Body::empty()).unwrap();
        let resp = app(t.state.clone()).oneshot(req).await.unwrap();
        let (parts, body) = resp.into_parts();
        let headers: HeaderMap = parts.headers;
        let link = headers.get("link").map(|l| l.to_str().unwrap().to_string());
        let bytes = body.collect().await.unwrap().to_bytes();
        (
            parts.status,
            link,
            serde_json::from_slice(&bytes).unwrap_or(Value::Null),
        )
    }

    fn count(v: &Value) -> usize {
        v.as_array()
            .unwrap_or_else(|| panic!("not an array: {v}"))
            .len()
    }

    each_backend!(
        a_job_with_3_replicates_queues_one_job_per_bed_on_seeds_s_to_s_plus_2,
        |url| async move {
            // the queue holds 7; a replicate counts against it whether or not its job exists, as
            // a repeated job does
            let t = spawn_app(url, 7).await;
            let body = r#"{"lug_id": 1, "seed": 70, "replicates": 3, "duration_s": 0.35}"#;
            let (s, v, text) = t.call("POST", "/api/jobs", Some(body)).await;
            assert_eq!(s, StatusCode::ACCEPTED, "{text}");
            let ids: Vec<i64> = v["job_ids"]
                .as_array()
                .unwrap()
                .iter()
                .map(|i| i.as_i64().unwrap())
                .collect();
            assert_eq!(ids.len(), 3);
            assert_eq!(
                v["id"].as_i64(),
                Some(ids[0]),
                "the first replicate is `id`"
            );
            assert_eq!(v["scenario"]["run"]["seed"], 70);
            let mut seeds = Vec::new();
            for id in &ids {
                let (_, j, _) = t.call("GET", &format!("/api/jobs/{id}"), None).await;
                seeds.push(j["scenario"]["run"]["seed"].as_u64().unwrap());
            }
            assert_eq!(seeds, [70, 71, 72]);
            // the same request again: every replicate is the existing job
            let (s, again, _) = t.call("POST", "/api/jobs", Some(body)).await;
            assert_eq!((s, &again["job_ids"]), (StatusCode::OK, &v["job_ids"]));
            // one bed more than before: the three existing jobs and one new
            let body4 = r#"{"lug_id": 1, "seed": 70, "replicates": 4, "duration_s": 0.35}"#;
            let (s, v4, text) = t.call("POST", "/api/jobs", Some(body4)).await;
            assert_eq!(s, StatusCode::ACCEPTED, "{text}");
            assert_eq!(count(&v4["job_ids"]), 4);
            assert_eq!(
                v4["job_ids"].as_array().unwrap()[..3],
                v["job_ids"].as_array().unwrap()[..]
            );

            // refused, naming the field, and nothing written
            for (body, status, field) in [
                (r#"{"lug_id": 1, "replicates": 0}"#, 422, "replicates"),
                (r#"{"lug_id": 1, "replicates": 21}"#, 422, "replicates"),
                (r#"{"lug_id": 1, "replicates": 1.5}"#, 422, "replicates"),
                (r#"{"lug_id": 1, "replicates": "3"}"#, 422, "replicates"),
                (r#"{"lug_id": 1, "replicates": -1}"#, 422, "replicates"),
                (
                    r#"{"lug_id": 1, "seed": 18446744073709551615, "replicates": 2}"#,
                    422,
                    "seed",
                ),
                (r#"{"lug_id": 99, "replicates": 2}"#, 422, "lug_id"),
            ] {
                let (s, v, text) = t.call("POST", "/api/jobs", Some(body)).await;
                assert_eq!(s.as_u16(), status, "{body}: {text}");
                assert_eq!(v["error"]["field"], field, "{body}: {text}");
            }
            // four queued: four more beds would overfill the queue, 429, none of them written
            let body = r#"{"lug_id": 2, "replicates": 4, "duration_s": 0.35}"#;
            let (s, _, text) = t.call("POST", "/api/jobs", Some(body)).await;
            assert_eq!(s, StatusCode::TOO_MANY_REQUESTS, "{text}");
            let (_, all, _) = t.call("GET", "/api/jobs", None).await;
            assert_eq!(count(&all), 4, "only the four replicates of lug 1");
        }
    );

    each_backend!(
        a_sweep_of_2_lugs_on_2_beds_pairs_replicate_k_on_seed_plus_k_and_reports_its_progress,
        |url| async move {
            use lugdem::store::comparison::replicates;
            let t = spawn_app(url, 100).await;
            let body = r#"{"lug_ids": [1, 2], "pulls_n": [3], "replicates": 2, "seed": 5,
                           "duration_s": 0.35}"#;
            let (s, v, text) = t.call("POST", "/api/sweeps", Some(body)).await;
            assert_eq!(s, StatusCode::ACCEPTED, "{text}");
            let id = v["id"].as_i64().unwrap();
            assert_eq!((count(&v["job_ids"]), v["queued"].as_i64()), (4, Some(4)));
            let keys = v["condition_keys"].as_array().unwrap();
            assert_eq!(keys.len(), 1, "one condition per pull");
            let key = keys[0].as_str().unwrap().to_string();

            let (_, v, _) = t.call("GET", &format!("/api/sweeps/{id}"), None).await;
            let beds: Vec<(i64, u64, u64)> = v["jobs"]
                .as_array()
                .unwrap()
                .iter()
                .map(|j| {
                    (
                        j["lug_id"].as_i64().unwrap(),
                        j["replicate"].as_u64().unwrap(),
                        j["bed_seed"].as_u64().unwrap(),
                    )
                })
                .collect();
            assert_eq!(beds, [(1, 0, 5), (1, 1, 6), (2, 0, 5), (2, 1, 6)]);
            assert_eq!(v["replicates"], 2);
            assert_eq!(v["condition_keys"][0], key.as_str());
            assert_eq!(
                v["counts"],
                json!({"queued": 4, "running": 0, "done": 0, "failed": 0, "cancelled": 0})
            );
            assert_eq!(
                (v["done"].as_i64(), v["total"].as_i64()),
                (Some(0), Some(4))
            );

            // one job run, one cancelled: the counts and the progress follow
            let first = v["jobs"][0]["id"].as_i64().unwrap();
            assert_eq!(run_next_job(&t.queue).await.unwrap(), Outcome::Ran(first));
            let last = v["jobs"][3]["id"].as_i64().unwrap();
            let (s, _, _) = t.call("DELETE", &format!("/api/jobs/{last}"), None).await;
            assert_eq!(s, StatusCode::OK);
            let (_, v, _) = t.call("GET", &format!("/api/sweeps/{id}"), None).await;
            assert_eq!(
                v["counts"],
                json!({"queued": 2, "running": 0, "done": 1, "failed": 0, "cancelled": 1})
            );
            assert_eq!(v["progress"], 0.5, "two of four ended");
            while run_next_job(&t.queue).await.unwrap() != Outcome::EmptyQueue {}
            // the comparison's replicates: both beds of lug 1, the first bed of lug 2, paired by
            // seed
            let r = replicates(&t.state.store, &key).await.unwrap();
            let got: Vec<(i64, u64)> = r
                .rows
                .iter()
                .map(|r| (r.lug_id, r.replicate.bed_seed))
                .collect();
            assert_eq!(got, [(1, 5), (1, 6), (2, 5)]);
            let points = v["curves"][0]["points"].as_array().unwrap().len();
            assert_eq!(points, 1, "the curves hold the done jobs at the time");
        }
    );

    each_backend!(
        a_refused_sweep_writes_no_row_and_the_sweeps_list_pages_with_counts,
        |url| async move {
            let t = spawn_app(url, 6).await;
            for (body, status, field) in [
                (
                    r#"{"lug_ids": [1], "pulls_n": [3], "replicates": 21}"#,
                    422,
                    Some("replicates"),
                ),
                (
                    r#"{"lug_ids": [1], "pulls_n": [3], "replicates": 0.5}"#,
                    422,
                    Some("replicates"),
                ),
                // 5 lugs × 5 pulls × 20 beds = 500 jobs, above the 400 of a sweep
                (
                    r#"{"lug_ids": [1, 2, 3, 4, 1], "pulls_n": [1, 2, 3, 4, 5], "replicates": 20}"#,
                    422,
                    Some("replicates"),
                ),
                (
                    r#"{"lug_ids": [1, 99], "pulls_n": [3], "replicates": 2}"#,
                    422,
                    Some("lug_ids[1]"),
                ),
                // 2 × 2 × 2 = 8 jobs, and the queue holds 6: never accepted, so not a 429
                (
                    r#"{"lug_ids": [1, 2], "pulls_n": [3, 4], "replicates": 2, "duration_s": 0.35}"#,
                    422,
                    Some("replicates"),
                ),
            ] {
                let (s, v, text) = t.call("POST", "/api/sweeps", Some(body)).await;
                assert_eq!(s.as_u16(), status, "{body}: {text}");
                if let Some(f) = field {
                    assert_eq!(v["error"]["field"], f, "{body}: {text}");
                }
            }
            let (_, all, _) = t.call("GET", "/api/jobs", None).await;
            let (_, sweeps, _) = t.call("GET", "/api/sweeps", None).await;
            assert_eq!((count(&all), count(&sweeps)), (0, 0), "nothing written");

            // three sweeps of two jobs each (the queue holds all six), two a page
            for pull in [2, 3, 4] {
                let body = format!(
                    r#"{{"lug_ids": [3], "pulls_n": [{pull}], "replicates": 2,
                        "preset": "quick-preliminary", "duration_s": 0.35}}"#
                );
                let (s, _, text) = t.call("POST", "/api/sweeps", Some(&body)).await;
                assert_eq!(s, StatusCode::ACCEPTED, "{text}");
            }
            // the queue is full now: 429, and neither the sweep nor its jobs are written
            let body = r#"{"lug_ids": [1], "pulls_n": [3], "duration_s": 0.35}"#;
            let (s, _, text) = t.call("POST", "/api/sweeps", Some(body)).await;
            assert_eq!(s, StatusCode::TOO_MANY_REQUESTS, "{text}");
            let (_, all, _) = t.call("GET", "/api/jobs", None).await;
            assert_eq!(count(&all), 6);

            let (s, link, v) = get_linked(&t, "/api/sweeps?limit=2").await;
            assert_eq!(s, StatusCode::OK, "{v}");
            let ids: Vec<i64> = v
                .as_array()
                .unwrap()
                .iter()
                .map(|s| s["id"].as_i64().unwrap())
                .collect();
            let next = format!("/api/sweeps?after={}&limit=2", ids[1]);
            assert_eq!(link.as_deref(), Some(&*format!("<{next}>; rel=\"next\"")));
            let first = &v[0];
            assert_eq!(first["lug_ids"], json!([3]));
            assert_eq!(first["pulls_n"], json!([2.0]));
            assert_eq!(
                (first["replicates"].as_i64(), first["preset"].as_str()),
                (Some(2), Some("quick-preliminary"))
            );
            assert_eq!(first["total"], 2);
            assert_eq!(
                first["counts"],
                json!({"queued": 2, "running": 0, "done": 0, "failed": 0, "cancelled": 0})
            );
            assert!(first["created_at"].as_str().unwrap().ends_with('Z'));
            let (_, link, v) = get_linked(&t, &next).await;
            assert_eq!((count(&v), link), (1, None), "the last page");
            let (s, _, v) = get_linked(&t, "/api/sweeps?limit=0").await;
            assert_eq!(
                (s, &v["error"]["field"]),
                (StatusCode::UNPROCESSABLE_ENTITY, &json!("limit"))
            );
        }
    );

    each_backend!(
        every_operation_of_the_openapi_document_has_a_summary_that_says_what_it_does,
        |url| async move {
            // Swagger showed "The handler." (or the bare route) for some endpoints
            let t = spawn_app(url, 100).await;
            let (_, doc, _) = t.call("GET", "/api/openapi.json", None).await;
            let mut operations = 0;
            for (path, item) in doc["paths"].as_object().unwrap() {
                for (method, op) in item.as_object().unwrap() {
                    let summary = op["summary"].as_str().unwrap_or("");
                    assert!(
                        summary.split_whitespace().count() >= 3
                            && summary != "The handler."
                            && !summary.contains(path.as_str())
                            && !summary.starts_with('`'),
                        "{method} {path}: summary {summary:?}"
                    );
                    operations += 1;
                }
            }
            assert_eq!(operations, 39, "every route of the API");
            assert!(
                doc["paths"]["/api/comparison/range"]["post"].is_object(),
                "the comparison over a range"
            );
            assert!(
                doc["paths"]["/api/sweeps"]["get"].is_object(),
                "the sweeps' list"
            );
            for (path, method) in [
                ("/api/optimisations", "post"),
                ("/api/optimisations/{id}", "delete"),
                ("/api/optimisations/{id}/files/{name}", "get"),
                ("/api/optimisations/{id}/lug", "post"),
                ("/api/soiltests", "post"),
                ("/api/soiltests/{id}/files/{name}", "get"),
            ] {
                assert!(doc["paths"][path][method].is_object(), "{method} {path}");
            }
        }
    );
}

/// Issue 12 item 3: `GET /api/comparison` of one condition over replicate beds — means, 95 %
/// intervals, groups, ranks, the exact CSV, the page and the chart — on replicates stored
/// directly through the store with figures chosen so the answer is known.
mod replicate_comparison {
    use axum::body::Body;
    use axum::http::{HeaderMap, Request};
    use http_body_util::BodyExt;
    use lugdem::api::app;
    use lugdem::wheel::spec::{LugSpec, Scenario};
    use tower::ServiceExt;

    use super::*;
    use crate::helpers::TestApp;

    /// (status, headers, body text) of a GET through the router.
    async fn get(t: &TestApp, uri: &str) -> (StatusCode, HeaderMap, String) {
        let req = Request::get(uri).body(Body::empty()).unwrap();
        let resp = app(t.state.clone()).oneshot(req).await.unwrap();
        let (parts, body) = resp.into_parts();
        let bytes = body.collect().await.unwrap().to_bytes();
        (
            parts.status,
            parts.headers,
            String::from_utf8(bytes.to_vec()).unwrap(),
        )
    }

    /// A done job of lug `lug_id` (its section `lug` in the scenario) on the bed of `seed`, stored
    /// through the store as a worker writes it, with thrust `t_n` and rolling resistance `r_n`
    /// (so F = T − R and F/T follow), and slip and sinkage.
    async fn replicate(
        t: &TestApp,
        base: &Scenario,
        (lug_id, lug): (i64, &LugSpec),
        seed: u64,
        [t_n, r_n, slip, sinkage_m]: [f64; 4],
    ) -> i64 {
        use lugdem::store::{jobs, lease::LeaseTerms};
        let store = &t.state.store;
        let scenario = base
            .modified(|s| {
                s.lug = lug.clone();
                s.run.seed = seed;
            })
            .unwrap();
        let text =
            std::fs::read_to_string("tests/fixtures/golden/quick-standard.result.json").unwrap();
        let mut result: Value = serde_json::from_str(&text).unwrap();
        result["inputs"] = serde_json::to_value(&scenario).unwrap();
        result["lug"]["thrust_n"] = t_n.into();
        result["lug"]["rolling_resistance_n"] = r_n.into();
        result["lug"]["tractive_force_n"] = (t_n - r_n).into();
        result["lug"]["tractive_efficiency"] = ((t_n - r_n) / t_n).into();
        result["slip"] = slip.into();
        result["sinkage_m"] = sinkage_m.into();
        let (job, created) = jobs::submit(store, &scenario, lug_id).await.unwrap();
        assert!(created, "a new spec");
        let terms = LeaseTerms::new("test", std::time::Duration::from_secs(60));
        let claim = jobs::claim_next(store, &terms).await.unwrap().unwrap();
        assert_eq!(claim.job.id, job.id);
        assert!(jobs::finish(
            store,
            job.id,
            claim.attempt,
            &result.to_string(),
            "angle_deg\n"
        )
        .await
        .unwrap());
        job.id
    }

    /// The bed seeds and each bed's effect on thrust, shared by every lug on it.
    const SEEDS: [u64; 4] = [11, 12, 13, 14];
    const BED_N: [f64; 4] = [0.0, 0.4, -0.3, 0.2];
    /// Each lug's own scatter of thrust on the four beds.
    const OWN_A: [f64; 4] = [0.02, -0.01, 0.0, 0.01];
    const OWN_B: [f64; 4] = [-0.01, 0.02, 0.01, -0.02];
    const OWN_C: [f64; 4] = [0.0, 0.01, -0.01, 0.0];
    /// A lug name that is markup.
    const MARKUP: &str = "<b>x</b>";

    /// Thrust of a lug of level `level` on bed k.
    fn thrust(level: f64, own: [f64; 4], k: usize) -> f64 {
        level + BED_N[k] + own[k]
    }

    struct Stored {
        t: TestApp,
        key: String,
        /// The jobs of type-1, type-2 and the markup lug, by bed.
        jobs: [Vec<i64>; 3],
        /// The older job of type-1 on bed 11, superseded.
        superseded: i64,
    }

    /// Three lugs on four beds: type-1 and type-2 alike (their difference within their scatter),
    /// the markup-named lug 2 N (about 10 of type-1's sd) weaker in thrust and 11 points lower in
    /// F/T; type-1's bed 11 stored twice, the first time with absurd figures.
    async fn three_lugs_on_four_beds(url: &str) -> Stored {
        let t = spawn_app(url, 100).await;
        let body = serde_json::to_string(
            &json!({"name": MARKUP, "vertices_m": [[-0.005, 0], [0.005, 0], [0, 0.01]]}),
        )
        .unwrap();
        let (s, v, text) = t.call("POST", "/api/lugs", Some(&body)).await;
        assert_eq!(s, StatusCode::CREATED, "{text}");
        let markup_id = v["id"].as_i64().unwrap();
        let markup = LugSpec::Polygon {
            name: MARKUP.into(),
            vertices_m: vec![[-0.005, 0.0], [0.005, 0.0], [0.0, 0.01]],
        };
        let type_1 = LugSpec::Builtin("type-1".into());
        let type_2 = LugSpec::Builtin("type-2".into());
        let base = quick_standard(|s| s.wheel.pull_n = 4.0);
        // type-1 on bed 11 once before, as its polygon (a spec of its own, the same lug and bed)
        let type_1_polygon = LugSpec::Polygon {
            name: "type-1".into(),
            vertices_m: vec![[-0.004, 0.0], [0.004, 0.0], [0.0, 0.02]],
        };
        let superseded =
            replicate(&t, &base, (1, &type_1_polygon), 11, [50.0, 0.1, 0.9, 0.1]).await;
        let mut jobs: [Vec<i64>; 3] = Default::default();
        for (k, &seed) in SEEDS.iter().enumerate() {
            let r = 2.0 + 0.2 * BED_N[k];
            jobs[0].push(
                replicate(
                    &t,
                    &base,
                    (1, &type_1),
                    seed,
                    [thrust(10.0, OWN_A, k), r, 0.1, 0.004],
                )
                .await,
            );
            jobs[1].push(
                replicate(
                    &t,
                    &base,
                    (2, &type_2),
                    seed,
                    [thrust(10.0, OWN_B, k), r, 0.1, 0.004],
                )
                .await,
            );
            jobs[2].push(
                replicate(
                    &t,
                    &base,
                    (markup_id, &markup),
                    seed,
                    [thrust(8.0, OWN_C, k), r + 0.5, 0.12, 0.006],
                )
                .await,
            );
        }
        let key = lugdem::wheel::condition::condition_key(&base);
        Stored {
            t,
            key,
            jobs,
            superseded,
        }
    }

    fn row<'a>(v: &'a Value, lug: &str) -> &'a Value {
        v["rows"]
            .as_array()
            .unwrap_or_else(|| panic!("no rows: {v}"))
            .iter()
            .find(|r| r["lug"] == lug)
            .unwrap_or_else(|| panic!("no row of {lug}: {v}"))
    }

    fn mean_sd(x: &[f64]) -> (f64, f64) {
        let n = x.len() as f64;
        let m = x.iter().sum::<f64>() / n;
        let var = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0);
        (m, var.sqrt())
    }

    /// t_{0.975, 3}, the 97.5 % quantile of Student's t with 3 degrees of freedom.
    const T_975_3: f64 = 3.182446305284263;

    each_backend!(
        a_condition_of_3_lugs_on_4_beds_has_its_means_intervals_groups_and_ranks,
        |url| async move {
            let st = three_lugs_on_four_beds(url).await;
            let (s, _, text) = get(&st.t, &format!("/api/comparison?condition={}", st.key)).await;
            assert_eq!(s, StatusCode::OK, "{text}");
            let v: Value = serde_json::from_str(&text).unwrap();
            assert_eq!(
                (v["rank_by"].as_str(), v["alpha"].as_f64()),
                (Some("tractive_efficiency"), Some(0.05))
            );
            assert_eq!(v["condition"]["key"], st.key.as_str());
            assert_eq!(v["rows"].as_array().map(Vec::len), Some(3), "{text}");

            // type-1: the mean and the t interval of its four beds, the superseded job not among them
            let a = row(&v, "type-1");
            let thrusts: Vec<f64> = (0..4).map(|k| thrust(10.0, OWN_A, k)).collect();
            let (m, sd) = mean_sd(&thrusts);
            assert!(
                (a["figures"]["thrust_n"]["mean"].as_f64().unwrap() - m).abs() < 1e-12,
                "{a}"
            );
            let ci = a["figures"]["thrust_n"]["ci95"].as_f64().unwrap();
            assert!(
                (ci - T_975_3 * sd / 2.0).abs() < 1e-9,
                "{ci} vs {}",
                T_975_3 * sd / 2.0
            );
            assert_eq!(a["replicates"], 4);
            assert_eq!(a["lug_id"], 1);
            assert_eq!(
                a["job_ids"],
                json!(st.jobs[0]),
                "the latest job of each bed"
            );
            assert!(!a["job_ids"]
                .as_array()
                .unwrap()
                .contains(&json!(st.superseded)));
            assert_eq!(a["bed_seeds"], json!(SEEDS));

            // type-1 and type-2 cannot be told apart; the markup lug is its own group, ranked 3rd
            let b = row(&v, "type-2");
            let c = row(&v, MARKUP);
            let groups = |r: &Value| (r["group"].as_str().unwrap().to_string(), r["rank"].as_i64());
            assert_eq!(groups(a), ("a".into(), Some(1)), "{text}");
            assert_eq!(groups(b), ("a".into(), Some(1)), "{text}");
            assert_eq!(groups(c), ("b".into(), Some(3)), "{text}");
            assert_eq!(v["rows"][2]["lug"], MARKUP, "worst last");
            for f in ["thrust_n", "tractive_force_n", "tractive_efficiency"] {
                assert_eq!(c["figures"][f]["group"], "b", "{f}: {c}");
                assert_eq!(a["figures"][f]["group"], "a", "{f}: {a}");
            }
            let d = &c["difference_from_best"];
            assert_eq!(
                (
                    d["significant"].as_bool(),
                    d["paired"].as_bool(),
                    d["pairs"].as_i64()
                ),
                (Some(true), Some(true), Some(4)),
                "{d}"
            );
            assert!(
                d["mean"].as_f64().unwrap() < -0.1 && d["replicates_to_resolve"].is_null(),
                "{d}"
            );
            // the one of the alike pair that is not the best: not significant
            let second = &v["rows"][1];
            assert_eq!(
                second["difference_from_best"]["significant"], false,
                "{second}"
            );
            assert!(v["rows"][0]["difference_from_best"].is_null());
            // pairing on the shared beds cancels the bed effect: far below 1
            let gain = v["pairing"]["median_sd_ratio"].as_f64().unwrap();
            assert!(gain < 0.5, "pairing gain {gain}");
            // 3 lugs: 3 pairs × the figures the runs have (all but the net traction, which the
            // pull sets in pull mode)
            let present = a["figures"]
                .as_object()
                .unwrap()
                .values()
                .filter(|e| e["n"] == 4)
                .count();
            assert_eq!(present, lugdem::figures::FIGURES.len() - 1, "{a}");
            assert_eq!(a["figures"]["net_traction_n"]["n"], 0, "{a}");
            assert_eq!(v["pairs"].as_array().map(Vec::len), Some(3 * present));
            assert_eq!(v["left_out"], 0);

            // ranked by thrust: the same groups, the order by thrust
            let (s, _, text) = get(
                &st.t,
                &format!("/api/comparison?condition={}&rank_by=thrust_n", st.key),
            )
            .await;
            assert_eq!(s, StatusCode::OK, "{text}");
            let v: Value = serde_json::from_str(&text).unwrap();
            assert_eq!(v["rank_by"], "thrust_n");
            assert_eq!(
                (
                    row(&v, MARKUP)["group"].as_str(),
                    row(&v, MARKUP)["rank"].as_i64()
                ),
                (Some("b"), Some(3))
            );
            assert_eq!(row(&v, "type-2")["group"], "a");
            assert_eq!(v["rows"][0]["difference_from_best"], Value::Null);
        }
    );

    each_backend!(
        the_comparison_csv_is_exactly_comparison_csv_and_names_its_condition_and_bad_rank_by_is_a_422,
        |url| async move {
            let st = three_lugs_on_four_beds(url).await;
            let (s, h, csv) = get(&st.t, &format!("/api/comparison?condition={}&format=csv", st.key)).await;
            assert_eq!(s, StatusCode::OK, "{csv}");
            let lines: Vec<&str> = csv.lines().collect();
            assert!(
                lines[0].starts_with(
                    "lug,vertical_load_n,pull_n,replicates,thrust_n_mean,thrust_n_ci95,\
                     rolling_resistance_n_mean,rolling_resistance_n_ci95,tractive_force_n_mean,\
                     tractive_force_n_ci95,tractive_efficiency_mean,tractive_efficiency_ci95,\
                     slip_mean,slip_ci95,sinkage_m_mean,sinkage_m_ci95,"
                ),
                "{csv}"
            );
            assert_eq!(lines[0], lugdem::compare::csv_header().join(","));
            assert_eq!(lines.len(), 4, "{csv}");
            assert!(lines[3].starts_with("<b>x</b>,40,4,4,") && lines[3].ends_with(",b"), "{csv}");
            assert_eq!(h["content-type"], "text/csv");
            assert_eq!(h["x-lugdem-condition"], st.key.as_str());
            assert_eq!(h["x-lugdem-left-out"], "0");
            // by Accept too
            let req = Request::get(format!("/api/comparison?condition={}", st.key))
                .header("accept", "text/csv")
                .body(Body::empty())
                .unwrap();
            let resp = app(st.t.state.clone()).oneshot(req).await.unwrap();
            let bytes = resp.into_body().collect().await.unwrap().to_bytes();
            assert_eq!(String::from_utf8(bytes.to_vec()).unwrap(), csv);

            for uri in [
                format!("/api/comparison?condition={}&rank_by=bogus", st.key),
                "/api/comparison?rank_by=bogus".to_string(),
                format!("/api/comparison/plot.svg?condition={}&rank_by=bogus", st.key),
            ] {
                let (s, _, text) = get(&st.t, &uri).await;
                assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY, "{uri}: {text}");
                let v: Value = serde_json::from_str(&text).unwrap();
                assert_eq!(v["error"]["field"], "rank_by", "{uri}: {text}");
                let message = v["error"]["message"].as_str().unwrap();
                for name in ["thrust_n", "rolling_resistance_n", "tractive_force_n", "tractive_efficiency", "slip", "sinkage_m"] {
                    assert!(message.contains(name), "{message}");
                }
            }
        }
    );

    each_backend!(
        the_chart_is_svg_naming_the_lugs_and_the_page_has_the_table_and_escapes_a_markup_name,
        |url| async move {
            let st = three_lugs_on_four_beds(url).await;
            let (s, h, svg) = get(
                &st.t,
                &format!("/api/comparison/plot.svg?condition={}", st.key),
            )
            .await;
            assert_eq!(s, StatusCode::OK, "{svg}");
            assert_eq!(h["content-type"], "image/svg+xml");
            assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
            for lug in [
                "type-1 [a] n=4",
                "type-2 [a] n=4",
                "&lt;b&gt;x&lt;/b&gt; [b] n=4",
            ] {
                assert!(svg.contains(lug), "{lug}");
            }
            assert!(!svg.contains(MARKUP));
            // by job and by filters matching one condition, as the JSON answer
            let (s, _, by_job) = get(
                &st.t,
                &format!("/api/comparison/plot.svg?job_id={}", st.jobs[1][0]),
            )
            .await;
            assert_eq!((s, by_job.len()), (StatusCode::OK, svg.len()));
            let (s, _, _) = get(
                &st.t,
                "/api/comparison/plot.svg?preset=quick-standard&pull_n=4",
            )
            .await;
            assert_eq!(s, StatusCode::OK);
            // no single condition: no chart, the JSON error
            for (uri, status, field) in [
                (
                    "/api/comparison/plot.svg",
                    StatusCode::UNPROCESSABLE_ENTITY,
                    Some("condition"),
                ),
                (
                    "/api/comparison/plot.svg?pull_n=99",
                    StatusCode::NOT_FOUND,
                    None,
                ),
                (
                    "/api/comparison/plot.svg?job_id=999",
                    StatusCode::NOT_FOUND,
                    None,
                ),
                (
                    "/api/comparison/plot.svg?condition=abc",
                    StatusCode::UNPROCESSABLE_ENTITY,
                    Some("condition"),
                ),
                (
                    "/api/comparison/plot.svg?format=png",
                    StatusCode::UNPROCESSABLE_ENTITY,
                    Some("format"),
                ),
            ] {
                let (s, _, text) = get(&st.t, uri).await;
                assert_eq!(s, status, "{uri}: {text}");
                let v: Value =
                    serde_json::from_str(&text).unwrap_or_else(|_| panic!("{uri}: {text}"));
                assert!(v["error"]["code"].is_string(), "{uri}: {text}");
                if let Some(f) = field {
                    assert_eq!(v["error"]["field"], f, "{uri}: {text}");
                }
            }

            let (s, h, html) = get(
                &st.t,
                &format!("/api/comparison?condition={}&format=html", st.key),
            )
            .await;
            assert_eq!(s, StatusCode::OK);
            assert_eq!(h["content-type"], "text/html; charset=utf-8");
            assert!(html.contains("<link rel=\"stylesheet\" href=\"/static/style.css\">"));
            assert!(html.contains("<table class=\"figures\">"), "{html}");
            assert_eq!(
                html.matches("<tr><td class=\"num\">").count(),
                3,
                "a row per lug"
            );
            assert!(html.contains("&lt;b&gt;x&lt;/b&gt;"), "the name, escaped");
            assert!(!html.contains(MARKUP), "never the name as markup");
            assert!(html.contains("<span class=\"ci\">± "), "intervals");
            assert!(
                html.contains("<td class=\"group\">b</td>"),
                "the markup lug's group"
            );
            assert!(
                html.contains("Condition: quick-standard, pull mode, 40 N load, 4 N pull"),
                "{html}"
            );
            assert!(html.contains("<svg"), "the chart inline");
            assert!(html.contains("Pairing: on common beds"), "the pairing gain");
        }
    );
}

/// The workbench's API (issue 12, item 4): a job with its lug inline (written with the job or not
/// at all), a dry run, deleting an unused lug, the bed-after picture, the presets.
mod workbench_api {
    use axum::body::Body;
    use axum::http::Request;
    use http_body_util::BodyExt;
    use lugdem::api::app;
    use tower::ServiceExt;

    use super::*;
    use crate::helpers::TestApp;

    /// A quick job of an inline lug: the wedge (or `vertices`) under `name`, quick-preliminary,
    /// 0.35 s, with `extra` keys added to the body.
    fn inline_job(name: &str, vertices: &Value, extra: Value) -> String {
        let mut body = json!({
            "lug": {"name": name, "vertices_m": vertices},
            "preset": "quick-preliminary",
            "duration_s": 0.35,
        });
        for (k, v) in extra.as_object().unwrap() {
            body[k] = v.clone();
        }
        body.to_string()
    }

    fn wedge() -> Value {
        json!([[-0.005, 0], [0.005, 0], [0, 0.02]])
    }

    /// (lug names, job count) in the store, through the API.
    async fn written(t: &TestApp) -> (Vec<String>, usize) {
        let (_, lugs, _) = t.call("GET", "/api/lugs", None).await;
        let (_, jobs, _) = t.call("GET", "/api/jobs", None).await;
        let names = lugs
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l["name"].as_str().unwrap().to_string())
            .collect();
        (names, jobs.as_array().unwrap().len())
    }

    fn builtins() -> Vec<String> {
        ["type-1", "type-2", "type-3", "type-4"]
            .map(String::from)
            .to_vec()
    }

    /// (status, content type, body text) of a GET through the router.
    async fn get_typed(t: &TestApp, uri: &str) -> (StatusCode, String, String) {
        let req = Request::get(uri).body(Body::empty()).unwrap();
        let resp = app(t.state.clone()).oneshot(req).await.unwrap();
        let status = resp.status();
        let content_type = resp.headers()["content-type"].to_str().unwrap().to_string();
        let bytes = resp.into_body().collect().await.unwrap().to_bytes();
        (
            status,
            content_type,
            String::from_utf8(bytes.to_vec()).unwrap(),
        )
    }

    each_backend!(
        a_refused_job_with_its_lug_inline_writes_neither_the_lug_nor_the_job,
        |url| async move {
            // the form made the lug first, so a job refused afterwards left an orphan lug
            let t = spawn_app(url, 100).await;
            let cases = [
                // a load the wheel cannot carry: the scenario's bounds
                (
                    inline_job("wedge", &wedge(), json!({"wheel": {"vertical_load_n": -8}})),
                    422,
                    "wheel.vertical_load_n",
                ),
                // a run of 400 s: over the service's simulated-time ceiling
                (
                    inline_job("wedge", &wedge(), json!({"duration_s": 400})),
                    422,
                    "duration_s",
                ),
                (
                    inline_job("wedge", &wedge(), json!({"replicates": 21})),
                    422,
                    "replicates",
                ),
                (
                    inline_job("wedge", &json!([[0, 0], [0.01, 0.01], [0.01, 0], [0, 0.01]]), json!({})),
                    422,
                    "lug.vertices_m[0]",
                ),
                (inline_job(" ", &wedge(), json!({})), 422, "lug.name"),
                (
                    inline_job("wedge", &wedge(), json!({"lug_id": 1})),
                    422,
                    "lug",
                ),
                (r#"{"preset": "quick-preliminary"}"#.to_string(), 422, "lug"),
                (
                    r#"{"lug": {"name": "w", "vertices_m": [[0, 0], [0.01, 0], [0, 0.01]], "colour": 1}}"#
                        .to_string(),
                    422,
                    "lug.colour",
                ),
            ];
            for (body, status, field) in &cases {
                let (s, v, text) = t.call("POST", "/api/jobs", Some(body)).await;
                assert_eq!(s.as_u16(), *status, "{body}: {text}");
                assert_eq!(v["error"]["field"], *field, "{body}: {text}");
            }
            // issue 26: a load the bed cannot carry (quick-preliminary bears about 126 N; 401 N
            // put the wheel on its floor with 46,936 wall stops and was reported as a figure),
            // refused at submission by the bearable-load bound, not by the scenario's bounds
            let body = inline_job(
                "wedge",
                &wedge(),
                json!({"wheel": {"vertical_load_n": 401}}),
            );
            let (s, v, text) = t.call("POST", "/api/jobs", Some(&body)).await;
            assert_eq!(s.as_u16(), 422, "{text}");
            assert_eq!(v["error"]["field"], "wheel.vertical_load_n", "{text}");
            let message = v["error"]["message"].as_str().unwrap_or_default();
            assert!(message.contains("more than this bed can carry"), "{text}");
            assert_eq!(written(&t).await, (builtins(), 0), "nothing written");

            // the queue has no room for 3 replicates: 429, and no lug either
            let t = spawn_app(url, 2).await;
            let body = inline_job("wedge", &wedge(), json!({"replicates": 3}));
            let (s, _, text) = t.call("POST", "/api/jobs", Some(&body)).await;
            assert_eq!(s, StatusCode::TOO_MANY_REQUESTS, "{text}");
            assert_eq!(written(&t).await, (builtins(), 0), "nothing written");
        }
    );

    each_backend!(
        the_same_inline_lug_run_again_reuses_its_lug_and_its_name_with_another_polygon_is_409,
        |url| async move {
            let t = spawn_app(url, 100).await;
            let (s, first, text) = t
                .call(
                    "POST",
                    "/api/jobs",
                    Some(&inline_job("wedge", &wedge(), json!({}))),
                )
                .await;
            assert_eq!(s, StatusCode::ACCEPTED, "{text}");
            assert_eq!(
                first["lug_id"], 5,
                "stored with the job, after the four built-ins"
            );
            assert_eq!(first["scenario"]["lug"]["name"], "wedge");

            // again at another load and pull: the same lug, a new job, no new name asked
            let again = inline_job(
                "wedge",
                &wedge(),
                json!({"wheel": {"vertical_load_n": 10, "pull_n": 4}}),
            );
            let (s, v, text) = t.call("POST", "/api/jobs", Some(&again)).await;
            assert_eq!(s, StatusCode::ACCEPTED, "{text}");
            assert_eq!(v["lug_id"], 5);
            assert_ne!(v["id"], first["id"]);
            // the wedge clockwise is the same polygon (stored counter-clockwise), and names are
            // compared regardless of case: still lug 5, and the very first job again
            let clockwise = json!([[0, 0.02], [0.005, 0], [-0.005, 0]]);
            let (s, v, text) = t
                .call(
                    "POST",
                    "/api/jobs",
                    Some(&inline_job("WEDGE", &clockwise, json!({}))),
                )
                .await;
            assert_eq!(s, StatusCode::OK, "an identical spec is its job: {text}");
            assert_eq!((v["lug_id"].as_i64(), &v["id"]), (Some(5), &first["id"]));

            // the name with another polygon: 409 on lug.name, nothing written
            let taller = json!([[-0.005, 0], [0.005, 0], [0, 0.03]]);
            let (s, v, text) = t
                .call(
                    "POST",
                    "/api/jobs",
                    Some(&inline_job("Wedge", &taller, json!({}))),
                )
                .await;
            assert_eq!(s, StatusCode::CONFLICT, "{text}");
            assert_eq!(
                (v["error"]["code"].as_str(), v["error"]["field"].as_str()),
                (Some("conflict"), Some("lug.name"))
            );
            assert!(text.contains("another polygon"), "{text}");
            let mut names = builtins();
            names.push("wedge".into());
            assert_eq!(written(&t).await, (names, 2));

            // a built-in's own name and polygon runs the built-in
            let (_, type2, _) = t.call("GET", "/api/lugs/2", None).await;
            let body = inline_job("type-2", &type2["vertices_m"], json!({}));
            let (s, v, text) = t.call("POST", "/api/jobs", Some(&body)).await;
            assert_eq!(
                (s, v["lug_id"].as_i64()),
                (StatusCode::ACCEPTED, Some(2)),
                "{text}"
            );
        }
    );

    each_backend!(
        a_dry_run_makes_every_check_writes_nothing_and_answers_the_cost,
        |url| async move {
            let t = spawn_app(url, 100).await;
            let body = inline_job("wedge", &wedge(), json!({"replicates": 3}));
            let (s, v, text) = t.call("POST", "/api/jobs?dry_run=true", Some(&body)).await;
            assert_eq!(s, StatusCode::OK, "{text}");
            let preset = lugdem::wheel::spec::preset("quick-preliminary").unwrap();
            let preset = preset.modified(|s| s.run.duration_s = 0.35).unwrap();
            let cost = lugdem::wheel::cost::Cost::of(&preset);
            assert_eq!(
                v,
                json!({"ok": true, "cost": cost, "replicates": 3, "lug_id": null}),
                "the cost of one replicate; the lug would be new"
            );
            assert_eq!(v["cost"]["drive_steps"], 3500, "0.35 s at 1e-4 s");
            assert_eq!(written(&t).await, (builtins(), 0), "nothing written");

            // a dry run of a stored lug names it
            let (s, v, _) = t
                .call(
                    "POST",
                    "/api/jobs?dry_run=true",
                    Some(r#"{"lug_id": 3, "duration_s": 0.35}"#),
                )
                .await;
            assert_eq!((s, v["lug_id"].as_i64()), (StatusCode::OK, Some(3)));
            // the same 4xx as the request itself
            let refused = inline_job("wedge", &wedge(), json!({"wheel": {"vertical_load_n": -8}}));
            let (s, dry, _) = t
                .call("POST", "/api/jobs?dry_run=true", Some(&refused))
                .await;
            let (s2, real, _) = t.call("POST", "/api/jobs", Some(&refused)).await;
            assert_eq!((s, &dry), (s2, &real));
            assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY);
            let (s, v, _) = t.call("POST", "/api/jobs?dry_run=yes", Some(&body)).await;
            assert_eq!(
                (s, v["error"]["field"].as_str()),
                (StatusCode::UNPROCESSABLE_ENTITY, Some("dry_run"))
            );
            let (s, v, _) = t.call("POST", "/api/jobs?dryrun=true", Some(&body)).await;
            assert_eq!(
                (s, v["error"]["field"].as_str()),
                (StatusCode::UNPROCESSABLE_ENTITY, Some("dryrun"))
            );
            assert_eq!(written(&t).await, (builtins(), 0), "still nothing written");
            // dry_run=false is the request itself
            let (s, v, text) = t.call("POST", "/api/jobs?dry_run=false", Some(&body)).await;
            assert_eq!(s, StatusCode::ACCEPTED, "{text}");
            assert_eq!(v["job_ids"].as_array().unwrap().len(), 3);
        }
    );

    each_backend!(
        a_lug_is_deleted_only_while_no_job_uses_it_and_a_built_in_never,
        |url| async move {
            let t = spawn_app(url, 100).await;
            let (s, unused, _) = t.call("POST", "/api/lugs", Some(WEDGE)).await;
            assert_eq!(s, StatusCode::CREATED);
            let uri = format!("/api/lugs/{}", unused["id"]);
            let (s, _, text) = t.call("DELETE", &uri, None).await;
            assert_eq!((s, text.as_str()), (StatusCode::NO_CONTENT, ""));
            let (s, _, _) = t.call("GET", &uri, None).await;
            assert_eq!(s, StatusCode::NOT_FOUND);
            let (s, v, _) = t.call("DELETE", &uri, None).await;
            assert_eq!(
                (s, v["error"]["code"].as_str()),
                (StatusCode::NOT_FOUND, Some("not_found"))
            );
            assert_eq!(written(&t).await, (builtins(), 0));

            // its name is free again; a lug with two jobs is kept, saying so
            let body = inline_job("wedge", &wedge(), json!({"replicates": 2}));
            let (s, v, text) = t.call("POST", "/api/jobs", Some(&body)).await;
            assert_eq!(s, StatusCode::ACCEPTED, "{text}");
            let uri = format!("/api/lugs/{}", v["lug_id"]);
            let (s, v, text) = t.call("DELETE", &uri, None).await;
            assert_eq!(
                (s, v["error"]["code"].as_str()),
                (StatusCode::CONFLICT, Some("lug_in_use"))
            );
            assert!(
                v["error"]["message"]
                    .as_str()
                    .unwrap()
                    .contains("used by 2 jobs"),
                "{text}"
            );
            let (s, _, _) = t.call("GET", &uri, None).await;
            assert_eq!(s, StatusCode::OK, "kept");

            let (s, v, _) = t.call("DELETE", "/api/lugs/1", None).await;
            assert_eq!(
                (s, v["error"]["code"].as_str()),
                (StatusCode::CONFLICT, Some("builtin_lug"))
            );
            let (s, _, _) = t.call("DELETE", "/api/lugs/x", None).await;
            assert_eq!(s, StatusCode::NOT_FOUND);
            assert_eq!(written(&t).await.0.len(), 5);
        }
    );

    each_backend!(
        a_finished_quick_job_serves_its_bed_after_picture_and_an_older_job_says_it_was_not_recorded,
        |url| async move {
            let t = spawn_app(url, 100).await;
            let body = r#"{"lug_id": 1, "preset": "quick-preliminary", "duration_s": 0.35}"#;
            let (s, v, text) = t.call("POST", "/api/jobs", Some(body)).await;
            assert_eq!(s, StatusCode::ACCEPTED, "{text}");
            let id = v["id"].as_i64().unwrap();
            let uri = format!("/api/jobs/{id}/bed_after.svg");
            let (s, _, text) = get_typed(&t, &uri).await;
            assert_eq!(s, StatusCode::NOT_FOUND, "not done yet: {text}");
            assert_eq!(run_next_job(&t.queue).await.unwrap(), Outcome::Ran(id));
            let (s, content_type, svg) = get_typed(&t, &uri).await;
            assert_eq!(
                (s, content_type.as_str()),
                (StatusCode::OK, "image/svg+xml")
            );
            assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
            assert!(svg.contains("Bed after the pass"), "its title");
            let discs = lugdem::wheel::spec::preset("quick-preliminary")
                .unwrap()
                .soil
                .disc_count;
            let circles = svg.matches("<circle").count();
            assert!(
                circles <= discs && circles > discs * 9 / 10,
                "{circles} circles of {discs} discs"
            );
            println!(
                "bed_after.svg of {discs} discs: {} bytes, {:.1} a disc",
                svg.len(),
                svg.len() as f64 / discs as f64
            );

            // a job finished before pictures were stored
            let older = stored_done(&t, &quick_standard(|_| {}), 2, |_| {}).await;
            let (s, v, _) = t
                .call("GET", &format!("/api/jobs/{older}/bed_after.svg"), None)
                .await;
            assert_eq!(
                (s, v["error"]["code"].as_str()),
                (StatusCode::NOT_FOUND, Some("not_available"))
            );
            assert!(v["error"]["message"]
                .as_str()
                .unwrap()
                .contains("not recorded"));
            let (s, _, _) = t.call("GET", "/api/jobs/999/bed_after.svg", None).await;
            assert_eq!(s, StatusCode::NOT_FOUND);
        }
    );

    each_backend!(
        the_presets_endpoint_gives_every_preset_its_own_loads_quick_preliminary_8_n_and_6_n,
        |url| async move {
            let t = spawn_app(url, 100).await;
            let (s, content_type, text) = get_typed(&t, "/api/presets").await;
            assert_eq!(
                (s, content_type.as_str()),
                (StatusCode::OK, "application/json")
            );
            let all: Vec<Value> = serde_json::from_str(&text).unwrap();
            let names: Vec<&str> = all.iter().map(|p| p["preset"].as_str().unwrap()).collect();
            assert_eq!(names, lugdem::dem::presets::NAMES);
            assert_eq!(names.len(), 8);
            let p = &all[names
                .iter()
                .position(|n| *n == "quick-preliminary")
                .unwrap()];
            assert_eq!(
                (&p["wheel"]["vertical_load_n"], &p["wheel"]["pull_n"]),
                (&json!(8.0), &json!(6.0))
            );
            // each is the full scenario a job of that preset runs
            for (name, p) in names.iter().zip(&all) {
                let full = lugdem::wheel::spec::preset(name).unwrap();
                assert_eq!(p, &serde_json::to_value(&full).unwrap(), "{name}");
            }
        }
    );
}
