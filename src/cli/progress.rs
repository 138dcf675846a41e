//! Progress bars with time left, on standard error; hidden in CI. When standard error is not a
//! terminal (a log file, a pipe), a bar is written as a line of its own once a minute from its
//! first minute on ([`LogLines`]): a run of an hour logged to a file says how far it is and how
//! long it has left, and a command of seconds says nothing.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle, TermLike};

/// How often a bar is logged when standard error is not a terminal.
const LOG_EVERY: Duration = Duration::from_secs(60);

/// A bar over `len` units named `unit` (e.g. "steps", "ms simulated").
pub fn bar(len: u64, message: &str) -> ProgressBar {
    let target = if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::term_like_with_hz(Box::new(LogLines::new(LOG_EVERY)), 1)
    };
    let pb = ProgressBar::with_draw_target(Some(len), target);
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

/// A draw target that turns a bar's frames into lines on standard error, one every `every` at
/// most and none before the first `every` has passed. indicatif draws a frame as a carriage
/// return or line clears, the bar's text padded to the width, then a flush: the text is gathered
/// until the flush and written then if it is time.
#[derive(Debug)]
struct LogLines {
    every: Duration,
    started: Instant,
    state: Mutex<LogState>,
}

#[derive(Debug, Default)]
struct LogState {
    frame: String,
    last: Option<Instant>,
}

impl LogLines {
    fn new(every: Duration) -> LogLines {
        LogLines {
            every,
            started: Instant::now(),
            state: Mutex::new(LogState::default()),
        }
    }

    /// The frame's line if it is due at `now` (and marks it written), else None.
    fn due(&self, now: Instant) -> Option<String> {
        let mut st = self.state.lock().ok()?;
        let line = std::mem::take(&mut st.frame).trim().to_string();
        let since = now.duration_since(st.last.unwrap_or(self.started));
        if line.is_empty() || since < self.every {
            return None;
        }
        st.last = Some(now);
        Some(line)
    }

    fn gather(&self, s: &str) {
        if let Ok(mut st) = self.state.lock() {
            match s {
                "\r" => st.frame.clear(),
                _ => st.frame.push_str(s),
            }
        }
    }
}

impl TermLike for LogLines {
    fn width(&self) -> u16 {
        100
    }
    fn move_cursor_up(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_down(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_right(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_left(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn write_line(&self, s: &str) -> std::io::Result<()> {
        self.gather(s);
        Ok(())
    }
    fn write_str(&self, s: &str) -> std::io::Result<()> {
        self.gather(s);
        Ok(())
    }
    fn clear_line(&self) -> std::io::Result<()> {
        if let Ok(mut st) = self.state.lock() {
            st.frame.clear();
        }
        Ok(())
    }
    fn flush(&self) -> std::io::Result<()> {
        if let Some(line) = self.due(Instant::now()) {
            eprintln!("{line}");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(log: &LogLines, text: &str) {
        log.write_str("\r").unwrap();
        log.write_str(text).unwrap();
        log.write_str("   ").unwrap();
    }

    /// User story: a long run logged to a file shows its bar once a minute, not at every frame,
    /// and nothing in its first minute.
    #[test]
    fn a_bar_not_on_a_terminal_is_logged_once_a_minute_after_its_first_minute() {
        let log = LogLines::new(Duration::from_secs(60));
        let t0 = log.started;
        frame(&log, "passes [=>  ] 10%");
        assert_eq!(log.due(t0 + Duration::from_secs(59)), None);
        frame(&log, "passes [==> ] 20%");
        assert_eq!(
            log.due(t0 + Duration::from_secs(61)).as_deref(),
            Some("passes [==> ] 20%")
        );
        frame(&log, "passes [===>] 30%");
        assert_eq!(log.due(t0 + Duration::from_secs(100)), None);
        frame(&log, "passes [====] 40%");
        assert_eq!(
            log.due(t0 + Duration::from_secs(122)).as_deref(),
            Some("passes [====] 40%")
        );
        // a cleared bar draws an empty frame: nothing is written
        log.clear_line().unwrap();
        assert_eq!(log.due(t0 + Duration::from_secs(300)), None);
    }
}
