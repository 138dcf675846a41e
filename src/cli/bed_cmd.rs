//! `lugdem bed PRESET --out FILE`: prepare a settled bed and save it.

use std::path::PathBuf;

use anyhow::{anyhow, Result};

use crate::bedfile;
use crate::dem::{presets, ContactLaw};
use crate::progress;

/// Arguments of `lugdem bed`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Preset name (see `lugdem presets`).
    preset: String,
    /// Where to write the bed.
    #[arg(long)]
    out: PathBuf,
    /// Override the contact law: conventional, modified or modified_continuous.
    #[arg(long)]
    law: Option<String>,
    /// Seed of the random fill.
    #[arg(long)]
    seed: Option<u64>,
}

pub fn run(args: Args) -> Result<()> {
    let mut spec = presets::bed(&args.preset).ok_or_else(|| {
        anyhow!(
            "unknown preset `{}`; presets are: {}",
            args.preset,
            presets::NAMES.join(", ")
        )
    })?;
    if let Some(law) = &args.law {
        spec.world.contact.law = serde_json::from_value::<ContactLaw>(serde_json::Value::String(
            law.clone(),
        ))
        .map_err(|_| {
            anyhow!("unknown law `{law}`: use conventional, modified or modified_continuous")
        })?;
    }
    if let Some(seed) = args.seed {
        spec.seed = seed;
    }
    let (world, report) = progress::settling(|p| bedfile::prepare_with(&spec, p))?;
    bedfile::save(&world, &args.out)?;
    println!("{}", serde_json::to_string(&report)?);
    Ok(())
}
