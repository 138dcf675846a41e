//! What a run measures, and the sign conventions.
//!
//! * slip s = 1 − v/(ω·R), R the rim radius, v the forward travel speed;
//! * sinkage, two definitions, both z = (an initial bed surface height) − (lowest rim point,
//!   y_C − R), the lugs not counted, in m, sampled every step at the wheel's centre before it moves:
//!   - local (`sinkage_m`, the seed's): the surface is the initial surface profile (columns
//!     4·r_max wide, each the top of its highest disc) averaged over the columns whose centres lie
//!     within ±1 cm of the centre's x ([`super::placement::Surface::local_m`]): what a gauge on the
//!     rig reads against the bed it ran on, with the bed's local humps and hollows;
//!   - bed mean (`sinkage_bed_mean_m`): the surface is the mean of all the columns farther than
//!     5 cm from either wall ([`super::placement::Surface::bed_mean_m`]): one datum for the whole
//!     pass, as a rut depth measured against the levelled bed;
//!
//!   the two differ by the local surface's departure from the bed mean, a fraction of a disc
//!   diameter on a settled bed;
//! * net traction: the horizontal force of the soil on the wheel, forward positive; in the steady
//!   part of a pull-mode run its mean balances the pull;
//! * each lug's reaction F (force of the soil on the lug) in the world frame (horizontal F_x,
//!   vertical F_y) and in the wheel frame: radial F_r = F·e_r (outward positive) and tangential
//!   F_t = F·e_t (positive along the direction of rotation), against the lug's angle φ from bottom
//!   dead centre (positive on the entry side);
//! * a lug's thrust is the forward horizontal component of its tangential reaction,
//!   T = (F_t·e_t)·x̂, its rolling resistance the backward horizontal component of its radial
//!   reaction, R = −(F_r·e_r)·x̂, so that F_x = T − R. Integrated over a passage and divided by the
//!   pitch Δ, ∫T dφ/Δ = (ω/Δ)·∫T dt; averaged over the passages of the steady part this equals the
//!   time mean of Σ_k T_k, which is what is accumulated. Tractive force F = T − R, tractive
//!   efficiency F/T.
//! * the lugs' shares plus the rim's horizontal force add up to the wheel's net traction; the
//!   result reports both sides of that sum, summed independently.
//!
//! # When R < 0 and F/T > 1
//! The seed determines thrust and rolling resistance "by integrating the distributions over the
//! contact surface", which is what T and R above are: the horizontal parts of the tangential and
//! of the radial reaction. Neither is an energy, and R is not bounded below by 0. On the entry
//! side (φ > 0) e_r points down and forward, and the soil's radial push on the lug (inward,
//! F_r < 0) has a backward horizontal part: R > 0 there. Behind bottom dead centre (φ < 0) e_r
//! points down and backward, and the same inward push has a forward part: R < 0 there. The
//! passage's R is the sum of both sides; when the exit side outweighs the entry side — deep
//! sinkage and high slip, where the lug leaving the rut is pressed on by the soil behind it
//! (quick-preliminary, type-2, 12 N pull: R = −1.54 N) — R < 0, so F = T − R > T and F/T > 1.
//! That is physical, and the drawbar power stays below the drive power (`power_efficiency` < 1);
//! the comparison flags such rows (`rolling_resistance_negative`, `efficiency_above_one`) and
//! the tables explain them.
//!
//! # Their uncertainty
//! Beside the running sums, a window built by [`Steady::batched`] keeps one set of sums per lug
//! passage, from which result.json's `uncertainty` (the standard errors of the means by batch
//! means, and the steadiness check) is computed: [`super::batches`].
//!
//! # The means, and when they are not figures
//! Every figure is the mean over the window's steps of its per-step value (standard deviations
//! from Σx and Σx²), F/T = mean F / mean T, and the power efficiency P·v/(T_drive·ω) from the mean
//! speed and drive torque. They are checked before they become a result ([`Steady::means`]): a
//! non-finite figure is an error naming it and the reason — the window held no step (so no lug
//! passage either), or the lugs' mean thrust is 0 N (no lug pushed on the soil: F/T undefined).
//!
//! The power efficiency is not a figure of a wheel that takes no drive power: with a mean drive
//! torque ≤ 0 N·m (a towed or over-run wheel, slip < 0 in mode `slip`: the soil turns it) it is
//! reported as 0 and left out of `meaningful_figures` — a result all the same, since its slip,
//! pull, torque and lug forces are what such a run is for (at slip −0.1 on quick-standard the
//! torque is −0.02 N·m).
//!
//! A lug's passage figures (T, R, F, F/T, the force distribution) equal a lug's mean over its
//! passage only over whole passages; over less than one they are means over part of a passage
//! and the result says so (`meaningful_figures`, [`MEANINGFUL_WITHOUT_A_PASSAGE`]). Slip (the
//! mean of 1 − v/(ω·R) is 1 − Δx/(ω·R·Δt) over any window), sinkage and the wheel's forces are
//! means over any window. Only for a wheel that could not hold its pull, whose short pass is a
//! result all the same, and for a smooth wheel (`lug_count` 0, no lug thrust by construction), an
//! F/T left undefined by a zero thrust is reported as 0 (it is not among the meaningful figures
//! then).

