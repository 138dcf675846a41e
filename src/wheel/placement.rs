//! Where the wheel starts, and the initial bed surface that placement and sinkage are measured
//! against.
//!
//! # The initial surface
//! The settled bed is cut into columns 4·r_max wide; each column's surface height is the top of
//! its highest disc ([`crate::dem::bed::surface_profile`]); empty columns are left out. Two
//! surface heights are read from it:
//! * local, at x: the mean of the column heights whose centres lie within ±h of x (h = 1 cm for
//!   sinkage, 5 cm for placement), or the bed mean of all columns if none does;
//! * bed mean: the mean of the column heights over the bin, columns whose centres lie within
//!   [`BED_MEAN_WALL_MARGIN_M`] of either wall excluded (the packing against a wall is looser and
//!   its surface stands differently).
//!
//! # Placement
//! The wheel starts at rest at `start_x_m`, with lug 0 at bottom dead centre (θ = 0), its lowest
//! point 0.5 mm above the highest column within ±5 cm of `start_x_m`: it is dropped onto the bed,
//! never into it. In mode `slip` it starts at the prescribed travel speed v_x = (1 − s)·ω·R.

use crate::dem::bed::surface_profile;
use crate::dem::World;

use super::polygon::P2;
use super::spec::{Mode, Scenario};

/// Margin near each wall left out of the bed-mean surface (m): some ten disc diameters of the
/// presets, past which the surface no longer feels the wall.
pub const BED_MEAN_WALL_MARGIN_M: f64 = 0.05;

/// Clearance of the wheel's lowest point above the bed when it is placed (m).
pub const DROP_CLEARANCE_M: f64 = 5e-4;

/// Half-width of the band of the surface under the centre that sinkage is measured from (m).
pub const SINKAGE_HALF_WIDTH_M: f64 = 0.01;

/// Half-width of the band searched for the highest surface under the starting wheel (m).
pub const PLACEMENT_HALF_WIDTH_M: f64 = 0.05;

/// The initial surface profile: (column centre x, surface height y) in m.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    columns: Vec<(f64, f64)>,
    width_m: f64,
}

impl Surface {
    /// The surface of `world`'s bed in columns 4·r_max wide.
    pub fn of(world: &World) -> Surface {
        let r_max = world.discs().iter().map(|d| d.r).fold(0.0, f64::max);
        let columns = surface_profile(world, 4.0 * r_max)
            .into_iter()
            .filter_map(|(x, y)| y.map(|y| (x, y)))
            .collect();
        Surface::from_columns(columns, world.params().bin.width_m)
    }

    /// A surface from its columns (x, y) in a bin `width_m` wide.
    pub fn from_columns(columns: Vec<(f64, f64)>, width_m: f64) -> Surface {
        Surface { columns, width_m }
    }

    /// Mean height of all columns (m).
    fn all_mean_m(&self) -> f64 {
        self.columns.iter().map(|p| p.1).sum::<f64>() / self.columns.len().max(1) as f64
    }

    /// The local surface height at `x_m`: the mean of the columns within ±`half_m`, or the mean of
    /// all columns if none lies there (m).
    pub fn local_m(&self, x_m: f64, half_m: f64) -> f64 {
        let (sum, n) = self
            .columns
            .iter()
            .filter(|(cx, _)| (cx - x_m).abs() <= half_m)
            .fold((0.0, 0), |(s, n), (_, y)| (s + y, n + 1));
        if n == 0 {
            self.all_mean_m()
        } else {
            sum / n as f64
        }
    }

    /// The highest column within ±`half_m` of `x_m`, or the local mean if none lies there (m).
    pub fn highest_near_m(&self, x_m: f64, half_m: f64) -> f64 {
        let h = self
            .columns
            .iter()
            .filter(|(cx, _)| (cx - x_m).abs() <= half_m)
            .map(|p| p.1)
            .fold(f64::NEG_INFINITY, f64::max);
        if h.is_finite() {
            h
        } else {
            self.local_m(x_m, half_m)
        }
    }

    /// The bed-mean surface height: the mean of the columns farther than
    /// [`BED_MEAN_WALL_MARGIN_M`] from both walls, or of all columns if the bin is too narrow for
    /// any (m).
    pub fn bed_mean_m(&self) -> f64 {
        let m = BED_MEAN_WALL_MARGIN_M;
        let (sum, n) = self
            .columns
            .iter()
            .filter(|(cx, _)| *cx >= m && *cx <= self.width_m - m)
            .fold((0.0, 0), |(s, n), (_, y)| (s + y, n + 1));
        if n == 0 {
            self.all_mean_m()
        } else {
            sum / n as f64
        }
    }
}

/// The wheel's initial state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Centre (m).
    pub centre_m: P2,
    /// Velocity (m/s).
    pub velocity_m_s: P2,
    /// Turn angle (rad, clockwise).
    pub theta_rad: f64,
}

/// The wheel of `scenario` set on `surface` (see the module docs).
pub fn place(scenario: &Scenario, surface: &Surface) -> Placement {
    let wp = &scenario.wheel;
    let theta = 0.0;
    let highest = surface.highest_near_m(wp.start_x_m, PLACEMENT_HALF_WIDTH_M);
    let centre_m = [
        wp.start_x_m,
        highest + scenario.shape().depth_below_centre_m(theta) + DROP_CLEARANCE_M,
    ];
    let mut velocity_m_s = [0.0, 0.0];
    if wp.mode == Mode::Slip {
        velocity_m_s[0] =
            (1.0 - wp.slip) * wp.angular_velocity_deg_s.to_radians() * wp.rim_radius_m;
    }
    Placement {
        centre_m,
        velocity_m_s,
        theta_rad: theta,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn surface() -> Surface {
        // a flat bed at 0.10 m with a 2 cm mound at x = 0.30 m and loose piles at the walls
        let cols = (0..60)
            .map(|i| {
                let x = 0.005 + 0.01 * i as f64;
                let y = if (x - 0.30).abs() < 0.006 {
                    0.12
                } else if !(0.05..=0.55).contains(&x) {
                    0.13
                } else {
                    0.10
                };
                (x, y)
            })
            .collect();
        Surface::from_columns(cols, 0.6)
    }

    #[test]
    fn local_surface_is_the_mean_of_the_columns_within_the_band() {
        let s = surface();
        // ±1 cm of 0.30 m: columns 0.295 (mound), 0.305 (mound), 0.285 and 0.315 → (2·0.12 + 2·0.10)/4
        assert!((s.local_m(0.30, 0.0151) - 0.11).abs() < 1e-12);
        assert!((s.local_m(0.40, 0.01) - 0.10).abs() < 1e-12);
        assert!((s.highest_near_m(0.30, 0.05) - 0.12).abs() < 1e-12);
    }

    #[test]
    fn bed_mean_surface_leaves_out_the_columns_near_the_walls() {
        let s = surface();
        // 50 columns from 0.055 to 0.545 m: 48 at 0.10 m, 2 at 0.12 m
        let want = (48.0 * 0.10 + 2.0 * 0.12) / 50.0;
        assert!((s.bed_mean_m() - want).abs() < 1e-12, "{}", s.bed_mean_m());
    }
}
