//! Leases: how queued work is claimed, held and handed back, for any table of queued work (jobs
//! today; any later table with the same columns: `id`, `status`, `progress`, `error`,
//! `started_at`, `finished_at`, `attempt`, `lease_expires_ms`, `claimed_by`).
//!
//! **The rule.** A row is claimable when it is `queued`, or `running` with a lease that ran out
//! (`lease_expires_ms` < now, by the database's clock, the one clock every machine shares). A
//! claim sets `running`, adds one to `attempt` and gives the claimer a lease of `duration`:
//!
//! ```sql
//! UPDATE jobs SET status = 'running', progress = 0, started_at = <now>,
//!        attempt = attempt + 1, lease_expires_ms = <now_ms> + $1, claimed_by = $2
//!  WHERE id = (SELECT id FROM jobs
//!               WHERE status = 'queued'
//!                  OR (status = 'running' AND COALESCE(lease_expires_ms, 0) < <now_ms>)
//!               ORDER BY id LIMIT 1 FOR UPDATE SKIP LOCKED)   -- SKIP LOCKED on PostgreSQL only
//! RETURNING …, attempt
//! ```
//!
//! One statement: two claimers never get the same row (PostgreSQL: the row lock, and concurrent
//! claimers skip locked rows instead of queueing behind them; SQLite: one writer at a time). The
//! holder renews its lease every quarter of its duration while it works; a holder that dies
//! (SIGKILL, a vanished machine) stops renewing, and the row is claimable again once the lease
//! runs out. `COALESCE` makes a running row without a lease (left by a version before leases)
//! claimable at once.
//!
//! **Fencing.** `attempt` is the holder's token: renewing, progress, finishing, failing and
//! releasing all say `WHERE id = $1 AND attempt = $2 AND status = 'running'`, so a slow holder
//! that comes back after its lease was taken over changes nothing. Its late result is refused.
//!
//! **Poison work.** A row whose holders died `max_attempts` times is marked failed instead of
//! claimed again, so one job that kills its workers cannot take the cluster down with it.

use std::time::Duration;

use sqlx::postgres::PgRow;
use sqlx::sqlite::SqliteRow;
use sqlx::FromRow;

use super::{on_backend, Sql, Store, StoreError};

/// How many claims a row may have before it is given up on.
pub const MAX_ATTEMPTS: i64 = 5;

/// What a claimer asks for: who it is and for how long.
#[derive(Debug, Clone)]
pub struct LeaseTerms {
    /// Who holds the lease (`host:pid/worker`), shown in the job.
    pub holder: String,
    /// How long the lease lasts without renewal.
    pub duration: Duration,
}

impl LeaseTerms {
    /// Terms for `holder` for `duration`.
    pub fn new(holder: impl Into<String>, duration: Duration) -> LeaseTerms {
        LeaseTerms {
            holder: holder.into(),
            duration,
        }
    }

    /// The lease in milliseconds (at least 1).
    pub fn millis(&self) -> i64 {
        (self.duration.as_millis() as i64).max(1)
    }

    /// How often a holder renews: a quarter of the lease, so three renewals may fail (a slow
    /// database, a network blip) before the lease runs out.
    pub fn renew_every(&self) -> Duration {
        self.duration / 4
    }
}

/// `host:pid`, naming this process among a cluster's workers.
pub fn process_name() -> String {
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "localhost".into());
    format!("{host}:{}", std::process::id())
}