use serde::{Deserialize, Serialize};

use super::batches::Batches;
use super::geometry::WheelShape;

/// Angle bins of the lug force distributions (degrees): [−90°, 90°) in 2° bins.
pub const BIN_DEG: f64 = 2.0;
/// Number of bins.
pub const BINS: usize = 90;

/// Mean reaction on a lug at one angle band.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LugForceBin {
    /// Centre of the band: angle from bottom dead centre (°), entry side positive.
    pub angle_deg: f64,
    /// Radial reaction F_r (N), outward positive.
    pub radial_n: f64,
    /// Tangential reaction F_t (N), along the direction of rotation positive.
    pub tangential_n: f64,
    /// Horizontal reaction F_x (N), forward positive.
    pub horizontal_n: f64,
    /// Vertical reaction F_y (N), up positive.
    pub vertical_n: f64,
    /// Thrust T (N).
    pub thrust_n: f64,
    /// Rolling resistance R (N).
    pub rolling_resistance_n: f64,
    /// Lug-steps averaged.
    pub samples: u64,
}

/// Running sums over the steady part of a run.
#[derive(Debug, Clone, Default)]
pub struct Steady {
    /// Steps accumulated.
    pub steps: u64,
    /// Σ over steps of Σ_k T_k, R_k (N).
    pub thrust: f64,
    /// See `thrust`.
    pub rolling: f64,
    /// Σ net traction (N), rim horizontal force (N), vertical force (N), drive torque (N·m).
    pub net_traction: f64,
    /// See `net_traction`.
    pub rim_traction: f64,
    /// See `net_traction`.
    pub vertical: f64,
    /// See `net_traction`.
    pub torque: f64,
    /// Σ slip, slip², sinkage, sinkage², speed.
    pub slip: [f64; 2],
    /// See `slip`.
    pub sinkage: [f64; 2],
    /// Σ sinkage below the bed-mean surface and its square (m, m²).
    pub sinkage_bed_mean: [f64; 2],
    /// Σ forward speed (m/s).
    pub speed: f64,
    /// Σ over steps of (Σ_k T_k)² (N²): the steps' scatter of the thrust, against which its
    /// batch standard error can be read.
    pub thrust_sq: f64,
    /// Per bin: Σ F_r, F_t, F_x, F_y, T, R and the count.
    pub bins: Vec<([f64; 6], u64)>,
    /// The window cut into lug passages, for the standard errors ([`super::batches`]); `None`
    /// when built by [`Steady::new`].
    pub batches: Option<Batches>,
}

impl Steady {
    /// Empty sums.
    pub fn new() -> Steady {
        Steady {
            bins: vec![([0.0; 6], 0); BINS],
            ..Steady::default()
        }
    }

