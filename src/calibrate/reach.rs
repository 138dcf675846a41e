//! Whether a target is within the reach of the disc bed inside the free parameters' bounds, and
//! if not, what would be needed.
//!
//! The figure's largest and smallest means over the bounds are the surrogate's extremes over the
//! calibration's candidates (μ_j at the argmax and argmin, with s_j there). A target is out of
//! reach when its whole interval lies beyond the extreme and its 95 % band: t − h > max μ +
//! 1.96·s (or t + h < min μ − 1.96·s). Then the verdict names the largest (smallest) value
//! reached and where, and what would move it further: a free parameter sitting at the bound
//! the figure climbs towards (its partial derivative, by central differences of μ_j of ±0.02 of
//! its range, points there) — widen that bound —, a parameter held fixed that is known to raise
//! the figure ([`super::params::Parameter::raises`]) — free it —, or, for a friction angle with
//! neither, grain shapes the disc bed does not have: circular discs without enough rolling
//! resistance cannot reach the φ of angular sand (2D discs of μ 0.5 reach φ* ≈ 15°; Estrada,
//! Taboada & Radjai 2008).

use serde::{Deserialize, Serialize};

use super::fit::Problem;
use super::params::{Free, Parameter};
use super::surrogate::Gp;
use super::targets::{Figure, Z95};

/// A figure's extreme within the bounds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Extreme {
    /// The surrogate's mean there.
    pub value: f64,
    /// Its sd there.
    pub sd: f64,
    /// Where: the free parameters' values.
    pub at: Vec<(Parameter, f64)>,
}

/// The range a figure spans within the bounds, and the target against it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reach {
    /// The largest mean.
    pub largest: Extreme,
    /// The smallest mean.
    pub smallest: Extreme,
    /// Whether the target's interval lies beyond the range and its band.
    pub out_of_reach: bool,
    /// What would move the figure towards the target (empty when in reach).
    pub needed: Vec<String>,
}

/// The reach of target `j` of `problem` over `candidates` (points of the unit cube).
pub fn of(problem: &Problem, j: usize, gp: &Gp, candidates: &[Vec<f64>]) -> Reach {
    let target = problem.targets[j];
    let means: Vec<f64> = candidates.iter().map(|x| gp.predict(x).mean).collect();
    let pick = |better: fn(f64, f64) -> bool| {
        let i = (0..means.len())
            .reduce(|a, b| if better(means[b], means[a]) { b } else { a })
            .expect("candidates");
        (i, gp.predict(&candidates[i]))
    };
    let (i_max, p_max) = pick(|a, b| a > b);
    let (i_min, p_min) = pick(|a, b| a < b);
    let [lo, hi] = target.interval();
    let above = lo > p_max.mean + Z95 * p_max.sd;
    let below = hi < p_min.mean - Z95 * p_min.sd;
    let extreme = |i: usize, p: super::surrogate::Prediction| Extreme {
        value: p.mean,
        sd: p.sd,
        at: named(&problem.free, &candidates[i]),
    };
    let needed = if above {
        needed(problem, gp, &candidates[i_max], target.figure, 1.0)
    } else if below {
        needed(problem, gp, &candidates[i_min], target.figure, -1.0)
    } else {
        Vec::new()
    };
    Reach {
        largest: extreme(i_max, p_max),
        smallest: extreme(i_min, p_min),
        out_of_reach: above || below,
        needed,
    }
}

fn named(free: &[Free], unit: &[f64]) -> Vec<(Parameter, f64)> {
    free.iter()
        .zip(unit)
        .map(|(f, u)| (f.parameter, f.from_unit(*u)))
        .collect()
}

/// What would move the figure in direction `dir` (+1 up) from the extreme at `x` (module docs).
fn needed(problem: &Problem, gp: &Gp, x: &[f64], figure: Figure, dir: f64) -> Vec<String> {
    let mut out = Vec::new();
    for (i, f) in problem.free.iter().enumerate() {
        let at = |u: f64| {
            let mut y = x.to_vec();
            y[i] = u.clamp(0.0, 1.0);
            gp.predict(&y).mean
        };
        let slope = dir * (at(x[i] + 0.02) - at(x[i] - 0.02));
        let sym = f.parameter.symbol();
        if x[i] >= 0.97 && slope > 0.0 {
            out.push(format!(
                "raise the upper bound of {sym} ({})",
                f.parameter.show(f.max)
            ));
        } else if x[i] <= 0.03 && slope < 0.0 {
            out.push(format!(
                "lower the lower bound of {sym} ({})",
                f.parameter.show(f.min)
            ));
        }
    }
    for p in Parameter::ALL {
        let is_free = problem.free.iter().any(|f| f.parameter == p);
        if !is_free && dir > 0.0 && p.raises(figure) {
            out.push(format!("free {}, held fixed", p.key()));
        }
    }
    if out.is_empty() {
        out.push(match figure {
            Figure::PeakPhiDeg | Figure::CriticalPhiDeg | Figure::ReposeDeg if dir > 0.0 => {
                "no disc parameter within these bounds raises it further: grains with corners \
                 (clumps or polygons), which the 2D disc bed does not have"
                    .to_string()
            }
            _ => "no free parameter moves it further at its extreme".to_string(),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::fit::{Budget, Calibrator};
    use crate::calibrate::targets::Target;

    /// A friction angle φ = 14 + 8·μ + 4·μr over μ, μr in [0, 1]: at most 26° at (1, 1), so a
    /// target of 38 ± 2° is out of reach; the verdict names the largest φ within 0.5° of 26 at
    /// μ and μr above 0.95, and asks for both upper bounds to be raised.
    #[test]
    fn a_target_above_the_largest_value_within_the_bounds_is_out_of_reach_and_says_so() {
        let free = |parameter| Free {
            parameter,
            min: 0.0,
            max: 1.0,
        };
        let problem = Problem {
            free: vec![
                free(Parameter::FrictionDisc),
                free(Parameter::RollingResistance),
            ],
            targets: vec![Target {
                figure: Figure::CriticalPhiDeg,
                value: 38.0,
                half_width: 2.0,
            }],
        };
        let budget = Budget {
            tests: 12,
            initial: 6,
            confirm: 2,
            first_seed: 4,
        };
        let mut c = Calibrator::new(problem, budget);
        while let Some(p) = c.plan().unwrap() {
            let phi = 14.0 + 8.0 * p.values[0] + 4.0 * p.values[1];
            c.record(p, vec![Some(phi)], vec![], vec![]);
        }
        let fit = c.finish().unwrap();
        let t = &fit.targets[0];
        let reach = t.reach.as_ref().unwrap();
        assert!(reach.out_of_reach && !t.within);
        assert!((reach.largest.value - 26.0).abs() < 0.5, "{reach:?}");
        assert!(reach.largest.at.iter().all(|(_, v)| *v > 0.95), "{reach:?}");
        assert_eq!(reach.needed.len(), 2, "{:?}", reach.needed);
        assert!(
            reach.needed[0].contains("upper bound of μ "),
            "{:?}",
            reach.needed
        );
        assert!(
            reach.needed[1].contains("upper bound of μr"),
            "{:?}",
            reach.needed
        );
    }
}
