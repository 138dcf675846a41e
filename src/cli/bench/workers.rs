//! `lugdem bench --scenario workers`: throughput of a cluster of `lugdem worker` processes on one
//! PostgreSQL, with 1 and then 2 worker processes of one simulation thread each. Each round gets a
//! database of its own (created on the server of `--database`, dropped afterwards) and the same
//! sweep: the four built-in lugs × three pulls on `quick-linear`, 12 jobs of 1.2 s simulated. The
//! bed is settled into the file cache before the first round, so the rounds time the runs alone,
//! from submission to the last result.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Context, Result};
use serde::Serialize;
use sqlx::{AssertSqlSafe, Connection, Executor, PgConnection};

use crate::store::{jobs, sweeps, Store};
use crate::wheel::spec::Scenario;

/// One round's line.
#[derive(Debug, Serialize)]
pub struct WorkersLine {
    /// Scenario name.
    pub scenario: &'static str,
    /// Worker processes (one simulation thread each).
    pub workers: usize,
    /// Jobs in the sweep.
    pub jobs: usize,
    /// From submission to the last result (s).
    pub wall_s: f64,
    /// Jobs per second.
    pub jobs_per_s: f64,
}

/// The sweep: (scenario, lug id) for lugs type-1…4 at 2, 6 and 10 N.
fn sweep() -> Result<Vec<(Scenario, i64)>> {
    let mut items = Vec::new();
    for lug in 1..=4 {
        for pull in [2.0, 6.0, 10.0] {
            let s = crate::wheel::spec::parse(&format!(
                r#"{{"preset": "quick-linear", "lug": "type-{lug}", "wheel": {{"pull_n": {pull}}}}}"#
            ))?;
            items.push((s, lug));
        }
    }
    Ok(items)
}

/// `admin_url` with its database replaced by `name`.
pub(super) fn with_database(admin_url: &str, name: &str) -> Result<String> {
    let (base, query) = match admin_url.split_once('?') {
        Some((b, q)) => (b, format!("?{q}")),
        None => (admin_url, String::new()),
    };
    let (server, _) = base
        .rsplit_once('/')
        .filter(|(s, _)| s.contains("://") && !s.ends_with('/'))
        .ok_or_else(|| anyhow!("--database must be postgres://…/DATABASE"))?;
    Ok(format!("{server}/{name}{query}"))
}

pub(super) async fn admin(admin_url: &str, sql: String) -> Result<()> {
    let mut conn = PgConnection::connect(admin_url)
        .await
        .context("connecting to the PostgreSQL server")?;
    conn.execute(AssertSqlSafe(sql)).await?;
    conn.close().await?;
    Ok(())
}

pub(super) fn spawn_worker(url: &str, cache: &Path) -> Result<Child> {
    Command::new(std::env::current_exe()?)
        .args(["worker", "--database", url, "--threads", "1", "--cache"])
        .arg(cache)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .context("starting a worker")
}

/// One round's cluster: a database of its own on the server of `admin_url`
/// (`lugdem_bench_<tag>_<pid>_<n>`), `n` `lugdem worker --threads 1` processes on it, given two
/// seconds to connect and listen; `body` runs on a store of that database; then the workers are
/// killed and the database dropped, whatever `body` gave.
pub(super) async fn with_cluster<T, F, Fut>(
    admin_url: &str,
    tag: &str,
    n: usize,
    cache: &Path,
    body: F,
) -> Result<T>
where
    F: FnOnce(Store) -> Fut,
    Fut: std::future::Future<Output = Result<T>>,
{
    // a name of digits and underscores only: it goes into CREATE DATABASE as is
    let name = format!("lugdem_bench_{tag}_{}_{n}", std::process::id());
    admin(admin_url, format!("DROP DATABASE IF EXISTS {name}")).await?;
    admin(admin_url, format!("CREATE DATABASE {name}")).await?;
    let url = with_database(admin_url, &name)?;
    let result = async {
        let store = Store::open(&url).await?;
        let mut workers = (0..n)
            .map(|_| spawn_worker(&url, cache))
            .collect::<Result<Vec<_>>>()?;
        tokio::time::sleep(Duration::from_secs(2)).await; // connected and listening
        let out = body(store.clone()).await;
        for w in &mut workers {
            let _ = w.kill();
            let _ = w.wait();
        }
        store.close().await;
        out
    }
    .await;
    admin(
        admin_url,
        format!("DROP DATABASE IF EXISTS {name} WITH (FORCE)"),
    )
    .await?;
    result
}

/// One round with `n` workers.
async fn round(admin_url: &str, n: usize, cache: &Path) -> Result<WorkersLine> {
    with_cluster(admin_url, "jobs", n, cache, |store| async move {
        let items = sweep()?;
        let t0 = Instant::now();
        sweeps::create(&store, &serde_json::json!({"bench": "workers"}), &items).await?;
        loop {
            let done = jobs::list(&store, Some(crate::store::Status::Done), None)
                .await?
                .len();
            if done == items.len() {
                break;
            }
            if !jobs::list(&store, Some(crate::store::Status::Failed), None)
                .await?
                .is_empty()
            {
                bail!("a job failed");
            }
            if t0.elapsed() > Duration::from_secs(900) {
                bail!("the sweep did not finish in 15 min");
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        let wall_s = t0.elapsed().as_secs_f64();
        Ok(WorkersLine {
            scenario: "workers",
            workers: n,
            jobs: items.len(),
            wall_s,
            jobs_per_s: items.len() as f64 / wall_s,
        })
    })
    .await
}

/// Runs the rounds for each worker count; the lines, then the ratio of the last to the first.
pub async fn workers(
    admin_url: &str,
    counts: &[usize],
    cache: PathBuf,
) -> Result<Vec<WorkersLine>> {
    if !admin_url.starts_with("postgres") {
        bail!("--scenario workers needs --database postgres://… (a server it may create databases on)");
    }
    let (first, _) = sweep()?.remove(0);
    let spec = first.bed_spec();
    let dir = cache.clone();
    tokio::task::spawn_blocking(move || crate::bedfile::cached(&spec, &dir)).await??;
    let mut lines = Vec::new();
    for &n in counts {
        lines.push(round(admin_url, n, &cache).await?);
    }
    Ok(lines)
}
