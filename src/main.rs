//! The `lugdem` binary: parses the command line and turns errors into messages.

use std::process::ExitCode;

fn main() -> ExitCode {
    lugdem::cli::main()
}
