//! `lugdem optimise SPEC --out DIR`: the lug section of the family that maximises the objective
//! for a wheel, a soil and a condition, with how sure that is ([`crate::optimise`]).
//!
//! SPEC (a file, or inline JSON starting with `{`) is a study: every key optional,
//!
//! ```json
//! {"scenario": {"preset": "quick-linear"},           // the run spec of `lugdem run`
//!  "objective": "tractive_efficiency",                // or any figure's key: power_efficiency, …,
//!                                                     // {"figure": K, "statistic": "worst"},
//!                                                     // {"net_traction_at_slip": 0.2},
//!                                                     // {"slip_at_pull_n": 10}
//!  "range": {"pulls_n": [1.69, 7.4, 13.6], "weights": [1, 2, 1]},  // or slips; angular velocities
//!  "limits": {"slip": {"at_most": "best_builtin"}},
//!  "pareto": "force_efficiency",                      // traction_resistance, efficiency_slip, power_slip
//!  "family": {"bounds": {"height_m": [0.008, 0.03], "lug_count": [12, 28]},
//!             "constraints": {"area_m2": [1.5e-4, 3e-4], "min_spacing_m": 0.02}},
//!  "search": {"budget": 200, "initial": 16, "beds_first": 3, "beds_max": 8, "seed": 1},
//!  "confirm_beds": 8}
//! ```
//!
//! `search.first_bed_seed` defaults to the scenario's `run.seed`. The options `--budget`,
//! `--objective`, `--seed`, `--initial`, `--replicates-max` (beds_max) and `--confirm-beds`
//! override the spec. A bad key or value is refused by its path (`search.beds_max`,
//! `scenario.wheel.pul_n`, `family.bounds.height_m`) before anything runs.
//!
//! The beds (`beds_max` for the search, `confirm_beds` fresh ones) are settled first, or read
//! from the cache; then a progress bar with the time left counts the simulations up to the most
//! the study can run. Files: see [`crate::artefacts::optimise`].

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{anyhow, Context, Result};
use serde_json::Value;

use crate::artefacts;
use crate::bedfile;
use crate::cli::progress;
use crate::dem::World;
use crate::optimise::dem::DemEvaluator;
use crate::optimise::evaluate::Objective;
use crate::optimise::spec;
use crate::optimise::study;

/// Arguments of `lugdem optimise`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The study (file or inline JSON), e.g. '{"scenario": {"preset": "quick-linear"}}'.
    spec: String,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Most simulations of the search (design, race, refinement).
    #[arg(long)]
    budget: Option<usize>,
    /// A figure's key (tractive_efficiency, the default; tractive_force_n, sinkage_m, …; net_traction_n
    /// in slip mode), minimised when lower is better; `efficiency`, `tractive_force` and
    /// `net_traction` are read as before.
    #[arg(long, value_parser = parse_objective)]
    objective: Option<Objective>,
    /// Seed of the space-filling design.
    #[arg(long)]
    seed: Option<u64>,
    /// Candidates of the space-filling design.
    #[arg(long)]
    initial: Option<usize>,
    /// Most beds a candidate runs on (the last rung, the refinement's decisions).
    #[arg(long)]
    replicates_max: Option<usize>,
    /// Fresh beds of the confirmation (0: none).
    #[arg(long)]
    confirm_beds: Option<usize>,
    /// Directory caching settled beds.
    #[arg(long, env = "LUGDEM_CACHE_DIR", default_value = "target/lugdem-cache")]
    cache: PathBuf,
}

fn parse_objective(s: &str) -> Result<Objective, String> {
    Objective::parse(s)
        .ok_or_else(|| format!("`{s}` is not an objective; one of {}", Objective::names()))
}

pub fn run(args: Args) -> Result<()> {
    let text = if args.spec.trim_start().starts_with('{') {
        args.spec.clone()
    } else {
        std::fs::read_to_string(&args.spec).with_context(|| format!("reading {}", args.spec))?
    };
    let value: Value = serde_json::from_str(&text).context("the study spec is not JSON")?;
    let mut s = spec::parse(value).map_err(|e| anyhow!("{e}"))?;
    let c = &mut s.config;
    if let Some(b) = args.budget {
        c.search.budget = b;
    }
    if let Some(o) = args.objective {
        c.objective = o;
    }
    if let Some(v) = args.seed {
        c.search.seed = v;
    }
    if let Some(v) = args.initial {
        c.search.initial = v;
    }
    if let Some(v) = args.replicates_max {
        c.search.beds_max = v;
    }
    if let Some(v) = args.confirm_beds {
        c.confirm_beds = Some(v);
    }
    let setup = spec::setup(&s).map_err(|e| anyhow!("{e}"))?;
    let done = execute(&s, &setup, &args.cache, &args.out)?;
    out!("{}", summary(&done.result))?;
    eprintln!(
        "{} simulations in {:.1} s (settling {:.1} s); files in {}",
        done.result.simulations.total,
        done.run_wall_s,
        done.settle_wall_s,
        args.out.display()
    );
    Ok(())
}

/// A study run by [`execute`].
pub struct Executed {
    /// Its result.
    pub result: study::StudyResult,
    /// Wall time of settling (or reading) its beds (s).
    pub settle_wall_s: f64,
    /// Wall time of its simulations (s).
    pub run_wall_s: f64,
}

