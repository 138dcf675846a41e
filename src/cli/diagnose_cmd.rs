//! `lugdem diagnose MEASURED.json --out DIR`: the sim-to-real gap diagnosis of a measured data set.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

use crate::artefacts::diagnosis::write_diagnosis;
use crate::bedfile;
use crate::cli::progress;
use crate::diagnosis::report_schema::CandidateSpec;
use crate::diagnosis::{diagnose, DemSimulator, Effect, MeasuredData, Settings};
use crate::wheel::spec::Scenario;

/// Arguments of `lugdem diagnose`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The measured data set (schema lugdem.measured/1).
    measured: PathBuf,
    /// Output directory: report.json, report.html, points.csv, plots/.
    #[arg(long)]
    out: PathBuf,
    /// Candidate effects, comma-separated (default all: adhesion, depth_profile,
    /// rolling_resistance, size_spread, wheel_friction).
    #[arg(long, value_delimiter = ',')]
    candidates: Option<Vec<String>>,
    /// Parameter sets simulated per candidate.
    #[arg(long, default_value_t = 10)]
    evaluations: usize,
    /// Bed seeds averaged per operating point (≥ 2 to estimate the simulation's scatter).
    #[arg(long, default_value_t = 2)]
    seeds: usize,
    /// Most bed seeds at a point: points where the simulation's scatter dominates get seeds up
    /// to this.
    #[arg(long, default_value_t = 4)]
    max_seeds: usize,
    /// First bed seed (default the baseline's).
    #[arg(long)]
    first_seed: Option<u64>,
    /// Level of the likelihood-ratio gate, family-wise over the candidates (Holm).
    #[arg(long, default_value_t = 0.05)]
    alpha: f64,
    /// Next tests to report: where the top two candidates' predictions differ most relative to
    /// the noise (0: none, and none of their simulations).
    #[arg(long, default_value_t = 5)]
    next_tests: usize,
    /// Most operating points simulated for the next tests (each: 2 models × seeds simulations).
    #[arg(long, default_value_t = 12)]
    next_test_points: usize,
    /// Fresh bed seeds the baseline runs on at every calibration point to calibrate the gate on
    /// the simulation's own scatter (0: none).
    #[arg(long, default_value_t = 8)]
    null_seeds: usize,
    /// The factor within which two candidates' evidence does not tell them apart (the verdict
    /// then names them as a set).
    #[arg(long, default_value_t = 8.0)]
    evidence_ratio: f64,
    /// Directory caching settled beds.
    #[arg(long, env = "LUGDEM_CACHE_DIR", default_value = "target/lugdem-cache")]
    cache: PathBuf,
}

/// The candidate list of a comma-separated option.
pub fn parse_candidates(names: Option<Vec<String>>) -> Result<Vec<CandidateSpec>> {
    let Some(names) = names else {
        return Ok(Settings::default().candidates);
    };
    names
        .iter()
        .map(|n| match Effect::from_name(n.trim()) {
            Some(e) => Ok(CandidateSpec::Name(e)),
            None => bail!(
                "--candidates: unknown effect `{n}`; effects are adhesion, depth_profile, \
                 rolling_resistance, size_spread, wheel_friction"
            ),
        })
        .collect()
}

/// The DEM simulator on the settled-bed cache in `cache`.
pub(crate) fn dem_simulator(
    cache: &Path,
) -> DemSimulator<impl Fn(&Scenario) -> Result<crate::dem::World, String> + Sync + '_> {
    DemSimulator::new(move |sc: &Scenario| {
        settled_bed(&sc.bed_spec(), cache).map_err(|e| format!("{e:#}"))
    })
}

/// The settled bed of `spec` from the cache, settling it (without a progress bar of its own: the
/// diagnosis shows one for the whole) when absent.
fn settled_bed(spec: &crate::dem::BedSpec, dir: &Path) -> Result<crate::dem::World> {
    let path = bedfile::cache_path(dir, spec);
    if let Ok(world) = bedfile::load(&path) {
        return Ok(world);
    }
    let (world, _) = spec.prepare()?;
    bedfile::save(&world, &path)?;
    Ok(world)
}

