//! `lugdem sweep`: every lug section at every vertical load and pull, on `--replicates` soil beds,
//! in parallel; the pull–slip and sinkage–pull tables and plots, and the lug comparison with its
//! intervals and groups.
//!
//! Replicate k of every lug and condition runs on the bed of fill seed `run.seed + k` (common
//! random numbers), so that lug-to-lug differences are paired over the same beds and their
//! scatter shrinks ([`crate::compare`]). A point whose wheel could not hold its pull is a result
//! (marked "not held", left out of the comparison's means and counted); only a run that errs is a
//! failure.
//!
//! Files in `--out`: `sweep.csv` and `table.md` (one row per run, with its bed seed),
//! `comparison.csv` (the exact columns of [`crate::compare::comparison_csv`]),
//! `comparison.json`, `comparison.md`, `plots/` (pull–slip and sinkage–pull curves of the lugs'
//! means, the lugs' bars per condition with their 95 % intervals), and with `--runs` every run's
//! own files under `runs/`. With more than one pull, the lugs compared over them too, by
//! `--objective` weighted by `--weights` ([`crate::compare::over_range`]):
//! `comparison_range.{json,md}` and `plots/comparison_range.svg` ([`crate::artefacts::over_range`]).
//! With `--until-decided MAX_BEDS` the comparison runs one look at a time
//! ([`super::sweep_sequential`]) and writes `sequential.{json,csv,md}` in place of `comparison.*`
//! and `comparison_range.*`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{anyhow, bail, Context, Result};

use crate::artefacts;
use crate::artefacts::sweep::Row;
use crate::bedfile;
use crate::cli::progress;
use crate::compare::{self, Comparison};
use crate::dem::World;
use crate::figures::Figure;
use crate::optimise::objective::Objective;
use crate::optimise::range::{Conditions, Range};
use crate::wheel::run::RunOutput;
use crate::wheel::spec::{LugSpec, Scenario};
use crate::wheel::sweep::{self, Point};

/// The seed's pulls (N).
pub const SEED_PULLS: [f64; 6] = [1.69, 7.4, 11.1, 13.6, 19.8, 23.3];

/// Most replicate beds per condition of one sweep.
pub const MAX_REPLICATES: usize = 100;

/// Arguments of `lugdem sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The base spec (file or inline JSON), e.g. '{"preset": "seed-linear"}'.
    #[arg(long, default_value = r#"{"preset": "quick-standard"}"#)]
    spec: String,
    /// Built-in lug sections.
    #[arg(long, value_delimiter = ',', default_values_t = ["type-1".to_string(), "type-2".to_string(), "type-3".to_string(), "type-4".to_string()])]
    lugs: Vec<String>,
    /// A lug polygon of yours, `{"name": …, "vertices_m": [[x, y], …]}` (inline JSON or a file;
    /// repeatable), compared beside `--lugs`.
    #[arg(long = "lug")]
    polygons: Vec<String>,
    /// Pulls (N); default the seed's six.
    #[arg(long, value_delimiter = ',')]
    pulls: Vec<f64>,
    /// Vertical loads (N); default the spec's.
    #[arg(long, value_delimiter = ',')]
    loads: Vec<f64>,
    /// Soil beds per lug and condition: fill seeds run.seed, run.seed + 1, … (the same beds for
    /// every lug).
    #[arg(long, default_value_t = 1)]
    replicates: usize,
    /// The figure that ranks the lugs and sets their groups: tractive_efficiency (the seed's
    /// measure), or another figure's key (`GET /api/figures` lists them: thrust_n, slip, …).
    #[arg(long, default_value = "tractive_efficiency", value_parser = parse_figure)]
    rank_by: Figure,
    /// With more than one pull, the objective over them that ranks the lugs, as a study's
    /// `objective` is written: a figure's key (its weighted mean over the pulls), or JSON such as
    /// '{"figure": "power_efficiency", "statistic": "worst"}', '{"net_traction_at_slip": 0.2}';
    /// default the mean of `--rank-by`. Written to comparison_range.*.
    #[arg(long)]
    objective: Option<String>,
    /// Weights of the pulls in the objective (a duty cycle), one per pull; default equal.
    #[arg(long, value_delimiter = ',')]
    weights: Vec<f64>,
    /// Run the comparison sequentially: `--replicates` beds (at least 3) for every lug first,
    /// then one more bed at a time, up to this many, only for the lugs of a condition that still
    /// have a pair neither told apart nor too alike to resolve, at the same family-wise α
    /// (spent over the looks, [`crate::compare::sequential`]). Writes sequential.{json,csv,md}
    /// in place of comparison.*.
    #[arg(long, value_name = "MAX_BEDS")]
    until_decided: Option<usize>,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Also write every run's own files under OUT/runs/.
    #[arg(long)]
    runs: bool,
    /// Directory caching settled beds.
    #[arg(long, env = "LUGDEM_CACHE_DIR", default_value = "target/lugdem-cache")]
    cache: PathBuf,
}

