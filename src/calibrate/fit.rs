//! The calibration loop and its answer, over any lab: the disc bed's virtual tests
//! ([`super::lab`]) or, in the tests, an analytic response with noise.
//!
//! [`Calibrator`] steps like the wheel pass: [`Calibrator::plan`] says where the next test runs
//! (a Latin-hypercube start, then the largest expected improvement, [`super::design`], then
//! `confirm` tests at the calibrated point), the caller runs it on a fresh seed and hands the
//! figures back with [`Calibrator::record`], and [`Calibrator::finish`] gives the [`Fit`].
//!
//! # The answer
//! With a surrogate μ_j ± s_j of each figure ([`super::surrogate`]) and the targets t_j ± σ_j,
//! the parameters' likelihood is that of the targets given the surrogate,
//!
//! −2·ln L(x) = χ²(x) = Σ_j (μ_j(x) − t_j)²/v_j(x) + ln v_j(x),   v_j = σ_j² + s_j(x)²,
//!
//! (constants dropped), so both the targets' uncertainty and the surrogate's enter, and a point
//! far from every test is not preferred for its wide s_j. The calibrated point x̂ minimises
//! χ² over 6,000 candidates (uniform, and about the best tested point), refined on 2,000 about the
//! first minimum. Each parameter's 95 % interval is its profile-likelihood interval: the range of
//! x_i over the candidates with χ²(x) ≤ χ²(x̂) + 3.84 (χ²₁ at 0.95; the largest and smallest x_i
//! of that set are where the profile min over the other parameters crosses the threshold). An
//! interval that reaches a bound says the targets do not pin the parameter down within it.
//!
//! The confirmation tests run at x̂ as chosen before them (the point reported, though the
//! surrogate refitted on them may move its least χ² a little). Each figure reached at x̂ is the mean of the confirmation tests there with its 95 % t interval
//! over their beds (the surrogate's μ ± 1.96·s beside it), and is within its target when that
//! mean lies in the target's interval. Whether a target is reachable at all is [`super::reach`].

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::soiltest::over_beds::OverBeds;

use super::design::{self, Aim};
use super::error::CalibrationError;
use super::params::{Free, Parameter};
use super::reach::{self, Reach};
use super::surrogate::{Gp, Prediction};
use super::targets::{Target, Z95};

/// χ²₁ at 0.95: the profile-likelihood threshold of one parameter's 95 % interval.
pub const PROFILE_THRESHOLD: f64 = 3.841_459;

/// What is calibrated: the free parameters and the targets their surrogates aim at.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Free parameters, the surrogate's dimensions.
    pub free: Vec<Free>,
    /// Targets, one surrogate each.
    pub targets: Vec<Target>,
}

/// How many tests, and where from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Budget {
    /// Tests in all, confirmations included.
    pub tests: usize,
    /// Tests of the Latin-hypercube start.
    pub initial: usize,
    /// Tests at the calibrated point at the end.
    pub confirm: usize,
    /// Seed of the first test's bed (the k-th test runs on `first_seed` + k); also seeds the
    /// design's random draws.
    pub first_seed: u64,
}

/// Why a test ran where it did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// The Latin-hypercube start.
    Initial,
    /// The largest expected improvement.
    Design,
    /// A confirmation at the calibrated point.
    Confirm,
}

/// A test to run: where, on which seed, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    /// Point of the unit cube.
    pub unit: Vec<f64>,
    /// The free parameters' values, in the problem's order.
    pub values: Vec<f64>,
    /// The bed seed.
    pub seed: u64,
    /// Why here.
    pub phase: Phase,
    /// The expected improvement that chose it (design tests).
    pub expected_improvement: Option<f64>,
}

/// A test that ran.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestRun {
    /// Its place in the series, from 0.
    pub index: usize,
    /// The bed seed.
    pub seed: u64,
    /// Why it ran there.
    pub phase: Phase,
    /// The free parameters' values, by key.
    pub parameters: Vec<(Parameter, f64)>,
    /// Each target's figure as measured (None when the test could not give it), in the targets'
    /// order.
    pub figures: Vec<Option<f64>>,
    /// Checks the test failed that bear on a targeted figure.
    pub problems: Vec<String>,
    /// Checks it failed that concern only figures no target uses (the critical state when the
    /// critical φ is not a target): listed, not counted.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub untargeted: Vec<String>,
    /// The expected improvement that chose it (design tests).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub expected_improvement: Option<f64>,
}

