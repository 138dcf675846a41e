//! A calibration of the disc bed from its spec, end to end:
//!
//! 1. the start soil, with the disc density set to ρ_bulk/P₀ when it is free (P₀ =
//!    [`FILL_PACKING`], a settled bidisperse 2D bed's packing fraction: the bulk density is nearly
//!    linear in the disc density, so no test is spent on it);
//! 2. the surrogate's loop ([`super::fit::Calibrator`]) over the other free parameters, each
//!    virtual test ([`super::lab`]) on a fresh bed seed;
//! 3. with a bulk density target, a density series of `density_beds` beds at the calibrated
//!    parameters: its packing fraction P ± h_P gives ρ_disc = ρ_bulk/P directly, with the 95 %
//!    interval ρ_disc·(1 ± 1.96·√((σ_t/ρ_bulk)² + (h_P/1.96/P)²)), and the bulk density reached
//!    P·ρ_disc ± h_P·ρ_disc (P measured at ρ₀: the discs' overlaps under their own weight, a share
//!    ρ·g·H·t·d/kn of a diameter, are what ties P to ρ, and stay small at the stiffnesses the
//!    tests accept). Without disc density free, the series' bulk density is the figure reached;
//! 4. the verdict ([`super::report::verdict`]).

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::soiltest::over_beds::OverBeds;
use crate::soiltest::soil::FILL_PACKING;
use crate::soiltest::{self, BedSource, Outcome, Soil, TestKind};

use super::error::CalibrationError;
use super::fit::{overlaps, Budget, Calibrator, Fitted, Iteration, Problem, Reached, TestRun};
use super::lab;
use super::params::{Free, Parameter};
use super::reach::{Extreme, Reach};
use super::report;
use super::spec::CalibrationSpec;
use super::targets::{Target, Z95};

/// Schema of `calibration.json`.
pub const SCHEMA: &str = "lugdem.calibration/1";

/// The density series that solved the disc density.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DensityStep {
    /// Disc density the series ran at (kg/m³).
    pub at_disc_density_kg_m3: f64,
    /// Packing fraction P over its beds.
    pub packing_fraction: OverBeds,
    /// Bulk density measured (kg/m³) over its beds.
    pub bulk_density_kg_m3: OverBeds,
    /// Its bed seeds.
    pub seeds: Vec<u64>,
    /// Checks it failed.
    pub problems: Vec<String>,
}

/// A calibration's answer: `calibration.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// [`SCHEMA`].
    pub schema: String,
    /// The verdict in words, first.
    pub verdict: String,
    /// What holds the calibrated soil to the conditions of its tests, in words
    /// ([`super::report::cautions`]); empty when nothing does.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cautions: Vec<String>,
    /// Whether every target is within its interval.
    pub calibrated: bool,
    /// The soil it started from.
    pub start: Soil,
    /// The calibrated soil (`soil.json`).
    pub soil: Soil,
    /// The free parameters and their bounds.
    pub free: Vec<Free>,
    /// The budget of the surrogate's tests.
    pub budget: Budget,
    /// Each free parameter calibrated, with its 95 % interval.
    pub parameters: Vec<Fitted>,
    /// Each target against what is reached.
    pub targets: Vec<Reached>,
    /// χ² of the surrogates at the calibrated point.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub misfit: Option<f64>,
    /// The density series, if a bulk density is targeted.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density: Option<DensityStep>,
    /// Every test of the surrogate, in order.
    pub tests: Vec<TestRun>,
    /// The surrogate's convergence.
    pub convergence: Vec<Iteration>,
    /// Virtual tests run in all (the surrogate's and the density series' beds).
    pub virtual_tests: usize,
    /// Wall-clock time (s).
    pub wall_s: f64,
}

