//! Whether a finished pass is a measurement of a wheel on soil, judged before it is called done.
//!
//! A pass can run to its end and give finite figures while measuring something else: the
//! wheel's lugs on the bin's rigid floor, or discs held in the bin only by the walls' last-resort
//! stop. Such a pass is a result (it is stored, its files are written), but it is flagged in
//! result.json's `unsound` and kept out of comparisons and objectives the way a pass with a
//! non-finite figure is. Every sound pass of the presets has neither flag.
//!
//! * **Near the floor** (`near_floor`): the lowest point of the wheel — its rim less nothing, its
//!   lug tips at the outer radius R_out — came within [`FLOOR_LAYERS`] layers of the largest discs
//!   of the floor during the driven phase, y_C − R_out < 2·[`FLOOR_LAYERS`]·r_max. That is the
//!   same soil [`super::bounds`] asks a bed to have under a lug at zero sinkage: with less, the lug
//!   tip presses the floor through the discs, the reaction is the floor's, and sinkage stops
//!   growing with the load (issue 26: 46.6 mm on a 50 mm bed at 401 N, F/T −1.59, judged steady).
//! * **Wall stops** (`wall_stops`): a disc was stopped by a wall's last-resort stop during the pass
//!   ([`crate::dem::walls`]): something pressed it harder than the wall's spring holds, so momentum
//!   was lost that no contact law accounts for. A sound pass has none (the same bad pass: 90,106).

use serde::{Deserialize, Serialize};

/// Layers of the largest discs that must stay between the wheel's lowest point and the floor.
pub const FLOOR_LAYERS: f64 = super::bounds::MIN_LAYERS_UNDER_LUG;

/// Why a pass is not a measurement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Unsound {
    /// The wheel's lowest point came near the floor.
    NearFloor {
        /// Least height of the wheel's lowest point above the floor in the driven phase (m).
        lowest_m: f64,
        /// The least height of a sound pass, 2·[`FLOOR_LAYERS`]·r_max (m).
        needed_m: f64,
    },
    /// Discs stopped by the walls' last-resort stop.
    WallStops {
        /// Stops during the pass.
        count: u64,
    },
}

impl Unsound {
    /// What is wrong in a few words, for a table's cell: `38 wall stops`, `wheel 3.1 mm above
    /// the floor`.
    pub fn short(&self) -> String {
        match self {
            Unsound::NearFloor { lowest_m, .. } => {
                format!("wheel {:.1} mm above the floor", lowest_m * 1e3)
            }
            Unsound::WallStops { count } => format!("{count} wall stops"),
        }
    }

    /// What is wrong, for people.
    pub fn message(&self) -> String {
        match self {
            Unsound::NearFloor { lowest_m, needed_m } => format!(
                "the wheel reached {:.1} mm above the bin's floor (a sound pass keeps {:.1} mm, \
                 {FLOOR_LAYERS} layers of the largest discs): its lugs pressed the floor, not the \
                 soil; use a deeper bed (more discs or `soil.fill_height_m`) or a lighter load",
                lowest_m * 1e3,
                needed_m * 1e3
            ),
            Unsound::WallStops { count } => format!(
                "{count} discs were stopped at a wall during the pass: something pressed them \
                 through the wall's spring (a load the bed cannot carry, or a wheel against a wall)"
            ),
        }
    }
}

/// The judgement of a pass whose wheel's lowest point came down to `lowest_m` above the floor,
/// with discs of largest radius `r_max_m` and `wall_stops` stops: None when it is sound.
pub fn judge(lowest_m: f64, r_max_m: f64, wall_stops: u64) -> Option<Vec<Unsound>> {
    let needed_m = 2.0 * FLOOR_LAYERS * r_max_m;
    let mut flags = Vec::new();
    if lowest_m < needed_m {
        flags.push(Unsound::NearFloor { lowest_m, needed_m });
    }
    if wall_stops > 0 {
        flags.push(Unsound::WallStops { count: wall_stops });
    }
    (!flags.is_empty()).then_some(flags)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wheel_two_layers_above_the_floor_with_no_wall_stop_is_sound() {
        // quick beds: r_max 2.5 mm, a sound pass's lug tips 24.8 mm above the floor
        assert_eq!(judge(0.0248, 0.0025, 0), None);
        assert_eq!(judge(0.0100, 0.0025, 0), None, "exactly two layers");
    }

    #[test]
    fn a_wheel_on_the_floor_and_stopped_discs_are_both_named() {
        let flags = judge(-0.017, 0.0025, 90_106).unwrap();
        assert_eq!(
            flags,
            vec![
                Unsound::NearFloor {
                    lowest_m: -0.017,
                    needed_m: 0.01
                },
                Unsound::WallStops { count: 90_106 }
            ]
        );
        assert!(
            flags[0].message().contains("-17.0 mm above"),
            "{}",
            flags[0].message()
        );
        let json = serde_json::to_value(&flags).unwrap();
        assert_eq!(
            json[1],
            serde_json::json!({"kind": "wall_stops", "count": 90106})
        );
    }
}
