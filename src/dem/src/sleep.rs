//! Sleeping soil: only the discs that move are integrated.
//!
//! # Why per-disc sleep, not a window
//! A wheel pass disturbs the soil near the wheel, but the rut it leaves and the far bed are at
//! rest. Measured on the seed-scale pass (`lugdem bench --scenario seed --sleep both`, the share
//! in [the speed guide](../../../static/docs/speed.md)), most disc-steps are spent on discs
//! that neither move nor are loaded by anything that changes. A fixed window around the wheel
//! would have to guess how far the disturbance reaches (ahead through force chains, behind as the
//! rut relaxes); a per-disc rule sees it, so the window is whatever the soil makes it.
//!
//! # The rule (the thresholds of [`SleepRule`])
//! An awake disc i with velocity v, spin ω, radius r and net acceleration a = F/m − g (all its
//! contacts, walls and gravity) is *quiet* in a step when
//!
//! |v| < v_s,   |ω|·r < v_s,   |a| < f_s·g,
//!
//! and it falls asleep after `quiet_steps` quiet steps in a row, unless the boundary (the wheel)
//! may reach it within `body_margin_radii` of the largest radius. Falling asleep sets v = 0 and
//! ω = 0. A sleeping disc is not integrated; it keeps its position, its wall springs and the
//! springs (tangential ξ, rolling torque, d_min) of every listed pair.
//!
//! A sleeping disc wakes, before it is integrated in a step, when
//! * the boundary may reach it (the same margin), or
//! * a listed neighbour that is awake moves, max(|v_j|, |ω_j|·r_j) > v_w, or
//! * it has an awake neighbour and its net acceleration from the step's pair forces, walls and
//!   gravity exceeds f_w·g (a neighbour that presses on it or gives way).
//!
//! v_w > v_s and f_w > f_s give hysteresis, so that the discs at the edge of the moving soil do
//! not flicker.
//!
//! # The far field: a moving window (optional)
//! A settled bed is never quite still: its discs creep at up to a few 1e-3 m/s, above v_s, so
//! under the rule above most of a bin stays awake however far it lies from the wheel. With
//! `far_m` = W set, a disc more than W from where the boundary may touch is quiet in a step when
//!
//! |v| < v_f,   |ω|·r < v_f
//!
//! (no force test: the creep is what is frozen), and after `quiet_steps` such steps it sleeps as
//! a *far-field sleeper*. Such a sleeper wakes when the boundary comes within
//! [`FAR_WAKE_SHARE`]·W (so the window's edge has hysteresis in distance), or when an awake
//! listed neighbour moves faster than [`FAR_WAKE_SPEED_RATIO`]·v_f (a disc thrown into it, a
//! slide reaching out of the window). Near the boundary the rule above applies as before, or,
//! with `near_sleeps` false, no disc sleeps there (a pure moving window). The
//! window is not exact physics: a far-field sleeper stops creeping, and its neighbours at the
//! window's edge press on a disc that does not give. So it is proven on paired beds, like the
//! rule above.
//!
//! # Why waking is seamless
//! A pair of two sleeping discs has both at rest: its force is the one stored at the last step
//! either disc moved, and its spring increments (v_t·dt, the relative turn) are zero, so the pair
//! kernel would give it again bit for bit. The pair pass therefore skips those pairs and keeps their
//! stored force and history; a disc that wakes gathers the same forces it would have had. The
//! neighbour list's partial updates search again only discs that moved (never a sleeper); after
//! any update the pair order changes, so that step evaluates every pair once (of two sleepers:
//! the same force again), and the next steps only the runs of pairs with an awake disc
//! ([`runs_and_frontier`]).
//!
//! A sleeping disc at a wall still adds its wall force to the wall reactions.
//!
//! # Off by default
//! A world has no rule until [`crate::World::set_sleep`] gives it one: the awake path is the
//! plain step, bit for bit (the golden results and this crate's tests hold it). With a rule the
//! arithmetic differs (sleepers stop at v_s instead of creeping on), so it is proven statistically
//! against the awake path on paired beds (`lugdem bench --scenario comparison --sleep both`).

use serde::{Deserialize, Serialize};

use crate::error::{positive, DemError};

