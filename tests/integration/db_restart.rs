//! PostgreSQL restarting under a running cluster (one API server, one `lugdem worker`): while it is
//! down the API answers 503 `database_unavailable` (not a hang, not a 500), and once it is back the
//! server and the worker carry on by themselves: every job finishes once, with one result.
//!
//! Needs `LUGDEM_TEST_POSTGRES_URL` and `LUGDEM_TEST_POSTGRES_RESTART`, a shell command that
//! restarts that server (`.ci/postgres.sh` sets both), when the tests are built; ignored without
//! them. The restart drops every connection to the server, so this test holds the PostgreSQL
//! server to itself ([`pg_exclusive`]): no other PostgreSQL test of this binary runs meanwhile.

use std::process::Command;
use std::time::Duration;

use crate::helpers::backends::pg_exclusive;
use crate::helpers::{fresh_postgres_blocking, postgres_admin_url, serve, spawn, wait_until};

const POLL: Duration = Duration::from_millis(100);

#[test]
#[cfg_attr(
    not(all(lugdem_test_postgres, lugdem_test_postgres_restart)),
    ignore = "needs LUGDEM_TEST_POSTGRES_URL and LUGDEM_TEST_POSTGRES_RESTART (see .ci/postgres.sh)"
)]
fn the_server_and_the_workers_carry_on_after_postgres_restarts() {
    let _alone = pg_exclusive();
    let restart = std::env::var("LUGDEM_TEST_POSTGRES_RESTART")
        .ok()
        .filter(|c| !c.is_empty())
        .expect("LUGDEM_TEST_POSTGRES_RESTART was set when the tests were built but is unset now");
    let url = fresh_postgres_blocking(&postgres_admin_url());
    let tmp = tempfile::tempdir().unwrap();
    let cache = tmp.path().join("cache");
    let server = serve(&url, 0, &cache, None, &[]);
    let _worker = spawn(
        &[
            "worker",
            "--database",
            &url,
            "--threads",
            "1",
            "--lease-s",
            "5",
        ],
        &cache,
        None,
        &[],
    );
    let (s, sweep) = server
        .http(
            "POST",
            "/api/sweeps",
            Some(r#"{"lug_ids": [1, 2, 3], "pulls_n": [4], "preset": "quick-standard", "duration_s": 0.8}"#),
        )
        .unwrap();
    assert_eq!(s, 202, "{sweep}");
    let id = sweep["id"].as_i64().unwrap();
    wait_until("a job under way", Duration::from_secs(120), POLL, || {
        let (_, v) = server.http("GET", "/api/jobs?status=running", None)?;
        (!v.as_array()?.is_empty()).then_some(())
    });

    let stopped = Command::new("sh")
        .args(["-c", &restart])
        .status()
        .expect("running the restart command");
    assert!(stopped.success(), "`{restart}` failed");

    let done = wait_until(
        "the sweep's 3 jobs done after the restart",
        Duration::from_secs(180),
        POLL,
        || {
            let (s, v) = server.http("GET", &format!("/api/sweeps/{id}"), None)?;
            assert!(s == 200 || s == 503, "{s} {v}");
            (v["done"] == 3).then_some(v)
        },
    );
    assert_eq!(done["total"], 3);
    let (s, jobs) = server.http("GET", "/api/jobs", None).unwrap();
    assert_eq!(s, 200);
    let jobs = jobs.as_array().unwrap();
    assert_eq!(jobs.len(), 3, "nothing lost, nothing duplicated");
    for j in jobs {
        let (_, j) = server
            .http("GET", &format!("/api/jobs/{}", j["id"]), None)
            .unwrap();
        assert_eq!(j["status"], "done", "{j}");
        assert!(j["result"]["slip"].is_number(), "{j}");
    }
}