    /// Empty sums that also cut the window into lug passages of `pitch_rad`/`omega_rad_s`, steps
    /// of `dt_s` ([`super::batches`]).
    pub fn batched(dt_s: f64, omega_rad_s: f64, pitch_rad: f64) -> Steady {
        Steady {
            batches: Some(Batches::new(dt_s, omega_rad_s, pitch_rad)),
            ..Steady::new()
        }
    }

    /// Adds one lug's reaction `f` (world frame) at direction α (rad) and angle φ from BDC (rad);
    /// returns (T, R).
    pub fn add_lug(&mut self, f: [f64; 2], alpha_rad: f64, phi_rad: f64) -> (f64, f64) {
        let (s, c) = alpha_rad.sin_cos();
        let (er, et) = ([c, s], [s, -c]);
        let fr = f[0] * er[0] + f[1] * er[1];
        let ft = f[0] * et[0] + f[1] * et[1];
        let thrust = ft * et[0];
        let rolling = -fr * er[0];
        let deg = phi_rad.to_degrees();
        if (-90.0..90.0).contains(&deg) {
            let b = (((deg + 90.0) / BIN_DEG) as usize).min(BINS - 1);
            let (sums, count) = &mut self.bins[b];
            for (acc, v) in sums.iter_mut().zip([fr, ft, f[0], f[1], thrust, rolling]) {
                *acc += v;
            }
            *count += 1;
        }
        (thrust, rolling)
    }

    /// Adds one driven step: each lug's reaction `lug_force[k]` (world frame) at the wheel's turn
    /// `theta_rad`, and the wheel's readings.
    pub fn add_step(
        &mut self,
        shape: &WheelShape,
        theta_rad: f64,
        lug_force: &[[f64; 2]],
        r: &StepReadings,
    ) {
        self.steps += 1;
        let (mut thrust, mut rolling) = (0.0, 0.0);
        for (k, lf) in lug_force.iter().enumerate() {
            let alpha = shape.lug_direction_rad(k, theta_rad);
            let phi = shape.lug_angle_from_bdc_rad(k, theta_rad);
            let (tk, rk) = self.add_lug(*lf, alpha, phi);
            // lug by lug into the window's sums, as always (their figures stay bit for bit)
            self.thrust += tk;
            self.rolling += rk;
            thrust += tk;
            rolling += rk;
        }
        self.thrust_sq += thrust * thrust;
        if let Some(b) = &mut self.batches {
            b.add(thrust, rolling, r.net_traction_n, r.slip, r.sinkage_m);
        }
        self.net_traction += r.net_traction_n;
        self.rim_traction += r.rim_traction_n;
        self.vertical += r.vertical_n;
        self.torque += r.drive_torque_nm;
        self.slip[0] += r.slip;
        self.slip[1] += r.slip * r.slip;
        self.sinkage[0] += r.sinkage_m;
        self.sinkage[1] += r.sinkage_m * r.sinkage_m;
        self.sinkage_bed_mean[0] += r.sinkage_bed_mean_m;
        self.sinkage_bed_mean[1] += r.sinkage_bed_mean_m * r.sinkage_bed_mean_m;
        self.speed += r.speed_m_s;
    }

    /// The steps' standard deviation of the lugs' thrust Σ_k T_k (N): the per-step scatter, which
    /// overstates the uncertainty of the mean's by far less than √steps (the steps are correlated).
    pub fn thrust_step_std_n(&self) -> f64 {
        mean_std([self.thrust, self.thrust_sq], self.steps).1
    }

    /// Lug passages in the window: its steps of `dt_s` turned at `omega_rad_s`, over the pitch.
    pub fn lug_passages(&self, dt_s: f64, omega_rad_s: f64, pitch_rad: f64) -> f64 {
        self.steps as f64 * dt_s * omega_rad_s / pitch_rad
    }

