//! Regression test for the rayon-pool deadlock fixed in 4d2a121.

use std::time::Duration;

use serde_json::{json, Value};

use crate::helpers::{serve, wait_until};

/// A diagnosis next to a job settling the same bed deadlocked the rayon pool (fixed in 4d2a121).
///
/// The diagnosis fetched its beds inside its parallel part, on rayon threads, blocking each on
/// the store's settling lock; a job that held that lock settled the bed with the rayon pool, whose
/// every thread was now waiting for the job: neither ever finished. Since then the diagnosis
/// fetches its beds before the parallel part, off the pool.
///
/// Reproduced in a real server (so that a hang stays in a process the test kills, not in this
/// binary's pool) with two workers and a rayon pool of two threads (more tasks in the diagnosis's
/// parallel part than threads, whatever the machine): a job on a small bed nobody has settled is
/// claimed first and starts settling it, then a diagnosis whose baseline needs that same bed (bed
/// seed 1, one of its two seeds) is submitted and taken by the other worker. Both must finish well
/// within the timeout; a deadlock leaves both `running` for ever and fails the test there.
#[test]
fn deadlock_a_diagnosis_next_to_a_job_settling_the_same_bed_does_not_hang_the_rayon_pool() {
    // the bed: quick-standard with fewer discs; settling it takes about a second here, ten times
    // what the diagnosis needs to be claimed and ask for it
    const DISCS: u32 = 1200;
    let tmp = tempfile::tempdir().unwrap();
    let db = format!("sqlite:{}", tmp.path().join("lugdem.db").display());
    let server = serve(
        &db,
        2,
        &tmp.path().join("cache"),
        Some(&tmp.path().join("server.log")),
        &[("RAYON_NUM_THREADS", "2"), ("RUST_LOG", "lugdem=info")],
    );
    let job = json!({
        "lug_id": 1, "preset": "quick-standard", "seed": 1,
        "soil": {"disc_count": DISCS}, "wheel": {"pull_n": 4}, "duration_s": 0.35
    });
    let (s, v) = server
        .http("POST", "/api/jobs", Some(&job.to_string()))
        .unwrap();
    assert_eq!(s, 202, "{v}");
    let job = format!("/api/jobs/{}", v["id"]);
    wait_until(
        "the job claimed (it then settles its bed)",
        Duration::from_secs(60),
        Duration::from_millis(20),
        || {
            let (_, j) = server.http("GET", &job, None)?;
            (j["status"] == "running").then_some(())
        },
    );

    let points: Vec<Value> = [4.0, 8.0, 12.0]
        .iter()
        .map(|p| {
            json!({
                "vertical_load_n": 40.0, "pull_n": p,
                "slip": {"value": 0.02 * p}, "sinkage_m": {"value": 0.01}
            })
        })
        .collect();
    let diagnosis = json!({
        "measured": {
            "schema": "lugdem.measured/1",
            "baseline": {
                "preset": "quick-standard",
                "soil": {"disc_count": DISCS},
                "run": {"duration_s": 0.35, "seed": 1}
            },
            "points": points
        },
        "settings": {"candidates": ["wheel_friction"], "evaluations": 1, "seeds": 2}
    });
    let (s, v) = server
        .http("POST", "/api/diagnoses", Some(&diagnosis.to_string()))
        .unwrap();
    assert_eq!(s, 202, "{v}");
    let diagnosis = format!("/api/diagnoses/{}", v["id"]);
    // the situation of the bug: the diagnosis under way while the job has not begun its pass (its
    // progress moves from 0 only once the bed is settled and 2% of the pass is run)
    wait_until(
        "the diagnosis claimed",
        Duration::from_secs(60),
        Duration::from_millis(20),
        || {
            let (_, d) = server.http("GET", &diagnosis, None)?;
            (d["status"] != "queued").then_some(())
        },
    );
    let (_, j) = server.http("GET", &job, None).unwrap();
    assert!(
        j["status"] == "running" && j["progress"] == 0.0,
        "not reproduced: the job was past settling its bed when the diagnosis started: {j}"
    );

    let ended = |path: &str| {
        let (_, v) = server.http("GET", path, None)?;
        (v["status"] != "queued" && v["status"] != "running").then_some(v)
    };
    let (j, d) = wait_until(
        "the job and the diagnosis sharing a bed both end (a deadlock leaves them running)",
        Duration::from_secs(240),
        Duration::from_millis(200),
        || Some((ended(&job)?, ended(&diagnosis)?)),
    );
    assert_eq!(j["status"], "done", "the job: {j}");
    assert_eq!(d["status"], "done", "the diagnosis: {d}");
}
