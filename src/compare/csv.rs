//! `comparison.csv`: the table a design script reads, one row per lug and condition.
//!
//! Exactly the columns of [`CSV_HEADER`], in that order; ci95 is the half-width of the 95 % interval.
//! Numbers are Rust's shortest round-trip form (`{}`: `7.4`, `0.8123456789`), so a script reads back
//! the value the JSON carries; a missing interval (n < 2) or a mean of no replicate is an empty cell.

use super::{Comparison, ComparisonRow};

/// The header line of `comparison.csv`.
pub const CSV_HEADER: &str = "lug,vertical_load_n,pull_n,replicates,thrust_n_mean,thrust_n_ci95,\
rolling_resistance_n_mean,rolling_resistance_n_ci95,tractive_force_n_mean,tractive_force_n_ci95,\
tractive_efficiency_mean,tractive_efficiency_ci95,slip_mean,slip_ci95,sinkage_m_mean,sinkage_m_ci95,group";

/// A number as a cell: shortest round-trip, empty when not finite.
fn number(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        String::new()
    }
}

fn interval(h: Option<f64>) -> String {
    h.map(number).unwrap_or_default()
}

fn record(r: &ComparisonRow) -> [String; 17] {
    [
        r.lug.clone(),
        number(r.vertical_load_n),
        number(r.pull_n),
        r.replicates.to_string(),
        number(r.thrust_n_mean),
        interval(r.thrust_n_ci95),
        number(r.rolling_resistance_n_mean),
        interval(r.rolling_resistance_n_ci95),
        number(r.tractive_force_n_mean),
        interval(r.tractive_force_n_ci95),
        number(r.tractive_efficiency_mean),
        interval(r.tractive_efficiency_ci95),
        number(r.slip_mean),
        interval(r.slip_ci95),
        number(r.sinkage_m_mean),
        interval(r.sinkage_m_ci95),
        r.group.clone(),
    ]
}

/// The comparison's rows as `comparison.csv` (header line first, `\n` line ends; a lug name with a
/// comma or quote is quoted by the csv crate).
pub fn comparison_csv(c: &Comparison) -> String {
    let mut w = ::csv::WriterBuilder::new()
        .terminator(::csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    // Writing to a Vec cannot fail, and every record has the header's 17 fields.
    w.write_record(CSV_HEADER.split(','))
        .expect("write to memory");
    for row in &c.rows {
        w.write_record(record(row)).expect("write to memory");
    }
    String::from_utf8(w.into_inner().expect("flush to memory"))
        .expect("csv of UTF-8 fields is UTF-8")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compare::{compare, Figure, Replicate};

    fn replicate(lug: &str, seed: u64, f_over_t: f64) -> Replicate {
        Replicate {
            lug: lug.into(),
            vertical_load_n: 40.0,
            pull_n: 7.4,
            bed_seed: seed,
            pull_held: true,
            thrust_n: 11.5,
            rolling_resistance_n: 2.25,
            tractive_force_n: 9.25,
            tractive_efficiency: f_over_t,
            slip: 0.08,
            sinkage_m: 0.0137,
        }
    }

    #[test]
    fn comparison_csv_header_is_the_contract_line() {
        assert_eq!(
            CSV_HEADER,
            "lug,vertical_load_n,pull_n,replicates,thrust_n_mean,thrust_n_ci95,rolling_resistance_n_mean,\
             rolling_resistance_n_ci95,tractive_force_n_mean,tractive_force_n_ci95,tractive_efficiency_mean,\
             tractive_efficiency_ci95,slip_mean,slip_ci95,sinkage_m_mean,sinkage_m_ci95,group"
                .replace(' ', "")
        );
        let c = compare(&[replicate("type-1", 1, 0.8)], Figure::TractiveEfficiency);
        let csv = comparison_csv(&c);
        assert_eq!(csv.lines().next(), Some(CSV_HEADER));
        assert_eq!(CSV_HEADER.split(',').count(), 17);
    }

    /// One replicate: every interval cell is empty, the numbers are the shortest round-trip form.
    #[test]
    fn comparison_csv_writes_a_missing_ci95_as_an_empty_cell() {
        let c = compare(&[replicate("type-1", 1, 0.8)], Figure::TractiveEfficiency);
        let csv = comparison_csv(&c);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 2);
        assert_eq!(
            lines[1],
            "type-1,40,7.4,1,11.5,,2.25,,9.25,,0.8,,0.08,,0.0137,,a"
        );
    }

    #[test]
    fn comparison_csv_rows_read_back_with_their_intervals() {
        let reps: Vec<Replicate> = [0.80, 0.82, 0.81]
            .iter()
            .enumerate()
            .map(|(k, &e)| replicate("lug, \"quoted\"", k as u64, e))
            .collect();
        let c = compare(&reps, Figure::TractiveEfficiency);
        let csv = comparison_csv(&c);
        let mut reader = ::csv::Reader::from_reader(csv.as_bytes());
        let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(header.join(","), CSV_HEADER);
        let record = reader.records().next().unwrap().unwrap();
        assert_eq!(&record[0], "lug, \"quoted\"");
        assert_eq!(&record[3], "3");
        let ci: f64 = record[11].parse().unwrap();
        assert_eq!(Some(ci), c.rows[0].tractive_efficiency_ci95);
        // Equal thrust (exact in binary) over beds: s = 0, so the interval is 0, written as 0.
        assert_eq!(&record[5], "0");
    }
}
