//! `lugdem bench`: JSON lines of the kernel's speed on 1 and 2 threads, and of the other
//! scenarios (a seed-scale pass, the API under load, a cluster of workers).

pub mod api;
pub mod calibration;
pub mod comparison;
pub mod cores;
pub mod design_range;
pub mod diagnosis;
pub mod kernel;
pub mod real_data;
pub mod sleep_proof;
pub mod soiltest;
pub mod study_workers;
pub mod workers;

use std::path::PathBuf;

use anyhow::Result;

use crate::bedfile;
use crate::cli::progress;

/// What to measure.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Scenario {
    /// The DEM kernel on the seed-size settled bed (conventional law), 1 and 2 threads.
    Kernel,
    /// The seed-scale wheel pass (seed-preliminary, 4 s) from a saved settled bed.
    Seed,
    /// Latency of GET /api/comparison (8 clients, 1,000 stored results) and of GET /healthz on
    /// loopback while two jobs run.
    Api,
    /// The diagnosis's blind tests: weak effects, pairs, the twelve cases and 30 controls (hit
    /// rate, false-positive rate with its interval, coverage, wall times).
    Diagnosis,
    /// A 4-lug × 1-pull × `--replicates`-bed comparison (the built-in lugs, paired beds) on
    /// quick-linear and on seed-linear (`--presets`): wall time, groups, pairing gain.
    Comparison,
    /// Throughput of 1 and 2 `lugdem worker` processes on PostgreSQL (`--database`; `--threads`
    /// gives the worker counts).
    Workers,
    /// One diagnosis on 1 and 2 `lugdem worker` processes on PostgreSQL (`--database`;
    /// `--threads` gives the worker counts): its simulations shared through the queue.
    DiagnosisWorkers,
    /// One optimisation study on 1 and 2 `lugdem worker` processes on PostgreSQL (`--database`;
    /// `--threads` gives the worker counts): each candidate simulation a work item.
    OptimisationWorkers,
    /// A design study over the seed's six pulls on seed-linear (the first of `--presets`): mean
    /// power efficiency, the lug count a variable, confirmed on `--confirm-beds` fresh beds; the
    /// recommendation against the best built-in with intervals, and the wall time.
    DesignRange,
    /// The virtual soil tests at full size against theory and the literature, with wall times
    /// (`--cases` picks some: shear-frictionless, shear-friction-0.5, shear-adhesive, and
    /// shear-, bevameter-, repose-, density-quick-standard).
    Soiltest,
    /// The disc bed calibrated to a published sand's lab sheet (φ ≈ 30°, 1.3–1.6 t/m³): the
    /// targets reached with intervals, the virtual tests and the wall time (`--cases` picks
    /// sand-30 or sand-30-no-rolling; files under `--out`/calibration/).
    Calibration,
    /// The rigs' data sets under tests/fixtures/real/ (`--cases` picks some) predicted with
    /// intervals, the two-step protocol where a set names a fit: errors, coverage, the
    /// grouser-to-smooth ratio and the wall time, against Bekker–Wong's yardstick.
    RealData,
}

/// Whether the soil may sleep ([`crate::dem::sleep`]) in `--scenario seed` and `comparison`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SleepMode {
    /// Every disc integrated at every step (what `lugdem run` does).
    Off,
    /// The default sleep rule.
    On,
    /// Off, then on, on the same beds, and the sleeping answer checked against the awake one.
    Both,
}

impl SleepMode {
    /// The runs it asks for: asleep or not, in order.
    pub fn asleep(self) -> &'static [bool] {
        match self {
            SleepMode::Off => &[false],
            SleepMode::On => &[true],
            SleepMode::Both => &[false, true],
        }
    }
}

impl Args {
    /// The sleep rule `--sleep on` runs: the default, with `--sleep-far-m`'s far field.
    fn sleep_rule(&self) -> crate::dem::SleepRule {
        crate::dem::SleepRule {
            far_m: self.sleep_far_m,
            near_sleeps: !self.sleep_far_only,
            ..crate::dem::SleepRule::default()
        }
    }
}

