//! The cluster: one API server with no workers of its own (`--workers 0`) and three `lugdem
//! worker` processes on one database; a 12-job sweep of quick presets; one worker killed with
//! SIGKILL while it runs a job. Every job must finish exactly once, with exactly one result each,
//! and nothing else may be lost: the killed worker's job runs again on another worker once its
//! lease (3 s here) runs out.
//!
//! On PostgreSQL (`LUGDEM_TEST_POSTGRES_URL`, a fresh database) and on a SQLite file (workers
//! sharing it on one machine).

mod common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{free_port, http, Proc};

const LEASE_S: &str = "3";

fn spawn(args: &[&str], cache: &std::path::Path, log: &std::path::Path) -> Proc {
    Proc(
        Command::new(env!("CARGO_BIN_EXE_lugdem"))
            .args(args)
            .env("LUGDEM_CACHE_DIR", cache)
            .env("RUST_LOG", "lugdem=info")
            .env("CI", "1")
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(log).unwrap())
            .spawn()
            .unwrap(),
    )
}

/// Polls `f` every 100 ms until it returns Some, for at most `limit`.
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

/// (jobs, results, distinct job ids among the results) counted in the database itself.
fn counts(url: &str) -> (i64, i64, i64) {
    const Q: &str = "SELECT (SELECT COUNT(*) FROM jobs), (SELECT COUNT(*) FROM results), \
                     (SELECT COUNT(DISTINCT job_id) FROM results)";
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap()
        .block_on(async {
            if url.starts_with("postgres") {
                let pool = sqlx::PgPool::connect(url).await.unwrap();
                sqlx::query_as(Q).fetch_one(&pool).await.unwrap()
            } else {
                let pool = sqlx::SqlitePool::connect(url).await.unwrap();
                sqlx::query_as(Q).fetch_one(&pool).await.unwrap()
            }
        })
}

/// The pid in a worker's name, `host:pid` or `host:pid/n`.
fn pid_of(worker: &str) -> Option<u32> {
    worker.rsplit_once(':')?.1.split('/').next()?.parse().ok()
}

fn sweep_with_a_killed_worker(url: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let cache = tmp.path().join("cache");
    let port = free_port();
    let addr = format!("127.0.0.1:{port}");
    let server = spawn(
        &[
            "serve",
            "--database",
            url,
            "--addr",
            &addr,
            "--workers",
            "0",
        ],
        &cache,
        &tmp.path().join("server.log"),
    );
    wait_until("the server starts", Duration::from_secs(30), || {
        http(port, "GET", "/healthz", None)
    });
    let mut workers: Vec<Proc> = (0..3)
        .map(|i| {
            spawn(
                &[
                    "worker",
                    "--database",
                    url,
                    "--threads",
                    "1",
                    "--lease-s",
                    LEASE_S,
                ],
                &cache,
                &tmp.path().join(format!("worker{i}.log")),
            )
        })
        .collect();
    let (s, sweep) = http(
        port,
        "POST",
        "/api/sweeps",
        Some(r#"{"lug_ids": [1, 2, 3, 4], "pulls_n": [2, 6, 10], "preset": "quick-linear", "duration_s": 0.8}"#),
    )
    .unwrap();
    assert_eq!(s, 202, "{sweep}");
    let sweep_id = sweep["id"].as_i64().unwrap();
    let job_ids: Vec<i64> = sweep["job_ids"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j.as_i64().unwrap())
        .collect();
    assert_eq!(job_ids.len(), 12);

    // a job well under way, and the worker process running it
    let (victim_job, victim_pid) = wait_until("a job under way", Duration::from_secs(120), || {
        let (_, jobs) = http(port, "GET", "/api/jobs?status=running", None)?;
        jobs.as_array()?.iter().find_map(|j| {
            let pid = pid_of(j["worker"].as_str()?)?;
            (j["progress"].as_f64()? > 0.1).then_some((j["id"].as_i64()?, pid))
        })
    });
    let i = workers
        .iter()
        .position(|w| w.0.id() == victim_pid)
        .expect("the job's worker is one of ours");
    let mut victim = workers.remove(i);
    victim.0.kill().unwrap(); // SIGKILL: no chance to hand the job back
    victim.0.wait().unwrap();

    let done = wait_until("the sweep finishes", Duration::from_secs(240), || {
        let (_, v) = http(port, "GET", &format!("/api/sweeps/{sweep_id}"), None)?;
        (v["done"] == 12).then_some(v)
    });
    assert_eq!(done["total"], 12);
    for id in &job_ids {
        let (_, j) = http(port, "GET", &format!("/api/jobs/{id}"), None).unwrap();
        assert_eq!(j["status"], "done", "{j}");
        assert!(j["result"]["slip"].is_number(), "job {id} has its result");
        if *id == victim_job {
            assert!(
                j["attempts"].as_i64() >= Some(2),
                "the killed job ran again: {j}"
            );
            assert_ne!(
                pid_of(j["worker"].as_str().unwrap()),
                Some(victim_pid),
                "and another worker finished it: {j}"
            );
        }
    }
    assert_eq!(
        counts(url),
        (12, 12, 12),
        "12 jobs, 12 results, one per job: nothing lost, nothing duplicated"
    );
    drop((workers, server));
}

#[test]
fn on_postgres_three_workers_one_killed_mid_job_every_job_finishes_exactly_once() {
    let Some(admin) = common::postgres_admin_url("the three-worker cluster") else {
        return;
    };
    sweep_with_a_killed_worker(&common::fresh_postgres_blocking(&admin));
}

#[test]
fn on_a_sqlite_file_three_workers_one_killed_mid_job_every_job_finishes_exactly_once() {
    let tmp = tempfile::tempdir().unwrap();
    let url = format!("sqlite:{}", tmp.path().join("cluster.db").display());
    sweep_with_a_killed_worker(&url);
}
