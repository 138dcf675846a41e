//! The SQLite store: lug sections, jobs and results (sqlx, schema in `migrations/sqlite/`, applied
//! at start). WAL journal and a busy timeout, so readers never block the writing worker.
//!
//! Every write that spans rows runs in one transaction: a failure leaves no half-written row.

pub mod jobs;
pub mod lugs;
pub mod sweeps;

use std::str::FromStr;
use std::time::Duration;

use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqlitePoolOptions};
use sqlx::SqlitePool;
use thiserror::Error;

/// Errors of the store.
#[derive(Debug, Error)]
pub enum StoreError {
    /// The database said no.
    #[error("database: {0}")]
    Db(#[from] sqlx::Error),
    /// A migration failed.
    #[error("migration: {0}")]
    Migrate(#[from] sqlx::migrate::MigrateError),
    /// A stored JSON column did not parse (a bug or a foreign write).
    #[error("corrupt row: {0}")]
    Corrupt(String),
    /// A unique name is taken.
    #[error("{0} already exists")]
    Conflict(String),
}

/// The store: a connection pool.
#[derive(Debug, Clone)]
pub struct Store {
    pool: SqlitePool,
}

impl Store {
    /// Opens (creating if needed) the database at `url` (`sqlite:lugdem.db`, `sqlite::memory:`),
    /// applies the migrations and makes sure the built-in lugs exist.
    pub async fn open(url: &str) -> Result<Store, StoreError> {
        let memory = url.contains(":memory:");
        let options = SqliteConnectOptions::from_str(url)?
            .create_if_missing(true)
            .journal_mode(if memory {
                SqliteJournalMode::Memory
            } else {
                SqliteJournalMode::Wal
            })
            .busy_timeout(Duration::from_secs(5))
            .foreign_keys(true);
        // an in-memory database lives as long as its one connection
        let pool = if memory {
            SqlitePoolOptions::new()
                .min_connections(1)
                .max_connections(1)
                .idle_timeout(None)
                .max_lifetime(None)
                .connect_with(options)
                .await?
        } else {
            SqlitePoolOptions::new()
                .max_connections(8)
                .connect_with(options)
                .await?
        };
        sqlx::migrate!("./migrations/sqlite").run(&pool).await?;
        let store = Store { pool };
        lugs::ensure_builtins(&store).await?;
        Ok(store)
    }

    /// The pool, for the store's own modules.
    pub(crate) fn pool(&self) -> &SqlitePool {
        &self.pool
    }
}
