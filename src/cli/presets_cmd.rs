//! `lugdem presets`: every preset as the full scenario it expands to (soil, wheel, run, lug), one JSON
//! line each; `--measure` settles each bed and reports it, with the largest overlap under the bed's
//! own weight.

use crate::bedfile;
use crate::cli::progress;
use crate::dem::presets;
use crate::wheel::spec;
use anyhow::Result;

/// Arguments of `lugdem presets`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Settle every preset's bed and report its surface, packing and overlaps (slow at full scale).
    #[arg(long)]
    measure: bool,
    /// Only these presets (default: all).
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
}

pub fn run(args: Args) -> Result<()> {
    for name in presets::NAMES {
        if !args.only.is_empty() && !args.only.iter().any(|o| o == name) {
            continue;
        }
        let scenario = spec::preset(name)?;
        let mut line = serde_json::to_value(&scenario)?;
        if args.measure {
            let (_, report) =
                progress::settling(|p| bedfile::prepare_with(&scenario.bed_spec(), p))?;
            line["settled"] = serde_json::to_value(report)?;
        }
        outln!("{line}")?;
    }
    Ok(())
}
