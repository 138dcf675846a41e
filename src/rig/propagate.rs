//! The calibration's uncertainty carried into a rig's prediction.
//!
//! A calibrated soil is known only to within its parameters' 95 % intervals [θ_lo, θ_hi]
//! (calibration.json's `parameters`: the profile-likelihood intervals of [`crate::calibrate`]).
//! The prediction at the calibrated point ([`super::predict`]) covers the bed-to-bed scatter; a
//! run of the real rig also differs by what the soil's parameters may be. Linearised (the
//! first-order delta method), with each interval read as θ̂ ± z·σ_θ, z = 1.96:
//!
//! ```text
//! σ_y,θ = |∂y/∂θ|·σ_θ ≈ |Δ_θ| / (θ_hi − θ_lo) · (θ_hi − θ_lo) / (2z) = |Δ_θ| / (2z),
//! Δ_θ = E[y(θ_hi)] − E[y(θ_lo)]
//! ```
//!
//! Δ_θ is estimated on the prediction's own bed seeds: every point runs at θ_lo and at θ_hi on the
//! same fill seeds, and with d_k = y_k(θ_hi) − y_k(θ_lo) over the n beds sound at both ends,
//! d̄² over-states Δ² by the noise of d̄, Var(d̄) = s_d²/n, so
//!
//! ```text
//! Δ̂_θ² = max(0, d̄² − s_d²/n)      (unbiased for Δ² before the truncation; d̄² with n = 1)
//! ```
//!
//! The parameters are taken as independent (their intervals are marginal), so their parts add in
//! quadrature: the calibration's half-width is h_cal = z·sqrt(Σ_θ Δ̂_θ²/(2z)²) = sqrt(Σ_θ Δ̂_θ²)/2
//! (each parameter adds half the change across its interval), and a new run of the rig falls in
//!
//! ```text
//! ȳ ± sqrt(h_bed² + h_cal²),      h_bed = t_{0.975, n−1}·s·sqrt(1 + 1/n)
//! ```
//!
//! with 95 % probability as far as the linearisation holds ([`super::predict::Band::with_calibration`]).
//! Left out, and said so in the docs: correlations between the parameters (a calibration that
//! trades friction against rolling resistance has a narrower joint region than the box of its
//! marginal intervals, so independent parts over-state the width), a response curved within the
//! interval (the secant slope stands for the derivative), and parameters the calibration held
//! fixed. Each parameter costs two more passes per point and bed: with k parameters a prediction
//! runs (1 + 2k) times the passes of the bed scatter alone.

use serde::{Deserialize, Serialize};

use crate::calibrate::params::Parameter;
use crate::compare::interval::Sample;

use super::predict::{bands, run_points, PassFigures, PointRuns, Predicted, Simulator};
use super::{RigError, RigSlice};

/// A calibrated parameter and its 95 % interval, as an entry of calibration.json's `parameters`
/// gives it (its other keys, `value`, `bounds`, `interval_at_bound`, are read and not used).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Uncertain {
    /// The parameter.
    pub parameter: Parameter,
    /// Its 95 % interval [lo, hi].
    pub interval: [f64; 2],
}

/// What one parameter's interval adds to one point's figures: |Δ̂_θ|/2 (module docs), forces and
/// torques at rig scale; None where no bed was sound at both ends.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Contribution {
    /// The parameter.
    pub parameter: Parameter,
    /// Its interval.
    pub interval: [f64; 2],
    /// Beds sound at both ends of the interval.
    pub beds: usize,
    /// Drawbar pull (N).
    pub drawbar_pull_n: Option<f64>,
    /// Drive torque (N·m).
    pub torque_nm: Option<f64>,
    /// Sinkage (m).
    pub sinkage_m: Option<f64>,
    /// Slip.
    pub slip: Option<f64>,
}

/// A prediction with the calibration's uncertainty in its bands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Propagated {
    /// Per point, its bands with the calibration's part added.
    pub predicted: Vec<Predicted>,
    /// Per point (in the same order), each parameter's part.
    pub contributions: Vec<Vec<Contribution>>,
}

/// The parameters of calibration.json (`{"parameters": [{"parameter": …, "interval": […]}, …]}`),
/// checked ([`validate`]), or why they cannot be read.
pub fn from_calibration(json: &serde_json::Value) -> Result<Vec<Uncertain>, RigError> {
    let list = json
        .get("parameters")
        .and_then(|p| p.as_array())
        .ok_or_else(|| {
            RigError::new(
                "parameters",
                "a calibration (calibration.json of `lugdem calibrate`) lists its calibrated \
                 parameters under `parameters`",
            )
        })?;
    list.iter()
        .enumerate()
        .map(|(i, p)| {
            let field = |k: &str| format!("parameters[{i}].{k}");
            let parameter = p
                .get("parameter")
                .cloned()
                .ok_or_else(|| RigError::new(field("parameter"), "missing"))
                .and_then(|v| {
                    serde_json::from_value(v)
                        .map_err(|e| RigError::new(field("parameter"), e.to_string()))
                })?;
            let interval = p
                .get("interval")
                .cloned()
                .ok_or_else(|| RigError::new(field("interval"), "missing"))
                .and_then(|v| {
                    serde_json::from_value(v).map_err(|e| {
                        RigError::new(field("interval"), format!("{e}: give [lo, hi]"))
                    })
                })?;
            Ok(Uncertain {
                parameter,
                interval,
            })
        })
        .collect::<Result<Vec<_>, RigError>>()
        .and_then(|u| validate(&u).map(|()| u))
}