/// Calibrates `spec` (in-situ beds from `beds`), reporting the fraction done to `report`
/// (false cancels). Each test runs on the rayon pool ([`crate::dem::on_pool`]).
pub fn calibrate(
    spec: &CalibrationSpec,
    beds: &BedSource,
    report: &(dyn Fn(f64) -> bool + Sync),
) -> Result<Calibration, CalibrationError> {
    let t0 = Instant::now();
    let bulk = spec.bulk_density();
    let surrogate_targets = spec.surrogate_targets();
    let units = (if surrogate_targets.is_empty() {
        0
    } else {
        spec.budget.tests
    }) + usize::from(bulk.is_some());
    let mut soil = spec.soil.clone();
    soil.preset = None;
    if let (Some(t), Some(f)) = (bulk, spec.disc_density) {
        Parameter::DiscDensity.write(&mut soil, (t.value / FILL_PACKING).clamp(f.min, f.max));
    }
    let mut parameters = Vec::new();
    let mut targets = Vec::new();
    let (mut tests, mut convergence, mut misfit) = (Vec::new(), Vec::new(), None);
    if !surrogate_targets.is_empty() {
        let problem = Problem {
            free: spec.free.clone(),
            targets: surrogate_targets.clone(),
        };
        let mut cal = Calibrator::new(problem, spec.budget);
        while let Some(planned) = cal.plan()? {
            let k = cal.done();
            let mut at = soil.clone();
            for (f, v) in spec.free.iter().zip(&planned.values) {
                f.parameter.write(&mut at, *v);
            }
            let mut test = spec.tests.clone();
            test.soil = at;
            test.first_seed = planned.seed;
            let described = describe(&spec.free, &planned.values);
            let fail =
                |e: soiltest::SoilTestError| lab::failed(k, planned.seed, described.clone(), e);
            test.validate().map_err(|e| fail(e.into()))?;
            let share = |f: f64| report((k as f64 + f) / units as f64);
            let m = crate::dem::on_pool(|| lab::measure(&test, &surrogate_targets, beds, &share))
                .map_err(fail)?;
            cal.record(planned, m.figures, m.problems, m.untargeted);
        }
        let fit = cal.finish()?;
        for p in &fit.parameters {
            p.parameter.write(&mut soil, p.value);
        }
        parameters = fit.parameters;
        targets = fit.targets;
        tests = fit.tests;
        convergence = fit.convergence;
        misfit = Some(fit.misfit);
    }
    let mut density = None;
    if let Some(t) = bulk {
        let done = units - 1;
        let mut test = spec.tests.clone();
        test.soil = soil.clone();
        test.beds = spec.density_beds;
        test.first_seed = spec
            .budget
            .first_seed
            .wrapping_add(spec.budget.tests as u64);
        let fail = |e: soiltest::SoilTestError| {
            lab::failed(
                tests.len(),
                test.first_seed,
                "the density series at the calibrated parameters".into(),
                e,
            )
        };
        test.validate().map_err(|e| fail(e.into()))?;
        let share = |f: f64| report((done as f64 + f) / units as f64);
        let r = crate::dem::on_pool(|| soiltest::run(TestKind::Density, &test, beds, &share))
            .map_err(fail)?;
        let Outcome::Density(d) = &r.outcome else {
            unreachable!("a density run gives a density outcome")
        };
        let step = DensityStep {
            at_disc_density_kg_m3: Parameter::DiscDensity.read(&soil),
            packing_fraction: d.packing_fraction,
            bulk_density_kg_m3: d.bulk_density_kg_m3,
            seeds: test.seeds(),
            problems: r.problems.clone(),
        };
        let (fitted, reached) = solve_density(t, spec.disc_density, &step);
        if let Some(f) = fitted {
            Parameter::DiscDensity.write(&mut soil, f.value);
            parameters.push(f);
        }
        targets.push(reached);
        density = Some(step);
    }
    targets.sort_by_key(|r| spec.targets.iter().position(|t| *t == r.target));
    let (calibrated, verdict) = report::verdict(&targets);
    Ok(Calibration {
        schema: SCHEMA.into(),
        verdict,
        cautions: report::cautions(spec, &soil),
        calibrated,
        start: spec.soil.clone(),
        soil,
        free: spec.free.iter().copied().chain(spec.disc_density).collect(),
        budget: spec.budget,
        parameters,
        targets,
        misfit,
        virtual_tests: tests.len() + density.as_ref().map_or(0, |d| d.seeds.len()),
        density,
        tests,
        convergence,
        wall_s: t0.elapsed().as_secs_f64(),
    })
}