/// When discs sleep and wake (module docs). SI units; the defaults were chosen on the seed
/// presets (see the speed guide for the figures they give).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SleepRule {
    /// v_s: a disc is quiet while its speed and its rim speed |ω|·r stay below this (m/s);
    /// default 5e-4 (half of what gravity adds in one 1e-4 s step).
    pub sleep_speed_m_s: f64,
    /// f_s: … and its net acceleration below this fraction of g; default 0.05.
    pub sleep_force_ratio: f64,
    /// Quiet steps in a row before a disc sleeps; default 200 (0.02 s at the seed's step).
    pub quiet_steps: u32,
    /// v_w: a sleeper wakes when an awake listed neighbour moves faster than this (m/s);
    /// default 2e-3.
    pub wake_speed_m_s: f64,
    /// f_w: … or, with an awake neighbour, its net acceleration passes this fraction of g;
    /// default 0.2.
    pub wake_force_ratio: f64,
    /// No disc sleeps, and a sleeper wakes, within this many largest disc radii of where the
    /// boundary may touch; default 4.
    pub body_margin_radii: f64,
    /// W: the far field begins this far from where the boundary may touch (m); `None` (the
    /// default) for no far field.
    pub far_m: Option<f64>,
    /// v_f: in the far field a disc is quiet while its speed and rim speed stay below this
    /// (m/s); default 5e-3.
    pub far_speed_m_s: f64,
    /// Whether discs within W of the boundary may sleep under the rule above (default true);
    /// false with a far field: a pure moving window, the soil near the wheel always awake.
    pub near_sleeps: bool,
}

/// A far-field sleeper wakes when the boundary comes within this share of W.
pub const FAR_WAKE_SHARE: f64 = 0.5;

/// … or when an awake listed neighbour moves faster than this many times v_f.
pub const FAR_WAKE_SPEED_RATIO: f64 = 2.0;

impl Default for SleepRule {
    fn default() -> SleepRule {
        SleepRule {
            sleep_speed_m_s: 5e-4,
            sleep_force_ratio: 0.05,
            quiet_steps: 200,
            wake_speed_m_s: 2e-3,
            wake_force_ratio: 0.2,
            body_margin_radii: 4.0,
            far_m: None,
            far_speed_m_s: 5e-3,
            near_sleeps: true,
        }
    }
}

impl SleepRule {
    /// Refuses thresholds that are not positive and finite, or a wake threshold below its sleep
    /// threshold (no hysteresis: discs would wake as soon as they slept).
    pub fn validate(&self) -> Result<(), DemError> {
        positive("sleep.sleep_speed_m_s", self.sleep_speed_m_s)?;
        positive("sleep.sleep_force_ratio", self.sleep_force_ratio)?;
        positive("sleep.wake_speed_m_s", self.wake_speed_m_s)?;
        positive("sleep.wake_force_ratio", self.wake_force_ratio)?;
        positive("sleep.body_margin_radii", self.body_margin_radii)?;
        positive("sleep.far_speed_m_s", self.far_speed_m_s)?;
        match self.far_m {
            Some(w) => positive("sleep.far_m", w)?,
            None if !self.near_sleeps => {
                return Err(DemError::param(
                    "sleep.near_sleeps",
                    "false needs a far field (far_m), or no disc would ever sleep",
                ))
            }
            None => {}
        }
        if self.quiet_steps == 0 {
            return Err(DemError::param("sleep.quiet_steps", "must be at least 1"));
        }
        if self.wake_speed_m_s < self.sleep_speed_m_s {
            return Err(DemError::param(
                "sleep.wake_speed_m_s",
                "must be at least sleep_speed_m_s",
            ));
        }
        if self.wake_force_ratio < self.sleep_force_ratio {
            return Err(DemError::param(
                "sleep.wake_force_ratio",
                "must be at least sleep_force_ratio",
            ));
        }
        Ok(())
    }
}

/// Disc-steps integrated against disc-steps run, since the world was built or read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct DiscSteps {
    /// Discs integrated, summed over the steps.
    pub integrated: u64,
    /// Discs in the world, summed over the steps.
    pub total: u64,
}

impl DiscSteps {
    /// integrated / total (1 before any step).
    pub fn share(&self) -> f64 {
        if self.total == 0 {
            1.0
        } else {
            self.integrated as f64 / self.total as f64
        }
    }
}

/// Gaps of fewer than this many sleeping pairs between two runs are evaluated with them: a pair
/// of sleepers evaluated again gives its stored force, and one long run vectorises better than
/// many short ones.
const RUN_GAP: usize = 32;