/// Runs the checked study `s` (`setup`) on the DEM: settles its beds (`beds_max` for the search,
/// `confirm_beds` fresh ones) or reads them from `cache`, runs the study with a progress bar, and
/// writes its files into `out`.
pub fn execute(
    s: &spec::StudySpec,
    setup: &study::Setup,
    cache: &std::path::Path,
    out: &std::path::Path,
) -> Result<Executed> {
    let cfg = &setup.config;
    let started = std::time::Instant::now();
    let mut beds: BTreeMap<u64, World> = BTreeMap::new();
    for k in 0..cfg.search.beds_max + cfg.confirm_beds() {
        let seed = cfg.search.bed_seed(k);
        let spec = s.scenario.with_seed(seed).bed_spec();
        let bed = progress::settling(|p| bedfile::cached_with(&spec, cache, p))
            .with_context(|| format!("settling the bed of seed {seed}"))?;
        beds.insert(seed, bed);
    }
    let settle_wall_s = started.elapsed().as_secs_f64();
    let started = std::time::Instant::now();
    let pb = progress::bar(cfg.max_simulations() as u64, "simulations");
    let tick = || pb.inc(1);
    let evaluator = DemEvaluator {
        base: &s.scenario,
        beds: &beds,
        tick: &tick,
    };
    let result = study::run(&evaluator, setup);
    pb.finish_and_clear();
    let run_wall_s = started.elapsed().as_secs_f64();
    let json =
        artefacts::optimise::study_json(&s.scenario, &result, Some(settle_wall_s), run_wall_s);
    let title =
        artefacts::optimise::title_over(&s.scenario, cfg.objective, result.conditions.as_ref());
    let files =
        artefacts::optimise::study_files(&result, &json, s.scenario.wheel.rim_radius_m, &title)?;
    artefacts::write_files(out, files)?;
    Ok(Executed {
        result,
        settle_wall_s,
        run_wall_s,
    })
}

/// The summary printed on standard output: the verdict in words, then the confirmation.
pub fn summary(r: &study::StudyResult) -> String {
    let o = r.config.objective.key();
    let e = |x: &study::Estimate| match x.ci95 {
        Some(h) => format!("{:.4} ± {h:.4} (n = {})", x.mean, x.n),
        None => format!("{:.4} (n = {})", x.mean, x.n),
    };
    let d = |x: &study::Difference| {
        format!(
            "{:+.4} ± {} (n = {}, Holm p = {})",
            x.mean,
            x.ci95.map_or("–".into(), |h| format!("{h:.4}")),
            x.n,
            x.p_holm.map_or("–".into(), |p| format!("{p:.3}"))
        )
    };
    let mut s = format!(
        "verdict: {}\n",
        crate::optimise::verdict::verdict(r).sentence
    );
    let Some(best) = &r.best else {
        // the verdict is then the recommendation's: the built-in to keep and why
        return s;
    };
    if let Some(rec) = &r.recommendation {
        // the sentence is the verdict's, said above; here what to use
        let act = if rec.adopt { "adopt" } else { "keep" };
        s += &format!("recommended: {} ({act})\n", rec.recommended);
    }
    if let Some(c) = &r.confirmation {
        s += &format!(
            "confirmation on {} fresh beds: {best} {o} = {}, {} = {}, difference {}\n",
            c.seeds.len(),
            e(&c.best),
            c.builtin,
            e(&c.builtin_objective),
            d(&c.difference)
        );
    }
    if let (Some(sec), Some(obj)) = (&r.best_section, &r.best_objective) {
        s += &format!(
            "best {best}: height {:.1} mm, base {:.1} mm, top {:.1} mm, lead lean {:.1}°, tip \
             round {:.1} mm; {o} in the search {}\n",
            sec.height_m * 1e3,
            sec.base_width_m * 1e3,
            sec.top_width_m * 1e3,
            sec.lead_lean_deg,
            sec.tip_round_m * 1e3,
            e(obj)
        );
    }
    if let Some(n) = r.best_lug_count {
        s += &format!("  on {n} lugs\n");
    }
    for p in &r.operating_points {
        let at =
            p.at.as_deref()
                .map_or(String::new(), |a| format!(" at {a}"));
        match &p.peak_at {
            Some(x) => {
                s += &format!(
                    "  {} {} peaks at {} = {}{at} (beyond the range on {} of {} beds)\n",
                    p.design,
                    p.figure.key(),
                    p.variable,
                    e(x),
                    p.below + p.above,
                    p.beds
                )
            }
            None => {
                s += &format!(
                    "  {} {} has no peak inside {} {}–{}{at}\n",
                    p.design,
                    p.figure.key(),
                    p.variable,
                    p.range[0],
                    p.range[1]
                )
            }
        }
    }
    for b in &r.builtins {
        s += &format!("  best − {}: {}\n", b.name, d(&b.difference));
    }
    s += &format!(
        "{} runners-up not significantly different; {} simulations ({} search of budget {}, every \
         candidate on {} beds: {})\n",
        r.runners_up.len(),
        r.simulations.total,
        r.simulations.search,
        r.simulations.budget,
        r.config.search.beds_max,
        r.simulations.exhaustive
    );
    s
}