/// The surrogate's state after some tests.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Iteration {
    /// Tests run so far.
    pub tests: usize,
    /// The least misfit of the surrogates' means at the tested points.
    pub best_misfit: f64,
    /// The parameters of that point.
    pub best: Vec<(Parameter, f64)>,
    /// The largest expected improvement of the next choice (none at the end).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub expected_improvement: Option<f64>,
}

/// A calibrated parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fitted {
    /// The parameter.
    pub parameter: Parameter,
    /// Its calibrated value.
    pub value: f64,
    /// Its 95 % profile-likelihood interval.
    pub interval: [f64; 2],
    /// Its bounds.
    pub bounds: [f64; 2],
    /// Whether the interval reaches a bound (the targets do not pin it down within them).
    pub interval_at_bound: bool,
}

/// A target against what the calibrated soil reaches.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reached {
    /// The target.
    pub target: Target,
    /// The figure at the calibrated parameters: the confirmations' mean, or the surrogate's.
    pub value: f64,
    /// Half-width of its 95 % interval, if it has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ci95: Option<f64>,
    /// Where the value comes from.
    pub source: String,
    /// The surrogate's mean and sd of the figure there, if it has a surrogate.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub surrogate: Option<Prediction>,
    /// The scatter of one test about the mean (the surrogate's σn: bed to bed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scatter_sd: Option<f64>,
    /// The confirmation tests' figure over their beds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub confirmed: Option<OverBeds>,
    /// Whether `value` lies in the target's interval.
    pub within: bool,
    /// Whether the value's 95 % interval overlaps the target's: outside it but not told apart
    /// from it on so few confirmation beds.
    pub consistent: bool,
    /// The range the figure spans within the bounds, and whether the target is in it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reach: Option<Reach>,
}

/// The calibration's answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fit {
    /// The calibrated free parameters.
    pub parameters: Vec<Fitted>,
    /// Each target against what is reached.
    pub targets: Vec<Reached>,
    /// χ² at the calibrated point (module docs).
    pub misfit: f64,
    /// Every test, in order.
    pub tests: Vec<TestRun>,
    /// The surrogate's convergence, by test.
    pub convergence: Vec<Iteration>,
}

/// The calibration loop (module docs).
#[derive(Debug)]
pub struct Calibrator {
    problem: Problem,
    budget: Budget,
    aims: Vec<Aim>,
    start: Vec<Vec<f64>>,
    rng: ChaCha8Rng,
    draws: Vec<Vec<f64>>,
    runs: Vec<(Vec<f64>, TestRun)>,
    convergence: Vec<Iteration>,
    calibrated: Option<Vec<f64>>,
}

impl Calibrator {
    /// A loop over `problem` spending `budget` (checked by the spec: initial ≥ 3, initial +
    /// confirm < tests).
    pub fn new(problem: Problem, budget: Budget) -> Calibrator {
        let mut rng = ChaCha8Rng::seed_from_u64(budget.first_seed);
        let start = design::latin_hypercube(budget.initial, problem.free.len(), &mut rng);
        let aims = problem
            .targets
            .iter()
            .map(|t| Aim {
                value: t.value,
                sigma: t.sigma(),
            })
            .collect();
        Calibrator {
            draws: design::draws(problem.targets.len(), budget.first_seed ^ 0x5eed),
            aims,
            start,
            rng,
            runs: Vec::new(),
            convergence: Vec::new(),
            calibrated: None,
            problem,
            budget,
        }
    }

    /// Tests run so far.
    pub fn done(&self) -> usize {
        self.runs.len()
    }