    /// The window's means (module docs), with `pull_n` the applied pull in mode `pull` (`None` in
    /// mode `slip`: the drawbar pull is the net traction) and the wheel turning at `omega_rad_s`.
    /// `short_pass_result`: the pass is a result however short (a wheel dragged back) or has no
    /// lugs, so an F/T left undefined by a zero thrust is 0. Refuses the first non-finite figure, in result.json
    /// order.
    pub fn means(
        &self,
        pull_n: Option<f64>,
        omega_rad_s: f64,
        short_pass_result: bool,
    ) -> Result<Means, NotFinite> {
        let n = self.steps.max(1) as f64;
        let (slip, slip_std) = mean_std(self.slip, self.steps);
        let (sinkage_m, sinkage_std_m) = mean_std(self.sinkage, self.steps);
        let (sinkage_bed_mean_m, _) = mean_std(self.sinkage_bed_mean, self.steps);
        let thrust_n = self.thrust / n;
        let rolling_resistance_n = self.rolling / n;
        let tractive_force_n = thrust_n - rolling_resistance_n;
        let net_traction_n = self.net_traction / n;
        let speed_m_s = self.speed / n;
        let drive_torque_nm = self.torque / n;
        let pull_n = pull_n.unwrap_or(net_traction_n);
        let tractive_efficiency = if thrust_n != 0.0 {
            tractive_force_n / thrust_n
        } else if short_pass_result {
            0.0
        } else {
            f64::NAN
        };
        let m = Means {
            slip,
            slip_std,
            sinkage_m,
            sinkage_std_m,
            sinkage_bed_mean_m,
            thrust_n,
            rolling_resistance_n,
            tractive_force_n,
            tractive_efficiency,
            net_traction_n,
            rim_traction_n: self.rim_traction / n,
            pull_n,
            vertical_reaction_n: self.vertical / n,
            drive_torque_nm,
            speed_m_s,
            power_efficiency: if drive_torque_nm > 0.0 {
                pull_n * speed_m_s / (drive_torque_nm * omega_rad_s)
            } else {
                0.0
            },
            power_defined: drive_torque_nm > 0.0,
        };
        let figures = [
            ("slip", m.slip),
            ("slip_std", m.slip_std),
            ("sinkage_m", m.sinkage_m),
            ("sinkage_std_m", m.sinkage_std_m),
            ("sinkage_bed_mean_m", m.sinkage_bed_mean_m),
            ("lug.thrust_n", m.thrust_n),
            ("lug.rolling_resistance_n", m.rolling_resistance_n),
            ("lug.tractive_force_n", m.tractive_force_n),
            ("lug.tractive_efficiency", m.tractive_efficiency),
            ("wheel.net_traction_n", m.net_traction_n),
            ("wheel.rim_traction_n", m.rim_traction_n),
            ("wheel.pull_n", m.pull_n),
            ("wheel.vertical_reaction_n", m.vertical_reaction_n),
            ("wheel.drive_torque_nm", m.drive_torque_nm),
            ("wheel.speed_m_s", m.speed_m_s),
            ("wheel.power_efficiency", m.power_efficiency),
        ];
        match figures.into_iter().find(|(_, v)| !v.is_finite()) {
            None => Ok(m),
            Some((figure, _)) => Err(NotFinite {
                figure,
                reason: self.why_not_finite(figure, &m),
            }),
        }
    }

    /// Why `figure` of `m` is not finite.
    fn why_not_finite(&self, figure: &str, m: &Means) -> String {
        if self.steps == 0 {
            return "the measuring window held no step, so no lug passage: the pass ended before \
                    its transient did"
                .into();
        }
        match figure {
            "lug.tractive_efficiency" if m.thrust_n == 0.0 => format!(
                "the lugs' mean thrust over the measuring window ({} step{}) is 0 N: no lug pushed \
                 on the soil (the window held no lug passage), so F/T is undefined",
                self.steps,
                if self.steps == 1 { "" } else { "s" }
            ),
            _ => "a non-finite force or motion entered the measuring window's sums".into(),
        }
    }

