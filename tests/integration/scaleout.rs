//! The cluster: one API server with no workers of its own (`--workers 0`) and three `lugdem
//! worker` processes on one database; a 12-job sweep of quick presets; one worker killed with
//! SIGKILL while it runs a job. Every job must finish exactly once, with exactly one result each,
//! and nothing else may be lost: the killed worker's job runs again on another worker once its
//! lease (3 s here) runs out.
//!
//! On PostgreSQL (`LUGDEM_TEST_POSTGRES_URL`, a fresh database) and on a SQLite file (workers
//! sharing it on one machine).

use std::path::Path;
use std::time::Duration;

use crate::helpers::{
    fresh_postgres_blocking, postgres_admin_url, serve, spawn, wait_until, PgShared, Proc,
};

const LEASE_S: &str = "3";
const POLL: Duration = Duration::from_millis(100);

fn worker(url: &str, cache: &Path, log: &Path) -> Proc {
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
        cache,
        Some(log),
        &[("RUST_LOG", "lugdem=info")],
    )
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
    let server = serve(
        url,
        0,
        &cache,
        Some(&tmp.path().join("server.log")),
        &[("RUST_LOG", "lugdem=info")],
    );
    let mut workers: Vec<Proc> = (0..3)
        .map(|i| worker(url, &cache, &tmp.path().join(format!("worker{i}.log"))))
        .collect();
    let (s, sweep) = server
        .http(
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
    let (victim_job, victim_pid) = wait_until(
        "a job more than 10% done",
        Duration::from_secs(120),
        POLL,
        || {
            let (_, jobs) = server.http("GET", "/api/jobs?status=running", None)?;
            jobs.as_array()?.iter().find_map(|j| {
                let pid = pid_of(j["worker"].as_str()?)?;
                (j["progress"].as_f64()? > 0.1).then_some((j["id"].as_i64()?, pid))
            })
        },
    );
    let i = workers
        .iter()
        .position(|w| w.id() == victim_pid)
        .expect("the job's worker is one of ours");
    let mut victim = workers.remove(i);
    victim.kill(); // SIGKILL: no chance to hand the job back

    let done = wait_until(
        "all 12 jobs of the sweep done",
        Duration::from_secs(240),
        POLL,
        || {
            let (_, v) = server.http("GET", &format!("/api/sweeps/{sweep_id}"), None)?;
            (v["done"] == 12).then_some(v)
        },
    );
    assert_eq!(done["total"], 12);
    for id in &job_ids {
        let (_, j) = server
            .http("GET", &format!("/api/jobs/{id}"), None)
            .unwrap();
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
#[cfg_attr(
    not(lugdem_test_postgres),
    ignore = "needs LUGDEM_TEST_POSTGRES_URL (see .ci/postgres.sh)"
)]
fn on_postgres_three_workers_one_killed_mid_job_every_job_finishes_exactly_once() {
    let _shared = PgShared::enter();
    sweep_with_a_killed_worker(&fresh_postgres_blocking(&postgres_admin_url()));
}

#[test]
fn on_a_sqlite_file_three_workers_one_killed_mid_job_every_job_finishes_exactly_once() {
    let tmp = tempfile::tempdir().unwrap();
    let url = format!("sqlite:{}", tmp.path().join("cluster.db").display());
    sweep_with_a_killed_worker(&url);
}