/// Arguments of `lugdem bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to measure.
    #[arg(long, value_enum, default_value = "kernel")]
    scenario: Scenario,
    /// Steps per measured run.
    #[arg(long, default_value_t = 2000)]
    steps: u64,
    /// Repeats per thread count (the median is reported).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Thread counts to measure (worker process counts for `--scenario workers`).
    #[arg(long, value_delimiter = ',', default_values_t = vec![1, 2])]
    threads: Vec<usize>,
    /// Directory caching the settled bench bed.
    #[arg(long, default_value = "target/lugdem-cache")]
    cache: PathBuf,
    /// Diagnosis: parameter sets per candidate.
    #[arg(long, default_value_t = 10)]
    evaluations: usize,
    /// Diagnosis: rows of the next tests in each case's report (0: none, and none of their
    /// simulations; a suspect set's hit needs its separating test, so the default plans them,
    /// on six points).
    #[arg(long, default_value_t = 5)]
    next_tests: usize,
    /// Diagnosis: tests (beds) averaged per measured point.
    #[arg(long, default_value_t = 3)]
    tests_per_point: u32,
    /// Diagnosis: where the blind cases' reports go.
    #[arg(long, default_value = "out/blind")]
    out: PathBuf,
    /// Diagnosis: run only these blind cases or groups (comma-separated names, e.g.
    /// `control,slip-adhesion-tension_ratio-0.35`, or `weak,pairs,twelve,controls`); all by
    /// default.
    #[arg(long, value_delimiter = ',')]
    cases: Vec<String>,
    /// For `--scenario comparison`: beds per lug.
    #[arg(long, default_value_t = 5)]
    replicates: usize,
    /// For `--scenario comparison`: also the sequential comparison of the same lugs, from 3 beds
    /// up to this many, beside the fixed one.
    #[arg(long, value_name = "MAX_BEDS")]
    sequential: Option<usize>,
    /// For `--scenario comparison`: the presets; for `optimisation-workers`: the first is the
    /// study's preset.
    #[arg(long, value_delimiter = ',', default_values_t = ["quick-linear".to_string(), "seed-linear".to_string()])]
    presets: Vec<String>,
    /// For `--scenario seed`: the driven duration (s) instead of the preset's 4 s (e.g. 0.1 for a
    /// 1,000-step run under a profiler; at least 0.085 s, a quarter of a lug passage after the
    /// transient).
    #[arg(long)]
    duration_s: Option<f64>,
    /// For `--scenario seed` and `comparison`: whether discs at rest far from the wheel sleep.
    #[arg(long, value_enum, default_value = "off")]
    sleep: SleepMode,
    /// With `--sleep`: the far field's distance W from the wheel's reach (m); discs beyond it
    /// sleep once slower than 5e-3 m/s (the moving window of [`crate::dem::sleep`]). Unset: no
    /// far field.
    #[arg(long)]
    sleep_far_m: Option<f64>,
    /// With `--sleep-far-m`: only the far field sleeps (the soil within W of the wheel stays
    /// awake).
    #[arg(long)]
    sleep_far_only: bool,
    /// For `--scenario design-range`: the search's budget in simulations (default 96).
    #[arg(long)]
    budget: Option<usize>,
    /// For `--scenario design-range`: fresh beds of the confirmation.
    #[arg(long, default_value_t = 3)]
    confirm_beds: usize,
    /// For `--scenario workers` and `diagnosis-workers`: a PostgreSQL server URL whose user may
    /// create databases.
    #[arg(long, env = "LUGDEM_BENCH_DATABASE")]
    database: Option<String>,
}

