//! The comparison's answer as CSV and as an HTML page.
//!
//! CSV: a table is one line per lug with the condition's key on every line (so rows pasted
//! together from several answers stay apart); the list is one line per condition. The header line
//! says which. HTML: the condition above its table (what sets it apart, its key, how many jobs
//! were left out and why), or the conditions as links to their tables.

use std::fmt::Write as _;

use super::{ComparisonAnswer, ComparisonTable};
use crate::store::comparison::ConditionInfo;

/// Header of a table's CSV.
pub const TABLE_HEADER: [&str; 11] = [
    "rank",
    "lug_id",
    "lug",
    "job_id",
    "thrust_n",
    "rolling_resistance_n",
    "tractive_force_n",
    "tractive_efficiency",
    "slip",
    "sinkage_m",
    "condition_key",
];

/// Header of the list's CSV.
pub const LIST_HEADER: [&str; 9] = [
    "condition_key",
    "description",
    "preset",
    "mode",
    "vertical_load_n",
    "pull_n",
    "slip",
    "lugs",
    "jobs",
];

/// `answer` as CSV (quoted where a field needs it).
pub fn csv(answer: &ComparisonAnswer) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
    // writing to a Vec cannot fail
    let mut put = |fields: &[String]| w.write_record(fields).expect("CSV into memory");
    match answer {
        ComparisonAnswer::Table(t) => {
            put(&TABLE_HEADER.map(String::from));
            for r in &t.rows {
                put(&[
                    r.rank.to_string(),
                    r.lug_id.to_string(),
                    r.lug.clone(),
                    r.job_id.to_string(),
                    r.thrust_n.to_string(),
                    r.rolling_resistance_n.to_string(),
                    r.tractive_force_n.to_string(),
                    r.tractive_efficiency.to_string(),
                    r.slip.to_string(),
                    r.sinkage_m.to_string(),
                    t.condition.key.clone(),
                ]);
            }
        }
        ComparisonAnswer::Conditions(l) => {
            put(&LIST_HEADER.map(String::from));
            for c in &l.conditions {
                put(&[
                    c.key.clone(),
                    c.description.clone(),
                    c.preset.clone(),
                    c.mode.clone(),
                    c.vertical_load_n.to_string(),
                    opt(c.pull_n),
                    opt(c.slip),
                    c.lugs.to_string(),
                    c.jobs.to_string(),
                ]);
            }
        }
    }
    let bytes = w.into_inner().expect("CSV into memory");
    String::from_utf8(bytes).expect("CSV of strings is UTF-8")
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

const HEAD: &str =
    "<!doctype html><html><head><meta charset=\"utf-8\"><title>lug comparison</title>\
                    </head><body><h1>Lug sections compared</h1>";

/// `answer` as an HTML page.
pub fn html(answer: &ComparisonAnswer) -> String {
    let mut s = String::from(HEAD);
    match answer {
        ComparisonAnswer::Table(t) => table_html(&mut s, t),
        ComparisonAnswer::Conditions(l) => {
            if l.conditions.is_empty() {
                s.push_str("<p>No condition has a done job yet.</p>");
            } else {
                s.push_str(
                    "<p>Lugs are compared under one condition at a time: the whole scenario but \
                     the lug and the bed seed. Choose one:</p><ul>",
                );
                for c in &l.conditions {
                    let _ = write!(
                        s,
                        "<li><a href=\"/api/comparison?condition={}&amp;format=html\">{}</a> — \
                         {} lug{}, {} done job{}</li>",
                        c.key,
                        escape(&c.description),
                        c.lugs,
                        plural(c.lugs),
                        c.jobs,
                        plural(c.jobs)
                    );
                }
                s.push_str("</ul>");
            }
        }
    }
    s.push_str("</body></html>");
    s
}

fn plural(n: i64) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

/// The heading of a condition: what sets it apart and its key.
fn condition_html(s: &mut String, c: &ConditionInfo) {
    let _ = write!(
        s,
        "<p class=\"condition\">Condition: {} <br><small>key <code>{}</code></small></p>",
        escape(&c.description),
        c.key
    );
}

