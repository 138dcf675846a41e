//! Waking idle workers when jobs are queued. In one process (SQLite, or `lugdem serve` with its
//! own workers) the API fires a [`Notify`]. Across machines, PostgreSQL delivers a `NOTIFY
//! lugdem_jobs` sent in the transaction that queued the jobs; [`listen`] turns it into the same
//! [`Notify`]. Idle workers also look at the queue every few seconds ([`IDLE_POLL`]), which covers
//! a notification lost while the listener reconnects (sqlx's listener reconnects by itself when
//! the database restarts).

use std::sync::Arc;
use std::time::Duration;

use sqlx::postgres::PgListener;
use tokio::sync::Notify;

use crate::store::{Store, JOBS_CHANNEL};

/// How long an idle worker sleeps at most before looking at the queue again.
pub const IDLE_POLL: Duration = Duration::from_secs(2);

/// On PostgreSQL, spawns a task that wakes `wake`'s waiters on each job notification; on SQLite,
/// nothing (the API wakes the workers of its own process).
pub fn listen(store: &Store, wake: Arc<Notify>) {
    let Some(pool) = store.postgres().cloned() else {
        return;
    };
    tokio::spawn(async move {
        while !pool.is_closed() {
            let mut listener = match PgListener::connect_with(&pool).await {
                Ok(l) => l,
                Err(e) => {
                    tracing::warn!("LISTEN {JOBS_CHANNEL}: {e}; polling until it is back");
                    tokio::time::sleep(IDLE_POLL).await;
                    continue;
                }
            };
            if let Err(e) = listener.listen(JOBS_CHANNEL).await {
                tracing::warn!("LISTEN {JOBS_CHANNEL}: {e}");
                tokio::time::sleep(IDLE_POLL).await;
                continue;
            }
            loop {
                match listener.recv().await {
                    Ok(_) => wake.notify_waiters(),
                    Err(_) if pool.is_closed() => return,
                    Err(e) => {
                        tracing::warn!("waiting for {JOBS_CHANNEL}: {e}");
                        tokio::time::sleep(IDLE_POLL).await;
                        break;
                    }
                }
            }
        }
    });
}