pub fn run(args: Args) -> Result<()> {
    if let Scenario::Api = args.scenario {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .enable_all()
            .build()?;
        let line = rt.block_on(api::api_load(2000, args.cache.clone()))?;
        outln!("{}", serde_json::to_string(&line)?)?;
        return Ok(());
    }
    if let Scenario::Diagnosis = args.scenario {
        let sim = super::diagnose_cmd::dem_simulator(&args.cache);
        // the next tests on six points: a suspect set's separating test is part of the hit rule
        let settings = crate::diagnosis::Settings {
            evaluations: args.evaluations,
            next_tests: args.next_tests,
            next_test_points: 6,
            ..Default::default()
        };
        let lines = diagnosis::run_blind(
            &sim,
            &settings,
            args.tests_per_point,
            &args.cases,
            &args.out,
        )?;
        outln!("{}", diagnosis::summary(&lines, settings.alpha))?;
        return Ok(());
    }
    if let Scenario::Workers = args.scenario {
        let Some(url) = args.database.as_deref() else {
            anyhow::bail!("--scenario workers needs --database postgres://…");
        };
        let rt = tokio::runtime::Builder::new_multi_thread()
            .enable_all()
            .build()?;
        let lines = rt.block_on(workers::workers(url, &args.threads, args.cache.clone()))?;
        for line in &lines {
            outln!("{}", serde_json::to_string(line)?)?;
        }
        if let (Some(a), Some(b)) = (lines.first(), lines.last()) {
            outln!(
                "{}",
                serde_json::json!({"scenario": "workers", "ratio": b.jobs_per_s / a.jobs_per_s,
                    "of_workers": [a.workers, b.workers]})
            )?;
        }
        return Ok(());
    }
    if let Scenario::DiagnosisWorkers | Scenario::OptimisationWorkers = args.scenario {
        let kind = match args.scenario {
            Scenario::DiagnosisWorkers => study_workers::Kind::Diagnosis,
            _ => study_workers::Kind::Optimisation(
                args.presets
                    .first()
                    .cloned()
                    .unwrap_or_else(|| "quick-linear".into()),
            ),
        };
        let Some(url) = args.database.as_deref() else {
            anyhow::bail!(
                "--scenario {} needs --database postgres://…",
                kind.scenario()
            );
        };
        let rt = tokio::runtime::Builder::new_multi_thread()
            .enable_all()
            .build()?;
        let lines = rt.block_on(study_workers::study_workers(
            &kind,
            url,
            &args.threads,
            args.cache.clone(),
        ))?;
        for line in &lines {
            outln!("{}", serde_json::to_string(line)?)?;
        }
        if let (Some(a), Some(b)) = (lines.first(), lines.last()) {
            outln!(
                "{}",
                serde_json::json!({"scenario": kind.scenario(), "ratio": a.wall_s / b.wall_s,
                    "of_workers": [a.workers, b.workers]})
            )?;
        }
        return Ok(());
    }
    if let Scenario::DesignRange = args.scenario {
        let preset = match args.presets.as_slice() {
            // the default list's first is the quick bed: the benchmark is on the seed's
            [a, b] if a == "quick-linear" && b == "seed-linear" => "seed-linear",
            [first, ..] => first.as_str(),
            [] => "seed-linear",
        };
        let line = design_range::design_range(
            preset,
            args.budget,
            args.confirm_beds,
            &args.cache,
            &args.out,
        )?;
        outln!("{}", serde_json::to_string(&line)?)?;
        return Ok(());
    }
    if let Scenario::Soiltest = args.scenario {
        for line in soiltest::soiltest(&args.cases, &args.cache)? {
            outln!("{}", serde_json::to_string(&line)?)?;
        }
        return Ok(());
    }
    if let Scenario::Calibration = args.scenario {
        for line in calibration::calibration(&args.cases, &args.cache, &args.out)? {
            outln!("{}", serde_json::to_string(&line)?)?;
        }
        return Ok(());
    }
    if let Scenario::RealData = args.scenario {
        for line in real_data::real_data(&args.cases, &args.cache)? {
            outln!("{}", serde_json::to_string(&line)?)?;
        }
        return Ok(());
    }
    if let Scenario::Comparison = args.scenario {
        let presets: Vec<&str> = args.presets.iter().map(String::as_str).collect();
        for line in comparison::comparison(
            &presets,
            args.replicates,
            args.sequential,
            args.sleep,
            args.sleep_rule(),
            &args.cache,
        )? {
            outln!("{}", serde_json::to_string(&line)?)?;
        }
        return Ok(());
    }
    if let Scenario::Seed = args.scenario {
        let scenario = kernel::seed_scenario(args.duration_s)?;
        let settled =
            progress::settling(|p| bedfile::cached_with(&scenario.bed_spec(), &args.cache, p))?;
        let modes = args.sleep.asleep();
        for &asleep in modes {
            let mut bed = settled.clone();
            bed.set_sleep(asleep.then_some(args.sleep_rule()))?;
            let line = kernel::scenario("seed-preliminary", &scenario, &bed)?;
            outln!("{}", serde_json::to_string(&line)?)?;
        }
        return Ok(());
    }
    let settled =
        progress::settling(|p| bedfile::cached_with(&kernel::kernel_bed_spec(), &args.cache, p))?;
    for line in kernel::kernel(&settled, args.steps, &args.threads, args.repeats)? {
        outln!("{}", serde_json::to_string(&line)?)?;
    }
    Ok(())
}
