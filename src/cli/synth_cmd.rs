//! `lugdem synth SPEC.json --out MEASURED.json --truth TRUTH.json`: synthetic soil-bin data from a
//! reference model with an effect switched on, for blind tests of the diagnosis.

use std::path::PathBuf;

use anyhow::{Context, Result};

use crate::cli::progress;
use crate::diagnosis::synth::{synthesize, SynthSpec};

use super::diagnose_cmd::dem_simulator;

/// Arguments of `lugdem synth`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The synthesis spec (schema lugdem.synth/1).
    spec: PathBuf,
    /// Where to write the measured data set.
    #[arg(long)]
    out: PathBuf,
    /// Where to write the truth (which effect, its parameters), kept apart from the data.
    #[arg(long)]
    truth: PathBuf,
    /// Directory caching settled beds.
    #[arg(long, env = "LUGDEM_CACHE_DIR", default_value = "target/lugdem-cache")]
    cache: PathBuf,
}

pub fn run(args: Args) -> Result<()> {
    let path = &args.spec;
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let spec = SynthSpec::parse(&text).with_context(|| format!("in {}", path.display()))?;
    let sim = dem_simulator(&args.cache);
    let pb = progress::bar(1000, "synthesis");
    let out = synthesize(
        &spec,
        &sim,
        &|f| pb.set_position((f * 1000.0) as u64),
        &|| false,
    );
    pb.finish_and_clear();
    let (data, truth) = out?;
    for (p, v) in [
        (&args.out, serde_json::to_string_pretty(&data)?),
        (&args.truth, serde_json::to_string_pretty(&truth)?),
    ] {
        if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        std::fs::write(p, v).with_context(|| format!("writing {}", p.display()))?;
    }
    outln!(
        "{} operating points written to {} (truth in {})",
        data.points.len(),
        args.out.display(),
        args.truth.display()
    )?;
    Ok(())
}
