//! Typed rows and the indexed condition columns, on each backend (a SQLite file, since these tests
//! write raw rows through a second connection, and a fresh PostgreSQL database when
//! `LUGDEM_TEST_POSTGRES_URL` is set): a renamed or missing field is a Corrupt error naming the
//! row, never a NaN; the comparison selects only the matching condition; the migration back-fills
//! the condition of rows written before it.

use std::path::Path;
use std::time::Duration;

use lugdem::store::comparison::{self, Condition};
use lugdem::store::lease::{self, LeaseTerms};
use lugdem::store::{jobs, Status, Store, StoreError};
use lugdem::wheel::spec::{preset, Scenario};
use serde_json::Value;

use crate::each_backend;

/// The database of `url`, with SQLite as a file in `dir` rather than in memory (raw writes need a
/// second connection to it).
fn on_file(url: &str, dir: &Path) -> String {
    if url.starts_with("sqlite:") {
        format!("sqlite:{}", dir.join("lugdem.db").display())
    } else {
        url.to_string()
    }
}

/// Runs `sql` on the database at `url` through a connection of its own.
async fn raw(url: &str, sql: &str) {
    if url.starts_with("sqlite:") {
        let opts: sqlx::sqlite::SqliteConnectOptions = url.parse().unwrap();
        let pool = sqlx::SqlitePool::connect_with(opts.create_if_missing(true))
            .await
            .unwrap();
        sqlx::raw_sql(sqlx::AssertSqlSafe(sql.to_owned()))
            .execute(&pool)
            .await
            .unwrap();
        pool.close().await;
    } else {
        let pool = sqlx::PgPool::connect(url).await.unwrap();
        sqlx::raw_sql(sqlx::AssertSqlSafe(sql.to_owned()))
            .execute(&pool)
            .await
            .unwrap();
        pool.close().await;
    }
}

/// The condition columns of job `id`, as text (`preset|mode|load|pull|slip|seed`).
async fn condition_columns(url: &str, id: i64) -> String {
    let sql = "SELECT preset || '|' || mode || '|' || CAST(vertical_load_n AS TEXT) || '|' || \
               CAST(pull_n AS TEXT) || '|' || CAST(slip AS TEXT) || '|' || CAST(seed AS TEXT) \
               FROM jobs WHERE id = $1";
    if url.starts_with("sqlite:") {
        let pool = sqlx::SqlitePool::connect(url).await.unwrap();
        let s = sqlx::query_scalar(sql)
            .bind(id)
            .fetch_one(&pool)
            .await
            .unwrap();
        pool.close().await;
        s
    } else {
        let pool = sqlx::PgPool::connect(url).await.unwrap();
        let s = sqlx::query_scalar(sql)
            .bind(id)
            .fetch_one(&pool)
            .await
            .unwrap();
        pool.close().await;
        s
    }
}

fn scenario(load: f64, pull: f64) -> Scenario {
    preset("quick-standard")
        .unwrap()
        .modified(|s| {
            s.wheel.vertical_load_n = load;
            s.wheel.pull_n = pull;
        })
        .unwrap()
}

/// A result.json for `scenario` (the recorded quick-standard one, its inputs replaced), with
/// `marker` as its tractive efficiency so a test can tell the results apart.
fn result_json(scenario: &Scenario, marker: f64) -> String {
    let text = std::fs::read_to_string("tests/fixtures/golden/quick-standard.result.json").unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    v["inputs"] = serde_json::to_value(scenario).unwrap();
    v["lug"]["tractive_efficiency"] = marker.into();
    v.to_string()
}

/// Submits, claims and finishes `scenario` of lug `lug_id` with a result marked `marker`.
async fn done_job(store: &Store, scenario: &Scenario, lug_id: i64, marker: f64) -> i64 {
    let (job, _) = jobs::submit(store, scenario, lug_id).await.unwrap();
    let terms = LeaseTerms::new("t", Duration::from_secs(60));
    let c = jobs::claim_next(store, &terms).await.unwrap().unwrap();
    assert_eq!(c.job.id, job.id);
    let json = result_json(scenario, marker);
    assert!(jobs::finish(store, c.job.id, c.attempt, &json, "csv")
        .await
        .unwrap());
    job.id
}

