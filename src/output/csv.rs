//! CSV exports of a run: the lug force distribution and the time series.

use std::fmt::Write as _;

use crate::wheel::run::RunResult;

/// The lug force distribution as CSV, one row per angle band.
pub fn lug_forces_csv(r: &RunResult) -> String {
    let mut s = String::from(
        "angle_deg,radial_n,tangential_n,horizontal_n,vertical_n,thrust_n,rolling_resistance_n,samples\n",
    );
    for b in &r.lug_forces {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{}",
            b.angle_deg,
            b.radial_n,
            b.tangential_n,
            b.horizontal_n,
            b.vertical_n,
            b.thrust_n,
            b.rolling_resistance_n,
            b.samples
        );
    }
    s
}

/// The time series as CSV.
pub fn time_series_csv(r: &RunResult) -> String {
    let mut s = String::from(
        "time_s,x_m,y_m,speed_m_s,slip,sinkage_m,net_traction_n,vertical_n,drive_torque_nm\n",
    );
    for p in &r.time_series {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{}",
            p.time_s,
            p.x_m,
            p.y_m,
            p.speed_m_s,
            p.slip,
            p.sinkage_m,
            p.net_traction_n,
            p.vertical_n,
            p.drive_torque_nm
        );
    }
    s
}
