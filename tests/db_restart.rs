//! PostgreSQL restarting under a running cluster (one API server, one `lugdem worker`): while it is
//! down the API answers 503 `database_unavailable` (not a hang, not a 500), and once it is back the
//! server and the worker carry on by themselves: every job finishes once, with one result.
//!
//! Needs `LUGDEM_TEST_POSTGRES_URL` and `LUGDEM_TEST_POSTGRES_RESTART`, a shell command that
//! restarts that server (`.ci/postgres.sh` sets both). This test binary holds this one test, so
//! the restart cannot disturb another test.

mod common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{free_port, http, Proc};

fn spawn(args: &[&str], cache: &std::path::Path) -> Proc {
    Proc(
        Command::new(env!("CARGO_BIN_EXE_lugdem"))
            .args(args)
            .env("LUGDEM_CACHE_DIR", cache)
            .env("CI", "1")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    )
}

fn wait_until<T>(what: &str, limit: Duration, mut f: impl FnMut() -> Option<T>) -> T {
    let t0 = Instant::now();
    loop {
        if let Some(v) = f() {
            return v;
        }
        assert!(t0.elapsed() < limit, "{what}: not within {limit:?}");
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn the_server_and_the_workers_carry_on_after_postgres_restarts() {
    let Some(admin) = common::postgres_admin_url("the PostgreSQL restart") else {
        return;
    };
    let restart = match std::env::var("LUGDEM_TEST_POSTGRES_RESTART") {
        Ok(c) if !c.is_empty() => c,
        _ => {
            assert!(
                std::env::var("LUGDEM_REQUIRE_POSTGRES").as_deref() != Ok("1"),
                "LUGDEM_REQUIRE_POSTGRES=1 but LUGDEM_TEST_POSTGRES_RESTART is unset"
            );
            eprintln!("skipped: the PostgreSQL restart (set LUGDEM_TEST_POSTGRES_RESTART)");
            return;
        }
    };
    let url = common::fresh_postgres_blocking(&admin);
    let tmp = tempfile::tempdir().unwrap();
    let cache = tmp.path().join("cache");
    let port = free_port();
    let addr = format!("127.0.0.1:{port}");
    let server = spawn(
        &[
            "serve",
            "--database",
            &url,
            "--addr",
            &addr,
            "--workers",
            "0",
        ],
        &cache,
    );
    wait_until("the server starts", Duration::from_secs(30), || {
        http(port, "GET", "/healthz", None)
    });
    let worker = spawn(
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
    );
    let (s, sweep) = http(
        port,
        "POST",
        "/api/sweeps",
        Some(r#"{"lug_ids": [1, 2, 3], "pulls_n": [4], "preset": "quick-standard", "duration_s": 0.8}"#),
    )
    .unwrap();
    assert_eq!(s, 202, "{sweep}");
    let id = sweep["id"].as_i64().unwrap();
    wait_until("a job under way", Duration::from_secs(120), || {
        let (_, v) = http(port, "GET", "/api/jobs?status=running", None)?;
        (!v.as_array()?.is_empty()).then_some(())
    });

    let stopped = Command::new("sh")
        .args(["-c", &restart])
        .status()
        .expect("running the restart command");
    assert!(stopped.success(), "`{restart}` failed");

    let done = wait_until("the sweep finishes", Duration::from_secs(180), || {
        let (s, v) = http(port, "GET", &format!("/api/sweeps/{id}"), None)?;
        assert!(s == 200 || s == 503, "{s} {v}");
        (v["done"] == 3).then_some(v)
    });
    assert_eq!(done["total"], 3);
    let (s, jobs) = http(port, "GET", "/api/jobs", None).unwrap();
    assert_eq!(s, 200);
    let jobs = jobs.as_array().unwrap();
    assert_eq!(jobs.len(), 3, "nothing lost, nothing duplicated");
    for j in jobs {
        let (_, j) = http(port, "GET", &format!("/api/jobs/{}", j["id"]), None).unwrap();
        assert_eq!(j["status"], "done", "{j}");
        assert!(j["result"]["slip"].is_number(), "{j}");
    }
    drop((worker, server));
}