each_backend!(
    the_comparison_selects_only_the_matching_load_and_pull,
    |url| async move {
        let dir = tempfile::tempdir().unwrap();
        let url = on_file(url, dir.path());
        {
            let store = Store::open(&url).await.unwrap();
            // two loads × two pulls for lug 1, and the matching condition for lug 2 twice (the later
            // one wins)
            let mut want = None;
            for (i, (load, pull)) in [(8.0, 2.0), (8.0, 6.0), (12.0, 2.0), (12.0, 6.0)]
                .into_iter()
                .enumerate()
            {
                let id = done_job(&store, &scenario(load, pull), 1, i as f64 / 10.0).await;
                if (load, pull) == (12.0, 2.0) {
                    want = Some(id);
                }
            }
            let older = scenario(12.0, 2.0).with_seed(7);
            done_job(&store, &older, 2, 0.9).await;
            let newer = scenario(12.0, 2.0).with_seed(8);
            let newer_id = done_job(&store, &newer, 2, 0.8).await;
            // a queued job of the condition is not compared
            jobs::submit(&store, &scenario(12.0, 2.0).with_seed(9), 3)
                .await
                .unwrap();

            let cond = Condition {
                preset: Some("quick-standard".into()),
                vertical_load_n: Some(12.0),
                pull_n: Some(2.0),
            };
            let rows = comparison::latest_done(&store, &cond).await.unwrap();
            let got: Vec<(i64, i64, f64)> = rows
                .iter()
                .map(|r| (r.lug_id, r.id, r.result.lug.tractive_efficiency))
                .collect();
            assert_eq!(
                got,
                vec![(1, want.unwrap(), 0.2), (2, newer_id, 0.8)],
                "{url}"
            );
            assert_eq!(rows[0].result.inputs.wheel.vertical_load_n, 12.0);

            let other_preset = Condition {
                preset: Some("quick-linear".into()),
                ..cond.clone()
            };
            assert!(comparison::latest_done(&store, &other_preset)
                .await
                .unwrap()
                .is_empty());
            let any_load = Condition {
                vertical_load_n: None,
                ..cond.clone()
            };
            // lug 1: the latest of (8, 2) and (12, 2)
            let rows = comparison::latest_done(&store, &any_load).await.unwrap();
            assert_eq!(rows.len(), 2, "{url}");
            assert_eq!(rows[0].result.lug.tractive_efficiency, 0.2);
            store.close().await;
        }
    }
);

each_backend!(
    a_stored_row_with_a_renamed_field_is_corrupt_not_a_nan,
    |url| async move {
        let dir = tempfile::tempdir().unwrap();
        let url = on_file(url, dir.path());
        {
            let store = Store::open(&url).await.unwrap();
            let done = done_job(&store, &scenario(8.0, 2.0), 1, 0.5).await;
            let (queued, _) = jobs::submit(&store, &scenario(8.0, 3.0), 1).await.unwrap();
            // a renamed field in a scenario, and a result without its slip
            raw(
                &url,
                &format!(
                    "UPDATE jobs SET scenario = REPLACE(scenario, '\"pull_n\"', '\"pul_n\"') \
                 WHERE id = {}",
                    queued.id
                ),
            )
            .await;
            raw(
                &url,
                &format!(
                    "UPDATE results SET result = REPLACE(result, '\"slip\":', '\"slip_ratio\":') \
                 WHERE job_id = {done}"
                ),
            )
            .await;

            let corrupt = |r: Result<_, StoreError>, id: i64| match r {
                Err(StoreError::Corrupt(m)) => assert!(m.contains(&format!("job {id}")), "{m}"),
                Err(e) => panic!("{url}: {e}"),
                Ok(_) => panic!("{url}: job {id} read back"),
            };
            corrupt(jobs::get(&store, queued.id).await.map(|_| ()), queued.id);
            corrupt(jobs::list(&store, None, None).await.map(|_| ()), queued.id);
            corrupt(jobs::run_result(&store, done).await.map(|_| ()), done);
            let all = Condition::default();
            corrupt(
                comparison::latest_done(&store, &all).await.map(|_| ()),
                done,
            );
            // a worker claiming the unreadable job fails it (it would fail every worker) and goes on
            let terms = LeaseTerms::new("w", Duration::from_secs(60));
            corrupt(
                jobs::claim_next(&store, &terms).await.map(|_| ()),
                queued.id,
            );
            assert!(jobs::claim_next(&store, &terms).await.unwrap().is_none());
            assert_eq!(lease::queued_count(&store, &jobs::TABLE).await.unwrap(), 0);
            // its row now reads (the renamed field is still there): only the status is checked
            raw(
                &url,
                &format!(
                    "UPDATE jobs SET scenario = REPLACE(scenario, '\"pul_n\"', '\"pull_n\"') \
                 WHERE id = {}",
                    queued.id
                ),
            )
            .await;
            let failed = jobs::get(&store, queued.id).await.unwrap().unwrap();
            assert_eq!(failed.status, Status::Failed, "{url}");
            assert!(failed.error.unwrap().contains("pul_n"));
            store.close().await;
        }
    }
);

