//! A worker stopped with SIGTERM (a deploy, a machine being drained) hands its running job back to
//! the queue at once, instead of leaving it to its lease, and exits; the next worker runs it.
//! On a SQLite file, so that it runs without PostgreSQL: the shutdown path is the same code.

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
fn a_worker_stopped_with_sigterm_hands_its_job_back_and_the_next_worker_runs_it() {
    let tmp = tempfile::tempdir().unwrap();
    let url = format!("sqlite:{}", tmp.path().join("lugdem.db").display());
    let cache = tmp.path().join("cache");
    let port = free_port();
    let addr = format!("127.0.0.1:{port}");
    let _server = spawn(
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
    let mut first = spawn(&worker_args, &cache);
    let (s, job) = http(
        port,
        "POST",
        "/api/jobs",
        Some(r#"{"lug_id": 1, "duration_s": 2}"#),
    )
    .unwrap();
    assert_eq!(s, 202, "{job}");
    let path = format!("/api/jobs/{}", job["id"]);
    wait_until("the job is under way", Duration::from_secs(120), || {
        let (_, j) = http(port, "GET", &path, None)?;
        (j["status"] == "running" && j["progress"].as_f64()? > 0.05).then_some(())
    });
    let term = Command::new("kill")
        .args(["-TERM", &first.0.id().to_string()])
        .status()
        .unwrap();
    assert!(term.success());
    let exit = wait_until("the worker exits", Duration::from_secs(30), || {
        first.0.try_wait().unwrap()
    });
    assert!(exit.success(), "a clean exit: {exit}");
    let (_, j) = http(port, "GET", &path, None).unwrap();
    assert_eq!(j["status"], "queued", "handed back: {j}");
    assert_eq!(j["attempts"], 1);

    let _second = spawn(&worker_args, &cache);
    let j = wait_until("the next worker runs it", Duration::from_secs(120), || {
        let (_, j) = http(port, "GET", &path, None)?;
        (j["status"] == "done").then_some(j)
    });
    assert_eq!(j["attempts"], 2, "{j}");
    assert!(j["result"]["slip"].is_number());
}
