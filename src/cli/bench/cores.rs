//! The cores' use during a benchmark: the process's CPU time (`/proc/self/stat`, all threads)
//! over wall time × the pool's threads, and the whole machine's busy share (`/proc/stat`, every
//! core, other processes included: on a shared host it says how loaded the host was).
//!
//! process share = (utime + stime) / (wall · threads),   machine share = 1 − (idle + iowait) / total,
//!
//! in clock ticks (USER_HZ, 100 a second on Linux). Off Linux both are `None`.

use std::time::Instant;

use serde::Serialize;

/// USER_HZ: the unit of /proc's tick counts on every Linux platform.
const TICKS_PER_S: f64 = 100.0;

/// Counters at the start of a measurement.
pub struct CoreUse {
    started: Instant,
    process_ticks: Option<u64>,
    machine: Option<(u64, u64)>,
}

/// The cores' use over a measurement.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Used {
    /// Threads of the pool the work ran on.
    pub threads: usize,
    /// The process's CPU time over wall time × threads (1 = every thread busy throughout).
    pub process_busy_share: Option<f64>,
    /// The machine's busy share over all its cores (other processes included).
    pub machine_busy_share: Option<f64>,
}

impl CoreUse {
    /// Reads the counters now.
    pub fn start() -> CoreUse {
        CoreUse {
            started: Instant::now(),
            process_ticks: process_ticks(),
            machine: machine_ticks(),
        }
    }

    /// The use since [`CoreUse::start`].
    pub fn stop(self) -> Used {
        let wall_s = self.started.elapsed().as_secs_f64();
        let threads = rayon::current_num_threads();
        let process_busy_share = match (self.process_ticks, process_ticks()) {
            (Some(a), Some(b)) if wall_s > 0.0 => {
                Some((b - a) as f64 / TICKS_PER_S / (wall_s * threads as f64))
            }
            _ => None,
        };
        let machine_busy_share = match (self.machine, machine_ticks()) {
            (Some((busy0, all0)), Some((busy1, all1))) if all1 > all0 => {
                Some((busy1 - busy0) as f64 / (all1 - all0) as f64)
            }
            _ => None,
        };
        Used {
            threads,
            process_busy_share,
            machine_busy_share,
        }
    }
}

/// utime + stime of this process (ticks).
fn process_ticks() -> Option<u64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // the fields after the command name, which is in parentheses and may hold spaces
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the line, 12 and 13 after the name and state
    Some(fields.get(11)?.parse::<u64>().ok()? + fields.get(12)?.parse::<u64>().ok()?)
}

/// (busy, total) ticks of all cores from the first line of /proc/stat.
fn machine_ticks() -> Option<(u64, u64)> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let line = stat.lines().next()?;
    let v: Vec<u64> = line
        .split_whitespace()
        .skip(1)
        .filter_map(|x| x.parse().ok())
        .collect();
    let total: u64 = v.iter().take(8).sum();
    let idle = v.get(3)? + v.get(4).copied().unwrap_or(0);
    Some((total - idle, total))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_busy_thread_uses_its_core_and_the_shares_are_fractions() {
        let u = CoreUse::start();
        let t = Instant::now();
        let mut x = 0u64;
        while t.elapsed().as_millis() < 300 {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
        }
        std::hint::black_box(x);
        let used = u.stop();
        if let Some(p) = used.process_busy_share {
            // one busy thread of `threads` (ticks of 10 ms: ±0.1 on 300 ms)
            let expected = 1.0 / used.threads as f64;
            assert!((p - expected).abs() < 0.15, "{p} against {expected}");
        }
        if let Some(m) = used.machine_busy_share {
            assert!((0.0..=1.0).contains(&m), "{m}");
        }
    }
}