    /// The mean distributions, bins with samples only.
    pub fn distribution(&self) -> Vec<LugForceBin> {
        self.bins
            .iter()
            .enumerate()
            .filter(|(_, (_, n))| *n > 0)
            .map(|(b, (s, n))| {
                let m = |i: usize| s[i] / *n as f64;
                LugForceBin {
                    angle_deg: -90.0 + (b as f64 + 0.5) * BIN_DEG,
                    radial_n: m(0),
                    tangential_n: m(1),
                    horizontal_n: m(2),
                    vertical_n: m(3),
                    thrust_n: m(4),
                    rolling_resistance_n: m(5),
                    samples: *n,
                }
            })
            .collect()
    }
}

/// The figures of a window, by their result.json paths, in result.json order.
pub const FIGURES: [&str; 17] = [
    "slip",
    "slip_std",
    "sinkage_m",
    "sinkage_std_m",
    "sinkage_bed_mean_m",
    "lug.thrust_n",
    "lug.rolling_resistance_n",
    "lug.tractive_force_n",
    "lug.tractive_efficiency",
    "wheel.net_traction_n",
    "wheel.rim_traction_n",
    "wheel.lugs_plus_rim_n",
    "wheel.pull_n",
    "wheel.vertical_reaction_n",
    "wheel.drive_torque_nm",
    "wheel.speed_m_s",
    "wheel.power_efficiency",
];

/// The window's figures that are means over any window (result.json paths): what stays meaningful
/// when the window holds less than one lug passage (with the static phase's figures, which do not
/// depend on the window).
pub const MEANINGFUL_WITHOUT_A_PASSAGE: [&str; 13] = [
    "slip",
    "slip_std",
    "sinkage_m",
    "sinkage_std_m",
    "sinkage_bed_mean_m",
    "wheel.net_traction_n",
    "wheel.rim_traction_n",
    "wheel.lugs_plus_rim_n",
    "wheel.pull_n",
    "wheel.vertical_reaction_n",
    "wheel.drive_torque_nm",
    "wheel.speed_m_s",
    "wheel.power_efficiency",
];

/// One driven step's readings of the wheel, as they are summed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReadings {
    /// Horizontal force of the soil on the wheel (N).
    pub net_traction_n: f64,
    /// Horizontal force on the rim alone (N).
    pub rim_traction_n: f64,
    /// Vertical force of the soil on the wheel (N).
    pub vertical_n: f64,
    /// Drive torque (N·m).
    pub drive_torque_nm: f64,
    /// Slip 1 − v/(ω·R).
    pub slip: f64,
    /// Sinkage, local definition (m).
    pub sinkage_m: f64,
    /// Sinkage below the bed-mean surface (m).
    pub sinkage_bed_mean_m: f64,
    /// Forward speed (m/s).
    pub speed_m_s: f64,
}

/// The means of a window, checked finite ([`Steady::means`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Means {
    /// Slip and its standard deviation.
    pub slip: f64,
    /// See `slip`.
    pub slip_std: f64,
    /// Sinkage (m), local definition, and its standard deviation (m).
    pub sinkage_m: f64,
    /// See `sinkage_m`.
    pub sinkage_std_m: f64,
    /// Sinkage below the bed-mean surface (m).
    pub sinkage_bed_mean_m: f64,
    /// A single lug's thrust T (N).
    pub thrust_n: f64,
    /// A single lug's rolling resistance R (N).
    pub rolling_resistance_n: f64,
    /// A single lug's tractive force F = T − R (N).
    pub tractive_force_n: f64,
    /// F/T.
    pub tractive_efficiency: f64,
    /// Net traction (N).
    pub net_traction_n: f64,
    /// Rim traction (N).
    pub rim_traction_n: f64,
    /// Drawbar pull: the applied pull (mode `pull`) or the net traction (mode `slip`) (N).
    pub pull_n: f64,
    /// Vertical reaction (N).
    pub vertical_reaction_n: f64,
    /// Drive torque (N·m).
    pub drive_torque_nm: f64,
    /// Forward speed (m/s).
    pub speed_m_s: f64,
    /// P·v/(T_drive·ω); 0 when the drive torque is ≤ 0 (`power_defined` false).
    pub power_efficiency: f64,
    /// Whether the wheel took drive power (mean drive torque > 0), so that the power efficiency
    /// is a figure.
    pub power_defined: bool,
}

