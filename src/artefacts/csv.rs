//! CSV exports of a run: the lug force distribution and the time series, one row per record,
//! the columns named after the fields (with their units), written by the `csv` crate.

use serde::Serialize;

use crate::wheel::run::RunResult;

/// `rows` as CSV with a header line of the field names (taken from the first record, so no rows
/// give an empty text).
pub fn to_csv<'a, T: Serialize + 'a>(rows: impl IntoIterator<Item = &'a T>) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    for row in rows {
        w.serialize(row).expect("a flat record serialises to CSV");
    }
    let bytes = w.into_inner().expect("writing to memory does not fail");
    String::from_utf8(bytes).expect("CSV of UTF-8 fields is UTF-8")
}

/// The lug force distribution as CSV, one row per angle band.
pub fn lug_forces_csv(r: &RunResult) -> String {
    to_csv(&r.lug_forces)
}

/// The time series as CSV.
pub fn time_series_csv(r: &RunResult) -> String {
    to_csv(&r.time_series)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_csv_exports_have_one_named_column_per_field_and_one_row_per_record() {
        let r = crate::artefacts::recorded_result();
        let csv = lug_forces_csv(&r);
        let mut lines = csv.lines();
        assert_eq!(
            lines.next(),
            Some(
                "angle_deg,radial_n,tangential_n,horizontal_n,vertical_n,thrust_n,\
                 rolling_resistance_n,samples"
            )
        );
        assert_eq!(lines.count(), r.lug_forces.len());
        let ts = time_series_csv(&r);
        assert!(ts.starts_with(
            "time_s,x_m,y_m,speed_m_s,slip,sinkage_m,net_traction_n,vertical_n,drive_torque_nm\n"
        ));
        let first: Vec<f64> = ts
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(first[0], r.time_series[0].time_s);
        assert_eq!(first[5], r.time_series[0].sinkage_m);
    }
}
