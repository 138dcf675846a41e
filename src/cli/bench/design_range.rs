//! `lugdem bench --scenario design-range`: the design study a tractor engineer would run (issue
//! 27) — a section and lug count for the seed's whole working range, judged by drawbar power
//! efficiency P·v/(T·ω) (which counts slip) and confirmed on fresh beds — and what it costs.
//!
//! The study ([`request`]): the first of `--presets` (default seed-linear, its 40 N wheel, set
//! down [`START_X_M`] from the left wall) over
//! the seed's six pulls, 1.69, 7.4, 11.1, 13.6, 19.8 and 23.3 N, equally weighted; the objective
//! the mean power efficiency over them; the lug count a design variable, 14–26 lugs (the seed
//! wheel has 20), with at least 15 mm clear between lugs at the rim; the family's default bounds
//! and rubber constraint otherwise; `--budget` simulations for the search (default 96), its
//! candidates as many as the budget runs on 2 beds in the 6 pulls (96: 8 candidates; the race's
//! one rung is its end), confirmed on `--confirm-beds` fresh beds (default 3). Every built-in
//! runs on the search's 2 beds in every pull: at most budget + 6·(4·2 + 2·confirm) simulations.
//! A pull a wheel does not hold counts as the stall it is (power efficiency 0 there,
//! [`crate::figures`], "A pull not held"), so a section that stalls at 23.3 N stays in the study
//! with that loss in its mean instead of leaving it.
//!
//! One JSON line: the recommendation (adopt or keep, against which built-in), its advantage over
//! the best built-in averaged over the range and at its worst pull, on the fresh beds, with their
//! 95 % intervals and p; what it costs in slip, sinkage and power; the operating points; the
//! simulations and the wall time. The study's files (report.html, candidates.csv, study.json,
//! plots) go to `--out`/design-range.

use std::path::Path;

use anyhow::{anyhow, Result};
use serde_json::{json, Value};

use crate::cli::optimise_cmd::execute;
use crate::optimise::spec;

/// The seed's six calibration pulls (N).
pub const PULLS_N: [f64; 6] = [1.69, 7.4, 11.1, 13.6, 19.8, 23.3];

/// Where the wheel is set down (m from the left wall): 0.16 m, not the seed's 0.12 m. At 0.12 m
/// the rim's rear reaches the left wall 34 mm above the lugs' lowest point, and at the heaviest
/// pulls the wheel sinks deeper (43–47 mm at 23.3 N on seed-linear): its rear lugs press discs
/// into the wall, the pass counts wall stops and is no measurement
/// ([`crate::wheel::soundness`]; type-3, 23.3 N, bed 1: 38 stops at 0.12 m, none at 0.16 m).
/// At 0.16 m the rear clears the wall down to 65 mm of sinkage; the lightest pull's window
/// loses a little of its travel to the end of the bin (type-1, 1.69 N: 5.6 lug passages
/// against 6.2).
pub const START_X_M: f64 = 0.16;

/// Beds of the benchmark's search.
pub const BEDS: usize = 2;

/// The study spec of the benchmark on `preset` (module docs).
pub fn request(preset: &str, budget: usize, confirm_beds: usize) -> Value {
    let initial = (budget / (BEDS * PULLS_N.len())).max(2);
    json!({
        "scenario": {"preset": preset, "wheel": {"start_x_m": START_X_M}},
        "objective": "power_efficiency",
        "range": {"pulls_n": PULLS_N},
        "family": {
            "bounds": {"lug_count": [14, 26]},
            "constraints": {"min_spacing_m": 0.015}
        },
        "search": {"initial": initial, "beds_first": BEDS, "beds_max": BEDS, "budget": budget},
        "confirm_beds": confirm_beds
    })
}

/// Runs the benchmark and returns its line.
pub fn design_range(
    preset: &str,
    budget: Option<usize>,
    confirm_beds: usize,
    cache: &Path,
    out: &Path,
) -> Result<Value> {
    let body = request(preset, budget.unwrap_or(96), confirm_beds);
    let s = spec::parse(body.clone()).map_err(|e| anyhow!("{e}"))?;
    let setup = spec::setup(&s).map_err(|e| anyhow!("{e}"))?;
    let dir = out.join("design-range");
    let done = execute(&s, &setup, cache, &dir)?;
    let r = &done.result;
    let rec = r.recommendation.as_ref();
    Ok(json!({
        "scenario": "design-range",
        "preset": preset,
        "pulls_n": PULLS_N,
        "objective": r.config.objective.key(),
        "spec": body,
        "lead": rec.map(|x| x.lead.clone()),
        "adopt": rec.map(|x| x.adopt),
        "recommended": rec.map(|x| x.recommended.clone()),
        "best": r.best,
        "best_section": r.best_section,
        "best_lug_count": r.best_lug_count,
        "against": rec.and_then(|x| x.against.clone()),
        "advantage_over_range": rec.and_then(|x| x.advantage),
        "worst_pull": rec.and_then(|x| x.worst.clone()),
        "costs": rec.map(|x| x.costs.clone()),
        "confirmation": r.confirmation.as_ref().map(|c| json!({
            "seeds": c.seeds,
            "best": c.best,
            "builtin": c.builtin,
            "builtin_objective": c.builtin_objective,
            "difference": c.difference,
            "by_condition": c.by_condition,
            "left_out": c.left_out,
        })),
        "operating_points": r.operating_points,
        "next": rec.map(|x| x.next.clone()),
        "simulations": r.simulations,
        "settle_wall_s": done.settle_wall_s,
        "run_wall_s": done.run_wall_s,
        "files": dir,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The benchmark's study is one the service and the CLI accept: its checks pass, six
    /// conditions, the lug count a variable, at most 96 + 6·(4·2 + 2·3) = 180 simulations.
    #[test]
    fn the_benchmark_study_is_valid_and_costs_at_most_180_simulations() {
        let s = spec::parse(request("seed-linear", 96, 3)).unwrap();
        let setup = spec::setup(&s).unwrap();
        assert_eq!(setup.conditions.len(), 6);
        assert!(setup.space.count_varies());
        assert_eq!(setup.config.max_simulations(), 180);
    }
}
