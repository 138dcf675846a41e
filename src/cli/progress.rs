//! Progress bars with time left, on standard error, hidden when it is not a terminal or in CI.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A bar over `len` units named `unit` (e.g. "steps", "ms simulated").
pub fn bar(len: u64, message: &str) -> ProgressBar {
    let pb = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    pb.set_style(
        ProgressStyle::with_template(
            "{msg:>12} [{bar:40}] {percent:>3}% {elapsed_precise} elapsed, {eta} left",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    pb.set_message(message.to_string());
    if std::env::var_os("CI").is_some() {
        pb.set_draw_target(ProgressDrawTarget::hidden());
    }
    pb
}

/// Runs `work` with a callback drawing a bar of a bed's settling (the fraction of its settling
/// time limit, as [`crate::bedfile::prepare_with`] reports it); the bar appears with the first
/// report (a bed from the cache shows none) and is cleared afterwards.
pub fn settling<T>(work: impl FnOnce(&mut dyn FnMut(f64)) -> T) -> T {
    let pb = std::cell::OnceCell::new();
    let out = work(&mut |f| {
        pb.get_or_init(|| bar(1000, "settling"))
            .set_position((f * 1000.0) as u64)
    });
    if let Some(pb) = pb.get() {
        pb.finish_and_clear();
    }
    out
}