/// Checks the intervals against `slice`'s soil: [`validate`], and each parameter acting in this
/// soil.
fn check(slice: &RigSlice, uncertain: &[Uncertain]) -> Result<(), RigError> {
    validate(uncertain)?;
    for (i, u) in uncertain.iter().enumerate() {
        if let Some(why) = u.parameter.inert_in(&slice.soil) {
            return Err(RigError::new(format!("parameters[{i}].parameter"), why));
        }
    }
    Ok(())
}

/// Checks the intervals by themselves: finite, lo < hi, within the parameter's limits, each
/// parameter once.
pub fn validate(uncertain: &[Uncertain]) -> Result<(), RigError> {
    for (i, u) in uncertain.iter().enumerate() {
        let field = format!("parameters[{i}].interval");
        let [lo, hi] = u.interval;
        let [min, max] = u.parameter.limits();
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(RigError::new(
                field,
                format!("[{lo}, {hi}] is no interval: give lo < hi"),
            ));
        }
        if lo < min || hi > max {
            return Err(RigError::new(
                field,
                format!("{} is given within [{min}, {max}]", u.parameter.key()),
            ));
        }
        if uncertain[..i].iter().any(|v| v.parameter == u.parameter) {
            return Err(RigError::new(
                format!("parameters[{i}].parameter"),
                format!("{} is listed twice", u.parameter.key()),
            ));
        }
    }
    Ok(())
}

/// `slice`'s rig with `parameter` at `v` in its soil.
fn at(slice: &RigSlice, parameter: Parameter, v: f64) -> Result<RigSlice, RigError> {
    let mut soil = slice.soil.clone();
    parameter.write(&mut soil, v);
    let mut rig = slice.rig.clone();
    rig.soil = serde_json::to_value(&soil).expect("a soil serialises");
    let variant = RigSlice::new(&rig)?;
    if variant.points.len() != slice.points.len() {
        return Err(RigError::new(
            "parameters",
            format!(
                "at {} = {v} the rig has {} points against {}",
                parameter.key(),
                variant.points.len(),
                slice.points.len()
            ),
        ));
    }
    Ok(variant)
}

/// Δ̂/2 of one figure from the paired runs at the two ends (module docs), None without a bed
/// sound at both.
fn half_change(lo: &PointRuns, hi: &PointRuns, f: fn(&PassFigures) -> f64) -> (usize, Option<f64>) {
    let d: Vec<f64> = lo
        .by_bed
        .iter()
        .zip(&hi.by_bed)
        .filter_map(|(a, b)| Some(f(b.as_ref()?) - f(a.as_ref()?)))
        .collect();
    if d.is_empty() {
        return (0, None);
    }
    let s = Sample::of(&d);
    let noise = s.sd.map_or(0.0, |sd| sd * sd / s.n as f64);
    (
        d.len(),
        Some((s.mean * s.mean - noise).max(0.0).sqrt() / 2.0),
    )
}

