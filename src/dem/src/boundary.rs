//! Rigid boundaries that the world steps together with the discs (the lugged wheel is one).
//!
//! A boundary computes, for each disc, the force and torque it exerts on that disc, and a record of
//! the reaction that the caller sums up afterwards for the boundary's own dynamics. The world keeps a
//! small per-disc contact history for it ([`BodyHistory`]) and reorders it with the discs, so that a
//! boundary never sees a disc's storage slot change under it.

use serde::{Deserialize, Serialize};

use crate::disc::Disc;

/// Number of boundary features (edges, vertices, arcs) a disc can touch at once with history.
pub const BODY_HISTORY_SLOTS: usize = 4;

/// Per-disc contact history with a boundary: tangential spring elongations keyed by feature.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BodyHistory {
    /// Feature key + 1 of each slot (0 = free slot).
    pub key: [u32; BODY_HISTORY_SLOTS],
    /// Tangential spring elongation ξ (m) of each slot.
    pub xi_m: [f64; BODY_HISTORY_SLOTS],
}

impl BodyHistory {
    /// The spring of feature `feature`, created (ξ = 0) if it is new; `None` if all slots are taken.
    pub fn slot(&mut self, feature: u32) -> Option<&mut f64> {
        let key = feature + 1;
        let idx = match self.key.iter().position(|&k| k == key) {
            Some(i) => i,
            None => {
                let free = self.key.iter().position(|&k| k == 0)?;
                self.key[free] = key;
                self.xi_m[free] = 0.0;
                free
            }
        };
        Some(&mut self.xi_m[idx])
    }

    /// Frees every slot whose feature is not in `touching` (a contact that ended).
    pub fn retain(&mut self, touching: impl Fn(u32) -> bool) {
        for s in 0..BODY_HISTORY_SLOTS {
            if self.key[s] != 0 && !touching(self.key[s] - 1) {
                self.key[s] = 0;
                self.xi_m[s] = 0.0;
            }
        }
    }
}

/// A rigid body interacting with the discs during a step. Its records come back from
/// [`crate::World::step_with`] as (storage slot, record) for the discs that touched it, in slot
/// order, so that summing them is deterministic.
pub trait Boundary: Sync {
    /// What the body records per disc for its own reaction (e.g. force, moment, which lug).
    type Output: Copy + Default + Send + Sync;

    /// The force (x, y) and torque on `disc` (of compression stiffness `kn_n_m`) from this body and
    /// the body's record of it, advancing the disc's history; `None` when the disc does not touch
    /// the body (its history must then be cleared).
    fn disc_force(
        &self,
        disc: &Disc,
        kn_n_m: f64,
        history: &mut BodyHistory,
        dt_s: f64,
    ) -> Option<([f64; 3], Self::Output)>;

    /// Whether the body may touch `disc` now or within `margin_m` of it: a sleeping disc
    /// ([`crate::sleep`]) wakes, and an awake one does not fall asleep, while this holds. The
    /// default, true, keeps every disc awake next to a body that does not say.
    #[inline(always)]
    fn may_touch(&self, _disc: &Disc, _margin_m: f64) -> bool {
        true
    }

    /// Whether the body may come within `margin_m` of any point of the box [lo, hi]: when it
    /// cannot, no disc inside the box passes [`Boundary::may_touch`] with a margin of
    /// `margin_m` less its radius (the sleeping step skips such blocks of discs). The default,
    /// true, reads every disc.
    #[inline(always)]
    fn may_reach_box(&self, _lo: [f64; 2], _hi: [f64; 2], _margin_m: f64) -> bool {
        true
    }
}

/// No boundary: the plain soil bin.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoBoundary;

impl Boundary for NoBoundary {
    type Output = ();

    #[inline(always)]
    fn disc_force(
        &self,
        _disc: &Disc,
        _kn_n_m: f64,
        _history: &mut BodyHistory,
        _dt_s: f64,
    ) -> Option<([f64; 3], ())> {
        None
    }

    #[inline(always)]
    fn may_touch(&self, _disc: &Disc, _margin_m: f64) -> bool {
        false
    }

    #[inline(always)]
    fn may_reach_box(&self, _lo: [f64; 2], _hi: [f64; 2], _margin_m: f64) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn history_slot_persists_per_feature_and_is_freed_when_contact_ends() {
        let mut h = BodyHistory::default();
        *h.slot(7).unwrap() = 1e-4;
        *h.slot(3).unwrap() = 2e-4;
        assert_eq!(*h.slot(7).unwrap(), 1e-4);
        h.retain(|f| f == 3);
        assert_eq!(*h.slot(3).unwrap(), 2e-4);
        assert_eq!(*h.slot(7).unwrap(), 0.0, "feature 7 starts a new contact");
    }

    #[test]
    fn history_refuses_a_fifth_feature() {
        let mut h = BodyHistory::default();
        for f in 0..4 {
            assert!(h.slot(f).is_some());
        }
        assert!(h.slot(9).is_none());
    }
}