/// A figure's name as `--rank-by` takes it.
pub fn parse_figure(s: &str) -> Result<Figure, String> {
    Figure::parse(s).ok_or_else(|| format!("`{s}` is not a figure; one of {}", Figure::keys()))
}

/// What a study asks for: lugs × loads × pulls × replicate beds on one base spec.
pub struct Study<'a> {
    /// The base scenario (its lug, load and pull are replaced).
    pub base: &'a Scenario,
    /// Lug sections.
    pub lugs: &'a [LugSpec],
    /// Vertical loads (N); empty: the base's.
    pub loads_n: &'a [f64],
    /// Pulls (N).
    pub pulls_n: &'a [f64],
    /// Beds per lug and condition.
    pub replicates: usize,
}

/// A study's runs: every point with its outcome (an error as text), in the points' order.
pub struct StudyRuns {
    /// The points run.
    pub points: Vec<Point>,
    /// Per point its output or why it failed.
    pub outcomes: Vec<Result<RunOutput, String>>,
    /// Wall time of the settling (s), beds from the cache included.
    pub settle_wall_s: f64,
    /// Wall time of the runs (s).
    pub run_wall_s: f64,
}

/// The points of a study, every one checked: replicate-major within each load, so that beds are
/// shared as the runs proceed.
pub fn study_points(study: &Study) -> Result<Vec<Point>> {
    if study.replicates == 0 || study.replicates > MAX_REPLICATES {
        bail!(
            "--replicates {} is outside 1…{MAX_REPLICATES}",
            study.replicates
        );
    }
    let loads: Vec<f64> = if study.loads_n.is_empty() {
        vec![study.base.wheel.vertical_load_n]
    } else {
        study.loads_n.to_vec()
    };
    let several_loads = loads.len() > 1;
    let mut out = Vec::new();
    for load in loads {
        let base = study
            .base
            .modified(|s| s.wheel.vertical_load_n = load)
            .with_context(|| format!("the vertical load {load} N"))?;
        let mut points = sweep::points(&base, study.lugs, study.pulls_n, study.replicates)
            .context("the sweep's points")?;
        if several_loads {
            for p in &mut points {
                p.label = format!("load{load}N_{}", p.label);
            }
        }
        out.extend(points);
    }
    Ok(out)
}

/// The settled bed of every seed the points use, from `cache` or settled now (with a progress
/// bar).
pub fn beds_of(points: &[Point], cache: &Path) -> Result<BTreeMap<u64, World>> {
    let mut beds: BTreeMap<u64, World> = BTreeMap::new();
    for p in points {
        let seed = p.scenario.run.seed;
        if let std::collections::btree_map::Entry::Vacant(e) = beds.entry(seed) {
            let bed =
                progress::settling(|pr| bedfile::cached_with(&p.scenario.bed_spec(), cache, pr))
                    .with_context(|| format!("settling the bed of seed {seed}"))?;
            e.insert(bed);
        }
    }
    Ok(beds)
}

/// Settles (or loads from `cache`) the bed of every seed the points use, then runs every point on
/// its bed in parallel, with progress bars.
pub fn run_study(points: Vec<Point>, cache: &Path) -> Result<StudyRuns> {
    let started = std::time::Instant::now();
    let beds = beds_of(&points, cache)?;
    let settle_wall_s = started.elapsed().as_secs_f64();
    let started = std::time::Instant::now();
    let pb = Mutex::new(progress::bar(points.len() as u64, "runs"));
    let outcomes = sweep::run_on_beds(&points, &|p: &Point| &beds[&p.scenario.run.seed], &|| {
        if let Ok(pb) = pb.lock() {
            pb.inc(1);
        }
    });
    if let Ok(pb) = pb.lock() {
        pb.finish_and_clear();
    }
    Ok(StudyRuns {
        points,
        outcomes: outcomes
            .into_iter()
            .map(|r| r.map_err(|e| e.to_string()))
            .collect(),
        settle_wall_s,
        run_wall_s: started.elapsed().as_secs_f64(),
    })
}

/// A `--lug` polygon: inline JSON, or the path of a file holding it.
fn read_polygon(text: &str) -> Result<LugSpec> {
    let json = if text.trim_start().starts_with('{') {
        text.to_string()
    } else {
        std::fs::read_to_string(text).with_context(|| format!("reading the lug file {text}"))?
    };
    let value: serde_json::Value =
        serde_json::from_str(&json).with_context(|| format!("--lug {text}: not JSON"))?;
    match crate::strict_json::from_value::<PolygonArg>(value) {
        Ok(p) => Ok(LugSpec::Polygon {
            name: p.name,
            vertices_m: p.vertices_m,
        }),
        Err(e) => bail!("--lug {text}: {e}"),
    }
}

/// What `--lug` takes.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct PolygonArg {
    name: String,
    vertices_m: Vec<[f64; 2]>,
}

/// The comparison of a study's rows.
pub fn comparison_of(rows: &[Row], rank_by: Figure) -> Comparison {
    let replicates: Vec<compare::Replicate> = rows.iter().map(Row::replicate).collect();
    compare::compare(&replicates, rank_by)
}