fn table_html(s: &mut String, t: &ComparisonTable) {
    condition_html(s, &t.condition);
    if t.left_out > 0 {
        let _ = write!(
            s,
            "<p class=\"left-out\">{} done job{} left out: {} not all finite (a run too short \
             or unstable for a steady part).</p>",
            t.left_out,
            plural(t.left_out),
            if t.left_out == 1 {
                "its figures are"
            } else {
                "their figures are"
            }
        );
    }
    s.push_str(
        "<table border=\"1\" cellpadding=\"4\"><thead><tr><th>rank</th><th>lug</th><th>section</th>\
         <th>thrust T (N)</th><th>rolling resistance R (N)</th><th>tractive force F (N)</th>\
         <th>F/T</th><th>slip</th><th>sinkage (mm)</th></tr></thead><tbody>",
    );
    for r in &t.rows {
        let _ = write!(
            s,
            "<tr><td>{}</td><td>{}</td><td><img src=\"/api/lugs/{}/preview.svg\" width=\"160\" alt=\"\"></td>\
             <td>{:.3}</td><td>{:.3}</td><td>{:.3}</td><td>{:.0}%</td><td>{:.3}</td><td>{:.1}</td></tr>",
            r.rank,
            escape(&r.lug),
            r.lug_id,
            r.thrust_n,
            r.rolling_resistance_n,
            r.tractive_force_n,
            100.0 * r.tractive_efficiency,
            r.slip,
            r.sinkage_m * 1e3
        );
    }
    s.push_str("</tbody></table>");
}

#[cfg(test)]
mod tests {
    use super::super::{ComparisonRow, ConditionList};
    use super::*;

    fn condition(key: &str, description: &str) -> ConditionInfo {
        ConditionInfo {
            key: key.into(),
            description: description.into(),
            preset: "quick-linear".into(),
            mode: "pull".into(),
            vertical_load_n: 40.0,
            pull_n: Some(7.4),
            slip: None,
            lugs: 2,
            jobs: 3,
            left_out: 0,
        }
    }

    #[test]
    fn a_table_and_the_list_have_their_own_csv_header_and_quote_commas() {
        let t = ComparisonAnswer::Table(ComparisonTable {
            condition: condition("ab", "quick-linear, pull mode"),
            rows: vec![ComparisonRow {
                rank: 1,
                lug_id: 5,
                lug: "wedge, sharp".into(),
                job_id: 9,
                thrust_n: 1.5,
                rolling_resistance_n: 0.5,
                tractive_force_n: 1.0,
                tractive_efficiency: 0.6666,
                slip: 0.1,
                sinkage_m: 0.004,
            }],
            left_out: 1,
        });
        assert_eq!(
            csv(&t),
            "rank,lug_id,lug,job_id,thrust_n,rolling_resistance_n,tractive_force_n,\
             tractive_efficiency,slip,sinkage_m,condition_key\n\
             1,5,\"wedge, sharp\",9,1.5,0.5,1,0.6666,0.1,0.004,ab\n"
        );
        let page = html(&t);
        assert!(
            page.contains("Condition: quick-linear, pull mode"),
            "{page}"
        );
        assert!(page.contains("1 done job left out"), "{page}");
        let l = ComparisonAnswer::Conditions(ConditionList {
            conditions: vec![condition(
                "cd",
                "quick-linear, pull mode, 40 N load, 7.4 N pull",
            )],
        });
        assert_eq!(
            csv(&l),
            "condition_key,description,preset,mode,vertical_load_n,pull_n,slip,lugs,jobs\n\
             cd,\"quick-linear, pull mode, 40 N load, 7.4 N pull\",quick-linear,pull,40,7.4,,2,3\n"
        );
        assert!(html(&l).contains("<a href=\"/api/comparison?condition=cd&amp;format=html\">"));
    }
}
