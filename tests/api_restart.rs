//! Jobs that survive: a server killed with SIGKILL mid-job is started again on the same database
//! file, and the interrupted job runs again to the end, with nothing else lost.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// A minimal HTTP/1.1 client on loopback: (status, JSON body).
fn http(port: u16, method: &str, path: &str, body: Option<&str>) -> Option<(u16, Value)> {
    let mut s = TcpStream::connect(("127.0.0.1", port)).ok()?;
    s.set_read_timeout(Some(Duration::from_secs(10))).ok()?;
    let body = body.unwrap_or("");
    let req = format!(
        "{method} {path} HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    );
    s.write_all(req.as_bytes()).ok()?;
    let mut text = String::new();
    s.read_to_string(&mut text).ok()?;
    let status = text.split(' ').nth(1)?.parse().ok()?;
    let json = text
        .split("\r\n\r\n")
        .nth(1)
        .and_then(|b| serde_json::from_str(b).ok())
        .unwrap_or(Value::Null);
    Some((status, json))
}

fn serve(db: &str, port: u16, cache: &std::path::Path) -> Child {
    let child = Command::new(env!("CARGO_BIN_EXE_lugdem"))
        .args([
            "serve",
            "--database",
            db,
            "--addr",
            &format!("127.0.0.1:{port}"),
            "--workers",
            "1",
        ])
        .env("LUGDEM_CACHE_DIR", cache)
        .env("CI", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while http(port, "GET", "/healthz", None).is_none() {
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "server did not start"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    child
}

fn wait_for(port: u16, id: i64, limit: Duration, done: impl Fn(&Value) -> bool) -> Value {
    let t0 = Instant::now();
    loop {
        if let Some((200, v)) = http(port, "GET", &format!("/api/jobs/{id}"), None) {
            if done(&v) {
                return v;
            }
        }
        assert!(
            t0.elapsed() < limit,
            "job {id} did not get there in {limit:?}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn a_job_running_when_the_server_is_killed_runs_again_after_a_restart() {
    let tmp = tempfile::tempdir().unwrap();
    let db = format!("sqlite:{}", tmp.path().join("lugdem.db").display());
    let cache = tmp.path().join("cache");
    let port = free_port();
    let mut server = serve(&db, port, &cache);
    let (s, first) = http(
        port,
        "POST",
        "/api/jobs",
        Some(r#"{"lug_id": 1, "duration_s": 1.5}"#),
    )
    .unwrap();
    assert_eq!(s, 202);
    let (_, second) = http(
        port,
        "POST",
        "/api/jobs",
        Some(r#"{"lug_id": 2, "duration_s": 0.3}"#),
    )
    .unwrap();
    let (a, b) = (
        first["id"].as_i64().unwrap(),
        second["id"].as_i64().unwrap(),
    );
    wait_for(port, a, Duration::from_secs(60), |v| {
        v["status"] == "running" && v["progress"].as_f64().unwrap() > 0.05
    });
    server.kill().unwrap(); // SIGKILL
    server.wait().unwrap();

    let port = free_port();
    let mut server = serve(&db, port, &cache);
    let va = wait_for(port, a, Duration::from_secs(120), |v| v["status"] == "done");
    let vb = wait_for(port, b, Duration::from_secs(120), |v| v["status"] == "done");
    assert!(va["result"]["slip"].is_number() && vb["result"]["slip"].is_number());
    let (_, all) = http(port, "GET", "/api/jobs", None).unwrap();
    assert_eq!(
        all.as_array().unwrap().len(),
        2,
        "nothing lost, nothing duplicated"
    );
    server.kill().unwrap();
    server.wait().unwrap();
}