pub fn run(args: Args) -> Result<()> {
    let base = super::run_cmd::read_spec(&args.spec)?;
    let pulls = if args.pulls.is_empty() {
        SEED_PULLS.to_vec()
    } else {
        args.pulls.clone()
    };
    let mut lugs: Vec<LugSpec> = args
        .lugs
        .iter()
        .filter(|l| !l.is_empty())
        .map(|l| LugSpec::Builtin(l.clone()))
        .collect();
    for text in &args.polygons {
        lugs.push(read_polygon(text)?);
    }
    let range = range_of(&args, &base, &pulls)?;
    let study = Study {
        base: &base,
        lugs: &lugs,
        loads_n: &args.loads,
        pulls_n: &pulls,
        replicates: args.replicates,
    };
    let (runs, sequential) = match args.until_decided {
        Some(max_beds) => {
            let plan = compare::sequential::Plan::new(
                args.replicates,
                max_beds,
                compare::ALPHA,
                compare::power::POWER,
                args.rank_by,
            )
            .map_err(|e| {
                anyhow!(
                    "--replicates {} --until-decided {max_beds}: {e}",
                    args.replicates
                )
            })?;
            let s = super::sweep_sequential::run_sequential(&study, plan, &args.cache)?;
            (s.runs, Some((s.conditions, s.plan, s.planned)))
        }
        None => (run_study(study_points(&study)?, &args.cache)?, None),
    };
    let mut rows = Vec::new();
    for (p, r) in runs.points.iter().zip(&runs.outcomes) {
        match r {
            Ok(out) => {
                if !out.result.pull_held {
                    eprintln!(
                        "{}: not held: {}",
                        p.label,
                        out.result
                            .stopped_reason
                            .as_deref()
                            .unwrap_or("dragged back")
                    );
                }
                if args.runs {
                    artefacts::write_run(out, &args.out.join("runs").join(&p.label))?;
                }
                rows.push(Row::of(out));
            }
            Err(e) => eprintln!("{}: failed: {e}", p.label),
        }
    }
    if rows.is_empty() {
        return Err(anyhow!("every run of the sweep failed"));
    }
    artefacts::sweep::write(&rows, &args.out)?;
    if let Some((conditions, plan, planned)) = sequential {
        artefacts::write_files(&args.out, artefacts::sequential::files(&conditions, plan)?)?;
        for c in &conditions {
            out!("{}", compare::sequential::verdict(c, plan))?;
        }
        eprintln!(
            "{} of {planned} planned runs in {:.1} s (settling {:.1} s); files in {}",
            runs.points.len(),
            runs.run_wall_s,
            runs.settle_wall_s,
            args.out.display()
        );
        return Ok(());
    }
    let comparison = comparison_of(&rows, args.rank_by);
    artefacts::write_files(
        &args.out,
        artefacts::comparison::comparison_files(&comparison)?,
    )?;
    out!("{}", artefacts::comparison::comparison_table(&comparison))?;
    if let Some((conditions, objective)) = &range {
        let replicates: Vec<compare::Replicate> = rows.iter().map(Row::replicate).collect();
        let over = compare::over_range::over_range(&replicates, conditions, *objective);
        artefacts::write_files(&args.out, artefacts::over_range::files(&over)?)?;
        for v in &over.verdicts {
            out!("{v}")?;
        }
    }
    eprintln!(
        "{} runs in {:.1} s (settling {:.1} s); files in {}",
        runs.points.len(),
        runs.run_wall_s,
        runs.settle_wall_s,
        args.out.display()
    );
    Ok(())
}

/// The range of the comparison over the pulls and its objective, checked before anything runs:
/// None for one pull without `--objective`.
fn range_of(
    args: &Args,
    base: &Scenario,
    pulls: &[f64],
) -> Result<Option<(Conditions, Objective)>> {
    // a sweep in slip mode sets no pull: its pulls are not a range
    let slip_mode = base.wheel.mode == crate::wheel::spec::Mode::Slip;
    if (pulls.len() < 2 || slip_mode) && args.objective.is_none() {
        return Ok(None);
    }
    let objective = match &args.objective {
        None => Objective::of(args.rank_by),
        Some(text) => parse_objective(text).map_err(|e| anyhow!("--objective: {e}"))?,
    };
    let range = Range {
        pulls_n: pulls.to_vec(),
        weights: args.weights.clone(),
        ..Range::default()
    };
    let conditions = Conditions::of(&range, base).map_err(|e| {
        anyhow!(
            "{}",
            e.to_string()
                .replace("range.pulls_n", "--pulls")
                .replace("range.weights", "--weights")
        )
    })?;
    objective
        .check(&conditions)
        .map_err(|e| anyhow!("--objective: {e}"))?;
    Ok(Some((conditions, objective)))
}

/// An objective as `--objective` takes it: a figure's key, or the JSON of a study's objective.
pub fn parse_objective(text: &str) -> Result<Objective, String> {
    let v = if text.trim_start().starts_with('{') {
        serde_json::from_str(text).map_err(|e| e.to_string())?
    } else {
        serde_json::Value::String(text.trim().to_string())
    };
    Objective::try_from(v)
}