    /// The problem.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// Where the next test runs, or None when the budget is spent.
    pub fn plan(&mut self) -> Result<Option<Planned>, CalibrationError> {
        let k = self.runs.len();
        if k >= self.budget.tests {
            return Ok(None);
        }
        let (unit, phase, ei) = if k < self.start.len() {
            (self.start[k].clone(), Phase::Initial, None)
        } else if k >= self.budget.tests - self.budget.confirm {
            if self.calibrated.is_none() {
                let gps = self.surrogates()?;
                let (x, _) = self.calibrated_point(&gps);
                self.calibrated = Some(x);
            }
            (
                self.calibrated.clone().expect("set above"),
                Phase::Confirm,
                None,
            )
        } else {
            let gps = self.surrogates()?;
            let (best_x, best) = self.best_tested(&gps);
            let candidates = design::candidates(self.problem.free.len(), &best_x, &mut self.rng);
            let (x, ei) = design::next_point(
                candidates,
                |x| predict_all(&gps, x),
                &self.aims,
                best,
                &self.draws,
            );
            self.convergence.push(Iteration {
                tests: k,
                best_misfit: best,
                best: self.named(&best_x),
                expected_improvement: Some(ei),
            });
            (x, Phase::Design, Some(ei))
        };
        Ok(Some(Planned {
            values: self.values(&unit),
            unit,
            seed: self.budget.first_seed.wrapping_add(k as u64),
            phase,
            expected_improvement: ei,
        }))
    }

    /// Records the figures (in the targets' order) and failed checks of test `planned`.
    pub fn record(
        &mut self,
        planned: Planned,
        figures: Vec<Option<f64>>,
        problems: Vec<String>,
        untargeted: Vec<String>,
    ) {
        let run = TestRun {
            index: self.runs.len(),
            seed: planned.seed,
            phase: planned.phase,
            parameters: self.named(&planned.unit),
            figures: figures
                .into_iter()
                .map(|f| f.filter(|v| v.is_finite()))
                .collect(),
            problems,
            untargeted,
            expected_improvement: planned.expected_improvement,
        };
        self.runs.push((planned.unit, run));
    }