/// Predicts every point of `slice` on `beds` beds with the calibration's parameter intervals
/// carried into its bands (module docs): (1 + 2·k) passes per point and bed.
pub fn propagate(
    slice: &RigSlice,
    beds: usize,
    sim: &dyn Simulator,
    uncertain: &[Uncertain],
) -> Result<Propagated, RigError> {
    check(slice, uncertain)?;
    let base = run_points(slice, beds, sim)?;
    let k_rig = slice.slice.rig_per_slice();
    let mut contributions: Vec<Vec<Contribution>> = vec![Vec::new(); base.len()];
    for u in uncertain {
        let [lo, hi] = u.interval;
        let runs_lo = run_points(&at(slice, u.parameter, lo)?, beds, sim)?;
        let runs_hi = run_points(&at(slice, u.parameter, hi)?, beds, sim)?;
        for (i, (a, b)) in runs_lo.iter().zip(&runs_hi).enumerate() {
            let (n, dp) = half_change(a, b, |f| f.drawbar_pull_n);
            contributions[i].push(Contribution {
                parameter: u.parameter,
                interval: u.interval,
                beds: n,
                drawbar_pull_n: dp.map(|h| h * k_rig),
                torque_nm: half_change(a, b, |f| f.torque_nm).1.map(|h| h * k_rig),
                sinkage_m: half_change(a, b, |f| f.sinkage_m).1,
                slip: half_change(a, b, |f| f.slip).1,
            });
        }
    }
    let predicted = base
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let p = bands(slice, i, r);
            let parts = &contributions[i];
            let h = |g: fn(&Contribution) -> Option<f64>| -> f64 {
                parts
                    .iter()
                    .filter_map(g)
                    .map(|x| x * x)
                    .sum::<f64>()
                    .sqrt()
            };
            if parts.is_empty() {
                return p;
            }
            let dp = h(|c| c.drawbar_pull_n);
            Predicted {
                drawbar_pull_n: p.drawbar_pull_n.with_calibration(dp),
                drawbar_pull_n_per_m: p
                    .drawbar_pull_n_per_m
                    .with_calibration(dp / k_rig / slice.slice.thickness_m),
                torque_nm: p.torque_nm.with_calibration(h(|c| c.torque_nm)),
                sinkage_m: p.sinkage_m.with_calibration(h(|c| c.sinkage_m)),
                slip: p.slip.with_calibration(h(|c| c.slip)),
                ..p
            }
        })
        .collect();
    Ok(Propagated {
        predicted,
        contributions,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::predict::Outcome;
    use crate::rig::Rig;
    use crate::wheel::spec::Scenario;
    use serde_json::json;

    /// A stand-in rig whose drawbar pull rises by `slope` N per unit of disc friction, whose
    /// sinkage does not depend on it, and whose bed (fill seed) shifts every figure by the same
    /// amount at both ends of an interval, plus `noise` N of scatter that the ends do not share.
    struct Linear {
        slope: f64,
        noise: f64,
    }

    /// A fixed pseudo-random number in [−1, 1) of (seed, salt): SplitMix64's finaliser, whose
    /// outputs for neighbouring inputs are independent for this purpose.
    fn unit(seed: u64, salt: u64) -> f64 {
        let mut z = (seed ^ salt.rotate_left(32)).wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    impl Simulator for Linear {
        fn simulate(&self, s: &Scenario) -> Result<Outcome, String> {
            let spec = s.spec();
            let mu = spec.soil.contact.friction_disc;
            let seed = spec.run.seed;
            let bed = unit(seed, 1);
            let own = unit(seed, mu.to_bits());
            Ok(Outcome::Sound(PassFigures {
                drawbar_pull_n: self.slope * mu + bed + self.noise * own,
                torque_nm: 0.2 + 0.01 * bed,
                sinkage_m: 0.01 + 0.001 * bed,
                slip: spec.wheel.slip,
            }))
        }
    }

    fn slice() -> RigSlice {
        RigSlice::new(
            &Rig::from_value(json!({
                "wheel": {"radius_m": 0.05, "width_m": 0.1},
                "grousers": {"count": 6, "height_m": 0.014, "thickness_m": 0.01},
                "vertical_load_n": 100, "control": {"slips": [0.2]},
                "rim_speed_m_s": 0.0785, "soil": "quick-standard", "expected_sinkage_m": 0.01
            }))
            .unwrap(),
        )
        .unwrap()
    }

    fn friction(lo: f64, hi: f64) -> Uncertain {
        Uncertain {
            parameter: Parameter::FrictionDisc,
            interval: [lo, hi],
        }
    }

    /// The delta method on a linear response without unshared noise: a friction interval of
    /// width 0.2 at 1 N (slice) per unit friction adds exactly half the change across it,
    /// 0.1 N × b/t at rig scale, in quadrature with the bed scatter; a figure that does not
    /// depend on friction gets nothing.
    #[test]
    fn a_linear_response_adds_half_its_change_across_the_interval_in_quadrature() {
        let s = slice();
        let sim = Linear {
            slope: 1.0,
            noise: 0.0,
        };
        let plain = crate::rig::predict::predict(&s, 4, &sim).unwrap();
        let p = propagate(&s, 4, &sim, &[friction(0.4, 0.6)]).unwrap();
        let k = s.slice.rig_per_slice();
        for (i, (a, b)) in plain.iter().zip(&p.predicted).enumerate() {
            let c = &p.contributions[i][0];
            assert_eq!(c.beds, 4);
            let want = 0.1 * k;
            assert!((c.drawbar_pull_n.unwrap() - want).abs() < 1e-9 * k, "{c:?}");
            assert!(
                c.sinkage_m.unwrap() < 1e-12 && c.slip.unwrap() < 1e-12,
                "{c:?}"
            );
            let h_bed = a.drawbar_pull_n.half_width.unwrap();
            let h = b.drawbar_pull_n.half_width.unwrap();
            assert!(
                (h - h_bed.hypot(want)).abs() < 1e-9 * k,
                "{h} against {h_bed} ⊕ {want}"
            );
            assert_eq!(b.drawbar_pull_n.calibration_half_width, c.drawbar_pull_n);
            assert_eq!(
                b.drawbar_pull_n.mean, a.drawbar_pull_n.mean,
                "the mean is the calibrated point's"
            );
            assert_eq!(b.sinkage_m.half_width, a.sinkage_m.half_width);
            // per metre of width: the same part over b
            let per_m = b.drawbar_pull_n_per_m.calibration_half_width.unwrap();
            assert!((per_m - 0.1 / s.slice.thickness_m).abs() < 1e-9 / s.slice.thickness_m);
        }
    }

    /// d̄² over-states Δ² by Var(d̄): the correction s_d²/n makes the estimate of Δ² unbiased.
    /// Over 400 rigs (bed seeds) with Δ = 0.2 N and unshared noise of ±1 N on 3 beds, the mean
    /// of (2·part)² is Δ² within 4 standard errors; without the correction it is biased high by
    /// about Var(d) / n = (2/3)/3 ≈ 0.22 N².
    #[test]
    fn the_noise_of_the_paired_differences_is_taken_out_of_the_estimate() {
        let sim = Linear {
            slope: 1.0,
            noise: 1.0,
        };
        let (mut sum, mut sum2, mut raw) = (0.0, 0.0, 0.0);
        let m = 400;
        for r in 0..m {
            let mut s = slice();
            s.rig.seed = 1000 + 10 * r;
            let lo = run_points(&at(&s, Parameter::FrictionDisc, 0.4).unwrap(), 3, &sim).unwrap();
            let hi = run_points(&at(&s, Parameter::FrictionDisc, 0.6).unwrap(), 3, &sim).unwrap();
            let d: Vec<f64> = lo[0]
                .by_bed
                .iter()
                .zip(&hi[0].by_bed)
                .map(|(a, b)| b.unwrap().drawbar_pull_n - a.unwrap().drawbar_pull_n)
                .collect();
            let sm = Sample::of(&d);
            let unbiased = sm.mean * sm.mean - sm.sd.unwrap().powi(2) / 3.0;
            sum += unbiased;
            sum2 += unbiased * unbiased;
            raw += sm.mean * sm.mean;
            // the truncated estimate is the one the prediction uses
            let part = half_change(&lo[0], &hi[0], |f| f.drawbar_pull_n).1.unwrap();
            assert!(((2.0 * part).powi(2) - unbiased.max(0.0)).abs() < 1e-12);
        }
        let mf = m as f64;
        let mean = sum / mf;
        let se = ((sum2 / mf - mean * mean) / mf).sqrt();
        assert!(
            (mean - 0.04).abs() < 4.0 * se,
            "mean {mean} ± {se} against Δ² 0.04"
        );
        assert!(
            raw / mf - 0.04 > 0.1,
            "uncorrected {} would be biased",
            raw / mf
        );
    }

    #[test]
    fn bad_intervals_are_refused_by_their_field() {
        let s = slice();
        let sim = Linear {
            slope: 1.0,
            noise: 0.0,
        };
        let e = propagate(&s, 2, &sim, &[friction(0.6, 0.4)]).unwrap_err();
        assert_eq!(e.path, "parameters[0].interval");
        let e = propagate(&s, 2, &sim, &[friction(0.4, 6.0)]).unwrap_err();
        assert!(e.message.contains("within [0, 5]"), "{}", e.message);
        let e = propagate(&s, 2, &sim, &[friction(0.4, 0.5), friction(0.3, 0.6)]).unwrap_err();
        assert_eq!(e.path, "parameters[1].parameter");
    }

    /// calibration.json's entries read as they are written (`lugdem calibrate`), extra keys and
    /// all; a missing interval is named by its path.
    #[test]
    fn the_parameters_of_a_calibration_file_are_read_with_their_intervals() {
        let c = json!({"verdict": "…", "parameters": [
            {"parameter": "friction_disc", "value": 0.5, "interval": [0.42, 0.58],
             "bounds": [0.1, 1.0], "interval_at_bound": false},
            {"parameter": "rolling_resistance", "value": 0.1, "interval": [0.05, 0.2],
             "bounds": [0.0, 0.5], "interval_at_bound": false}]});
        let u = from_calibration(&c).unwrap();
        assert_eq!(
            u,
            [
                friction(0.42, 0.58),
                Uncertain {
                    parameter: Parameter::RollingResistance,
                    interval: [0.05, 0.2]
                }
            ]
        );
        let e = from_calibration(&json!({"parameters": [{"parameter": "kn"}]})).unwrap_err();
        assert_eq!(e.path, "parameters[0].interval");
        assert!(from_calibration(&json!({})).is_err());
    }
}
