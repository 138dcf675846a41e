//! The crash loop of issue 11: a job whose server dies while running it (SIGKILL here, an abort on
//! a failed allocation in the report) is queued again by each restart of that server; after the
//! fifth death the restart fails it ("abandoned after 5 attempts") instead, and the server stays
//! up and keeps serving the others.

use std::time::Duration;

use serde_json::Value;

use crate::helpers::{serve, wait_until, Server};

fn job(server: &Server, id: i64) -> Value {
    server
        .http("GET", &format!("/api/jobs/{id}"), None)
        .map(|(_, v)| v)
        .unwrap_or(Value::Null)
}

#[test]
fn a_job_that_kills_its_server_five_times_ends_failed_and_the_server_stays_up() {
    let tmp = tempfile::tempdir().unwrap();
    let db = format!("sqlite:{}", tmp.path().join("lugdem.db").display());
    let cache = tmp.path().join("cache");
    let mut server = serve(&db, 1, &cache, None, &[]);
    let (s, v) = server
        .http(
            "POST",
            "/api/jobs",
            Some(r#"{"lug_id": 1, "preset": "quick-preliminary", "duration_s": 5}"#),
        )
        .unwrap();
    assert_eq!(s, 202, "{v}");
    let id = v["id"].as_i64().unwrap();
    for attempt in 1..=5 {
        wait_until(
            &format!("job {id} running its attempt {attempt}"),
            Duration::from_secs(60),
            Duration::from_millis(20),
            || {
                let v = job(&server, id);
                (v["status"] == "running" && v["attempts"] == attempt).then_some(())
            },
        );
        server.proc.kill(); // SIGKILL, as the kernel's OOM killer or an abort would
        server = serve(&db, 1, &cache, None, &[]);
    }
    let v = job(&server, id);
    assert_eq!(v["status"], "failed", "{v}");
    assert_eq!(v["attempts"], 5, "{v}");
    assert!(
        v["error"]
            .as_str()
            .unwrap_or("")
            .starts_with("abandoned after 5 attempts"),
        "{v}"
    );
    // the server that failed it is up and runs other work to the end
    let (s, other) = server
        .http(
            "POST",
            "/api/jobs",
            Some(r#"{"lug_id": 2, "duration_s": 0.35}"#),
        )
        .unwrap();
    assert_eq!(s, 202, "{other}");
    let other = other["id"].as_i64().unwrap();
    wait_until(
        &format!("job {other} done"),
        Duration::from_secs(120),
        Duration::from_millis(50),
        || (job(&server, other)["status"] == "done").then_some(()),
    );
    assert_eq!(job(&server, id)["status"], "failed", "stays failed");
}
