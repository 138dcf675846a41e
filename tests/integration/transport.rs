//! The transport of `lugdem serve` under abuse (issue 11): thousands of idle connections, a
//! connection limit, an over-limit body written whole, an endless body, a stalled body. A real
//! server on loopback with short timeouts (set through their environment variables), raw
//! `TcpStream`s as the clients.

use std::io::{ErrorKind, Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::helpers::{http, serve, Server};

/// The header timeout of these servers (s): short, so that the tests run in seconds.
const HEADER_TIMEOUT_S: f64 = 2.0;

fn server(env: &[(&str, &str)]) -> (Server, tempfile::TempDir) {
    let tmp = tempfile::tempdir().unwrap();
    let header = HEADER_TIMEOUT_S.to_string();
    let mut all = vec![("LUGDEM_HEADER_TIMEOUT_S", header.as_str())];
    all.extend_from_slice(env);
    let s = serve("sqlite::memory:", 0, &tmp.path().join("cache"), None, &all);
    (s, tmp)
}

fn connect(port: u16) -> TcpStream {
    let s = TcpStream::connect(("127.0.0.1", port)).expect("connecting");
    s.set_nodelay(true).unwrap();
    s
}

/// This process's soft limit of open files (from /proc/self/limits), which the server inherits.
fn open_files_limit() -> usize {
    let limits = std::fs::read_to_string("/proc/self/limits").unwrap_or_default();
    limits
        .lines()
        .find(|l| l.starts_with("Max open files"))
        .and_then(|l| l.split_whitespace().nth(3))
        .and_then(|n| n.parse().ok())
        .unwrap_or(1024)
}

/// Waits (at most `limit`) for the server to close `s`: Some(time waited) on EOF or reset, None
/// while it stays open.
fn closed_within(s: &mut TcpStream, limit: Duration) -> Option<Duration> {
    let t0 = Instant::now();
    s.set_read_timeout(Some(limit)).unwrap();
    let mut buf = [0u8; 256];
    loop {
        match s.read(&mut buf) {
            Ok(0) => return Some(t0.elapsed()),
            Ok(_) => continue, // an answer (408) before the close
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                return None
            }
            Err(_) => return Some(t0.elapsed()),
        }
    }
}

/// (status, JSON body) of the answer on `s`, read to the end.
fn answer(s: &mut TcpStream) -> (u16, Value) {
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    let mut raw = Vec::new();
    s.read_to_end(&mut raw).expect("reading the answer");
    let text = String::from_utf8_lossy(&raw);
    let status = text
        .split(' ')
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or_else(|| panic!("no status line in {text:?}"));
    let body = text.split("\r\n\r\n").nth(1).unwrap_or("");
    (status, serde_json::from_str(body).unwrap_or(Value::Null))
}

#[test]
fn two_thousand_idle_connections_leave_healthz_answering_and_close_after_the_header_timeout() {
    // the test and the server each hold one descriptor per connection
    let n = 2000.min(open_files_limit().saturating_sub(200) / 2);
    assert!(n >= 500, "this machine allows only {n} connections");
    let (server, _tmp) = server(&[("LUGDEM_MAX_CONNECTIONS", "4096")]);
    let opened = Instant::now();
    let mut idle: Vec<TcpStream> = (0..n).map(|_| connect(server.port)).collect();
    let open_s = opened.elapsed().as_secs_f64();

    let t = Instant::now();
    let health = http(server.port, "GET", "/healthz", None);
    let health_ms = t.elapsed().as_secs_f64() * 1e3;
    assert_eq!(
        health.map(|(s, _)| s),
        Some(200),
        "with {n} idle connections"
    );
    assert!(health_ms < 1000.0, "/healthz took {health_ms:.0} ms");

    // a fresh connection, and a kept-alive one that has had its answer, each watched by a thread
    let watch = |mut s: TcpStream, from: Instant| {
        std::thread::spawn(move || {
            closed_within(&mut s, Duration::from_secs(10)).map(|_| from.elapsed().as_secs_f64())
        })
    };
    let fresh = watch(connect(server.port), Instant::now());
    let mut kept = connect(server.port);
    kept.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
        .unwrap();
    let mut buf = [0u8; 512];
    kept.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    assert!(kept.read(&mut buf).unwrap() > 0, "the answer");
    let kept = watch(kept, Instant::now());

    // still open halfway through the timeout, closed soon after it
    let half = Duration::from_secs_f64(HEADER_TIMEOUT_S / 2.0);
    std::thread::sleep(half.saturating_sub(opened.elapsed()));
    assert_eq!(
        closed_within(&mut idle[n - 1], Duration::from_millis(50)),
        None,
        "the last idle connection is open after {:?}",
        opened.elapsed()
    );
    let deadline = Duration::from_secs_f64(HEADER_TIMEOUT_S + open_s + 5.0);
    let mut latest = Duration::ZERO;
    for (i, s) in idle.iter_mut().enumerate() {
        let left = deadline.saturating_sub(opened.elapsed()) + Duration::from_millis(10);
        closed_within(s, left).unwrap_or_else(|| {
            panic!(
                "idle connection {i} still open {:?} after it was opened",
                opened.elapsed()
            )
        });
        latest = latest.max(opened.elapsed());
    }
    let window = HEADER_TIMEOUT_S - 0.1..HEADER_TIMEOUT_S + 1.0;
    let first_closed = fresh
        .join()
        .unwrap()
        .expect("a fresh idle connection closes");
    assert!(
        window.contains(&first_closed),
        "an idle connection was closed after {first_closed:.2} s (header timeout {HEADER_TIMEOUT_S} s)"
    );
    let kept_s = kept
        .join()
        .unwrap()
        .expect("the kept-alive connection closes");
    assert!(
        window.contains(&kept_s),
        "a kept-alive connection was closed {kept_s:.2} s after its answer"
    );
    eprintln!(
        "{n} idle connections opened in {open_s:.2} s; /healthz answered in {health_ms:.1} ms; \
         all closed {:.2} s after the first opened; a fresh one after {first_closed:.2} s, a \
         kept-alive one {kept_s:.2} s after its answer",
        latest.as_secs_f64()
    );
}

