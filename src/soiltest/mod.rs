//! # Virtual soil tests on the disc bed
//!
//! The laboratory and in-situ tests an engineer calibrates a DEM soil on, run on lugdem's own
//! discs and contact laws (the [`crate::dem`] core's `World`, the same [`crate::dem::BedSpec`]s and
//! presets as the wheel pass, rigid rig parts as a [`crate::dem::rig`] boundary), each with its
//! set-up, equations and validity checks in its module:
//!
//! * [`biaxial`] and [`shear`]: biaxial compression at three or more confinements → the peak and
//!   critical-state Mohr–Coulomb φ and c ([`mohr_coulomb`]);
//! * [`bevameter`]: plate sinkage → p(z) and Bekker's k and n ([`bekker`]);
//! * [`repose`]: a heap from a lifted container → the angle of repose;
//! * [`density`]: the settled bed → packing fraction, porosity and the slice's bulk density.
//!
//! A layer beside the wheel pass: pure (no IO, no async; the in-situ tests get their settled beds
//! from a [`BedSource`] the caller supplies, e.g. the CLI's bed cache), each test steppable like
//! [`crate::wheel::pass::WheelPass`] (`new` → `step` → `state` → `finish`), and a series
//! ([`run`]) over `beds` seeds in parallel, every figure with its mean, sd, 95 % t interval and n
//! over beds ([`over_beds`]). A result is never a silent number: every test lists its checks
//! ([`validity`]), and a series is valid only when all its tests are.
//!
//! # 2D
//! Every test is a slice of thickness t (the soil's `thickness_m`): stresses and pressures are
//! forces over (length × t), a plate is a strip in plane strain, a bulk density is the slice's
//! mass over its volume. A 2D disc packing is denser and rounder than a sand: its friction angle
//! without rolling resistance is well below a sand's, and its packing fraction well above a sand's
//! solid fraction. The results say what they are; mapping them onto a sand is the calibration's
//! business.

pub mod bekker;
pub mod bevameter;
pub mod biaxial;
pub mod cell;
pub mod density;
pub mod error;
pub mod least_squares;
pub mod mohr_coulomb;
pub mod over_beds;
pub mod progress;
pub mod repose;
pub mod shear;
pub mod soil;
pub mod spec;
pub mod specimen;
pub mod stationarity;
pub mod validity;

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::dem::{BedSpec, World};

pub use error::{SoilTestError, SpecError};
pub use progress::Stepped;
pub use soil::Soil;
pub use spec::{SoilTestSpec, TestKind};

/// Schema of a soil test's `result.json`.
pub const SCHEMA: &str = "lugdem.soiltest/1";

/// Why a [`BedSource`] could not give a bed.
pub type BedError = Box<dyn std::error::Error + Send + Sync>;

/// Where an in-situ test gets the settled bed of a spec: prepared here, or read from a cache.
pub type BedSource<'a> = dyn Fn(&BedSpec) -> Result<World, BedError> + Sync + 'a;

/// Prepares the bed of `spec` (no cache): the [`BedSource`] of a caller without one.
pub fn prepare_bed(spec: &BedSpec) -> Result<World, BedError> {
    Ok(spec.prepare()?.0)
}

/// What a test measured (boxed: a result is built once and read, and the four differ in size).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The shear series.
    Shear(Box<shear::ShearResult>),
    /// The bevameter series.
    Bevameter(Box<bevameter::BevameterResult>),
    /// The repose series.
    Repose(Box<repose::ReposeResult>),
    /// The density series.
    Density(Box<density::DensityResult>),
}

/// A soil test's result: what ran, on what, whether it is valid, and its figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SoilTestResult {
    /// [`SCHEMA`].
    pub schema: String,
    /// The test.
    pub test: TestKind,
    /// The soil it ran on.
    pub soil: Soil,
    /// Beds (specimens, heaps) per figure: the n of every interval.
    pub beds: usize,
    /// Whether every test of the series passed every check.
    pub valid: bool,
    /// The failed checks, each with the bed (and confinement) it is about.
    pub problems: Vec<String>,
    /// Wall-clock time of the series (s), beds from a cache not prepared.
    pub wall_s: f64,
    /// The figures, under the test's name.
    #[serde(flatten)]
    pub outcome: Outcome,
}

