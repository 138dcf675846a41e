//! Within-run uncertainty: batch means over lug passages, and a steadiness check.
//!
//! A step's forces are far from independent of the next step's: the lug in contact enters, bites
//! and leaves once a pitch, so the per-step scatter (`slip_std`, …) says nothing about how well a
//! window's mean is known. Batch means do: cut the window into stretches long enough that their
//! means are nearly independent, and take the scatter of those means.
//!
//! # Batches
//! A batch is one lug passage, Δ/ω seconds (Δ the pitch, ω the angular velocity): over it the sum
//! over the lugs runs through one full period, so the within-passage oscillation averages out of
//! each batch and what is left between batches is the bed's randomness and any drift. Counting the
//! window's steps i = 1, 2, …, batch b (b = 1, 2, …) closes at the first step with
//! i·dt·ω/Δ ≥ b, so the complete batches are ⌊n·dt·ω/Δ⌋ = ⌊`lug_passages`⌋ exactly (the same
//! expression). The steps after the last complete batch (a partial passage) count in the window's
//! means but are dropped from the batch statistics. One push per passage, none per step.
//!
//! # Standard errors (n_b ≥ 2 batches)
//! Per batch b with m_b steps and sums S_b of a per-step value, the batch mean is x_b = S_b/m_b;
//! for T, R, F = T − R, slip, sinkage (local) and net traction
//!
//! SE = s/√n_b,   s² = Σ_b (x_b − x̄)²/(n_b − 1),   x̄ = Σ_b x_b/n_b.
//!
//! F/T is a ratio of means; its standard error is the ratio estimator's (delta method on the
//! batch sums): r = Σ S^F_b / Σ S^T_b, d_b = S^F_b − r·S^T_b,
//!
//! SE(r) = √(Σ_b d_b² / (n_b·(n_b − 1))) / |S̄^T|,   S̄^T = Σ_b S^T_b / n_b.
//!
//! The lag-1 autocorrelation of the batch means (n_b ≥ 3; of the d_b for F/T),
//! ρ₁ = Σ_{b<n_b} (x_b − x̄)(x_{b+1} − x̄) / Σ_b (x_b − x̄)², tells whether the batches are long
//! enough: near 0 the SE is sound, clearly positive (≳ 0.3) it is too small, negative it is
//! conservative; for uncorrelated batches it averages −1/n_b (−0.33 at 3). A figure that does not
//! vary across the batches (slip in mode `slip` is prescribed; `s` below 10⁻¹² of |x̄|, round-off)
//! has SE 0 and ρ₁ 0.
//!
//! # Steadiness (n_b ≥ 3)
//! For slip and for sinkage, the least-squares slope b̂ of the batch means against the batch
//! mid-times t_b = (b − ½)·Δ/ω (from the window's start), and its 95 % half-width
//! h = t₀.₉₇₅(n_b − 2)·s_e/√Σ(t_b − t̄)², s_e² the residual variance over n_b − 2 (Student's t
//! from `statrs`). A figure is steady when **|b̂| ≤ h** (its trend's 95 % interval includes 0)
//! **or |b̂|·n_b·Δ/ω ≤ s** (the drift over the batched span is within the scatter s = √n_b·SE of
//! one passage's mean: detectable in a long window, but not to be seen among the passages). The
//! window is `steady` when slip and sinkage both are; else `reason` names the figure that drifts
//! and by how much.
//!
//! Why s and not SE: for a linear drift D over the span, a detectable one has
//! D > t₀.₉₇₅·√12·s_e/√n_b ≈ 6.8·SE, so "D ≤ 2·SE" could never forgive a drift the interval finds;
//! against s the second clause acts once n_b ≳ 12·t₀.₉₇₅² ≈ 50 passages, where a drift far smaller
//! than the bed's passage-to-passage scatter becomes detectable. A window steady by that clause
//! alone has a mean whose SE does not cover the drift (up to D/2 from its end value): its trend is
//! in the object for that reason.
//!
//! # Fewer batches
//! The object is in every new result. With n_b < 2 it has `batches` and `batch_s` but no
//! `standard_error` and no `lag1_autocorrelation` (absent, not null: a result holds no nulls), and
//! `steady: false` with the reason "fewer than 2 lug passages in the window" (no standard errors
//! either when one would not be finite: the batches' mean thrust 0 N leaves F/T's undefined);
//! with n_b = 2 the standard errors are there but no trend and no ρ₁, `steady: false`, "fewer
//! than 3 lug passages in the window: no trend can be judged".

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// `method` of the uncertainty object.
pub const METHOD: &str = "batch means over lug passages";

