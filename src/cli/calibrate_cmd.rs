//! `lugdem calibrate SPEC --out DIR`: the disc parameters that reproduce a soil's lab figures
//! ([`crate::calibrate`]), with intervals. The verdict is printed first ("calibrated: every
//! target within its interval", or which target is out of reach and what would be needed), then
//! each target against what is reached and each parameter with its interval; the files
//! ([`crate::calibrate::report`]) go to DIR, `soil.json` the calibrated soil. A calibration that
//! misses a target is a result (exit code 0); a refused spec writes nothing and exits 1, naming
//! the field.

use std::path::PathBuf;

use anyhow::{Context, Result};

use crate::bedfile;
use crate::calibrate::{self, report, CalibrationSpec};
use crate::cli::progress;
use crate::soiltest;

/// Arguments of `lugdem calibrate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The spec: a JSON file, or the JSON itself, e.g. '{"soil": "quick-standard",
    /// "targets": {"critical_phi_deg": {"value": 20, "pm": 2}}}'.
    spec: String,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Directory caching settled beds (the density and bevameter tests' beds).
    #[arg(long, env = "LUGDEM_CACHE_DIR", default_value = "target/lugdem-cache")]
    cache: PathBuf,
}

/// A spec from a file, or inline JSON (an argument starting with `{`).
fn read_spec(arg: &str) -> Result<CalibrationSpec> {
    if arg.trim_start().starts_with('{') {
        return CalibrationSpec::parse(arg).context("in the spec given on the command line");
    }
    let text = std::fs::read_to_string(arg).with_context(|| format!("reading {arg}"))?;
    CalibrationSpec::parse(&text).with_context(|| format!("in {arg}"))
}

pub fn run(args: Args) -> Result<()> {
    let spec = read_spec(&args.spec)?;
    let pb = progress::bar(1000, "calibrating");
    let cache = args.cache.clone();
    let beds = move |bed: &crate::dem::BedSpec| -> Result<crate::dem::World, soiltest::BedError> {
        Ok(bedfile::cached(bed, &cache)?)
    };
    let result = calibrate::calibrate(&spec, &beds, &|f| {
        pb.set_position((f * 1000.0) as u64);
        true
    });
    pb.finish_and_clear();
    let c = result?;
    for (name, text) in report::files(&c)? {
        let p = args.out.join(&name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("creating {}", parent.display()))?;
        }
        std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?;
    }
    outln!("{}", c.verdict)?;
    for caution in &c.cautions {
        outln!("  note: {caution}")?;
    }
    for r in &c.targets {
        let f = r.target.figure;
        let reached = match r.ci95 {
            Some(h) => format!("{} ± {}", f.show(r.value), f.show(h)),
            None => f.show(r.value),
        };
        outln!(
            "  {}: target {}, reached {reached} ({}){}",
            f.label(),
            r.target.describe().trim_start_matches(f.label()).trim(),
            r.source,
            if r.within { "" } else { "  OUTSIDE" }
        )?;
    }
    for p in &c.parameters {
        outln!(
            "  {} {} (95 % interval {} – {}{})",
            p.parameter.key(),
            p.parameter.show(p.value),
            p.parameter.show(p.interval[0]),
            p.parameter.show(p.interval[1]),
            if p.interval_at_bound {
                ", reaching a bound: not pinned down within it"
            } else {
                ""
            }
        )?;
    }
    let flagged = c.tests.iter().filter(|t| !t.problems.is_empty()).count();
    let aside = c
        .tests
        .iter()
        .filter(|t| t.problems.is_empty() && !t.untargeted.is_empty())
        .count();
    let set_aside = match aside {
        0 => String::new(),
        n => format!(
            "; {n} more failed only checks of figures no target uses, such as the critical state"
        ),
    };
    outln!(
        "  {} virtual tests ({flagged} failed a check that bears on a target{set_aside}; all \
         listed in calibration.json), {:.1} s; the calibrated soil: {}",
        c.virtual_tests,
        c.wall_s,
        args.out.join("soil.json").display()
    )?;
    Ok(())
}
