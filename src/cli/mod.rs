//! The command line: `lugdem serve`, `worker`, `run`, `sweep`, `synth`, `diagnose`, `optimise`,
//! `presets`, `bed`, `soiltest`, `calibrate`, `rig`, `predict`, `bench`.
//!
//! Errors are printed as one message with its causes ("error: loading bed x.bed: cannot read saved
//! bed: …") and exit code 1; the process never panics on bad input.
//!
//! Standard output is written through [`outln!`] and [`out!`], which return the write's error
//! instead of panicking as `println!` does: a reader that closes the pipe early
//! (`lugdem presets | head -1`) ends the command quietly with exit code 0, the output it wanted
//! having been written.

/// `println!` that returns the `std::io::Result` of writing the line to the locked standard
/// output (flushed), for `?`.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` that returns the `std::io::Result` of the write, for `?`.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!($($arg)*))
    };
}

mod bed_cmd;
pub mod bench;
mod calibrate_cmd;
pub(crate) mod diagnose_cmd;
pub mod optimise_cmd;
pub mod pass_cache;
mod presets_cmd;
pub mod progress;
mod queue_process;
pub mod rig_cmd;
mod run_cmd;
mod serve_cmd;
mod soil_file;
mod soiltest_cmd;
pub mod sweep_cmd;
pub mod sweep_sequential;
mod synth_cmd;
mod worker_cmd;

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// lugdem: lug cross-section design exploration with a 2D DEM soil model.
#[derive(Debug, Parser)]
#[command(name = "lugdem", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// List the soil presets with their values (and, with --measure, their settled beds).
    Presets(presets_cmd::Args),
    /// Fill and settle a bed, and save it for later runs.
    Bed(bed_cmd::Args),
    /// Measure the DEM kernel's speed (JSON lines on standard output).
    Bench(bench::Args),
    /// Run one lugged wheel over a settled bed and write its results.
    Run(run_cmd::Args),
    /// Run lug sections × pulls in parallel; pull–slip and sinkage–pull tables and plots.
    Sweep(sweep_cmd::Args),
    /// Synthetic soil-bin data from a reference model with an effect switched on (blind tests).
    Synth(synth_cmd::Args),
    /// Sim-to-real gap diagnosis of a measured data set: where, why, and how far it shrinks.
    Diagnose(diagnose_cmd::Args),
    /// The lug section of a family that maximises an objective, with its intervals.
    Optimise(optimise_cmd::Args),
    /// Virtual lab tests of the disc bed: shear (φ, c), bevameter (k, n), repose, density.
    Soiltest(soiltest_cmd::Args),
    /// Calibrate the disc bed to a soil's lab figures (φ, c, bulk density, k, n, repose).
    Calibrate(calibrate_cmd::Args),
    /// A testbed as 2D slice scenarios: the slice's scaling and sizes, one spec per point.
    Rig(rig_cmd::RigArgs),
    /// A testbed's drawbar pull, torque and sinkage against slip with 95 % prediction intervals,
    /// against measured points, and the two-step protocol (calibrate on the smooth wheel).
    Predict(rig_cmd::PredictArgs),
    /// Serve the HTTP API with its job workers (127.0.0.1:8080, ./lugdem.db).
    Serve(serve_cmd::Args),
    /// Run queued jobs from a shared database, with no HTTP (one of a cluster's workers).
    Worker(worker_cmd::Args),
}

/// Writes to the locked standard output and flushes it, so that a closed pipe is reported here,
/// as an error of kind `BrokenPipe`, and not at exit.
pub(crate) fn write_stdout(args: std::fmt::Arguments) -> std::io::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_fmt(args)?;
    out.flush()
}

/// Whether `e` is, or was caused by, a write to a pipe whose reader has gone.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// The error and its causes, outermost first, joined by ": ", leaving out a cause whose text the
/// message already holds: several of the library's errors name their source in their own text
/// (so that they read whole on their own, e.g. in the API's answers), and the chain would
/// otherwise say the innermost failure once per layer.
fn error_message(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}

/// Runs the command line and maps errors to an exit code.
pub fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Presets(a) => presets_cmd::run(a),
        Command::Bed(a) => bed_cmd::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Run(a) => run_cmd::run(a),
        Command::Sweep(a) => sweep_cmd::run(a),
        Command::Synth(a) => synth_cmd::run(a),
        Command::Diagnose(a) => diagnose_cmd::run(a),
        Command::Optimise(a) => optimise_cmd::run(a),
        Command::Soiltest(a) => soiltest_cmd::run(a),
        Command::Calibrate(a) => calibrate_cmd::run(a),
        Command::Rig(a) => rig_cmd::run_rig(a),
        Command::Predict(a) => rig_cmd::run_predict(a),
        Command::Serve(a) => serve_cmd::run(a),
        Command::Worker(a) => worker_cmd::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // the reader took what it wanted and closed the pipe: not a failure of the command
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", error_message(&e));
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::error_message;

    #[derive(Debug, thiserror::Error)]
    #[error("the density series failed: {0}")]
    struct Wrapping(#[source] std::io::Error);

    /// User story: a calibration whose density series fails says the innermost failure once, not
    /// once per layer that names its source in its own text.
    #[test]
    fn an_error_chain_says_each_cause_once() {
        let inner = std::io::Error::other("bed 3 did not settle");
        let e = anyhow::Error::new(Wrapping(inner)).context("calibrating tests/c.json");
        assert_eq!(
            error_message(&e),
            "calibrating tests/c.json: the density series failed: bed 3 did not settle"
        );
    }

    /// User story: causes that do not repeat each other are all given, outermost first.
    #[test]
    fn an_error_chain_of_distinct_causes_gives_them_all() {
        let e = anyhow::anyhow!("no such file").context("reading rig.json");
        assert_eq!(error_message(&e), "reading rig.json: no such file");
    }
}
