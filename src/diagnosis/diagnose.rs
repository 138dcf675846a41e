//! The diagnosis itself: gap, cause, shrink.
//!
//! 1. **Gap.** The baseline is simulated at every point with `seeds` bed seeds; the seed-to-seed
//!    scatter is pooled ([`Scatter`]), first over the baseline's runs (to weight the fits), and for
//!    the reported figures over every run of the diagnosis (each parameter set runs on all seeds,
//!    so the estimate gains degrees of freedom at no cost); residuals, gap and breakdown follow
//!    ([`super::gap`]).
//! 2. **Cause.** Each candidate effect's parameters are fitted to the calibration points by
//!    [`compass_search`], minimising χ²_cal; every batch of parameter sets × points × seeds runs in
//!    parallel. Its score is BIC-style, S = χ²_cal + k·ln N_cal (k parameters, N_cal residuals);
//!    the baseline's is χ²_cal,0 (k = 0). Candidates are ranked by S.
//! 3. **Shrink.** The best candidate is simulated at the withheld points with its fitted
//!    parameters; shrink = 1 − gap_withheld,after / gap_withheld,before.
//!
//! The verdict names an effect only when all of these hold:
//! * the baseline misses the data by more than the noise: gap > [`noise_gap`]\(N);
//! * the best candidate beats the baseline's score by at least `min_score_gain` (default 6);
//! * on the withheld points its gap shrinks by at least `min_withheld_shrink` (default 10%);
//!   otherwise it is reported as `overfitting` and no effect is named.
//!
//! The withheld points play no part in fitting or ranking; they only confirm or refute the winner.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use crate::wheel::spec::Scenario;

use super::data::{lug_name, MeasuredData};
use super::effects::{Effect, ProfileForm};
use super::gap::{
    breakdown, chi2, gap, group_key, noise_gap, observations, residuals, Observation, Residual,
    Scatter,
};
use super::observe::{SimObservables, Simulator};
use super::optimise::compass_search;
use super::report::{
    CandidateResult, DiagnosisReport, ObservationRow, PatternCheck, PointReport, Settings,
    TraceRow, Verdict, REPORT_SCHEMA,
};
use super::scenarios::point_scenario;
use super::DiagnosisError;

/// A model: the baseline, or the baseline with one effect at given parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The effect and its parameters; None for the baseline.
    pub effect: Option<(Effect, Vec<f64>, ProfileForm)>,
}

/// Simulations of one model at some points: `sims[point]` holds one result per seed (empty for
/// points not simulated).
pub type PointSims = Vec<Vec<SimObservables>>;

/// What runs the simulations and reports progress.
pub struct Runner<'a> {
    /// The simulator.
    pub sim: &'a dyn Simulator,
    /// The scenario of each point (baseline).
    pub base: Vec<Scenario>,
    /// Bed seeds.
    pub seeds: Vec<u64>,
    /// Simulations expected in all.
    pub total: usize,
    /// Simulations done.
    pub done: AtomicUsize,
    /// Called with the fraction done.
    pub progress: &'a (dyn Fn(f64) + Sync),
    /// True when the caller wants to stop.
    pub cancelled: &'a (dyn Fn() -> bool + Sync),
}