/// "μ 0.52, μr 0.100".
pub fn describe(free: &[Free], values: &[f64]) -> String {
    free.iter()
        .zip(values)
        .map(|(f, v)| format!("{} {}", f.parameter.symbol(), f.parameter.show(*v)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The disc density from the density series (module docs), and the bulk density reached.
fn solve_density(t: Target, free: Option<Free>, step: &DensityStep) -> (Option<Fitted>, Reached) {
    let p = step.packing_fraction;
    let h_p = p.ci95.unwrap_or(0.0);
    let Some(f) = free else {
        let b = step.bulk_density_kg_m3;
        let within = t.covers(b.mean);
        let extreme = Extreme {
            value: b.mean,
            sd: b.ci95.unwrap_or(0.0) / Z95,
            at: vec![(Parameter::DiscDensity, step.at_disc_density_kg_m3)],
        };
        return (
            None,
            Reached {
                target: t,
                value: b.mean,
                ci95: b.ci95,
                source: format!("the density series ({} beds), disc density held", b.n),
                surrogate: None,
                scatter_sd: b.sd,
                confirmed: Some(b),
                within,
                consistent: overlaps(&t, b.mean, b.ci95),
                reach: Some(Reach {
                    out_of_reach: !within,
                    needed: if within {
                        vec![]
                    } else {
                        vec!["free disc_density, held fixed".into()]
                    },
                    largest: extreme.clone(),
                    smallest: extreme,
                }),
            },
        );
    };
    let rho = (t.value / p.mean).clamp(f.min, f.max);
    let rel = ((t.sigma() / t.value).powi(2) + (h_p / Z95 / p.mean).powi(2)).sqrt();
    let half = Z95 * rel * rho;
    let value = p.mean * rho;
    let at = |r: f64| Extreme {
        value: p.mean * r,
        sd: h_p / Z95 * r,
        at: vec![(Parameter::DiscDensity, r)],
    };
    let (largest, smallest) = (at(f.max), at(f.min));
    let [lo, hi] = t.interval();
    let above = lo > largest.value + Z95 * largest.sd;
    let below = hi < smallest.value - Z95 * smallest.sd;
    let needed = if above {
        vec![format!(
            "raise the upper bound of disc density ({})",
            Parameter::DiscDensity.show(f.max)
        )]
    } else if below {
        vec![format!(
            "lower the lower bound of disc density ({})",
            Parameter::DiscDensity.show(f.min)
        )]
    } else {
        vec![]
    };
    let fitted = Fitted {
        parameter: Parameter::DiscDensity,
        value: rho,
        interval: [(rho - half).max(f.min), (rho + half).min(f.max)],
        bounds: [f.min, f.max],
        interval_at_bound: rho - half <= f.min || rho + half >= f.max,
    };
    let reached = Reached {
        target: t,
        value,
        ci95: p.ci95.map(|h| h * rho),
        source: format!(
            "P·ρ_disc, P over the density series' {} beds at ρ_disc {:.0} kg/m³",
            p.n, step.at_disc_density_kg_m3
        ),
        surrogate: None,
        scatter_sd: p.sd.map(|s| s * rho),
        confirmed: None,
        within: t.covers(value),
        consistent: overlaps(&t, value, p.ci95.map(|h| h * rho)),
        reach: Some(Reach {
            largest,
            smallest,
            out_of_reach: above || below,
            needed,
        }),
    };
    (Some(fitted), reached)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::targets::Figure;

    fn step(p: f64, h: f64) -> DensityStep {
        let over = |m: f64, h: f64| OverBeds {
            n: 3,
            mean: m,
            sd: Some(h / 4.3),
            ci95: Some(h),
        };
        DensityStep {
            at_disc_density_kg_m3: 1800.0,
            packing_fraction: over(p, h),
            bulk_density_kg_m3: over(p * 1800.0, h * 1800.0),
            seeds: vec![1, 2, 3],
            problems: vec![],
        }
    }

    /// ρ_bulk = P·ρ_disc: a packing of 0.8 and a target of 1450 kg/m³ give 1812.5 kg/m³ discs
    /// and the target reached exactly; a target above P times the largest disc density is out of
    /// reach, naming the bound to raise.
    #[test]
    fn the_disc_density_is_the_bulk_density_over_the_packing_fraction() {
        let t = |v| Target {
            figure: Figure::BulkDensityKgM3,
            value: v,
            half_width: 150.0,
        };
        let f = Free {
            parameter: Parameter::DiscDensity,
            min: 500.0,
            max: 5000.0,
        };
        let (fitted, reached) = solve_density(t(1450.0), Some(f), &step(0.8, 0.004));
        let fitted = fitted.unwrap();
        assert!((fitted.value - 1812.5).abs() < 1e-9);
        assert!((reached.value - 1450.0).abs() < 1e-9 && reached.within);
        assert!(fitted.interval[0] < 1812.5 && fitted.interval[1] > 1812.5);
        let (_, far) = solve_density(t(8000.0), Some(f), &step(0.8, 0.004));
        let reach = far.reach.unwrap();
        assert!(reach.out_of_reach && !far.within);
        assert_eq!(reach.largest.value, 4000.0);
        assert!(reach.needed[0].contains("upper bound of disc density"));
    }
}