/// Below this fraction of |mean| the scatter of batch means is round-off: the figure is constant.
const CONSTANT_REL: f64 = 1e-12;

/// The per-step values summed per batch, in this order.
const THRUST: usize = 0;
const ROLLING: usize = 1;
const NET_TRACTION: usize = 2;
const SLIP: usize = 3;
const SINKAGE: usize = 4;

/// One batch's sums: Σ Σ_k T_k, Σ Σ_k R_k, Σ net traction, Σ slip, Σ sinkage, and its steps.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BatchSums {
    /// Sums of the per-step values, indexed by `THRUST`, `ROLLING`, … (N, N, N, –, m).
    pub sums: [f64; 5],
    /// Steps in the batch.
    pub steps: u64,
}

/// The batches of a window, built step by step (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Batches {
    /// Time step (s), angular velocity (rad/s) and pitch (rad): a batch is Δ/ω.
    dt_s: f64,
    omega_rad_s: f64,
    pitch_rad: f64,
    /// Steps added.
    steps: u64,
    /// The open batch.
    open: BatchSums,
    /// The complete batches.
    done: Vec<BatchSums>,
}

impl Batches {
    /// No batch yet, for steps of `dt_s` turned at `omega_rad_s` with lugs `pitch_rad` apart.
    pub fn new(dt_s: f64, omega_rad_s: f64, pitch_rad: f64) -> Batches {
        Batches {
            dt_s,
            omega_rad_s,
            pitch_rad,
            steps: 0,
            open: BatchSums::default(),
            done: Vec::new(),
        }
    }

    /// Adds one step's Σ_k T_k, Σ_k R_k (N), net traction (N), slip and sinkage (m); closes the
    /// open batch when the window's turn reaches the next whole passage.
    pub fn add(&mut self, thrust_n: f64, rolling_n: f64, net_n: f64, slip: f64, sinkage_m: f64) {
        self.steps += 1;
        for (acc, v) in self
            .open
            .sums
            .iter_mut()
            .zip([thrust_n, rolling_n, net_n, slip, sinkage_m])
        {
            *acc += v;
        }
        self.open.steps += 1;
        // the same expression as `Steady::lug_passages`, so that batches = ⌊lug_passages⌋
        let passages = self.steps as f64 * self.dt_s * self.omega_rad_s / self.pitch_rad;
        if passages.floor() as usize > self.done.len() {
            self.done.push(std::mem::take(&mut self.open));
        }
    }

    /// The complete batches.
    pub fn complete(&self) -> &[BatchSums] {
        &self.done
    }

    /// Duration of a batch, Δ/ω (s).
    pub fn batch_s(&self) -> f64 {
        self.pitch_rad / self.omega_rad_s
    }

    /// The standard errors, autocorrelations and steadiness of the complete batches (module docs).
    pub fn uncertainty(&self) -> Uncertainty {
        uncertainty(&self.done, self.batch_s())
    }
}

/// The figures an uncertainty is given for, by their result.json names.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PerFigure {
    /// A single lug's thrust T (N).
    pub thrust_n: f64,
    /// A single lug's rolling resistance R (N).
    pub rolling_resistance_n: f64,
    /// A single lug's tractive force F = T − R (N).
    pub tractive_force_n: f64,
    /// F/T.
    pub tractive_efficiency: f64,
    /// Slip.
    pub slip: f64,
    /// Sinkage, local definition (m).
    pub sinkage_m: f64,
    /// The wheel's net traction (N).
    pub net_traction_n: f64,
}