    /// The answer from the tests run (module docs).
    pub fn finish(mut self) -> Result<Fit, CalibrationError> {
        let gps = self.surrogates()?;
        let (best_x, best) = self.best_tested(&gps);
        self.convergence.push(Iteration {
            tests: self.runs.len(),
            best_misfit: best,
            best: self.named(&best_x),
            expected_improvement: None,
        });
        // the confirmations ran at the point chosen before them: it stays the calibrated point,
        // so the figures reached are measured where the parameters are reported
        let (x_least, candidates) = self.calibrated_point(&gps);
        let x_hat = self.calibrated.clone().unwrap_or_else(|| x_least.clone());
        let chi = |x: &[f64]| design::misfit_with_uncertainty(&predict_all(&gps, x), &self.aims);
        let chi_hat = chi(&x_hat[..]);
        let chi_least = chi(&x_least[..]).min(chi_hat);
        let inside: Vec<&Vec<f64>> = candidates
            .iter()
            .filter(|x| chi(x.as_slice()) <= chi_least + PROFILE_THRESHOLD)
            .chain(std::iter::once(&x_hat))
            .collect();
        let parameters = self
            .problem
            .free
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let lo = inside.iter().map(|x| x[i]).fold(1.0, f64::min);
                let hi = inside.iter().map(|x| x[i]).fold(0.0, f64::max);
                Fitted {
                    parameter: f.parameter,
                    value: f.from_unit(x_hat[i]),
                    interval: [f.from_unit(lo), f.from_unit(hi)],
                    bounds: [f.min, f.max],
                    interval_at_bound: lo <= 0.01 || hi >= 0.99,
                }
            })
            .collect();
        let confirm: Vec<&TestRun> = self
            .runs
            .iter()
            .map(|r| &r.1)
            .filter(|r| r.phase == Phase::Confirm)
            .collect();
        let targets = self
            .problem
            .targets
            .iter()
            .enumerate()
            .map(|(j, t)| {
                let p = gps[j].predict(&x_hat);
                let confirmed: Vec<f64> = confirm.iter().filter_map(|r| r.figures[j]).collect();
                let over = (!confirmed.is_empty()).then(|| OverBeds::of(&confirmed));
                let (value, ci95, source) = match over {
                    Some(o) => (
                        o.mean,
                        o.ci95,
                        format!("{} confirmation tests at the calibrated parameters", o.n),
                    ),
                    None => (
                        p.mean,
                        Some(Z95 * p.sd),
                        "the surrogate at the calibrated parameters".into(),
                    ),
                };
                let reach = reach::of(&self.problem, j, &gps[j], &candidates);
                Reached {
                    target: *t,
                    value,
                    ci95,
                    source,
                    surrogate: Some(p),
                    scatter_sd: Some(gps[j].noise_sd()),
                    confirmed: over,
                    within: t.covers(value),
                    consistent: overlaps(t, value, ci95),
                    reach: Some(reach),
                }
            })
            .collect();
        Ok(Fit {
            parameters,
            targets,
            misfit: chi_hat,
            tests: self.runs.into_iter().map(|r| r.1).collect(),
            convergence: self.convergence,
        })
    }

    fn values(&self, unit: &[f64]) -> Vec<f64> {
        self.problem
            .free
            .iter()
            .zip(unit)
            .map(|(f, u)| f.from_unit(*u))
            .collect()
    }

    fn named(&self, unit: &[f64]) -> Vec<(Parameter, f64)> {
        self.problem
            .free
            .iter()
            .zip(self.values(unit))
            .map(|(f, v)| (f.parameter, v))
            .collect()
    }

    /// One surrogate per target, over the tests that gave its figure.
    fn surrogates(&self) -> Result<Vec<Gp>, CalibrationError> {
        (0..self.problem.targets.len())
            .map(|j| {
                let (x, y): (Vec<Vec<f64>>, Vec<f64>) = self
                    .runs
                    .iter()
                    .filter_map(|(u, r)| r.figures[j].map(|y| (u.clone(), y)))
                    .unzip();
                Gp::fit(&x, &y).map_err(|e| match e {
                    CalibrationError::Surrogate { reason } => CalibrationError::Surrogate {
                        reason: format!(
                            "{} ({} of {} tests gave it): {reason}",
                            self.problem.targets[j].figure.label(),
                            y.len(),
                            self.runs.len()
                        ),
                    },
                    e => e,
                })
            })
            .collect()
    }

    /// The tested point whose surrogate means fit the targets best, and that misfit.
    fn best_tested(&self, gps: &[Gp]) -> (Vec<f64>, f64) {
        self.runs
            .iter()
            .map(|(u, _)| {
                let f: Vec<f64> = predict_all(gps, u).iter().map(|p| p.mean).collect();
                (u.clone(), design::misfit(&f, &self.aims))
            })
            .fold(
                (Vec::new(), f64::INFINITY),
                |a, b| if b.1 < a.1 { b } else { a },
            )
    }

    /// The calibrated point and the candidates it was chosen from (module docs).
    fn calibrated_point(&self, gps: &[Gp]) -> (Vec<f64>, Vec<Vec<f64>>) {
        let d = self.problem.free.len();
        let mut rng = ChaCha8Rng::seed_from_u64(self.budget.first_seed ^ 0xca1b);
        let (best_x, _) = self.best_tested(gps);
        let mut candidates: Vec<Vec<f64>> = (0..4)
            .flat_map(|_| design::candidates(d, &best_x, &mut rng))
            .collect();
        candidates.truncate(6000);
        let chi = |x: &[f64]| design::misfit_with_uncertainty(&predict_all(gps, x), &self.aims);
        let argmin = |c: &[Vec<f64>]| {
            c.iter()
                .min_by(|a, b| chi(a.as_slice()).total_cmp(&chi(b.as_slice())))
                .cloned()
                .expect("candidates")
        };
        let first = argmin(&candidates);
        let refined: Vec<Vec<f64>> = (0..2000)
            .map(|_| {
                first
                    .iter()
                    .map(|c| {
                        (c + 0.05
                            * rand::Rng::sample::<f64, _>(&mut rng, rand_distr::StandardNormal))
                        .clamp(0.0, 1.0)
                    })
                    .collect()
            })
            .collect();
        candidates.extend(refined);
        (argmin(&candidates), candidates)
    }
}

/// Whether `value` ± `ci95` overlaps the target's interval.
pub fn overlaps(t: &Target, value: f64, ci95: Option<f64>) -> bool {
    (value - t.value).abs() <= t.half_width + ci95.unwrap_or(0.0)
}

