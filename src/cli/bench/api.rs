//! `lugdem bench --scenario api`: latency of `GET /api/comparison` on loopback while two DEM jobs
//! run on the server's two workers. A bounded loop: `requests` sequential requests, or 60 s, which
//! ever ends first; each request opens its own connection (as a script's one-off call does).

use std::io::{Read, Write};
use std::net::TcpStream;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{anyhow, Result};
use serde::Serialize;
use tokio::sync::Notify;

use crate::api::{app, AppState};
use crate::queue::{worker_loop, Queue};
use crate::store::{jobs, Store};

/// The report line.
#[derive(Debug, Serialize)]
pub struct ApiLoadLine {
    /// Scenario name.
    pub scenario: &'static str,
    /// Requests timed.
    pub requests: usize,
    /// Of those, how many were answered while both jobs were still running.
    pub during_jobs: usize,
    /// Median latency (ms).
    pub p50_ms: f64,
    /// 99th percentile latency (ms).
    pub p99_ms: f64,
    /// Slowest (ms).
    pub max_ms: f64,
}

fn get(addr: std::net::SocketAddr, path: &str) -> Result<u16> {
    let mut s = TcpStream::connect(addr)?;
    s.set_read_timeout(Some(Duration::from_secs(10)))?;
    write!(
        s,
        "GET {path} HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n"
    )?;
    let mut text = String::new();
    s.read_to_string(&mut text)?;
    text.split(' ')
        .nth(1)
        .and_then(|c| c.parse().ok())
        .ok_or_else(|| anyhow!("bad response"))
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((p * (sorted.len() - 1) as f64).round() as usize).min(sorted.len() - 1);
    sorted[i]
}

/// Runs the benchmark on a throwaway in-memory server.
pub async fn api_load(requests: usize, cache_dir: std::path::PathBuf) -> Result<ApiLoadLine> {
    let store = Store::open("sqlite::memory:").await?;
    let wake = Arc::new(Notify::new());
    let queue = Queue::new(store.clone(), cache_dir, wake.clone());
    let workers: Vec<_> = (0..2)
        .map(|n| tokio::spawn(worker_loop(queue.worker(n))))
        .collect();
    let state = AppState {
        store: store.clone(),
        wake,
        queue_capacity: 100,
        api_token: None,
        ceilings: crate::wheel::cost::Ceilings::default(),
    };
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await?;
    let addr = listener.local_addr()?;
    let server = tokio::spawn(async move { axum::serve(listener, app(state)).await });
    // two jobs for the workers, submitted through the store as the API would
    let mut ids = Vec::new();
    for lug in [1, 2] {
        let scenario = crate::wheel::spec::parse(&format!(
            r#"{{"preset": "quick-linear", "lug": "type-{lug}", "wheel": {{"pull_n": 18}}, "run": {{"duration_s": 3}}}}"#
        ))?;
        ids.push(jobs::submit(&store, &scenario, lug).await?.0.id);
    }
    queue.wake.notify_waiters();
    let t0 = Instant::now();
    while jobs::list(&store, Some(crate::store::Status::Running), None)
        .await?
        .len()
        < 2
    {
        if t0.elapsed() > Duration::from_secs(60) {
            return Err(anyhow!("the jobs did not start"));
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    let started = Instant::now();
    let mut lat = Vec::with_capacity(requests);
    let mut during = 0;
    for _ in 0..requests {
        if started.elapsed() > Duration::from_secs(60) {
            break;
        }
        let running = jobs::list(&store, Some(crate::store::Status::Running), None)
            .await?
            .len()
            == 2;
        let t = Instant::now();
        let code = tokio::task::spawn_blocking(move || {
            get(addr, "/api/comparison?preset=quick-linear&pull_n=18")
        })
        .await??;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        if code != 200 {
            return Err(anyhow!("GET /api/comparison answered {code}"));
        }
        if running {
            during += 1;
        }
        lat.push(ms);
    }
    server.abort();
    for w in workers {
        w.abort();
    }
    lat.sort_by(f64::total_cmp);
    Ok(ApiLoadLine {
        scenario: "api-comparison-while-2-jobs-run",
        requests: lat.len(),
        during_jobs: during,
        p50_ms: percentile(&lat, 0.5),
        p99_ms: percentile(&lat, 0.99),
        max_ms: lat.last().copied().unwrap_or(f64::NAN),
    })
}