/// The trends of slip and sinkage across the window, and the verdict (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Steadiness {
    /// Least-squares slope of the slip's batch means against time (1/s); n_b ≥ 3 only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip_trend_per_s: Option<f64>,
    /// Its 95 % half-width (1/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip_trend_ci95_per_s: Option<f64>,
    /// Slope of the sinkage's batch means (m/s); n_b ≥ 3 only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sinkage_trend_m_per_s: Option<f64>,
    /// Its 95 % half-width (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sinkage_trend_ci95_m_per_s: Option<f64>,
    /// Slip and sinkage both steady by the rule of the module docs.
    pub steady: bool,
    /// Why not, when not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// The `uncertainty` object of result.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Uncertainty {
    /// [`METHOD`].
    pub method: String,
    /// Complete batches (lug passages) in the window.
    pub batches: u64,
    /// Duration of a batch, one lug passage (s).
    pub batch_s: f64,
    /// Standard error of each steady-state mean; n_b ≥ 2 only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub standard_error: Option<PerFigure>,
    /// Lag-1 autocorrelation of the batch means; n_b ≥ 3 only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lag1_autocorrelation: Option<PerFigure>,
    /// The trends of slip and sinkage.
    pub steadiness: Steadiness,
}

/// Mean, standard deviation (n − 1) and lag-1 autocorrelation of `xs`, with `scale` the size
/// below which a standard deviation is round-off (then 0, and ρ₁ 0).
fn spread(xs: &[f64], scale: f64) -> (f64, f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let ss: f64 = xs.iter().map(|x| (x - mean).powi(2)).sum();
    let sd = (ss / (n - 1.0)).sqrt();
    if sd <= CONSTANT_REL * scale.abs() {
        return (mean, 0.0, 0.0);
    }
    let lag: f64 = xs.windows(2).map(|w| (w[0] - mean) * (w[1] - mean)).sum();
    (mean, sd, lag / ss)
}