pub fn run(args: Args) -> Result<()> {
    let path = &args.measured;
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let data = MeasuredData::parse(&text).with_context(|| format!("in {}", path.display()))?;
    let settings = Settings {
        candidates: parse_candidates(args.candidates)?,
        evaluations: args.evaluations,
        seeds: args.seeds,
        max_seeds: args.max_seeds,
        first_seed: args.first_seed,
        alpha: args.alpha,
        next_tests: args.next_tests,
        next_test_points: args.next_test_points,
        null_seeds: args.null_seeds,
        evidence_ratio: args.evidence_ratio,
        ..Settings::default()
    };
    let sim = dem_simulator(&args.cache);
    let pb = progress::bar(1000, "diagnosis");
    let report = diagnose(
        &data,
        &settings,
        &sim,
        &|f| pb.set_position((f * 1000.0) as u64),
        &|| false,
    );
    pb.finish_and_clear();
    let report = report?;
    write_diagnosis(&report, &args.out)?;
    let v = &report.verdict;
    outln!(
        "baseline gap {:.2} (calibration {:.2}, withheld {:.2}; noise level {:.2})",
        report.baseline_gap,
        report.baseline_gap_calibration,
        report.baseline_gap_withheld,
        report.noise_gap
    )?;
    for c in &report.candidates {
        outln!("{}", candidate_line(c))?;
    }
    outln!("verdict ({}): {}", v.kind, v.reason)?;
    for line in verdict_lines(v) {
        outln!("  {line}")?;
    }
    for line in &v.below_resolution {
        outln!("  {line}")?;
    }
    for line in crate::artefacts::diagnosis::next_test_lines(&report.next_tests) {
        outln!("{line}")?;
    }
    outln!("report: {}", args.out.join("report.html").display())?;
    Ok(())
}

/// The verdict's structure: the suspects with their weights, the pair, the remainder tests.
pub fn verdict_lines(v: &crate::diagnosis::report_schema::Verdict) -> Vec<String> {
    use crate::diagnosis::diagnose::verdict::sig;
    let mut out = Vec::new();
    if v.kind == "suspects" {
        for s in &v.suspects {
            let params: Vec<String> = s
                .params
                .iter()
                .map(|(k, x)| format!("{k} = {}", sig(*x)))
                .collect();
            out.push(format!(
                "suspect {} (weight {:.2}): {}",
                s.effect.name(),
                s.weight,
                params.join(", ")
            ));
        }
    }
    if let Some(p) = &v.pair {
        let params = crate::diagnosis::diagnose::verdict::params_text(
            &p.params,
            &p.intervals,
            [" [", ", ", "]"],
        );
        out.push(format!(
            "pair {}: {}; Δχ² over {} alone {:.1}, withheld {:.1} ({}; search {})",
            p.effects
                .iter()
                .map(|e| e.name())
                .collect::<Vec<_>>()
                .join(" + "),
            params.join(", "),
            p.effects[0].name(),
            p.delta_chi2,
            p.delta_chi2_withheld,
            p.status,
            if p.search.converged {
                "converged"
            } else {
                "not converged"
            }
        ));
    }
    if let Some(r) = &v.remainder {
        for t in &r.tests {
            out.push(format!(
                "remainder after {}: {} Δχ² {:.1} (V̂ {:.2}, share {:.2}) Holm p {:.3}",
                r.after.name(),
                t.effect.name(),
                t.delta_chi2,
                t.null_variance,
                t.orthogonal_share,
                t.p_holm
            ));
        }
    }
    out
}

/// One candidate's summary: its fit with the 95 % intervals, the gaps, the likelihood-ratio test,
/// its resolution and its status.
pub fn candidate_line(c: &crate::diagnosis::report_schema::CandidateResult) -> String {
    use crate::diagnosis::diagnose::verdict::sig;
    let params: Vec<String> = c
        .params
        .iter()
        .map(
            |(k, v)| match c.intervals.iter().find(|i| &i.parameter == k) {
                Some(i) => format!("{k}={v:.3} [{:.3}, {:.3}]", i.lower, i.upper),
                None => format!("{k}={v:.3}"),
            },
        )
        .collect();
    let form = c
        .form
        .map(|f| format!(" ({f:?})").to_lowercase())
        .unwrap_or_default();
    let test = c.lr.as_ref().map_or(String::new(), |t| {
        format!(
            "  Δχ² {:.1} (k {}) /V̂ {:.2} = {:.1} (ν {}) Holm p {:.3}{}",
            t.statistic,
            t.dof,
            t.null_variance,
            t.scaled,
            t.null_dof.map_or("∞".to_string(), |d| format!("{d:.0}")),
            t.p_holm,
            if t.significant { " *" } else { "" }
        )
    });
    let weight = c
        .weight
        .map_or(String::new(), |w| format!("  weight {}", sig(w)));
    let search = c.search.as_ref().map_or("", |s| {
        if s.converged {
            ""
        } else {
            "  (search not converged)"
        }
    });
    let res = c
        .resolution
        .as_ref()
        .map_or(String::new(), |r| match r.min_detectable {
            Some(d) => format!("  resolution ±{} in {}", sig(d), r.parameter),
            None => format!("  {} not resolvable", r.parameter),
        });
    format!(
        "  {:<19} {}{}  gap cal {:.2} withheld {:.2}{}{}{}  {}{}",
        c.effect.name(),
        params.join(" "),
        form,
        c.gap_calibration,
        c.gap_withheld,
        test,
        weight,
        res,
        c.status,
        search
    )
}
