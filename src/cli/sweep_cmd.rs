//! `lugdem sweep`: every lug section at every pull, in parallel, with pull–slip and sinkage–pull
//! tables and plots. A point whose wheel could not hold its pull is a result (marked "not held",
//! and table.md ends with the largest pull each lug held); only a run that errs is a failure.

use std::path::PathBuf;
use std::sync::Mutex;

use anyhow::{anyhow, Context, Result};

use crate::artefacts;
use crate::bedfile;
use crate::cli::progress;
use crate::wheel::spec::LugSpec;
use crate::wheel::sweep::{self, Row};

/// The seed's pulls (N).
pub const SEED_PULLS: [f64; 6] = [1.69, 7.4, 11.1, 13.6, 19.8, 23.3];

/// Arguments of `lugdem sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The base spec (file or inline JSON), e.g. '{"preset": "seed-linear"}'.
    #[arg(long, default_value = r#"{"preset": "quick-standard"}"#)]
    spec: String,
    /// Built-in lug sections.
    #[arg(long, value_delimiter = ',', default_values_t = ["type-1".to_string(), "type-2".to_string(), "type-3".to_string(), "type-4".to_string()])]
    lugs: Vec<String>,
    /// Pulls (N); default the seed's six.
    #[arg(long, value_delimiter = ',')]
    pulls: Vec<f64>,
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

pub fn run(args: Args) -> Result<()> {
    let base = super::run_cmd::read_spec(&args.spec)?;
    let pulls = if args.pulls.is_empty() {
        SEED_PULLS.to_vec()
    } else {
        args.pulls.clone()
    };
    let lugs: Vec<LugSpec> = args
        .lugs
        .iter()
        .map(|l| LugSpec::Builtin(l.clone()))
        .collect();
    let points = sweep::points(&base, &lugs, &pulls, 1).context("the sweep's points")?;
    let settled = progress::settling(|p| bedfile::cached_with(&base.bed_spec(), &args.cache, p))?;
    let pb = Mutex::new(progress::bar(points.len() as u64, "runs"));
    let results = sweep::run_all(&points, &settled, &|| {
        if let Ok(pb) = pb.lock() {
            pb.inc(1);
        }
    });
    if let Ok(pb) = pb.lock() {
        pb.finish_and_clear();
    }
    let mut rows = Vec::new();
    for (p, r) in points.iter().zip(results) {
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
                    artefacts::write_run(&out, &args.out.join("runs").join(&p.label))?;
                }
                rows.push(Row::of(&out));
            }
            Err(e) => eprintln!("{}: failed: {e}", p.label),
        }
    }
    if rows.is_empty() {
        return Err(anyhow!("every run of the sweep failed"));
    }
    artefacts::sweep::write(&rows, &args.out)?;
    out!("{}", artefacts::sweep::rows_table(&rows))?;
    Ok(())
}
