//! `lugdem bench --scenario diagnosis-workers`: one diagnosis on a cluster of `lugdem worker`
//! processes on one PostgreSQL, with 1 and then 2 worker processes of one simulation thread each
//! (`--threads` gives the counts). One worker claims the diagnosis and coordinates it; every other
//! worker claims its simulations from `diagnosis_sims` ([`crate::queue::diagnosis_sims`]).
//!
//! The diagnosis ([`request`]): quick-linear beds, three pulls (2, 6, 10 N; the middle one
//! calibrating), slip and sinkage measured, the candidates `wheel_friction` and
//! `rolling_resistance` with 3 parameter sets each, 2 bed seeds a point (`max_seeds` 2, so the plan
//! does not grow).
//! `wheel_friction` leaves the bed as it is; `rolling_resistance` changes the contact law and so
//! needs beds of its own, which the workers settle (and share through the store) during the round.
//! Each round gets a database of its own (created on the server of `--database`, dropped
//! afterwards), so nothing is shared between rounds but the file cache of the baseline's beds,
//! settled before the first round. A line per round: workers, simulations (the report's count),
//! passes run by each worker (from the items' `claimed_by`), wall time from submission to the
//! stored report.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{bail, Result};
use serde::Serialize;
use serde_json::{json, Value};

use super::workers::{admin, spawn_worker, with_database};
use crate::store::{diagnoses, Status, Store};

/// One round's line.
#[derive(Debug, Serialize)]
pub struct DiagnosisWorkersLine {
    /// Scenario name.
    pub scenario: &'static str,
    /// Worker processes (one simulation thread each).
    pub workers: usize,
    /// Simulations of the diagnosis (the report's `simulations`).
    pub simulations: usize,
    /// Simulation items (distinct scenarios) run, by the worker that ran them (`pid/n`).
    pub passes_by_worker: BTreeMap<String, i64>,
    /// From submission to the stored report (s).
    pub wall_s: f64,
}

/// The diagnosis of every round (module docs).
pub fn request() -> Value {
    let points: Vec<Value> = [2.0, 6.0, 10.0]
        .iter()
        .map(|p| {
            json!({
                "id": format!("pull-{p}"), "vertical_load_n": 40.0, "pull_n": p,
                "slip": {"value": 0.03 * p}, "sinkage_m": {"value": 0.02}
            })
        })
        .collect();
    json!({
        "measured": {
            "schema": "lugdem.measured/1",
            "description": "bench: diagnosis-workers",
            "baseline": {"preset": "quick-linear"},
            "points": points
        },
        "settings": {
            "candidates": ["wheel_friction", "rolling_resistance"],
            "evaluations": 3, "seeds": 2, "max_seeds": 2
        }
    })
}

/// Settles the baseline's beds (the points share them: one per seed) into the file cache.
async fn settle_baseline_beds(cache: &Path) -> Result<()> {
    let request: crate::queue::diagnosis::Request = serde_json::from_value(request())?;
    let scenarios = crate::diagnosis::diagnose::plan::point_scenarios(&request.measured)?;
    let first = request.settings.first_seed.unwrap_or(scenarios[0].run.seed);
    for seed in first..first + request.settings.seed_cap() as u64 {
        let spec = scenarios[0].with_seed(seed).bed_spec();
        let dir = cache.to_path_buf();
        tokio::task::spawn_blocking(move || crate::bedfile::cached(&spec, &dir)).await??;
    }
    Ok(())
}

/// One round with `n` workers.
async fn round(admin_url: &str, n: usize, cache: &Path) -> Result<DiagnosisWorkersLine> {
    let name = format!("lugdem_bench_diag_{}_{n}", std::process::id());
    admin(admin_url, format!("DROP DATABASE IF EXISTS {name}")).await?;
    admin(admin_url, format!("CREATE DATABASE {name}")).await?;
    let url = with_database(admin_url, &name)?;
    let result = async {
        let store = Store::open(&url).await?;
        let mut workers = (0..n)
            .map(|_| spawn_worker(&url, cache))
            .collect::<Result<Vec<_>>>()?;
        tokio::time::sleep(Duration::from_secs(2)).await; // connected and listening
        let t0 = Instant::now();
        let d = diagnoses::submit(&store, &request()).await?;
        let d = loop {
            let d = diagnoses::get(&store, d.id)
                .await?
                .ok_or_else(|| anyhow::anyhow!("diagnosis vanished"))?;
            match d.status {
                Status::Done => break d,
                Status::Failed | Status::Cancelled => {
                    bail!("the diagnosis ended {}: {:?}", d.status, d.error)
                }
                _ => {}
            }
            if t0.elapsed() > Duration::from_secs(1800) {
                bail!("the diagnosis did not finish in 30 min");
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        };
        let wall_s = t0.elapsed().as_secs_f64();
        for w in &mut workers {
            let _ = w.kill();
            let _ = w.wait();
        }
        let simulations = d
            .report
            .as_ref()
            .and_then(|r| r["simulations"].as_u64())
            .unwrap_or(0) as usize;
        let passes_by_worker = crate::store::diagnosis_sims::done_by_holder(&store, d.id)
            .await?
            .into_iter()
            .map(|(holder, k)| {
                // `host:pid/n` → `pid/n`
                (holder.rsplit(':').next().unwrap_or(&holder).to_string(), k)
            })
            .collect();
        store.close().await;
        Ok::<_, anyhow::Error>(DiagnosisWorkersLine {
            scenario: "diagnosis-workers",
            workers: n,
            simulations,
            passes_by_worker,
            wall_s,
        })
    }
    .await;
    admin(
        admin_url,
        format!("DROP DATABASE IF EXISTS {name} WITH (FORCE)"),
    )
    .await?;
    result
}

/// Runs the rounds for each worker count.
pub async fn diagnosis_workers(
    admin_url: &str,
    counts: &[usize],
    cache: PathBuf,
) -> Result<Vec<DiagnosisWorkersLine>> {
    if !admin_url.starts_with("postgres") {
        bail!(
            "--scenario diagnosis-workers needs --database postgres://… (a server it may create \
             databases on)"
        );
    }
    settle_baseline_beds(&cache).await?;
    let mut lines = Vec::new();
    for &n in counts {
        lines.push(round(admin_url, n, &cache).await?);
    }
    Ok(lines)
}
