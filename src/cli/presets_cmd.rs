//! `lugdem presets`: the soil presets and their values; `--measure` settles each and reports the
//! largest overlap under the bed's own weight.

use anyhow::Result;
use serde_json::json;

use crate::bedfile;
use crate::dem::presets;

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
        let spec = presets::bed(name).expect("listed preset exists");
        let mut line = json!({ "preset": name, "bed": spec });
        if args.measure {
            let (_, report) = bedfile::prepare(&spec)?;
            line["settled"] = serde_json::to_value(report)?;
        }
        println!("{line}");
    }
    Ok(())
}