/// Copies the first `n` migrations of `backend` to a folder of their own.
fn first_migrations(backend: &str, n: usize, into: &Path) {
    let mut files: Vec<_> = std::fs::read_dir(Path::new("migrations").join(backend))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    for f in &files[..n] {
        std::fs::copy(f, into.join(f.file_name().unwrap())).unwrap();
    }
}

each_backend!(
    the_migration_back_fills_the_condition_of_older_rows,
    |url| async move {
        let dir = tempfile::tempdir().unwrap();
        let url = on_file(url, dir.path());
        {
            // the schema before the condition columns, and a job written by that version
            let (backend, before) = if url.starts_with("sqlite:") {
                ("sqlite", 4)
            } else {
                ("postgres", 2)
            };
            let old = tempfile::tempdir().unwrap();
            first_migrations(backend, before, old.path());
            let migrator = sqlx::migrate::Migrator::new(old.path()).await.unwrap();
            let spec = scenario(11.5, 4.25).with_seed(42);
            let json = serde_json::to_string(&spec).unwrap().replace('\'', "''");
            let insert = format!(
                "INSERT INTO lugs (name, vertices_m) VALUES ('old', '[]'); \
             INSERT INTO jobs (spec_hash, scenario, lug_id) VALUES ('h', '{json}', \
             (SELECT id FROM lugs WHERE name = 'old'))"
            );
            if backend == "sqlite" {
                let opts: sqlx::sqlite::SqliteConnectOptions = url.parse().unwrap();
                let pool = sqlx::SqlitePool::connect_with(opts.create_if_missing(true))
                    .await
                    .unwrap();
                migrator.run(&pool).await.unwrap();
                pool.close().await;
            } else {
                let pool = sqlx::PgPool::connect(&url).await.unwrap();
                migrator.run(&pool).await.unwrap();
                pool.close().await;
            }
            raw(&url, &insert).await;

            // this version opens it: the rest of the migrations run, the back-fill among them
            let store = Store::open(&url).await.unwrap();
            let id = jobs::list(&store, None, None).await.unwrap()[0].id;
            assert_eq!(
                condition_columns(&url, id).await,
                "quick-standard|pull|11.5|4.25|0.2|42",
                "{url}"
            );
            // and the comparison finds it by its back-filled condition once done
            let terms = LeaseTerms::new("t", Duration::from_secs(60));
            let c = jobs::claim_next(&store, &terms).await.unwrap().unwrap();
            let json = result_json(&spec, 0.3);
            assert!(jobs::finish(&store, id, c.attempt, &json, "")
                .await
                .unwrap());
            let cond = Condition {
                preset: Some("quick-standard".into()),
                vertical_load_n: Some(11.5),
                pull_n: Some(4.25),
            };
            let rows = comparison::latest_done(&store, &cond).await.unwrap();
            assert_eq!(rows.iter().map(|r| r.id).collect::<Vec<_>>(), vec![id]);
            store.close().await;
        }
    }
);
