//! A worker stopped with SIGTERM (a deploy, a machine being drained) hands its running job back to
//! the queue at once, instead of leaving it to its lease, and exits; the next worker runs it.
//! On a SQLite file, so that it runs without PostgreSQL: the shutdown path is the same code.

use std::process::Command;
use std::time::Duration;

use crate::helpers::{serve, spawn, wait_until};

const POLL: Duration = Duration::from_millis(100);

#[test]
fn a_worker_stopped_with_sigterm_hands_its_job_back_and_the_next_worker_runs_it() {
    let tmp = tempfile::tempdir().unwrap();
    let url = format!("sqlite:{}", tmp.path().join("lugdem.db").display());
    let cache = tmp.path().join("cache");
    let server = serve(&url, 0, &cache, None, &[]);
    // a lease far longer than the test: only the hand-back can free the job in time
    let worker_args = [
        "worker",
        "--database",
        &url,
        "--threads",
        "1",
        "--lease-s",
        "600",
    ];
    let mut first = spawn(&worker_args, &cache, None, &[]);
    let (s, job) = server
        .http(
            "POST",
            "/api/jobs",
            Some(r#"{"lug_id": 1, "duration_s": 2}"#),
        )
        .unwrap();
    assert_eq!(s, 202, "{job}");
    let path = format!("/api/jobs/{}", job["id"]);
    wait_until(
        "the job is under way",
        Duration::from_secs(120),
        POLL,
        || {
            let (_, j) = server.http("GET", &path, None)?;
            (j["status"] == "running" && j["progress"].as_f64()? > 0.05).then_some(())
        },
    );
    let term = Command::new("kill")
        .args(["-TERM", &first.id().to_string()])
        .status()
        .unwrap();
    assert!(term.success());
    let exit = wait_until(
        "the worker exits after SIGTERM",
        Duration::from_secs(30),
        POLL,
        || first.0.try_wait().unwrap(),
    );
    assert!(exit.success(), "a clean exit: {exit}");
    let (_, j) = server.http("GET", &path, None).unwrap();
    assert_eq!(j["status"], "queued", "handed back: {j}");
    assert_eq!(j["attempts"], 1);

    let _second = spawn(&worker_args, &cache, None, &[]);
    let j = wait_until(
        "the next worker runs the job",
        Duration::from_secs(120),
        POLL,
        || {
            let (_, j) = server.http("GET", &path, None)?;
            (j["status"] == "done").then_some(j)
        },
    );
    assert_eq!(j["attempts"], 2, "{j}");
    assert!(j["result"]["slip"].is_number());
}
