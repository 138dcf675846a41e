//! Whether the wheel holds its pull: when a pull-mode pass stops because the wheel is being
//! dragged backwards, and how far a wheel may slide back before that is no longer a set-down
//! transient.
//!
//! # Why a wheel slides back at all
//! The pass sets the wheel down at rest with the full pull P already acting on it. Until its lugs
//! bite, nothing holds it: every pull-mode pass begins with a backward slide, and a holding wheel
//! then turns round and drives forward (on quick-preliminary, 8 N load, from x = 0.12 m: 10 mm at
//! 3 N, 27 mm at 6 N, 49 mm at 11 N before turning round). A wheel that cannot hold P never turns
//! round: its slip stays above 1. In a finite bin that has to be decided before the wheel reaches
//! the soil at the left wall, where the wall — not the soil — would hold it, and would have
//! discs pressed through it.
//!
//! # The criterion
//! Two lengths of the wheel's own geometry, with R the rim radius, R_o the outer radius (rim plus
//! lugs), Δ = 2π/N the lug pitch and d the largest disc diameter of the bed:
//!
//! * the **patch half-length** a = sqrt(R_o² − R²): with the rim resting on the surface, the lug
//!   tips are in the soil over x_C ± a. A wheel whose centre has slid back by more than a from where
//!   it was set down has dragged its lugs out of all the soil they were set into and is still
//!   going: that is no longer the set-down transient. *Dragged back past its patch*:
//!   x_C − x_0 < −max(a, [`WALL_MARGIN_DIAMETERS`]·d).
//! * the **biting reach** b = R_o·sin(min(Δ, φ_a)), φ_a = acos(R/R_o): how far behind the centre
//!   the lug that bites reaches — the one nearest behind bottom dead centre, within a pitch, while
//!   it is still in the soil. The soil that lug pushes back needs room between it and the wall.
//!   *At the left wall*: x_C < b + [`WALL_MARGIN_DIAMETERS`]·d, the left wall at x = 0.
//!
//! Either one, at any driven step of a pull-mode pass, ends the pass with `pull_held: false`
//! ([`super::run::EndedBy::DraggedBack`]). A wheel set down inside the wall line (a spec's
//! `start_x_m`) may slide back by the margin alone: the line is then min(b + m, x_0 − m), m the
//! margin. In slip mode the travel is prescribed (slip ≤ 1: never backwards) and nothing is judged.
//!
//! For the presets (R = 0.21 m, type-1 lugs 2 cm high, R_o = 0.2301 m, N = 20, discs up to 5 mm):
//! a = 0.094 m, b = R_o·sin 18° = 0.071 m, the wall line at x = 0.081 m. Set down at
//! x_0 = 0.12 m, the wheel may slide back 39 mm: the seed's preliminary run (6 N on 8 N) slides
//! 30 mm on its 1 m bin and 27 mm on the quick bin and holds; at 12 N both reach the line (the
//! quick bin's wheel after 0.1 s) and would otherwise press discs through the wall at x_C ≈ 0.066 m.
//! With R_o ≥ x_0, the rear lugs already sweep the wall's plane at set-down and scrape discs
//! along it (the spring holds them, up to 0.21·r past the plane); a disc pressed deeper is kept in
//! the bin by the wall's stop (`lugdem_dem::walls`), counted in `performance.wall_stops`.

use super::geometry::WheelShape;

/// The margin between the biting lug and the left wall, in disc diameters: room for the soil the
/// lug pushes back to move as soil, grains past one another, rather than be pressed into the wall.
pub const WALL_MARGIN_DIAMETERS: f64 = 2.0;

/// The two limits of one wheel on one bed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldLimits {
    /// Largest backward travel of the centre from where it was set down (m).
    pub slide_m: f64,
    /// Smallest distance of the centre from the left wall (m), for a wheel set down beyond it.
    pub wall_line_m: f64,
    /// The margin m between the biting lug and the wall (m).
    pub margin_m: f64,
}

/// Why a pass was stopped as dragged back.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DragBack {
    /// The centre slid back farther than the patch half-length.
    PastPatch {
        /// Backward travel (m, positive).
        back_m: f64,
        /// The limit (m).
        limit_m: f64,
    },
    /// The centre reached the wall line.
    AtWall {
        /// Backward travel (m, positive).
        back_m: f64,
        /// The wall line (m from the left wall).
        line_m: f64,
    },
}

impl DragBack {
    /// Backward travel of the centre from where it was set down (m, positive).
    pub fn back_m(&self) -> f64 {
        match *self {
            DragBack::PastPatch { back_m, .. } | DragBack::AtWall { back_m, .. } => back_m,
        }
    }

    /// The reason, for `stopped_reason` in result.json.
    pub fn reason(&self, pull_n: f64) -> String {
        match *self {
            DragBack::PastPatch { back_m, limit_m } => format!(
                "dragged back {back_m:.4} m from where it was set down, past the {limit_m:.4} m its \
                 lugs reach into the soil: the wheel could not hold the pull of {pull_n} N"
            ),
            DragBack::AtWall { back_m, line_m } => format!(
                "dragged back {back_m:.4} m, to {line_m:.4} m from the left wall, where its biting \
                 lug would press the soil against the wall: the wheel did not hold the pull of \
                 {pull_n} N within the room the bin gives it"
            ),
        }
    }
}

