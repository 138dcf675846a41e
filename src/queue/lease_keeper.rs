//! What keeps a claim alive while its work runs: the lease renewed every quarter lease, and the
//! progress the work reports written into its row. Both set `lost` when a fenced write finds the
//! row no longer this attempt's (cancelled, or the lease ran out and another worker took it), which
//! the running work polls to stop.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use tokio::sync::{watch, Notify};
use tokio::task::JoinHandle;

use crate::store::lease::{self, LeaseTerms, WorkTable};
use crate::store::Store;

/// Renews the lease of row `id` of `table` until aborted; sets `lost` when the row is no longer
/// this attempt's.
pub(crate) async fn keep_lease(
    store: Store,
    terms: LeaseTerms,
    table: &'static WorkTable,
    id: i64,
    attempt: i64,
    lost: Arc<AtomicBool>,
) {
    loop {
        tokio::time::sleep(terms.renew_every()).await;
        match lease::renew(&store, table, id, attempt, &terms).await {
            Ok(true) => {}
            Ok(false) => {
                tracing::warn!(
                    table = table.name,
                    id,
                    attempt,
                    "lease lost (cancelled or taken over)"
                );
                lost.store(true, Ordering::Relaxed);
                return;
            }
            Err(e) => tracing::warn!(table = table.name, id, "renewing the lease: {e}"),
        }
    }
}

/// The task writing a running row's progress. Progress flows from the work's blocking thread
/// through a watch channel (the thread never blocks on the runtime, and a slow write only means
/// that intermediate values are skipped) to an async task that writes the latest value, at most
/// once per `min_interval`.
pub(crate) struct ProgressWriter {
    task: JoinHandle<()>,
    /// Ends the writer's wait between two writes, so closing it never waits out `min_interval`.
    closed: Arc<Notify>,
}

impl ProgressWriter {
    /// Spawns the writer of row `id` of `table`, attempt `attempt`; it sets `lost` when the row is
    /// no longer this attempt's. The work sends progress on the returned sender.
    pub(crate) fn spawn(
        store: &Store,
        table: &'static WorkTable,
        id: i64,
        attempt: i64,
        lost: Arc<AtomicBool>,
        min_interval: Duration,
    ) -> (watch::Sender<f64>, ProgressWriter) {
        let (tx, mut rx) = watch::channel(0.0f64);
        let store = store.clone();
        let closed = Arc::new(Notify::new());
        let wake = closed.clone();
        let task = tokio::spawn(async move {
            while rx.changed().await.is_ok() {
                let f = *rx.borrow_and_update();
                match lease::set_progress(&store, table, id, attempt, f).await {
                    Ok(true) => {}
                    Ok(false) => lost.store(true, Ordering::Relaxed),
                    Err(e) => tracing::warn!(table = table.name, id, "writing progress: {e}"),
                }
                if !min_interval.is_zero() {
                    tokio::select! {
                        _ = tokio::time::sleep(min_interval) => {}
                        _ = wake.notified() => return,
                    }
                }
            }
        });
        (tx, ProgressWriter { task, closed })
    }

    /// Waits for the writer to end, once the sender is dropped (the work ended): a progress write
    /// in flight completes (it is fenced, so it cannot undo the work's end).
    pub(crate) async fn close(self) {
        self.closed.notify_one();
        let _ = self.task.await;
    }
}
