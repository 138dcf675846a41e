//! One virtual test of the calibration on the disc bed: at given disc parameters and a fresh
//! bed seed, the soil tests the targets need, one bed each ([`crate::soiltest::run`]): the
//! biaxial series at every confinement for φ and c, the bevameter for Bekker's k and n, the heap
//! for the angle of repose. A test's figures come from its one bed (the envelope through that
//! specimen's states), so the surrogate sees the bed-to-bed scatter as its noise.

use crate::soiltest::{self, BedSource, Outcome, SoilTestSpec, TestKind};

use super::error::CalibrationError;
use super::targets::{Figure, Target};

/// The test a figure is measured by.
pub fn test_of(f: Figure) -> TestKind {
    match f {
        Figure::PeakPhiDeg | Figure::CriticalPhiDeg | Figure::CohesionPa => TestKind::Shear,
        Figure::BulkDensityKgM3 => TestKind::Density,
        Figure::BekkerKPaPerMN | Figure::BekkerN => TestKind::Bevameter,
        Figure::ReposeDeg => TestKind::Repose,
    }
}

/// The figures of one virtual test, in the targets' order, and the checks it failed.
pub struct Measured {
    /// Each target's figure (None when its fit had no answer).
    pub figures: Vec<Option<f64>>,
    /// Failed checks that bear on a targeted figure, each naming its test.
    pub problems: Vec<String>,
    /// Failed checks that concern only figures no target uses (the critical state when the
    /// critical φ is not a target): listed, not counted against the test.
    pub untargeted: Vec<String>,
}

/// Runs the tests `targets` need on `spec` (its soil and seed set by the caller), reporting the
/// fraction done to `report` (false cancels). Call it on a rayon pool thread.
pub fn measure(
    spec: &SoilTestSpec,
    targets: &[Target],
    beds: &BedSource,
    report: &(dyn Fn(f64) -> bool + Sync),
) -> Result<Measured, soiltest::SoilTestError> {
    let kinds: Vec<TestKind> = [TestKind::Shear, TestKind::Bevameter, TestKind::Repose]
        .into_iter()
        .filter(|k| targets.iter().any(|t| test_of(t.figure) == *k))
        .collect();
    let mut figures = vec![None; targets.len()];
    let critical_targeted = targets.iter().any(|t| t.figure == Figure::CriticalPhiDeg);
    let (mut problems, mut untargeted) = (Vec::new(), Vec::new());
    for (i, &kind) in kinds.iter().enumerate() {
        let share = |f: f64| report((i as f64 + f) / kinds.len() as f64);
        let r = soiltest::run(kind, spec, beds, &share)?;
        let named = |p: &String| format!("{}: {p}", kind.name());
        match &r.outcome {
            Outcome::Shear(s) if !critical_targeted => {
                let (general, critical) = soiltest::shear_problems(s);
                problems.extend(general.iter().map(named));
                untargeted.extend(critical.iter().map(named));
            }
            _ => problems.extend(r.problems.iter().map(named)),
        }
        for (j, t) in targets.iter().enumerate() {
            if test_of(t.figure) == kind {
                figures[j] = figure(&r.outcome, t.figure);
            }
        }
    }
    Ok(Measured {
        figures,
        problems,
        untargeted,
    })
}

/// Figure `f` of an outcome (the mean over its beds), if it has it.
pub fn figure(o: &Outcome, f: Figure) -> Option<f64> {
    let v = match (o, f) {
        (Outcome::Shear(s), Figure::PeakPhiDeg) => s.peak.friction_angle_deg.mean,
        (Outcome::Shear(s), Figure::CriticalPhiDeg) => s.critical.friction_angle_deg.mean,
        (Outcome::Shear(s), Figure::CohesionPa) => s.peak.cohesion_pa.mean,
        (Outcome::Density(d), Figure::BulkDensityKgM3) => d.bulk_density_kg_m3.mean,
        (Outcome::Bevameter(b), Figure::BekkerKPaPerMN) => b.k_pa_per_m_n.mean,
        (Outcome::Bevameter(b), Figure::BekkerN) => b.n.mean,
        (Outcome::Repose(r), Figure::ReposeDeg) => r.angle_deg.mean,
        _ => return None,
    };
    v.is_finite().then_some(v)
}

/// The error of test `index` at `parameters`.
pub fn failed(
    index: usize,
    seed: u64,
    parameters: String,
    source: soiltest::SoilTestError,
) -> CalibrationError {
    match source {
        soiltest::SoilTestError::Cancelled => CalibrationError::Cancelled,
        source => CalibrationError::Test {
            index,
            seed,
            parameters,
            source,
        },
    }
}
