//! Jobs that survive: a server killed with SIGKILL mid-job is started again on the same database
//! file, and the interrupted job runs again to the end, with nothing else lost.

use std::time::Duration;

use serde_json::Value;

use crate::helpers::{serve, wait_until, Server};

fn job_reaches(
    server: &Server,
    id: i64,
    what: &str,
    limit: Duration,
    done: impl Fn(&Value) -> bool,
) -> Value {
    wait_until(
        &format!("job {id} {what}"),
        limit,
        Duration::from_millis(50),
        || match server.http("GET", &format!("/api/jobs/{id}"), None) {
            Some((200, v)) if done(&v) => Some(v),
            _ => None,
        },
    )
}

#[test]
fn a_job_running_when_the_server_is_killed_runs_again_after_a_restart() {
    let tmp = tempfile::tempdir().unwrap();
    let db = format!("sqlite:{}", tmp.path().join("lugdem.db").display());
    let cache = tmp.path().join("cache");
    let mut server = serve(&db, 1, &cache, None, &[]);
    let (s, first) = server
        .http(
            "POST",
            "/api/jobs",
            Some(r#"{"lug_id": 1, "duration_s": 1.5}"#),
        )
        .unwrap();
    assert_eq!(s, 202);
    let (_, second) = server
        .http(
            "POST",
            "/api/jobs",
            Some(r#"{"lug_id": 2, "duration_s": 0.35}"#),
        )
        .unwrap();
    let (a, b) = (
        first["id"].as_i64().unwrap(),
        second["id"].as_i64().unwrap(),
    );
    job_reaches(
        &server,
        a,
        "is running past 5%",
        Duration::from_secs(60),
        |v| v["status"] == "running" && v["progress"].as_f64().unwrap() > 0.05,
    );
    server.proc.kill(); // SIGKILL
    drop(server);

    let server = serve(&db, 1, &cache, None, &[]);
    let va = job_reaches(&server, a, "is done", Duration::from_secs(120), |v| {
        v["status"] == "done"
    });
    let vb = job_reaches(&server, b, "is done", Duration::from_secs(120), |v| {
        v["status"] == "done"
    });
    assert!(va["result"]["slip"].is_number() && vb["result"]["slip"].is_number());
    let (_, all) = server.http("GET", "/api/jobs", None).unwrap();
    assert_eq!(
        all.as_array().unwrap().len(),
        2,
        "nothing lost, nothing duplicated"
    );
}