/// The claim statement of `$table`, returning `$columns` (which must include `attempt`).
macro_rules! claim_sql {
    ($table:literal, $($columns:tt)+) => {
        $crate::store::sql!(
            "UPDATE ", $table, " SET status = 'running', progress = 0, started_at = ", now!(),
            ", attempt = attempt + 1, lease_expires_ms = ", now_ms!(), " + $1, claimed_by = $2
             WHERE id = (SELECT id FROM ", $table,
            " WHERE status = 'queued' OR (status = 'running' AND COALESCE(lease_expires_ms, 0) < ",
            now_ms!(), ") ORDER BY id LIMIT 1 ", skip_locked!(), ") RETURNING ", $($columns)+
        )
    };
}
pub(crate) use claim_sql;

/// The statement failing `$table`'s rows whose lease ran out after `$1` attempts, with message `$2`.
macro_rules! abandon_sql {
    ($table:literal) => {
        $crate::store::sql!(
            "UPDATE ",
            $table,
            " SET status = 'failed', error = $2, finished_at = ",
            now!(),
            ", lease_expires_ms = NULL WHERE status = 'running' AND attempt >= $1
               AND COALESCE(lease_expires_ms, 0) < ",
            now_ms!()
        )
    };
}
pub(crate) use abandon_sql;

/// The statement renewing the lease of row `$1`, attempt `$2`, for `$3` ms.
macro_rules! renew_sql {
    ($table:literal) => {
        $crate::store::sql!(
            "UPDATE ",
            $table,
            " SET lease_expires_ms = ",
            now_ms!(),
            " + $3 WHERE id = $1 AND attempt = $2 AND status = 'running'"
        )
    };
}
pub(crate) use renew_sql;

/// The statement handing row `$1`, attempt `$2`, back to the queue (a worker shutting down).
macro_rules! release_sql {
    ($table:literal) => {
        $crate::store::sql!(
            "UPDATE ",
            $table,
            " SET status = 'queued', progress = 0, started_at = NULL,
                lease_expires_ms = NULL, claimed_by = NULL
              WHERE id = $1 AND attempt = $2 AND status = 'running'"
        )
    };
}
pub(crate) use release_sql;

/// The statement recording progress `$3` of row `$1`, attempt `$2`.
macro_rules! progress_sql {
    ($table:literal) => {
        $crate::store::sql!(
            "UPDATE ",
            $table,
            " SET progress = $3 WHERE id = $1 AND attempt = $2 AND status = 'running'"
        )
    };
}
pub(crate) use progress_sql;

/// The statement failing row `$1`, attempt `$2`, with message `$3`.
macro_rules! fail_sql {
    ($table:literal) => {
        $crate::store::sql!(
            "UPDATE ",
            $table,
            " SET status = 'failed', error = $3, lease_expires_ms = NULL,
                finished_at = ",
            now!(),
            " WHERE id = $1 AND attempt = $2 AND status = 'running'"
        )
    };
}
pub(crate) use fail_sql;

/// Fails the rows abandoned [`MAX_ATTEMPTS`] times, then claims the oldest claimable row.
pub(crate) async fn claim<R>(
    store: &Store,
    abandon: &Sql,
    claim: &Sql,
    terms: &LeaseTerms,
) -> Result<Option<R>, StoreError>
where
    R: for<'r> FromRow<'r, SqliteRow> + for<'r> FromRow<'r, PgRow> + Send + Unpin,
{
    let message = format!(
        "abandoned after {MAX_ATTEMPTS} attempts: each time its worker stopped renewing its lease \
         (killed, out of memory, or its machine vanished)"
    );
    let (abandon, claim) = (abandon.pick(store), claim.pick(store));
    let row = on_backend!(store, pool => {
        sqlx::query(abandon)
            .bind(MAX_ATTEMPTS)
            .bind(&message)
            .execute(pool)
            .await?;
        sqlx::query_as::<_, R>(claim)
            .bind(terms.millis())
            .bind(&terms.holder)
            .fetch_optional(pool)
            .await?
    });
    Ok(row)
}

/// Runs a fenced statement (`$1` = id, `$2` = attempt, then `extra`); true if it changed the row,
/// that is if `attempt` still holds it.
pub(crate) async fn fenced(
    store: &Store,
    sql: &Sql,
    id: i64,
    attempt: i64,
    extra: Extra<'_>,
) -> Result<bool, StoreError> {
    let sql = sql.pick(store);
    let n = on_backend!(store, pool => {
        let q = sqlx::query(sql).bind(id).bind(attempt);
        let q = match extra {
            Extra::None => q,
            Extra::Millis(ms) => q.bind(ms),
            Extra::Fraction(f) => q.bind(f),
            Extra::Text(t) => q.bind(t),
        };
        q.execute(pool).await?.rows_affected()
    });
    Ok(n == 1)
}

/// The third parameter of a fenced statement.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Extra<'a> {
    None,
    Millis(i64),
    Fraction(f64),
    Text(&'a str),
}
