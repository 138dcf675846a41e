//! `lugdem bench`: JSON lines of the kernel's speed on 1 and 2 threads.

use std::path::PathBuf;

use anyhow::Result;

use crate::bedfile;
use crate::bench;

/// Arguments of `lugdem bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Steps per measured run.
    #[arg(long, default_value_t = 2000)]
    steps: u64,
    /// Repeats per thread count (the median is reported).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Thread counts to measure.
    #[arg(long, value_delimiter = ',', default_values_t = vec![1, 2])]
    threads: Vec<usize>,
    /// Directory caching the settled bench bed.
    #[arg(long, default_value = "target/lugdem-cache")]
    cache: PathBuf,
}

pub fn run(args: Args) -> Result<()> {
    let settled = bedfile::cached(&bench::kernel_bed_spec(), &args.cache)?;
    for line in bench::kernel(&settled, args.steps, &args.threads, args.repeats)? {
        println!("{}", serde_json::to_string(&line)?);
    }
    Ok(())
}
