//! Wheel passes on disk: the [`Outcome`] of one rig-slice scenario, kept under the cache
//! directory's `passes/`, so that a prediction run again pays only for the passes it has not run
//! yet: the two-step protocol's "before" after a plain prediction, a candidate equal to the rig's
//! own value, a benchmark repeated, a prediction cut short and started again.
//!
//! # The key
//! A pass is keyed by the SHA-256 of `{"physics": P, "scenario": S}`: S the scenario's JSON (its
//! bed spec and seed included, so the bed is part of it) and P the build's digest of the sources
//! the pass's figures depend on (`LUGDEM_PASS_PHYSICS`, from `build.rs`: the DEM core, the wheel,
//! `Cargo.lock`). A binary built after any edit there keys its passes apart and runs them again; a
//! binary built after edits elsewhere (the service, the statistics, the docs) reuses them. The
//! file is named by the key's first 24 hex digits and holds the whole key: a file whose key is
//! not the requested one (renamed, copied, or unreadable) is ignored and the pass is run.
//!
//! To run every pass afresh, remove `passes/` from the cache directory.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::rig::predict::Outcome;
use crate::wheel::spec::Scenario;

/// The digest of the physics sources this binary was built from (module docs).
pub const PHYSICS: &str = env!("LUGDEM_PASS_PHYSICS");

/// A cached pass: its key and its outcome.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Stored {
    key: String,
    physics: String,
    outcome: Outcome,
}

/// The key of `scenario`'s pass under this binary's physics (module docs).
pub fn key(scenario: &Scenario) -> String {
    crate::digest::json_sha256(&json!({"physics": PHYSICS, "scenario": scenario}))
}

/// The file of `scenario`'s pass under the cache directory `dir`.
pub fn path(dir: &Path, scenario: &Scenario) -> PathBuf {
    dir.join("passes")
        .join(format!("pass-{}.json", &key(scenario)[..24]))
}

/// The cached outcome of `scenario`'s pass, if `dir` holds it under its whole key.
pub fn load(dir: &Path, scenario: &Scenario) -> Option<Outcome> {
    let text = std::fs::read_to_string(path(dir, scenario)).ok()?;
    let stored: Stored = serde_json::from_str(&text).ok()?;
    (stored.key == key(scenario)).then_some(stored.outcome)
}

/// Keeps `outcome` as `scenario`'s pass under `dir`, atomically (a temporary file renamed into
/// place, so that a pass cut short never leaves half a file).
pub fn save(dir: &Path, scenario: &Scenario, outcome: &Outcome) -> Result<()> {
    let path = path(dir, scenario);
    let stored = Stored {
        key: key(scenario),
        physics: PHYSICS.into(),
        outcome: outcome.clone(),
    };
    let parent = path.parent().expect("a pass file has a directory");
    std::fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
    let tmp = path.with_extension(format!("tmp-{}", std::process::id()));
    std::fs::write(&tmp, serde_json::to_string_pretty(&stored)?)
        .with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, &path).with_context(|| format!("renaming into {}", path.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::predict::PassFigures;

    fn scenario(seed: u64) -> Scenario {
        crate::wheel::spec::parse("{}").unwrap().with_seed(seed)
    }

    fn figures(pull: f64) -> Outcome {
        Outcome::Sound(PassFigures {
            drawbar_pull_n: pull,
            torque_nm: 0.5,
            sinkage_m: 0.01,
            slip: 0.2,
        })
    }

    /// A kept pass is read back as it was, for its own scenario only.
    #[test]
    fn a_saved_pass_is_read_back_for_its_scenario_and_for_no_other() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (scenario(1), scenario(2));
        assert!(load(dir.path(), &a).is_none());
        save(dir.path(), &a, &figures(1.25)).unwrap();
        assert_eq!(load(dir.path(), &a), Some(figures(1.25)));
        assert!(
            load(dir.path(), &b).is_none(),
            "another seed is another pass"
        );
        let unsound = Outcome::Unsound("the wheel reached the floor".into());
        save(dir.path(), &b, &unsound).unwrap();
        assert_eq!(load(dir.path(), &b), Some(unsound));
    }

    /// A file renamed to another scenario's name is not that scenario's pass.
    #[test]
    fn a_pass_file_under_another_scenarios_name_is_ignored() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (scenario(1), scenario(2));
        save(dir.path(), &a, &figures(1.0)).unwrap();
        std::fs::rename(path(dir.path(), &a), path(dir.path(), &b)).unwrap();
        assert!(load(dir.path(), &b).is_none());
        std::fs::write(path(dir.path(), &a), "not json").unwrap();
        assert!(
            load(dir.path(), &a).is_none(),
            "an unreadable file is a miss"
        );
    }

    /// User story: a prediction run again is served its kept passes, without settling a bed.
    #[test]
    fn the_rig_simulator_serves_a_kept_pass_without_settling_its_bed() {
        use crate::rig::predict::Simulator;
        let dir = tempfile::tempdir().unwrap();
        let sc = scenario(7);
        save(dir.path(), &sc, &figures(3.5)).unwrap();
        let sim = crate::cli::rig_cmd::DemRig::new(dir.path());
        assert_eq!(sim.simulate(&sc).unwrap(), figures(3.5));
        assert_eq!(sim.counts(), (0, 1), "none run, one from the cache");
        let beds = std::fs::read_dir(dir.path())
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .path()
                    .extension()
                    .is_some_and(|x| x == "bed")
            })
            .count();
        assert_eq!(beds, 0, "no bed was settled");
    }

    /// The physics digest is the build's: 16 hex digits, part of every key.
    #[test]
    fn the_key_carries_the_builds_physics_digest() {
        assert_eq!(PHYSICS.len(), 16);
        assert!(PHYSICS.chars().all(|c| c.is_ascii_hexdigit()));
        let sc = scenario(1);
        let without = crate::digest::json_sha256(&json!({"physics": "", "scenario": sc}));
        assert_ne!(key(&sc), without);
    }
}