impl HoldLimits {
    /// The limits of `shape` on a bed whose largest disc radius is `r_max_m` (module docs).
    pub fn new(shape: &WheelShape, r_max_m: f64) -> HoldLimits {
        let (r, r_o) = (shape.rim_radius_m, shape.outer_radius_m());
        let margin = WALL_MARGIN_DIAMETERS * 2.0 * r_max_m;
        let patch = (r_o * r_o - r * r).max(0.0).sqrt();
        let phi_patch = (r / r_o).clamp(-1.0, 1.0).acos();
        let bite = r_o * shape.pitch_rad().min(phi_patch).sin();
        HoldLimits {
            slide_m: patch.max(margin),
            wall_line_m: bite + margin,
            margin_m: margin,
        }
    }

    /// Whether a centre at `x_m`, set down at `x0_m`, is being dragged back.
    pub fn check(&self, x0_m: f64, x_m: f64) -> Option<DragBack> {
        let back_m = x0_m - x_m;
        let line_m = self.wall_line_m.min(x0_m - self.margin_m);
        if x_m < line_m {
            Some(DragBack::AtWall { back_m, line_m })
        } else if back_m > self.slide_m {
            Some(DragBack::PastPatch {
                back_m,
                limit_m: self.slide_m,
            })
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wheel::lug::LugShape;

    fn preset_wheel() -> WheelShape {
        WheelShape::new(0.21, 20, LugShape::builtin("type-1").unwrap()).unwrap()
    }

    #[test]
    fn preset_wheel_limits_are_the_patch_half_length_and_the_biting_lugs_reach_plus_two_diameters()
    {
        let w = preset_wheel();
        let r_o = w.outer_radius_m();
        let lim = HoldLimits::new(&w, 0.0025);
        let patch = (r_o * r_o - 0.21f64 * 0.21).sqrt();
        assert!((lim.slide_m - patch).abs() < 1e-12, "{lim:?}");
        assert!((0.093..0.095).contains(&lim.slide_m), "{lim:?}");
        // the pitch (18°) is inside the patch angle (acos(R/R_o) ≈ 24°): the bite is R_o·sin 18°
        let bite = r_o * 18f64.to_radians().sin();
        assert!((lim.wall_line_m - (bite + 0.01)).abs() < 1e-12, "{lim:?}");
    }

    #[test]
    fn a_wheel_set_down_at_the_presets_start_may_slide_back_39_mm_before_the_wall_line() {
        let lim = HoldLimits::new(&preset_wheel(), 0.0025);
        assert_eq!(lim.check(0.12, 0.12 - 0.030), None, "the seed's 6 N slide");
        match lim.check(0.12, 0.12 - 0.040) {
            Some(d @ DragBack::AtWall { .. }) => {
                assert!((d.back_m() - 0.040).abs() < 1e-12);
                assert!(d.reason(12.0).contains("12 N"), "{}", d.reason(12.0));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_wheel_set_down_inside_the_wall_line_may_slide_back_by_the_margin() {
        let lim = HoldLimits::new(&preset_wheel(), 0.0025);
        assert_eq!(
            lim.check(0.05, 0.05),
            None,
            "not at the wall for being set down there"
        );
        assert_eq!(lim.check(0.05, 0.045), None);
        assert!(matches!(
            lim.check(0.05, 0.039),
            Some(DragBack::AtWall { line_m, .. }) if (line_m - 0.04).abs() < 1e-12
        ));
    }

    #[test]
    fn far_from_the_wall_a_slide_past_the_patch_is_a_drag_back() {
        let lim = HoldLimits::new(&preset_wheel(), 0.0025);
        assert_eq!(lim.check(0.40, 0.40 - 0.090), None);
        assert!(matches!(
            lim.check(0.40, 0.40 - 0.100),
            Some(DragBack::PastPatch { .. })
        ));
    }

    #[test]
    fn few_lugs_bite_within_the_patch_and_short_lugs_keep_a_slide_of_two_diameters() {
        // 4 lugs: the pitch (90°) is beyond the patch angle, so the bite is the patch half-length
        let w = WheelShape::new(0.21, 4, LugShape::builtin("type-1").unwrap()).unwrap();
        let lim = HoldLimits::new(&w, 0.0025);
        let r_o = w.outer_radius_m();
        let patch = (r_o * r_o - 0.21f64 * 0.21).sqrt();
        assert!((lim.wall_line_m - (patch + 0.01)).abs() < 1e-12, "{lim:?}");
        // discs as large as the patch: the slide is at least the margin
        let lim = HoldLimits::new(&w, 0.05);
        assert!((lim.slide_m - 0.2).abs() < 1e-12, "{lim:?}");
    }
}
