//! Shared by the test binaries: the backends to run a suite against, each a fresh database.
//!
//! `sqlite::memory:` always; PostgreSQL when `LUGDEM_TEST_POSTGRES_URL` names a server the tests
//! may create databases on (`postgres://lugdem@127.0.0.1:5432/postgres`). Each call makes a new
//! database `lugdem_t_<pid>_<n>` there, so tests never see each other's rows. Unset, the
//! PostgreSQL half is skipped with a line saying so, unless `LUGDEM_REQUIRE_POSTGRES=1` (as in
//! `.ci/run`), which makes it a failure.
#![allow(dead_code)]

use std::sync::atomic::{AtomicUsize, Ordering};

use sqlx::{AssertSqlSafe, Connection, Executor, PgConnection};

/// The PostgreSQL server URL for tests, or None (after saying the test is skipped there).
pub fn postgres_admin_url(test: &str) -> Option<String> {
    match std::env::var("LUGDEM_TEST_POSTGRES_URL") {
        Ok(u) if !u.is_empty() => Some(u),
        _ => {
            if std::env::var("LUGDEM_REQUIRE_POSTGRES").as_deref() == Ok("1") {
                panic!("{test}: LUGDEM_REQUIRE_POSTGRES=1 but LUGDEM_TEST_POSTGRES_URL is unset");
            }
            eprintln!(
                "skipped: {test} on PostgreSQL (set LUGDEM_TEST_POSTGRES_URL=postgres://… to run it)"
            );
            None
        }
    }
}

/// A new, empty database on the server of `admin_url`; its URL.
pub async fn fresh_postgres(admin_url: &str) -> String {
    static N: AtomicUsize = AtomicUsize::new(0);
    let name = format!(
        "lugdem_t_{}_{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    );
    let mut admin = PgConnection::connect(admin_url)
        .await
        .unwrap_or_else(|e| panic!("connecting to {admin_url}: {e}"));
    admin
        .execute(AssertSqlSafe(format!("DROP DATABASE IF EXISTS {name}")))
        .await
        .unwrap();
    admin
        .execute(AssertSqlSafe(format!("CREATE DATABASE {name}")))
        .await
        .unwrap();
    admin.close().await.unwrap();
    let (base, query) = match admin_url.split_once('?') {
        Some((b, q)) => (b, format!("?{q}")),
        None => (admin_url, String::new()),
    };
    let (server, _) = base.rsplit_once('/').expect("URL has a database path");
    format!("{server}/{name}{query}")
}

/// [`fresh_postgres`] from synchronous code.
pub fn fresh_postgres_blocking(admin_url: &str) -> String {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap()
        .block_on(fresh_postgres(admin_url))
}

/// The database URLs to run `test` against: in-memory SQLite, and a fresh PostgreSQL database when
/// one is configured.
pub async fn backends(test: &str) -> Vec<String> {
    let mut urls = vec!["sqlite::memory:".to_string()];
    if let Some(admin) = postgres_admin_url(test) {
        urls.push(fresh_postgres(&admin).await);
    }
    urls
}

/// A free TCP port on loopback.
pub fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// A minimal HTTP/1.1 client on loopback: (status, JSON body).
pub fn http(
    port: u16,
    method: &str,
    path: &str,
    body: Option<&str>,
) -> Option<(u16, serde_json::Value)> {
    use std::io::{Read, Write};
    let mut s = std::net::TcpStream::connect(("127.0.0.1", port)).ok()?;
    s.set_read_timeout(Some(std::time::Duration::from_secs(10)))
        .ok()?;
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
        .unwrap_or(serde_json::Value::Null);
    Some((status, json))
}

/// A child process killed when dropped, so that a failing test leaves no server or worker behind.
pub struct Proc(pub std::process::Child);

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}