/// The pairs a sleeping step must evaluate, and the sleepers a neighbour can wake, found in
/// one walk over the list:
/// * the runs [start, end) of pair indices holding every pair with at least one awake disc
///   (`asleep[pi[k]] && asleep[pj[k]]` is false), with gaps of fewer than [`RUN_GAP`] pairs
///   merged;
/// * the frontier: the sleepers with at least one awake listed neighbour, in slot order, the only
///   sleepers a neighbour's motion or force can wake (the wake pass reads the neighbours of these
///   alone).
pub fn runs_and_frontier(
    asleep: &[bool],
    pi: &[u32],
    pj: &[u32],
) -> (Vec<(usize, usize)>, Vec<u32>) {
    let mut runs: Vec<(usize, usize)> = Vec::new();
    let mut on = vec![false; asleep.len()];
    for (k, (&i, &j)) in pi.iter().zip(pj).enumerate() {
        let (a, b) = (asleep[i as usize], asleep[j as usize]);
        if a && b {
            continue;
        }
        if a != b {
            on[if a { i } else { j } as usize] = true;
        }
        match runs.last_mut() {
            Some(last) if k - last.1 < RUN_GAP => last.1 = k + 1,
            _ => runs.push((k, k + 1)),
        }
    }
    let frontier = (0..asleep.len() as u32)
        .filter(|&i| on[i as usize])
        .collect();
    (runs, frontier)
}

/// `runs` cut into pieces of at most `max_len` pairs, in order.
pub fn split_runs(runs: &[(usize, usize)], max_len: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::with_capacity(runs.len());
    for &(a, b) in runs {
        let mut s = a;
        while s < b {
            let e = (s + max_len).min(b);
            out.push((s, e));
            s = e;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_pair_with_an_awake_disc_is_in_a_run_and_long_sleeping_gaps_are_not() {
        // discs 0..4 awake, 4..200 asleep; pairs (k, k+1)
        let asleep: Vec<bool> = (0..200).map(|i| i >= 4).collect();
        let pi: Vec<u32> = (0..199).collect();
        let pj: Vec<u32> = (1..200).collect();
        let runs = runs_and_frontier(&asleep, &pi, &pj).0;
        assert_eq!(runs, vec![(0, 4)], "pairs 0–3 have an awake disc");
        let mut asleep = asleep;
        asleep[150] = false;
        let runs = runs_and_frontier(&asleep, &pi, &pj).0;
        assert_eq!(runs, vec![(0, 4), (149, 151)]);
        asleep[160] = false;
        let runs = runs_and_frontier(&asleep, &pi, &pj).0;
        assert_eq!(runs, vec![(0, 4), (149, 161)], "a gap of 8 is merged");
        for (k, (&i, &j)) in pi.iter().zip(&pj).enumerate() {
            let needed = !(asleep[i as usize] && asleep[j as usize]);
            let listed = runs.iter().any(|&(a, b)| a <= k && k < b);
            assert!(!needed || listed, "pair {k}");
        }
    }

    #[test]
    fn the_frontier_is_every_sleeper_next_to_an_awake_disc_and_no_other() {
        // a chain 0-1-2-3-4-5, discs 2..6 asleep: only 2 touches an awake disc (1)
        let asleep = [false, false, true, true, true, true];
        let pi = [0, 1, 2, 3, 4];
        let pj = [1, 2, 3, 4, 5];
        assert_eq!(runs_and_frontier(&asleep, &pi, &pj).1, vec![2]);
        // pairs listed either way round; 5 woken makes 4 a frontier sleeper too
        let asleep = [false, false, true, true, true, false];
        let pi = [1, 2, 3, 5, 0];
        let pj = [2, 3, 4, 4, 1];
        assert_eq!(runs_and_frontier(&asleep, &pi, &pj).1, vec![2, 4]);
        assert!(
            runs_and_frontier(&[false; 3], &[0, 1], &[1, 2])
                .1
                .is_empty(),
            "nobody sleeps"
        );
    }

    #[test]
    fn split_runs_keeps_every_pair_once_in_pieces_no_longer_than_asked() {
        let pieces = split_runs(&[(0, 5), (10, 21)], 4);
        assert_eq!(pieces, vec![(0, 4), (4, 5), (10, 14), (14, 18), (18, 21)]);
    }

    #[test]
    fn a_rule_without_hysteresis_or_with_a_zero_threshold_is_refused_naming_the_field() {
        assert!(SleepRule::default().validate().is_ok());
        let e = SleepRule {
            wake_speed_m_s: 1e-4,
            ..SleepRule::default()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("wake_speed_m_s"), "{e}");
        let e = SleepRule {
            quiet_steps: 0,
            ..SleepRule::default()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("quiet_steps"), "{e}");
        let e = SleepRule {
            sleep_force_ratio: f64::NAN,
            ..SleepRule::default()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("sleep_force_ratio"), "{e}");
        let e = SleepRule {
            far_m: Some(-0.1),
            ..SleepRule::default()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("far_m"), "{e}");
        let e = SleepRule {
            near_sleeps: false,
            ..SleepRule::default()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("near_sleeps"), "{e}");
    }
}
