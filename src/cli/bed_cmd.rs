//! `lugdem bed PRESET|SPEC --out FILE [--law L] [--settle-law L] [--seed N]`: prepare a settled bed
//! and save it.
//!
//! The bed is a preset's (by name) or a spec's (a JSON file, or inline JSON starting with `{`, read
//! as `lugdem run` reads it: a preset with overrides). `--law` sets the law the bed is handed over
//! with (the run's), `--settle-law` the law it settles under; by default it settles under its own
//! law, except that the literal `modified` law, which cannot bring a bed to rest, settles under
//! `conventional`.

use std::path::PathBuf;

use anyhow::{anyhow, bail, Result};

use crate::bedfile;
use crate::cli::progress;
use crate::dem::{presets, ContactLaw};

use super::run_cmd;

/// Arguments of `lugdem bed`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A preset name (see `lugdem presets`), or a spec: a JSON file, or the JSON itself, e.g.
    /// '{"preset": "quick-linear", "soil": {"disc_count": 2000}}'.
    spec: String,
    /// Where to write the bed.
    #[arg(long)]
    out: PathBuf,
    /// Override the bed's contact law (the one the run uses): conventional, modified or
    /// modified_continuous.
    #[arg(long)]
    law: Option<String>,
    /// The law to settle under: conventional, modified or modified_continuous. Default: the bed's
    /// own law, or conventional when that is the literal `modified` law (which cannot bring a bed
    /// to rest).
    #[arg(long)]
    settle_law: Option<String>,
    /// Seed of the random fill.
    #[arg(long)]
    seed: Option<u64>,
}

/// A law from its JSON name, or a refusal naming the option and the accepted names.
fn parse_law(option: &str, name: &str) -> Result<ContactLaw> {
    serde_json::from_value::<ContactLaw>(serde_json::Value::String(name.to_string())).map_err(
        |_| {
            anyhow!(
                "{option}: unknown law `{name}`; use conventional, modified or modified_continuous"
            )
        },
    )
}

pub fn run(args: Args) -> Result<()> {
    let mut spec = if let Some(bed) = presets::bed(&args.spec) {
        bed
    } else if args.spec.trim_start().starts_with('{') || std::path::Path::new(&args.spec).is_file()
    {
        run_cmd::read_spec(&args.spec)?.bed_spec()
    } else {
        bail!(
            "`{}` is neither a preset nor a spec file (nor inline JSON starting with `{{`); \
             presets are: {}",
            args.spec,
            presets::NAMES.join(", ")
        );
    };
    if let Some(law) = &args.law {
        spec.world.contact.law = parse_law("--law", law)?;
    }
    let settle_law = args
        .settle_law
        .as_deref()
        .map(|l| parse_law("--settle-law", l))
        .transpose()?;
    if let Some(seed) = args.seed {
        spec.seed = seed;
    }
    let (world, report) =
        progress::settling(|p| bedfile::prepare_under_with(&spec, settle_law, p))?;
    bedfile::save(&world, &args.out)?;
    outln!("{}", serde_json::to_string(&report)?)?;
    Ok(())
}
