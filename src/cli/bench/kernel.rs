//! `lugdem bench`: particle-steps per second of the DEM kernel, on 1 and 2 threads side by side.
//!
//! The workload is the one of the LIGGGHTS anchor input: the seed-size settled bed of the
//! seed-standard soil under the conventional law, stepped `steps` times. Each repeat runs every
//! thread count on a clone of the same settled world, interleaved, and the report gives the median
//! of the repeats, so that a noisy neighbour on a shared machine shifts both alike.

use std::time::Instant;

use anyhow::Result;
use serde::Serialize;

use crate::dem::{presets, BedSpec, ContactLaw, World};

/// One line of the report.
#[derive(Debug, Clone, Serialize)]
pub struct KernelLine {
    /// Discs stepped.
    pub particles: usize,
    /// Steps per repeat.
    pub steps: u64,
    /// Rayon threads.
    pub threads: usize,
    /// Median over repeats of particles·steps / wall time.
    pub particle_steps_per_s: f64,
    /// Best repeat's particle-steps per second (the machine is shared: the spread is information).
    pub best_particle_steps_per_s: f64,
    /// Median wall time of one repeat (s).
    pub wall_s: f64,
    /// Repeats behind the median.
    pub repeats: usize,
    /// Neighbour-list rebuilds during one repeat.
    pub rebuilds: u64,
}

/// The bench bed: seed-standard, conventional law.
pub fn kernel_bed_spec() -> BedSpec {
    let mut spec = presets::bed("seed-standard").expect("preset exists");
    spec.world.contact.law = ContactLaw::Conventional;
    spec
}

/// Steps clones of `settled` on each thread count, `repeats` times interleaved.
pub fn kernel(
    settled: &World,
    steps: u64,
    threads: &[usize],
    repeats: usize,
) -> Result<Vec<KernelLine>> {
    let pools: Vec<rayon::ThreadPool> = threads
        .iter()
        .map(|&n| rayon::ThreadPoolBuilder::new().num_threads(n).build())
        .collect::<Result<_, _>>()?;
    let mut walls: Vec<Vec<f64>> = vec![Vec::new(); threads.len()];
    let mut rebuilds = vec![0u64; threads.len()];
    for _ in 0..repeats.max(1) {
        for (k, pool) in pools.iter().enumerate() {
            let mut w = settled.clone();
            // one untimed step: the loaded bed's first neighbour build and first touch of memory
            pool.install(|| w.run(1))?;
            // let the other pool's idle workers stop spinning before the clock starts
            std::thread::sleep(std::time::Duration::from_millis(200));
            let before = w.rebuilds();
            let t0 = Instant::now();
            pool.install(|| w.run(steps))?;
            walls[k].push(t0.elapsed().as_secs_f64());
            rebuilds[k] = w.rebuilds() - before;
        }
    }
    let n = settled.discs().len();
    Ok(threads
        .iter()
        .enumerate()
        .map(|(k, &t)| {
            let wall = median(&mut walls[k]);
            let best = walls[k].iter().cloned().fold(f64::INFINITY, f64::min);
            KernelLine {
                particles: n,
                steps,
                threads: t,
                particle_steps_per_s: n as f64 * steps as f64 / wall,
                best_particle_steps_per_s: n as f64 * steps as f64 / best,
                wall_s: wall,
                repeats: walls[k].len(),
                rebuilds: rebuilds[k],
            }
        })
        .collect())
}

/// One line of the seed-scenario report.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioLine {
    /// Scenario measured.
    pub scenario: String,
    /// Discs.
    pub particles: usize,
    /// Steps run.
    pub steps: u64,
    /// Wall time of the pass, from the saved settled bed (s).
    pub wall_s: f64,
    /// Neighbour-list rebuilds during the pass.
    pub rebuilds: u64,
    /// particles·steps / wall_s.
    pub particle_steps_per_s: f64,
    /// Whether the bed's discs could sleep ([`crate::dem::sleep`]).
    pub sleep: bool,
    /// The share of the pass's disc-steps that were integrated (1 awake).
    pub integrated_share: f64,
}

/// The seed-scale run: the seed's preliminary simulation (8,379 discs, 4 s at 1e-4 s, lug type-1,
/// 8 N load, 6 N pull), timed from a settled bed; `duration_s` shortens it (a profile of a few
/// hundred steps needs no 40,000), checked as `run.duration_s` of a spec would be.
pub fn seed_scenario(duration_s: Option<f64>) -> Result<crate::wheel::spec::Scenario> {
    let spec = match duration_s {
        Some(d) => serde_json::json!({"preset": "seed-preliminary", "run": {"duration_s": d}}),
        None => serde_json::json!({"preset": "seed-preliminary"}),
    };
    Ok(crate::wheel::spec::from_value(spec)?)
}

/// Times `scenario` on `settled`.
pub fn scenario(
    name: &str,
    scenario: &crate::wheel::spec::Scenario,
    settled: &World,
) -> Result<ScenarioLine> {
    // on a rayon thread: each step's two parallel loops then start on the pool they run on
    // instead of waking a pool thread from outside (as `lugdem run` and the workers do)
    let (out, steps) = crate::dem::on_pool(|| crate::wheel::pass::run_counted(scenario, settled))?;
    let p = out.result.performance;
    Ok(ScenarioLine {
        scenario: name.into(),
        particles: p.particles,
        steps: p.steps,
        wall_s: p.wall_s,
        rebuilds: p.rebuilds,
        particle_steps_per_s: p.particles as f64 * p.steps as f64 / p.wall_s,
        sleep: settled.sleep_rule().is_some(),
        integrated_share: steps.share(),
    })
}

/// Median of `xs` (sorted in place).
pub fn median(xs: &mut [f64]) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(&mut []).is_nan());
    }

    #[test]
    fn a_shortened_seed_scenario_keeps_the_preset_and_refuses_a_negative_duration_by_its_path() {
        let full = seed_scenario(None).unwrap();
        assert_eq!(full.run.duration_s, 4.0);
        let short = seed_scenario(Some(0.1)).unwrap();
        assert_eq!(short.run.duration_s, 0.1);
        assert_eq!(short.soil.disc_count, full.soil.disc_count);
        let e = seed_scenario(Some(-1.0)).unwrap_err();
        assert!(e.to_string().contains("run.duration_s"), "{e}");
    }
}