/// Runs the `test` series of `spec` (in-situ beds from `beds`), reporting its fraction done to
/// `report`, which returns false to cancel. Call it on a rayon pool thread
/// ([`crate::dem::on_pool`]): the beds run in parallel.
pub fn run(
    test: TestKind,
    spec: &SoilTestSpec,
    beds: &BedSource,
    report: &(dyn Fn(f64) -> bool + Sync),
) -> Result<SoilTestResult, SoilTestError> {
    let t0 = Instant::now();
    let (outcome, problems) = match test {
        TestKind::Shear => {
            let r = shear::run(spec, report)?;
            let (mut problems, critical) = shear_problems(&r);
            problems.extend(critical);
            (Outcome::Shear(Box::new(r)), problems)
        }
        TestKind::Bevameter => {
            let r = bevameter::run(spec, beds, report)?;
            let mut problems: Vec<String> = r.pooled_error.iter().cloned().collect();
            problems.extend(seeded(r.plates.iter().map(|p| (p.seed, &p.validity))));
            (Outcome::Bevameter(Box::new(r)), problems)
        }
        TestKind::Repose => {
            let r = repose::run(spec, report)?;
            let problems = seeded(r.heaps.iter().map(|h| (h.seed, &h.validity)));
            (Outcome::Repose(Box::new(r)), problems)
        }
        TestKind::Density => {
            let r = density::run(spec, beds, report)?;
            let problems = seeded(r.beds.iter().map(|b| (b.seed, &b.validity)));
            (Outcome::Density(Box::new(r)), problems)
        }
    };
    Ok(SoilTestResult {
        schema: SCHEMA.into(),
        test,
        soil: spec.soil.clone(),
        beds: spec.beds,
        valid: problems.is_empty(),
        problems,
        wall_s: t0.elapsed().as_secs_f64(),
        outcome,
    })
}

/// The failed checks of a shear series, split: those that bear on every figure of the series
/// (the peak envelope's fit, each specimen's width, confinement, rate and overlap), and those
/// that concern only the critical state (its envelope's fit and
/// [`biaxial::CRITICAL_STATE_CHECKS`]), which a user after the peak φ and c can set aside.
pub fn shear_problems(r: &shear::ShearResult) -> (Vec<String>, Vec<String>) {
    let specimens: Vec<(u64, f64, &validity::Validity)> = r
        .tests
        .iter()
        .map(|t| (t.seed, t.confining_pa, &t.validity))
        .collect();
    split_shear_checks(
        r.peak.pooled_error.as_ref(),
        r.critical.pooled_error.as_ref(),
        &specimens,
    )
}

/// [`shear_problems`] of the envelopes' fit errors and each specimen's (seed, σ₃, checks).
fn split_shear_checks(
    peak_error: Option<&String>,
    critical_error: Option<&String>,
    specimens: &[(u64, f64, &validity::Validity)],
) -> (Vec<String>, Vec<String>) {
    let mut general: Vec<String> = peak_error.into_iter().cloned().collect();
    let mut critical: Vec<String> = critical_error.into_iter().cloned().collect();
    for (seed, confining_pa, validity) in specimens {
        for c in validity.checks.iter().filter(|c| !c.passed) {
            let line = format!("seed {seed}, σ₃ = {confining_pa} Pa: {}", c.message);
            if biaxial::CRITICAL_STATE_CHECKS.contains(&c.name.as_str()) {
                critical.push(line);
            } else {
                general.push(line);
            }
        }
    }
    (general, critical)
}

fn seeded<'a>(tests: impl Iterator<Item = (u64, &'a validity::Validity)>) -> Vec<String> {
    tests
        .flat_map(|(seed, v)| v.problems().map(move |p| format!("seed {seed}: {p}")))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::validity::{Check, Validity};
    use super::*;

    /// User story: an engineer calibrating the peak φ and c is told of a specimen too narrow
    /// for a shear band (it bears on every figure), while a critical state not reached is set
    /// apart as a check of a figure not asked for.
    #[test]
    fn a_critical_state_not_reached_is_set_apart_from_checks_that_bear_on_the_peak() {
        let narrow = Check::at_least("discs_across_specimen", 8.0, 10.0, "too narrow".into());
        let drift = Check::at_most(
            biaxial::CRITICAL_STATE_CHECKS[0],
            3.0,
            2.0,
            "drifting".into(),
        );
        let dilating = Check::at_most(
            biaxial::CRITICAL_STATE_CHECKS[1],
            0.2,
            0.1,
            "dilating".into(),
        );
        let fine = Check::at_most("max_overlap_fraction", 0.01, 0.2, "fine".into());
        let a = Validity::of(vec![narrow, drift, fine.clone()]);
        let b = Validity::of(vec![dilating, fine]);
        let critical_fit = "the critical envelope has one point".to_string();
        let (general, critical) = split_shear_checks(
            None,
            Some(&critical_fit),
            &[(1, 1000.0, &a), (2, 5000.0, &b)],
        );
        assert_eq!(general, ["seed 1, σ₃ = 1000 Pa: too narrow"]);
        assert_eq!(
            critical,
            [
                "the critical envelope has one point",
                "seed 1, σ₃ = 1000 Pa: drifting",
                "seed 2, σ₃ = 5000 Pa: dilating",
            ]
        );
    }
}
