//! The HTTP API through the router (no socket), on each backend (in-memory SQLite, and a fresh
//! PostgreSQL database when `LUGDEM_TEST_POSTGRES_URL` is set): every endpoint so far, bad input
//! of each kind, deduplication, cancellation and the queue limit.

use axum::http::StatusCode;
use lugdem::queue::{run_next, run_next_job, Outcome};
use serde_json::{json, Value};

use crate::each_backend;
use crate::helpers::{spawn_app, spawn_app_with_token};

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
        let rows = v.as_array().unwrap();
        assert_eq!(rows.len(), 2);
        assert!(rows[0]["tractive_efficiency"].as_f64() >= rows[1]["tractive_efficiency"].as_f64());
        assert_eq!(
            (rows[0]["rank"].as_i64(), rows[1]["rank"].as_i64()),
            (Some(1), Some(2))
        );
        let lugs: Vec<&str> = rows.iter().map(|r| r["lug"].as_str().unwrap()).collect();
        assert!(lugs.contains(&"type-1") && lugs.contains(&"type-3"));
        let (s, _, csv) = t
            .call("GET", "/api/comparison?pull_n=5&format=csv", None)
            .await;
        assert_eq!(s, StatusCode::OK);
        assert_eq!(csv.lines().count(), 3);
        assert!(csv.starts_with("rank,lug_id,lug,job_id,thrust_n"));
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
        // valid as a spec, but a smooth rim of friction 0.05 cannot carry a pull of 30 N: the
        // wheel is dragged back off the bin before any steady part
        let bad = r#"{"lug_id": 1, "wheel": {"lug_count": 0, "friction": 0.05, "pull_n": 30}, "duration_s": 0.35}"#;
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
            v["error"].as_str().unwrap().contains("end of the bin"),
            "{}",
            v["error"]
        );
        assert!(v.get("result").is_none());
        let (_, v, _) = t.call("GET", &format!("/api/jobs/{good_id}"), None).await;
        assert_eq!(v["status"], "done");
    }
);

/// A measured data set on the quick bed: three pulls, slip and sinkage, the middle one calibrating.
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

each_backend!(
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