/// Least-squares slope of `ys` against `ts` and its 95 % half-width (n ≥ 3); a constant `ys`
/// (round-off scatter, see [`spread`]) has slope 0 ± 0.
fn trend(ts: &[f64], ys: &[f64]) -> (f64, f64) {
    let n = ts.len() as f64;
    let (tm, ym) = (ts.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let (_, sd, _) = spread(ys, ym);
    if sd == 0.0 {
        return (0.0, 0.0);
    }
    let stt: f64 = ts.iter().map(|t| (t - tm).powi(2)).sum();
    let sty: f64 = ts.iter().zip(ys).map(|(t, y)| (t - tm) * (y - ym)).sum();
    let slope = sty / stt;
    let sse: f64 = ts
        .iter()
        .zip(ys)
        .map(|(t, y)| (y - ym - slope * (t - tm)).powi(2))
        .sum();
    let se = (sse / (n - 2.0) / stt).sqrt();
    (slope, t_975(n - 2.0) * se)
}

/// The 97.5 % quantile of Student's t with `df` degrees of freedom.
fn t_975(df: f64) -> f64 {
    StudentsT::new(0.0, 1.0, df)
        .expect("df ≥ 1 is a valid Student's t")
        .inverse_cdf(0.975)
}

/// Whether a figure with trend `slope ± half` and batch means scattered by `sd` over `span_s`
/// is steady (module docs), and if not, why.
fn judge(
    name: &str,
    unit: &str,
    (slope, half): (f64, f64),
    sd: f64,
    span_s: f64,
) -> Option<String> {
    let drift = slope * span_s;
    if slope.abs() <= half || drift.abs() <= sd {
        return None;
    }
    Some(format!(
        "{name} drifts by {drift:+.3e}{unit} over the {span_s:.3} s of batches (trend \
         {slope:+.3e} ± {half:.1e}{unit}/s at 95 %), more than the scatter {sd:.1e}{unit} of a \
         passage's mean"
    ))
}

/// The uncertainty of complete batches `b` of `batch_s` each (module docs).
pub fn uncertainty(b: &[BatchSums], batch_s: f64) -> Uncertainty {
    let n_b = b.len();
    let mut u = Uncertainty {
        method: METHOD.into(),
        batches: n_b as u64,
        batch_s,
        standard_error: None,
        lag1_autocorrelation: None,
        steadiness: Steadiness {
            slip_trend_per_s: None,
            slip_trend_ci95_per_s: None,
            sinkage_trend_m_per_s: None,
            sinkage_trend_ci95_m_per_s: None,
            steady: false,
            reason: Some("fewer than 2 lug passages in the window".into()),
        },
    };
    if n_b < 2 {
        return u;
    }
    let means = |f: &dyn Fn(&BatchSums) -> f64| -> Vec<f64> {
        b.iter().map(|s| f(s) / s.steps as f64).collect()
    };
    let series = [
        means(&|s| s.sums[THRUST]),
        means(&|s| s.sums[ROLLING]),
        means(&|s| s.sums[THRUST] - s.sums[ROLLING]),
        means(&|s| s.sums[SLIP]),
        means(&|s| s.sums[SINKAGE]),
        means(&|s| s.sums[NET_TRACTION]),
    ];
    let stats: Vec<(f64, f64, f64)> = series
        .iter()
        .map(|xs| {
            let mean = xs.iter().sum::<f64>() / n_b as f64;
            spread(xs, mean)
        })
        .collect();
    let se = |i: usize| stats[i].1 / (n_b as f64).sqrt();
    // F/T: the ratio estimator on the batch sums
    let sf: Vec<f64> = b.iter().map(|s| s.sums[THRUST] - s.sums[ROLLING]).collect();
    let st: Vec<f64> = b.iter().map(|s| s.sums[THRUST]).collect();
    let (sf_mean, st_mean) = (
        sf.iter().sum::<f64>() / n_b as f64,
        st.iter().sum::<f64>() / n_b as f64,
    );
    let r = sf_mean / st_mean;
    let d: Vec<f64> = sf.iter().zip(&st).map(|(f, t)| f - r * t).collect();
    // the d_b sum to 0: their scatter about 0 is round-off below 1e-12 of the sums themselves
    let (_, d_sd, d_lag) = spread(&d, sf_mean.abs().max(st_mean.abs()));
    let ratio_se = d_sd / (n_b as f64).sqrt() / st_mean.abs();
    let per = |v: [f64; 7]| PerFigure {
        thrust_n: v[0],
        rolling_resistance_n: v[1],
        tractive_force_n: v[2],
        tractive_efficiency: v[3],
        slip: v[4],
        sinkage_m: v[5],
        net_traction_n: v[6],
    };
    let ses = [se(0), se(1), se(2), ratio_se, se(3), se(4), se(5)];
    if ses.iter().all(|v| v.is_finite()) {
        u.standard_error = Some(per(ses));
    }
    if n_b < 3 {
        u.steadiness.reason =
            Some("fewer than 3 lug passages in the window: no trend can be judged".into());
        return u;
    }
    let lags = [
        stats[0].2, stats[1].2, stats[2].2, d_lag, stats[3].2, stats[4].2, stats[5].2,
    ];
    if lags.iter().all(|v| v.is_finite()) {
        u.lag1_autocorrelation = Some(per(lags));
    }
    let ts: Vec<f64> = (0..n_b).map(|i| (i as f64 + 0.5) * batch_s).collect();
    let span_s = n_b as f64 * batch_s;
    let slip = trend(&ts, &series[3]);
    let sinkage = trend(&ts, &series[4]);
    let why: Vec<String> = [
        judge("slip", "", slip, stats[3].1, span_s),
        judge("sinkage", " m", sinkage, stats[4].1, span_s),
    ]
    .into_iter()
    .flatten()
    .collect();
    u.steadiness = Steadiness {
        slip_trend_per_s: Some(slip.0),
        slip_trend_ci95_per_s: Some(slip.1),
        sinkage_trend_m_per_s: Some(sinkage.0),
        sinkage_trend_ci95_m_per_s: Some(sinkage.1),
        steady: why.is_empty(),
        reason: (!why.is_empty()).then(|| why.join("; ")),
    };
    u
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    use super::*;

    /// A pitch of π/10 at ω = π/10 rad/s and dt = 0.01 s: 100 steps a batch, 1 s.
    fn batches() -> Batches {
        let p = std::f64::consts::PI / 10.0;
        Batches::new(0.01, p, p)
    }

    /// Adds `steps` steps of slip `slip(i)`, sinkage `sinkage(i)`, thrust 2 + noise, R 0.5.
    fn fill(
        b: &mut Batches,
        steps: usize,
        mut thrust: impl FnMut(usize) -> f64,
        mut slip: impl FnMut(usize) -> f64,
        mut sinkage: impl FnMut(usize) -> f64,
    ) {
        for i in 0..steps {
            b.add(thrust(i), 0.5, 1.0, slip(i), sinkage(i));
        }
    }

    #[test]
    fn complete_batches_are_the_floor_of_the_lug_passages_and_the_partial_one_is_dropped() {
        let mut b = batches();
        fill(&mut b, 1050, |_| 2.0, |_| 0.2, |_| 0.01);
        assert_eq!(b.complete().len(), 10, "10.5 passages");
        assert!(b.complete().iter().all(|s| s.steps == 100));
        assert_eq!(b.uncertainty().batches, 10);
        assert!((b.batch_s() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn batch_standard_error_of_an_uncorrelated_series_is_the_iid_standard_error_within_10_percent()
    {
        // white noise, σ = 0.3 per step: SE of the mean over N steps is σ/√N
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let noise = Normal::new(0.0, 0.3).unwrap();
        let mut b = batches();
        let steps = 400 * 100;
        let mut xs = Vec::with_capacity(steps);
        fill(
            &mut b,
            steps,
            |_| {
                let x = 2.0 + noise.sample(&mut rng);
                xs.push(x);
                x
            },
            |_| 0.2,
            |_| 0.01,
        );
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let iid = sd / n.sqrt();
        let u = b.uncertainty();
        let se = u.standard_error.unwrap();
        assert!(
            (se.thrust_n / iid - 1.0).abs() < 0.1,
            "batch SE {} against iid SE {iid}",
            se.thrust_n
        );
        // F = T − 0.5 carries T's noise; R is constant
        assert!((se.tractive_force_n - se.thrust_n).abs() < 1e-12);
        assert_eq!(se.rolling_resistance_n, 0.0);
        // the batch means of white noise are uncorrelated: ρ₁ within ±2/√400
        let lag = u.lag1_autocorrelation.unwrap();
        assert!(lag.thrust_n.abs() < 0.1, "ρ₁ {}", lag.thrust_n);
    }

    #[test]
    fn tractive_efficiency_standard_error_is_the_ratio_estimators_delta_method() {
        // F/T = 1 − 0.5/T: with T = 2 ± δ per batch, d(F/T)/dT = 0.5/T² = 0.125, so
        // SE(F/T) ≈ 0.125·SE(T)
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let noise = Normal::new(0.0, 0.3).unwrap();
        let mut b = batches();
        fill(
            &mut b,
            400 * 100,
            |_| 2.0 + noise.sample(&mut rng),
            |_| 0.2,
            |_| 0.01,
        );
        let se = b.uncertainty().standard_error.unwrap();
        let want = 0.125 * se.thrust_n;
        assert!(
            (se.tractive_efficiency / want - 1.0).abs() < 0.02,
            "SE(F/T) {} against 0.5/T²·SE(T) = {want}",
            se.tractive_efficiency
        );
    }

    #[test]
    fn a_linearly_drifting_slip_is_flagged_not_steady_and_a_stationary_one_steady() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let noise = Normal::new(0.0, 0.05).unwrap();
        let mut stationary = batches();
        let mut drifting = batches();
        let mut rng2 = ChaCha8Rng::seed_from_u64(3);
        // 20 batches of 1 s; the drift: 0.01 /s, 0.2 over the window against a noise of 0.05 a step
        fill(
            &mut stationary,
            2000,
            |_| 2.0,
            |_| 0.2 + noise.sample(&mut rng),
            |_| 0.01,
        );
        fill(
            &mut drifting,
            2000,
            |_| 2.0,
            |i| 0.2 + 0.01 * (i as f64 * 0.01) + noise.sample(&mut rng2),
            |_| 0.01,
        );
        let s = stationary.uncertainty().steadiness;
        assert!(s.steady, "{:?}", s.reason);
        assert_eq!(s.reason, None);
        assert!(s.slip_trend_per_s.unwrap().abs() <= s.slip_trend_ci95_per_s.unwrap());
        // the sinkage is constant: slope 0 ± 0, steady
        assert_eq!(
            (s.sinkage_trend_m_per_s, s.sinkage_trend_ci95_m_per_s),
            (Some(0.0), Some(0.0))
        );
        let d = drifting.uncertainty().steadiness;
        assert!(!d.steady);
        let slope = d.slip_trend_per_s.unwrap();
        // the same noise on a slope of 0.01 /s: the fit finds it within its interval
        assert!(
            (slope - 0.01).abs() <= d.slip_trend_ci95_per_s.unwrap(),
            "{slope}"
        );
        assert!(d.reason.unwrap().starts_with("slip drifts by +"));
    }

    #[test]
    fn a_detectable_drift_smaller_than_one_passages_scatter_is_steady_and_a_clean_ramp_is_not() {
        // 400 passages; sinkage noise 1 mm a step, so 0.1 mm a passage's mean; a ramp of
        // 0.07 mm over the 400 s: its interval excludes 0 (h ≈ 0.034 mm/400 s), the drift is
        // below the passages' scatter
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let noise = Normal::new(0.0, 1e-3).unwrap();
        let mut b = batches();
        let slope = 7e-5 / 400.0;
        fill(
            &mut b,
            40_000,
            |_| 2.0,
            |_| 0.2,
            |i| 0.01 + slope * i as f64 * 0.01 + noise.sample(&mut rng),
        );
        let s = b.uncertainty().steadiness;
        let (got, half) = (
            s.sinkage_trend_m_per_s.unwrap(),
            s.sinkage_trend_ci95_m_per_s.unwrap(),
        );
        assert!(got.abs() > half, "detectable: {got} ± {half}");
        assert!(s.steady, "{:?}", s.reason);
        // a ramp with no noise: the interval is 0 wide and the passages do not scatter
        let mut clean = batches();
        fill(
            &mut clean,
            2000,
            |_| 2.0,
            |_| 0.2,
            |i| 0.01 + 1e-7 * i as f64 * 0.01,
        );
        let s = clean.uncertainty().steadiness;
        assert!(!s.steady);
        assert!(s.reason.unwrap().starts_with("sinkage drifts by +"));
    }

    #[test]
    fn fewer_than_2_passages_give_no_standard_errors_and_2_give_no_trend() {
        let mut b = batches();
        fill(&mut b, 150, |_| 2.0, |_| 0.2, |_| 0.01);
        let u = b.uncertainty();
        assert_eq!(
            (u.batches, u.standard_error, u.steadiness.steady),
            (1, None, false)
        );
        assert_eq!(
            u.steadiness.reason.as_deref(),
            Some("fewer than 2 lug passages in the window")
        );
        let v = serde_json::to_value(&u).unwrap();
        assert!(v.get("standard_error").is_none(), "absent, not null: {v}");
        fill(&mut b, 60, |_| 2.0, |_| 0.2, |_| 0.01);
        let u = b.uncertainty();
        assert_eq!(u.batches, 2);
        assert!(u.standard_error.is_some() && u.lag1_autocorrelation.is_none());
        assert!(!u.steadiness.steady && u.steadiness.slip_trend_per_s.is_none());
        assert_eq!(
            serde_json::from_value::<Uncertainty>(serde_json::to_value(&u).unwrap()).unwrap(),
            u
        );
    }

    #[test]
    fn student_t_quantile_is_the_tabulated_one() {
        // tables: t₀.₉₇₅(1) = 12.706, (10) = 2.228, (∞) → 1.960
        assert!((t_975(1.0) - 12.706).abs() < 1e-3);
        assert!((t_975(10.0) - 2.228).abs() < 1e-3);
        assert!((t_975(1e6) - 1.960).abs() < 1e-3);
    }
}