impl Means {
    /// `meaningful_figures` of the result (module docs): `None` when every figure is meaningful,
    /// else those that are, with the static phase's when the pass had one; `lug_passages` those of
    /// the window.
    pub fn meaningful_figures(&self, lug_passages: f64, static_phase: bool) -> Option<Vec<String>> {
        let partial = lug_passages < 1.0;
        if !partial && self.power_defined {
            return None;
        }
        let mut list: Vec<String> = if partial {
            MEANINGFUL_WITHOUT_A_PASSAGE
                .iter()
                .map(|f| f.to_string())
                .collect()
        } else {
            FIGURES.iter().map(|f| f.to_string()).collect()
        };
        if !partial {
            list.push("lug_forces".into());
        }
        if !self.power_defined {
            list.retain(|f| f != "wheel.power_efficiency");
        }
        if static_phase {
            list.extend([
                "static_sinkage_m".into(),
                "static_vertical_reaction_n".into(),
            ]);
        }
        Some(list)
    }
}

/// A figure that came out non-finite, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct NotFinite {
    /// Its result.json path.
    pub figure: &'static str,
    /// Why.
    pub reason: String,
}

/// Mean and standard deviation from Σx and Σx² over n samples.
pub fn mean_std(sums: [f64; 2], n: u64) -> (f64, f64) {
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let n = n as f64;
    let mean = sums[0] / n;
    let var = (sums[1] / n - mean * mean).max(0.0);
    (mean, var.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lug_at_bdc_pushed_forward_gives_pure_thrust() {
        let mut s = Steady::new();
        let alpha = -std::f64::consts::FRAC_PI_2;
        let (t, r) = s.add_lug([2.0, 0.0], alpha, 0.0);
        assert!((t - 2.0).abs() < 1e-12 && r.abs() < 1e-12);
    }

    #[test]
    fn a_lug_on_the_entry_side_pushed_up_and_back_gives_rolling_resistance_and_fx_is_t_minus_r() {
        let mut s = Steady::new();
        let phi = 30f64.to_radians();
        let alpha = phi - std::f64::consts::FRAC_PI_2;
        let f = [-1.0, 3.0];
        let (t, r) = s.add_lug(f, alpha, phi);
        assert!(r > 0.0, "radial push from the soil ahead resists: R = {r}");
        assert!((t - r - f[0]).abs() < 1e-12, "F_x = T − R");
        let d = s.distribution();
        assert_eq!(d.len(), 1);
        assert!((d[0].angle_deg - 31.0).abs() < 1e-12);
        assert!((d[0].horizontal_n + 1.0).abs() < 1e-12);
    }

    fn readings(torque: f64) -> StepReadings {
        StepReadings {
            net_traction_n: 2.0,
            rim_traction_n: 0.5,
            vertical_n: 8.0,
            drive_torque_nm: torque,
            slip: 0.3,
            sinkage_m: 0.01,
            sinkage_bed_mean_m: 0.011,
            speed_m_s: 0.2,
        }
    }

    fn wheel() -> WheelShape {
        WheelShape::new(
            0.21,
            20,
            crate::wheel::lug::LugShape::builtin("type-1").unwrap(),
        )
        .unwrap()
    }

    #[test]
    fn a_window_with_no_step_is_refused_naming_slip_as_holding_no_lug_passage() {
        let e = Steady::new().means(Some(6.0), 1.4, false).unwrap_err();
        assert_eq!(e.figure, "slip");
        assert!(
            e.reason.contains("held no step, so no lug passage"),
            "{}",
            e.reason
        );
        // a wheel dragged back is a result only if something was measured
        let e = Steady::new().means(Some(6.0), 1.4, true).unwrap_err();
        assert_eq!(e.figure, "slip");
    }

    #[test]
    fn a_window_where_no_lug_touched_the_soil_refuses_tractive_efficiency_unless_dragged_back() {
        let mut s = Steady::new();
        // no lug force: the lugs' thrust is exactly 0 N
        s.add_step(&wheel(), 0.0, &[[0.0; 2]; 20], &readings(0.3));
        let e = s.means(Some(6.0), 1.4, false).unwrap_err();
        assert_eq!(e.figure, "lug.tractive_efficiency");
        assert!(
            e.reason.contains("mean thrust") && e.reason.contains("0 N"),
            "{}",
            e.reason
        );
        let m = s.means(Some(6.0), 1.4, true).unwrap();
        assert_eq!(
            m.tractive_efficiency, 0.0,
            "documented value of a short dragged-back pass"
        );
    }

    #[test]
    fn a_wheel_that_takes_no_drive_power_has_power_efficiency_0_and_not_among_its_figures() {
        let mut lugs = [[0.0; 2]; 20];
        lugs[0] = [3.0, 0.0]; // lug 0 at bottom dead centre pushed forward: pure thrust
        let mut s = Steady::new();
        for _ in 0..20_000 {
            s.add_step(&wheel(), 0.0, &lugs, &readings(-0.25));
        }
        let m = s.means(None, 1.4, false).unwrap();
        assert_eq!((m.power_efficiency, m.power_defined), (0.0, false));
        // 20,000 steps of 1e-4 s at 1.4 rad/s: 8.9 passages, so only the power is left out
        let f = m.meaningful_figures(s.lug_passages(1e-4, 1.4, 0.1 * std::f64::consts::PI), false);
        let f = f.unwrap();
        assert!(!f.iter().any(|f| f == "wheel.power_efficiency"));
        assert!(
            f.iter().any(|f| f == "lug.tractive_efficiency") && f.iter().any(|f| f == "lug_forces")
        );
        assert_eq!(f.len(), FIGURES.len());
        let mut s = Steady::new();
        s.add_step(&wheel(), 0.0, &lugs, &readings(0.25));
        let m = s.means(Some(6.0), 1.4, false).unwrap();
        // P·v/(T·ω) = 6·0.2/(0.25·1.4)
        assert!((m.power_efficiency - 6.0 * 0.2 / (0.25 * 1.4)).abs() < 1e-12);
        assert!((m.thrust_n - 3.0).abs() < 1e-12 && (m.tractive_efficiency - 1.0).abs() < 1e-12);
        assert_eq!(
            m.meaningful_figures(8.9, false),
            None,
            "every figure meaningful"
        );
        let f = m.meaningful_figures(0.5, true).unwrap();
        assert!(!f.iter().any(|f| f.starts_with("lug")), "{f:?}");
        assert!(f.iter().any(|f| f == "static_sinkage_m"));
    }

    #[test]
    fn lug_passages_are_the_windows_turn_over_the_pitch() {
        let mut s = Steady::new();
        for _ in 0..10 {
            s.add_step(&wheel(), 0.0, &[[0.0; 2]; 20], &readings(0.3));
        }
        // 10 steps of 1e-3 s at π/10 rad/s over a pitch of π/10: 0.01 passage
        let p = s.lug_passages(
            1e-3,
            std::f64::consts::PI / 10.0,
            std::f64::consts::PI / 10.0,
        );
        assert!((p - 0.01).abs() < 1e-12, "{p}");
    }

    #[test]
    fn mean_and_standard_deviation_of_sums() {
        let (m, s) = mean_std([6.0, 14.0], 3); // 1, 2, 3
        assert!((m - 2.0).abs() < 1e-12);
        assert!((s - (2.0f64 / 3.0).sqrt()).abs() < 1e-12);
    }
}