#[test]
fn connections_beyond_the_limit_wait_until_an_idle_one_is_closed() {
    let (server, _tmp) = server(&[("LUGDEM_MAX_CONNECTIONS", "20")]);
    let idle: Vec<TcpStream> = (0..20).map(|_| connect(server.port)).collect();
    std::thread::sleep(Duration::from_millis(300)); // all twenty accepted
    let t = Instant::now();
    let health = http(server.port, "GET", "/healthz", None);
    let waited = t.elapsed().as_secs_f64();
    assert_eq!(health.map(|(s, _)| s), Some(200));
    assert!(
        (HEADER_TIMEOUT_S - 0.3 - 0.5..HEADER_TIMEOUT_S + 2.0).contains(&waited),
        "the 21st connection was answered after {waited:.2} s, when the idle ones were closed \
         ({HEADER_TIMEOUT_S} s)"
    );
    drop(idle);
    let t = Instant::now();
    assert_eq!(
        http(server.port, "GET", "/healthz", None).map(|(s, _)| s),
        Some(200)
    );
    assert!(
        t.elapsed() < Duration::from_secs(1),
        "below the limit again"
    );
}

#[test]
fn a_client_writing_a_whole_over_limit_body_reads_the_json_413() {
    let (server, _tmp) = server(&[]);
    let len = 100 * 1024; // the limit is 64 KiB
    let (head, tail) = (r#"{"lug_id": 1, "preset": ""#, r#""}"#);
    let body = format!("{head}{}{tail}", "x".repeat(len - head.len() - tail.len()));
    let mut s = connect(server.port);
    write!(
        s,
        "POST /api/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\
         Content-Length: {len}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    // as a client on a network writes: a chunk at a time, so the server answers mid-body
    for chunk in body.as_bytes().chunks(4096) {
        s.write_all(chunk).expect("the server reads the whole body");
        std::thread::sleep(Duration::from_millis(2));
    }
    let (status, v) = answer(&mut s);
    assert_eq!(status, 413, "{v}");
    assert_eq!(v["error"]["code"], "body_too_large", "{v}");
    assert!(
        v["error"]["message"].as_str().unwrap().contains("64 KiB"),
        "{v}"
    );
}

#[test]
fn a_body_beyond_the_discard_bound_is_cut_instead_of_read_to_its_end() {
    let (server, _tmp) = server(&[]);
    let len: usize = 64 * 1024 * 1024;
    let mut s = connect(server.port);
    write!(
        s,
        "POST /api/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\
         Content-Length: {len}\r\n\r\n"
    )
    .unwrap();
    s.set_write_timeout(Some(Duration::from_secs(10))).unwrap();
    let chunk = vec![b' '; 64 * 1024];
    let t = Instant::now();
    let mut written = 0;
    while written < len {
        match s.write(&chunk) {
            Ok(k) => written += k,
            Err(_) => break,
        }
    }
    assert!(
        written < len / 4,
        "the server read {written} of {len} bytes; it discards at most 1 MiB past the limit"
    );
    assert!(
        t.elapsed() < Duration::from_secs(9),
        "cut at once, not by a timeout"
    );
}

#[test]
fn a_stalled_body_is_answered_408_after_the_body_timeout() {
    let (server, _tmp) = server(&[("LUGDEM_BODY_TIMEOUT_S", "1")]);
    let mut s = connect(server.port);
    s.write_all(
        b"POST /api/lugs HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\
          Content-Length: 100\r\nConnection: close\r\n\r\n{\"name\": ",
    )
    .unwrap();
    let t = Instant::now();
    let (status, v) = answer(&mut s);
    let waited = t.elapsed().as_secs_f64();
    assert_eq!(status, 408, "{v}");
    assert_eq!(v["error"]["code"], "body_timeout", "{v}");
    assert!((0.9..3.0).contains(&waited), "answered after {waited:.2} s");
}
