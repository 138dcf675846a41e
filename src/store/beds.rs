//! Settled beds shared through the database, so that a worker on another machine finds a bed that
//! one worker has settled instead of settling it again. A row is the core's versioned binary of
//! the settled world (postcard, ~0.1–1 MB), keyed by the SHA-256 (hex) of the bed spec's canonical
//! JSON, and is written once.
//!
//! Settling the same bed twice at the same moment is avoided on PostgreSQL by a session-level
//! advisory lock on the key ([`lock_settling`]): the second worker waits for the first, then
//! finds its row. The lock lives on a connection of its own, so it is released when the holder
//! says so or when its process dies and the connection drops. On SQLite (one machine) the lock is
//! the caller's, in process ([`crate::queue::beds`]).

use sqlx::postgres::PgConnection;
use sqlx::{Connection, Row};

use super::{on_backend, Store, StoreError};

/// The stored bytes of the bed of `key`.
pub async fn get(store: &Store, key: &str) -> Result<Option<Vec<u8>>, StoreError> {
    Ok(on_backend!(store, pool => {
        sqlx::query("SELECT bytes FROM beds WHERE spec_hash = $1")
            .bind(key)
            .fetch_optional(pool)
            .await?
            .map(|r| r.try_get::<Vec<u8>, _>(0))
            .transpose()?
    }))
}

/// Stores the bed of `key` unless one is there; true if this call stored it.
pub async fn put(store: &Store, key: &str, bytes: &[u8]) -> Result<bool, StoreError> {
    Ok(on_backend!(store, pool => {
        sqlx::query("INSERT INTO beds (spec_hash, bytes) VALUES ($1, $2) ON CONFLICT DO NOTHING")
            .bind(key)
            .bind(bytes)
            .execute(pool)
            .await?
            .rows_affected()
            == 1
    }))
}

/// Whether a bed of `key` is stored.
pub async fn exists(store: &Store, key: &str) -> Result<bool, StoreError> {
    Ok(on_backend!(store, pool => {
        sqlx::query_scalar::<_, i64>("SELECT COUNT(*) FROM beds WHERE spec_hash = $1")
            .bind(key)
            .fetch_one(pool)
            .await?
            > 0
    }))
}

/// The right to settle one bed, across the cluster (PostgreSQL) or nothing (SQLite).
pub struct SettleLock {
    conn: Option<PgConnection>,
    id: i64,
}

/// The advisory lock id of a bed key: its first 16 hex digits as a signed 64-bit number.
fn lock_id(key: &str) -> i64 {
    u64::from_str_radix(key.get(..16).unwrap_or(key), 16).unwrap_or(0) as i64
}

/// Waits until no other worker is settling the bed of `key`, and takes the right to.
pub async fn lock_settling(store: &Store, key: &str) -> Result<SettleLock, StoreError> {
    let id = lock_id(key);
    let Some(pool) = store.postgres() else {
        return Ok(SettleLock { conn: None, id });
    };
    let mut conn = pool.acquire().await?.detach();
    sqlx::query("SELECT pg_advisory_lock($1)")
        .bind(id)
        .execute(&mut conn)
        .await?;
    Ok(SettleLock {
        conn: Some(conn),
        id,
    })
}

impl SettleLock {
    /// Gives the right back. (Dropping the lock without this closes its connection, which
    /// releases it too.)
    pub async fn release(self) -> Result<(), StoreError> {
        if let Some(mut conn) = self.conn {
            sqlx::query("SELECT pg_advisory_unlock($1)")
                .bind(self.id)
                .execute(&mut conn)
                .await?;
            conn.close().await?;
        }
        Ok(())
    }
}