/// Every surrogate's prediction at `x`.
pub fn predict_all(gps: &[Gp], x: &[f64]) -> Vec<Prediction> {
    gps.iter().map(|g| g.predict(x)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::targets::Figure;
    use rand::Rng;
    use rand_distr::StandardNormal;

    fn free(p: Parameter) -> Free {
        Free {
            parameter: p,
            min: 0.0,
            max: 1.0,
        }
    }

    /// Runs a calibration of `problem` against `lab` (figures at physical values and a seed).
    fn calibrate(problem: Problem, budget: Budget, lab: impl Fn(&[f64], u64) -> Vec<f64>) -> Fit {
        let mut c = Calibrator::new(problem, budget);
        while let Some(p) = c.plan().unwrap() {
            let y = lab(p.values.as_slice(), p.seed)
                .into_iter()
                .map(Some)
                .collect();
            c.record(p, y, vec![], vec![]);
        }
        c.finish().unwrap()
    }

    /// Two figures of two parameters, noiseless, whose targets are met at exactly one point,
    /// (μ, μr) = (0.3, 0.6): 14 tests (6 to start, 6 chosen by expected improvement, 2 to
    /// confirm) land within 0.03 of it on both parameters.
    #[test]
    fn expected_improvement_finds_the_parameters_of_an_analytic_response_in_14_tests() {
        let f = |x: &[f64]| vec![10.0 + 20.0 * x[0] + 5.0 * x[1] * x[1], 3.0 + 4.0 * x[1]];
        let truth = f(&[0.3, 0.6]);
        let target = |figure, value| Target {
            figure,
            value,
            half_width: 0.2,
        };
        let problem = Problem {
            free: vec![
                free(Parameter::FrictionDisc),
                free(Parameter::RollingResistance),
            ],
            targets: vec![
                target(Figure::CriticalPhiDeg, truth[0]),
                target(Figure::ReposeDeg, truth[1]),
            ],
        };
        let budget = Budget {
            tests: 14,
            initial: 6,
            confirm: 2,
            first_seed: 11,
        };
        let fit = calibrate(problem, budget, |x, _| f(x));
        let got: Vec<f64> = fit.parameters.iter().map(|p| p.value).collect();
        assert!(
            (got[0] - 0.3).abs() < 0.03 && (got[1] - 0.6).abs() < 0.03,
            "{got:?}"
        );
        assert!(fit.targets.iter().all(|t| t.within), "{:?}", fit.targets);
        assert_eq!(fit.tests.len(), 14);
        // the convergence record: one entry per design choice and one at the end, the least
        // misfit at the end below the start's
        assert_eq!(fit.convergence.len(), 7);
        let (first, last) = (&fit.convergence[0], &fit.convergence[6]);
        assert!(
            last.best_misfit < first.best_misfit,
            "{:?}",
            fit.convergence
        );
    }

    /// A response y = 10 + 20·x with bed-to-bed noise of sd 0.5, and a lab target measured with
    /// its own error (σ_t = 1, the target given as ± 1.96): over 60 replications (fresh beds,
    /// fresh target draws) the 95 % profile interval of x covers the truth x = 0.4 in at least
    /// 90 % of them.
    #[test]
    fn the_profile_interval_covers_the_true_parameter_in_nine_of_ten_noisy_calibrations() {
        let reps = 60;
        let mut covered = 0;
        for rep in 0..reps {
            let mut rng = ChaCha8Rng::seed_from_u64(1000 + rep);
            let t_obs = 18.0 + rng.sample::<f64, _>(StandardNormal);
            let problem = Problem {
                free: vec![free(Parameter::FrictionDisc)],
                targets: vec![Target {
                    figure: Figure::CriticalPhiDeg,
                    value: t_obs,
                    half_width: Z95,
                }],
            };
            let budget = Budget {
                tests: 10,
                initial: 5,
                confirm: 2,
                first_seed: 100 * rep,
            };
            let fit = calibrate(problem, budget, |x, seed| {
                let mut r = ChaCha8Rng::seed_from_u64(seed);
                vec![10.0 + 20.0 * x[0] + 0.5 * r.sample::<f64, _>(StandardNormal)]
            });
            let [lo, hi] = fit.parameters[0].interval;
            if lo <= 0.4 && 0.4 <= hi {
                covered += 1;
            }
        }
        assert!(covered * 10 >= reps * 9, "covered {covered} of {reps}");
    }
}