impl Runner<'_> {
    /// Simulates each model at `points`, all (model, point, seed) runs in parallel. A model whose
    /// effect cannot be applied or whose simulation fails gets that error; cancellation is an
    /// error of the whole batch.
    pub fn run(
        &self,
        models: &[Model],
        points: &[usize],
    ) -> Result<Vec<Result<PointSims, DiagnosisError>>, DiagnosisError> {
        // the scenarios first, so that the simulator can prepare their beds before the parallel
        // part (see [`Simulator::prepare`])
        let mut tasks = Vec::new();
        for (m, model) in models.iter().enumerate() {
            for &p in points {
                for &seed in &self.seeds {
                    let mut sc = self.base[p].with_seed(seed);
                    let sc = match &model.effect {
                        Some((effect, params, form)) => {
                            effect.apply(&mut sc, params, *form).map(|()| sc)
                        }
                        None => Ok(sc),
                    };
                    tasks.push((m, p, sc));
                }
            }
        }
        let ready: Vec<&Scenario> = tasks.iter().filter_map(|t| t.2.as_ref().ok()).collect();
        self.sim.prepare(&ready, self.cancelled);
        let results: Vec<(usize, usize, Result<SimObservables, DiagnosisError>)> = tasks
            .into_par_iter()
            .map(|(m, p, sc)| {
                let r = (|| {
                    if (self.cancelled)() {
                        return Err(DiagnosisError::Cancelled);
                    }
                    self.sim.simulate(&sc?, self.cancelled)
                })();
                let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
                (self.progress)((done as f64 / self.total.max(1) as f64).min(1.0));
                (m, p, r)
            })
            .collect();
        if results
            .iter()
            .any(|(_, _, r)| matches!(r, Err(DiagnosisError::Cancelled)))
        {
            return Err(DiagnosisError::Cancelled);
        }
        let n = self.base.len();
        let mut out: Vec<Result<PointSims, DiagnosisError>> =
            models.iter().map(|_| Ok(vec![Vec::new(); n])).collect();
        for (m, p, r) in results {
            match (r, &mut out[m]) {
                (Ok(s), Ok(sims)) => sims[p].push(s),
                (Err(e), slot @ Ok(_)) => *slot = Err(e),
                (_, Err(_)) => {}
            }
        }
        Ok(out)
    }
}

/// Indices where `mask` is `want`.
fn indices(mask: &[bool], want: bool) -> Vec<usize> {
    (0..mask.len()).filter(|&i| mask[i] == want).collect()
}

/// Parameters by name.
fn named(effect: Effect, x: &[f64]) -> BTreeMap<String, f64> {
    effect
        .params()
        .iter()
        .zip(x)
        .map(|(d, &v)| (d.name.to_string(), v))
        .collect()
}

/// Merges the simulations of two disjoint point sets.
fn merged(a: &PointSims, b: &PointSims) -> PointSims {
    a.iter()
        .zip(b)
        .map(|(x, y)| if x.is_empty() { y.clone() } else { x.clone() })
        .collect()
}

/// A fitted candidate, with the simulations of its best parameters at every point.
struct Fitted {
    result: CandidateResult,
    sims: Option<PointSims>,
}

/// One candidate's fit: every parameter set tried with its simulations, and the best.
struct Search {
    effect: Effect,
    form: ProfileForm,
    /// (parameters, objective) in the order tried.
    trace: Vec<(Vec<f64>, f64)>,
    /// Simulations of every parameter set that ran.
    kept: Vec<(Vec<f64>, PointSims)>,
    /// The best parameters, if any simulation ran.
    best: Option<Vec<f64>>,
    /// The best parameters' simulations at the withheld points.
    withheld: Option<PointSims>,
    /// The first failure.
    error: Option<String>,
}

/// Fits `effect` on the calibration points `cal` by compass search on `objective`.
fn fit(
    runner: &Runner,
    effect: Effect,
    form: ProfileForm,
    settings: &Settings,
    cal: &[usize],
    objective: &dyn Fn(&PointSims) -> f64,
) -> Result<Search, DiagnosisError> {
    let defs = effect.params();
    let bounds: Vec<(f64, f64)> = defs.iter().map(|d| (d.lower, d.upper)).collect();
    let start: Vec<f64> = defs.iter().map(|d| d.start).collect();
    let mut kept: Vec<(Vec<f64>, PointSims)> = Vec::new();
    let mut error: Option<String> = None;
    let mut cancelled = false;
    let search = compass_search(&bounds, &start, settings.evaluations, &mut |xs| {
        let models: Vec<Model> = xs
            .iter()
            .map(|x| Model {
                effect: Some((effect, x.clone(), form)),
            })
            .collect();
        match runner.run(&models, cal) {
            Err(_) => {
                cancelled = true;
                vec![f64::INFINITY; xs.len()]
            }
            Ok(results) => xs
                .iter()
                .zip(results)
                .map(|(x, r)| match r {
                    Ok(sims) => {
                        let f = objective(&sims);
                        kept.push((x.clone(), sims));
                        f
                    }
                    Err(e) => {
                        error.get_or_insert(format!("some parameter sets failed: {e}"));
                        f64::INFINITY
                    }
                })
                .collect(),
        }
    });
    if cancelled {
        return Err(DiagnosisError::Cancelled);
    }
    Ok(Search {
        effect,
        form,
        trace: search.trace.iter().map(|e| (e.x.clone(), e.f)).collect(),
        best: search.best.f.is_finite().then(|| search.best.x.clone()),
        kept,
        withheld: None,
        error,
    })
}

