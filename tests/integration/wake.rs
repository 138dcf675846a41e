//! Idle workers wake on new jobs: on PostgreSQL through `LISTEN lugdem_jobs`, notified in the
//! transaction that queues a job or a sweep, so a worker on another machine starts within
//! moments rather than at its next poll.

use std::sync::Arc;
use std::time::Duration;

use lugdem::queue::wake;
use lugdem::store::{jobs, sweeps, Store};
use lugdem::wheel::spec::preset;
use tokio::sync::Notify;

use crate::helpers::{fresh_postgres, postgres_admin_url, PgShared};

/// Waits up to 5 s for `notify`, after `act` (retried: the listener may still be connecting).
async fn woken_by<F, Fut>(notify: &Notify, mut act: F) -> bool
where
    F: FnMut(u32) -> Fut,
    Fut: std::future::Future<Output = ()>,
{
    for i in 0..5 {
        let woken = notify.notified();
        tokio::pin!(woken);
        woken.as_mut().enable();
        act(i).await;
        if tokio::time::timeout(Duration::from_secs(1), woken)
            .await
            .is_ok()
        {
            return true;
        }
    }
    false
}

#[tokio::test]
#[cfg_attr(
    not(lugdem_test_postgres),
    ignore = "needs LUGDEM_TEST_POSTGRES_URL (see .ci/postgres.sh)"
)]
async fn a_worker_listening_on_postgres_wakes_when_a_job_or_a_sweep_is_queued() {
    let _shared = PgShared::enter();
    let url = fresh_postgres(&postgres_admin_url()).await;
    let api = Store::open(&url).await.unwrap();
    let worker = Store::open(&url).await.unwrap(); // another process's pool
    let notify = Arc::new(Notify::new());
    wake::listen(&worker, notify.clone());
    let woken = woken_by(&notify, |i| {
        let api = api.clone();
        async move {
            let s = preset("quick-standard")
                .unwrap()
                .modified(|s| s.wheel.pull_n = 1.0 + f64::from(i))
                .unwrap();
            jobs::submit(&api, &s, 1).await.unwrap();
        }
    })
    .await;
    assert!(woken, "no notification for a submitted job");
    let woken = woken_by(&notify, |i| {
        let api = api.clone();
        async move {
            let s = preset("quick-standard")
                .unwrap()
                .modified(|s| s.wheel.pull_n = 20.0 + f64::from(i))
                .unwrap();
            sweeps::create(&api, &serde_json::json!({}), &[(s, 1)])
                .await
                .unwrap();
        }
    })
    .await;
    assert!(woken, "no notification for a sweep");
}