/// Runs the diagnosis of `data` with `settings` on `sim`. `progress(f)` receives the fraction of
/// the planned simulations done; `cancelled()` turning true stops it with
/// [`DiagnosisError::Cancelled`].
pub fn diagnose(
    data: &MeasuredData,
    settings: &Settings,
    sim: &dyn Simulator,
    progress: &(dyn Fn(f64) + Sync),
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<DiagnosisReport, DiagnosisError> {
    let started = Instant::now();
    settings.validate()?;
    data.validate()?;
    let base: Vec<Scenario> = data
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            point_scenario(
                &data.baseline,
                p.lug.as_ref(),
                p.vertical_load_n,
                p.pull_n,
                p.conditions.as_ref(),
                &format!("points[{i}]"),
            )
        })
        .collect::<Result<_, _>>()?;
    let first = settings.first_seed.unwrap_or(base[0].run.seed);
    let seeds: Vec<u64> = (0..settings.seeds as u64).map(|k| first + k).collect();
    let withheld = data.withheld()?;
    let high = data.high_pull();
    let cal = indices(&withheld, false);
    let wh = indices(&withheld, true);
    let obs = observations(data);
    let cal_obs: Vec<Observation> = obs.iter().copied().filter(|o| !withheld[o.point]).collect();
    let wh_obs: Vec<Observation> = obs.iter().copied().filter(|o| withheld[o.point]).collect();
    let n_seeds = seeds.len();
    let total = n_seeds
        * (base.len() + settings.candidates.len() * (settings.evaluations * cal.len() + wh.len()));
    let runner = Runner {
        sim,
        base,
        seeds,
        total,
        done: AtomicUsize::new(0),
        progress,
        cancelled,
    };
    let bed_in_data = data.uncertainty.includes_bed_scatter;

    // 1. the gap (the baseline's runs give a first estimate of the seed-to-seed scatter, which
    // weights the fits; the final figures use the scatter pooled over every run of the diagnosis)
    let all: Vec<usize> = (0..data.points.len()).collect();
    let base_sims = runner
        .run(&[Model { effect: None }], &all)?
        .pop()
        .expect("one model")
        .map_err(|e| DiagnosisError::Baseline(e.to_string()))?;
    let prelim = Scatter::pooled(&obs, &base_sims);

    // 2. the candidates, fitted on the calibration points
    let mut searches: Vec<Search> = Vec::new();
    for cand in &settings.candidates {
        searches.push(fit(
            &runner,
            cand.effect(),
            cand.form(),
            settings,
            &cal,
            &|sims| chi2(&residuals(&cal_obs, sims, &prelim, bed_in_data)),
        )?);
        if cancelled() {
            return Err(DiagnosisError::Cancelled);
        }
        let last = searches.last_mut().expect("just pushed");
        if let Some(best) = &last.best {
            let model = Model {
                effect: Some((last.effect, best.clone(), last.form)),
            };
            match runner.run(&[model], &wh)?.pop().expect("one model") {
                Ok(s) => last.withheld = Some(s),
                Err(e) => last.error = Some(format!("failed at the withheld points: {e}")),
            }
        }
    }

    // the final scatter and the figures
    let mut pool: Vec<&[Vec<SimObservables>]> = vec![&base_sims];
    for s in &searches {
        pool.extend(s.kept.iter().map(|(_, sims)| sims.as_slice()));
        pool.extend(s.withheld.iter().map(|w| w.as_slice()));
    }
    let scatter = Scatter::pooled_many(&obs, &pool);
    let res_all = residuals(&obs, &base_sims, &scatter, bed_in_data);
    let res_cal = residuals(&cal_obs, &base_sims, &scatter, bed_in_data);
    let res_wh = residuals(&wh_obs, &base_sims, &scatter, bed_in_data);
    let baseline_gap = gap(&res_all);
    let base_score = chi2(&res_cal);
    let n_cal = res_cal.len().max(1) as f64;
    let mut fitted: Vec<Fitted> = searches
        .into_iter()
        .map(|s| {
            let chi2_cal =
                |sims: &PointSims| chi2(&residuals(&cal_obs, sims, &scatter, bed_in_data));
            let k = s.effect.params().len() as f64;
            let trace = s
                .trace
                .iter()
                .map(|(x, f)| TraceRow {
                    params: named(s.effect, x),
                    gap_calibration: match s.kept.iter().find(|(y, _)| y == x) {
                        Some((_, sims)) => (chi2_cal(sims) / n_cal).sqrt(),
                        None => f.sqrt(),
                    },
                })
                .collect();
            let best_sims = s
                .best
                .as_ref()
                .and_then(|b| s.kept.iter().find(|(y, _)| y == b).map(|(_, sims)| sims));
            let mut result = CandidateResult {
                effect: s.effect,
                form: (s.effect == Effect::DepthProfile).then_some(s.form),
                params: s
                    .best
                    .as_ref()
                    .map(|b| named(s.effect, b))
                    .unwrap_or_default(),
                gap_calibration: f64::NAN,
                gap_withheld: f64::NAN,
                score: f64::INFINITY,
                score_gain: f64::NEG_INFINITY,
                evaluations: s.trace.len(),
                status: "failed".into(),
                note: s.error.clone().unwrap_or_default(),
                trace,
            };
            let mut sims_all = None;
            if let (Some(cal_sims), Some(wh_sims)) = (best_sims, &s.withheld) {
                let c = chi2_cal(cal_sims);
                result.gap_calibration = (c / n_cal).sqrt();
                result.gap_withheld = gap(&residuals(&wh_obs, wh_sims, &scatter, bed_in_data));
                result.score = c + k * n_cal.ln();
                result.score_gain = base_score - result.score;
                result.status = "fitted".into();
                sims_all = Some(merged(cal_sims, wh_sims));
            }
            Fitted {
                result,
                sims: sims_all,
            }
        })
        .collect();
    fitted.sort_by(|a, b| a.result.score.total_cmp(&b.result.score));

    // 3. the verdict
    let gap_wh_before = gap(&res_wh);
    let gap_cal_before = gap(&res_cal);
    let noise = noise_gap(res_all.len());
    let mut verdict = Verdict {
        effect: None,
        params: BTreeMap::new(),
        gap_withheld_before: gap_wh_before,
        gap_withheld_after: gap_wh_before,
        shrink: 0.0,
        gap_calibration_before: gap_cal_before,
        gap_calibration_after: gap_cal_before,
        reason: String::new(),
        pattern: None,
    };
    let mut winner_sims: Option<PointSims> = None;
    let best = fitted.iter_mut().find(|f| f.result.status == "fitted");
    if baseline_gap <= noise {
        verdict.reason = format!(
            "no unmodelled effect found: the baseline's gap {baseline_gap:.2} is within the \
             measurement noise (a model within it stays below {noise:.2} for {} residuals)",
            res_all.len()
        );
    } else if let Some(best) = best {
        let r = &mut best.result;
        if r.score_gain < settings.min_score_gain {
            verdict.reason = format!(
                "no unmodelled effect found: the best candidate, {}, improves the calibration \
                 score by {:.1}, less than the {:.1} required",
                r.effect.name(),
                r.score_gain,
                settings.min_score_gain
            );
        } else {
            let shrink = 1.0 - r.gap_withheld / gap_wh_before;
            if shrink.is_finite() && shrink >= settings.min_withheld_shrink {
                verdict.effect = Some(r.effect);
                verdict.params = r.params.clone();
                verdict.gap_withheld_after = r.gap_withheld;
                verdict.shrink = shrink;
                verdict.gap_calibration_after = r.gap_calibration;
                verdict.reason = format!(
                    "{} explains the gap: calibration gap {:.2} → {:.2}, withheld {:.2} → {:.2} \
                     ({:.0}% smaller) on points the fit never saw",
                    r.effect.name(),
                    gap_cal_before,
                    r.gap_calibration,
                    gap_wh_before,
                    r.gap_withheld,
                    100.0 * shrink
                );
                winner_sims = best.sims.clone();
            } else {
                r.status = "overfitting".into();
                verdict.reason = format!(
                    "no unmodelled effect found: {} fits the calibration points (gap {:.2} → \
                     {:.2}) but not the withheld ones ({:.2} → {:.2}): overfitting",
                    r.effect.name(),
                    gap_cal_before,
                    r.gap_calibration,
                    gap_wh_before,
                    r.gap_withheld
                );
            }
        }
    } else {
        verdict.reason = "no unmodelled effect found: every candidate failed to simulate".into();
    }
    let winner_res = winner_sims
        .as_ref()
        .map(|s| residuals(&obs, s, &scatter, bed_in_data));
    if let Some(w) = &winner_res {
        verdict.pattern = Some(pattern(&res_all, w, &high));
    }

    let points = point_reports(data, &withheld, &high, &res_all, winner_res.as_deref());
    Ok(DiagnosisReport {
        schema: REPORT_SCHEMA.into(),
        description: data.description.clone(),
        baseline_gap,
        baseline_gap_calibration: gap_cal_before,
        baseline_gap_withheld: gap_wh_before,
        noise_gap: noise,
        residual_count: res_all.len(),
        scatter,
        breakdown: breakdown(&res_all, &high),
        candidates: fitted.into_iter().map(|f| f.result).collect(),
        verdict,
        points,
        settings: settings.clone(),
        simulations: runner.done.load(Ordering::Relaxed),
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// Compares the χ² the winner removes, group by group, with where the baseline's gap lies.
fn pattern(base: &[Residual], winner: &[Residual], high: &[bool]) -> PatternCheck {
    let mut before: BTreeMap<_, f64> = BTreeMap::new();
    let mut after: BTreeMap<_, f64> = BTreeMap::new();
    for r in base {
        *before.entry(group_key(r, high)).or_default() += r.r * r.r;
    }
    for r in winner {
        *after.entry(group_key(r, high)).or_default() += r.r * r.r;
    }
    let (top, top_chi2) = before
        .iter()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(k, v)| (*k, *v))
        .expect("at least one residual");
    let removed = |k| before.get(k).copied().unwrap_or(0.0) - after.get(k).copied().unwrap_or(0.0);
    let top_removed = removed(&top) / top_chi2.max(f64::MIN_POSITIVE);
    let (mut dot, mut nb, mut nr) = (0.0, 0.0, 0.0);
    for (k, b) in &before {
        let r = removed(k);
        dot += b * r;
        nb += b * b;
        nr += r * r;
    }
    let (o, hi, band) = top;
    let mut name = format!("{} / {}", o.name(), if hi { "high" } else { "low" });
    if let Some(b) = band {
        name.push_str(&format!(" / {b:?}").to_lowercase());
    }
    PatternCheck {
        top_group: name,
        top_group_removed: top_removed,
        similarity: if nb > 0.0 && nr > 0.0 {
            dot / (nb.sqrt() * nr.sqrt())
        } else {
            0.0
        },
        matches: top_removed >= 0.5,
    }
}

fn point_reports(
    data: &MeasuredData,
    withheld: &[bool],
    high: &[bool],
    base: &[Residual],
    winner: Option<&[Residual]>,
) -> Vec<PointReport> {
    data.points
        .iter()
        .enumerate()
        .map(|(i, p)| PointReport {
            id: p.id.clone(),
            split: if withheld[i] {
                "withheld"
            } else {
                "calibration"
            }
            .into(),
            range: if high[i] { "high" } else { "low" }.into(),
            lug: lug_name(p.lug.as_ref(), &data.baseline),
            vertical_load_n: p.vertical_load_n,
            pull_n: p.pull_n,
            observations: base
                .iter()
                .enumerate()
                .filter(|(_, r)| r.obs.point == i)
                .map(|(k, r)| {
                    let w = winner.map(|w| w[k]);
                    ObservationRow {
                        observable: r.obs.observable.name().into(),
                        at: r.obs.at,
                        measured: r.obs.measured,
                        sigma: r.obs.sigma,
                        baseline: r.simulated,
                        residual_baseline: r.r,
                        winner: w.map(|w| w.simulated),
                        residual_winner: w.map(|w| w.r),
                    }
                })
                .collect(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    //! The diagnosis on an analytic stand-in for the DEM, whose effects have known signatures:
    //! adhesion lowers slip in proportion to the pull and sinkage by a constant, wheel friction
    //! shifts slip by a constant, and every run carries a seed-dependent scatter of ±0.005.
    use super::*;
    use crate::dem::ContactLaw;
    use crate::diagnosis::report::CandidateSpec;
    use crate::diagnosis::synth::{synthesize, SynthPoint, SynthSpec, TruthEffect};
    use crate::wheel::measure::LugForceBin;
    use serde_json::json;

    struct Analytic;

    /// A deterministic scatter in [−1, 1] from the seed.
    fn jitter(seed: u64, salt: u64) -> f64 {
        let h = (seed ^ salt).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11;
        (h as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    impl Simulator for Analytic {
        fn simulate(
            &self,
            sc: &Scenario,
            _: &(dyn Fn() -> bool + Sync),
        ) -> Result<SimObservables, DiagnosisError> {
            let pull = sc.wheel.pull_n;
            let t = match sc.soil.contact.law {
                ContactLaw::ModifiedContinuous => sc.soil.contact.tension_ratio,
                _ => 0.0,
            };
            let mu = sc.wheel.friction;
            let seed = sc.run.seed;
            let slip = 0.03 * pull * (1.0 - 0.6 * t) + 0.2 * (mu - 0.52) + 0.005 * jitter(seed, 1);
            let sinkage = 0.002 + 0.001 * pull - 0.006 * t + 0.0002 * jitter(seed, 2);
            let lug_forces = (0..90)
                .map(|b| {
                    let a = -89.0 + 2.0 * b as f64;
                    LugForceBin {
                        angle_deg: a,
                        radial_n: 0.0,
                        tangential_n: 0.0,
                        horizontal_n: 0.1 * pull * (1.0 + t) * (-(a / 30.0).powi(2)).exp(),
                        vertical_n: 2.0 * (-(a / 30.0).powi(2)).exp(),
                        thrust_n: 0.0,
                        rolling_resistance_n: 0.0,
                        samples: 10,
                    }
                })
                .collect();
            Ok(SimObservables {
                slip,
                sinkage_m: sinkage,
                lug_forces,
                rut_x_m: vec![],
                rut_depth_m: vec![],
            })
        }
    }

    fn synth(truth: Option<TruthEffect>) -> MeasuredData {
        let spec = SynthSpec {
            schema: crate::diagnosis::synth::SYNTH_SCHEMA.into(),
            description: String::new(),
            baseline: json!({"preset": "quick-standard", "soil": {"contact": {"law": "conventional"}}}),
            truth,
            points: [4.0, 8.0, 12.0, 16.0]
                .iter()
                .map(|&pull| SynthPoint {
                    id: String::new(),
                    lug: None,
                    vertical_load_n: 40.0,
                    pull_n: pull,
                    conditions: None,
                })
                .collect(),
            observe: Default::default(),
            noise: Default::default(),
            seed: 3,
            bed_seed: 1001,
            split: Default::default(),
            repeats: 1,
        };
        synthesize(&spec, &Analytic, &|_| {}, &|| false).unwrap().0
    }

    fn settings() -> Settings {
        Settings {
            candidates: vec![
                CandidateSpec::Name(Effect::Adhesion),
                CandidateSpec::Name(Effect::WheelFriction),
            ],
            evaluations: 16,
            ..Settings::default()
        }
    }

    fn adhesion(t: f64) -> Option<TruthEffect> {
        Some(TruthEffect {
            effect: Effect::Adhesion,
            params: [("tension_ratio".to_string(), t)].into(),
            form: ProfileForm::Linear,
        })
    }

    #[test]
    fn blind_adhesion_is_named_and_the_withheld_gap_shrinks_by_half() {
        let data = synth(adhesion(0.6));
        let r = diagnose(&data, &settings(), &Analytic, &|_| {}, &|| false).unwrap();
        assert_eq!(
            r.verdict.effect,
            Some(Effect::Adhesion),
            "{}",
            r.verdict.reason
        );
        assert!(r.verdict.shrink >= 0.5, "{:?}", r.verdict);
        // the optimiser's final step is 1/64 of the bounds
        assert!(
            (r.verdict.params["tension_ratio"] - 0.6).abs() < 0.05,
            "{:?}",
            r.verdict
        );
        assert_eq!(r.candidates[0].effect, Effect::Adhesion);
        assert!(r.verdict.pattern.as_ref().unwrap().matches);
        // report.json reads back, failed values and all
        let json = serde_json::to_string(&r).unwrap();
        let back: DiagnosisReport = serde_json::from_str(&json).unwrap();
        assert_eq!(back.verdict.effect, r.verdict.effect);
        // progress counts every planned simulation at most once
        assert!(r.simulations <= 2 * (4 + 2 * (16 * 2 + 2)));
    }

    #[test]
    fn control_without_an_effect_finds_none() {
        let data = synth(None);
        let r = diagnose(&data, &settings(), &Analytic, &|_| {}, &|| false).unwrap();
        assert_eq!(r.verdict.effect, None, "{}", r.verdict.reason);
        assert!(r.verdict.reason.starts_with("no unmodelled effect found"));
        assert!(
            r.baseline_gap <= r.noise_gap,
            "{} {}",
            r.baseline_gap,
            r.noise_gap
        );
    }

    #[test]
    fn a_candidate_that_only_helps_the_calibration_points_is_overfitting() {
        // slip raised by 0.1 at the calibration pulls only: a constant wheel-friction shift fits
        // them and then misses the withheld extremes
        let mut data = synth(None);
        for p in &mut data.points {
            if p.pull_n == 8.0 || p.pull_n == 12.0 {
                p.slip.as_mut().unwrap().value += 0.1;
            }
        }
        let s = Settings {
            candidates: vec![CandidateSpec::Name(Effect::WheelFriction)],
            ..settings()
        };
        let r = diagnose(&data, &s, &Analytic, &|_| {}, &|| false).unwrap();
        assert_eq!(r.verdict.effect, None, "{}", r.verdict.reason);
        assert_eq!(
            r.candidates[0].status, "overfitting",
            "{:?}",
            r.candidates[0]
        );
        assert!(r.candidates[0].gap_calibration < r.baseline_gap_calibration);
    }

    #[test]
    fn cancellation_stops_the_diagnosis() {
        let data = synth(adhesion(0.6));
        let e = diagnose(&data, &settings(), &Analytic, &|_| {}, &|| true).unwrap_err();
        assert!(matches!(e, DiagnosisError::Cancelled));
    }
}
