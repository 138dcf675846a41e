//! Handing back the work of dead processes of this machine: a server or worker that crashed and is
//! started again requeues what its previous life held, so it runs now rather than when the leases
//! run out.

use crate::store::lease::{self, WorkTable};
use crate::store::{diagnoses, jobs, Store, StoreError};

/// Every table of leased work.
const TABLES: [&WorkTable; 2] = [&jobs::TABLE, &diagnoses::TABLE];

/// Whether `holder` (`host:pid/n`, of this `host`) names a process that no longer exists.
fn holder_is_dead(host: &str, holder: &str) -> bool {
    let pid = holder
        .get(host.len() + 1..)
        .unwrap_or("")
        .split('/')
        .next()
        .unwrap_or("");
    !pid.parse::<u32>().is_ok_and(|p| {
        p == std::process::id() || std::path::Path::new(&format!("/proc/{p}")).exists()
    })
}

/// Hands back the running jobs and diagnoses of dead processes of this machine. A holder counts as
/// dead when it names this host and its pid has no `/proc` entry; where there is no `/proc`,
/// nothing is handed back and leases do the work. Returns how many.
pub async fn reclaim_orphans_of_this_host(store: &Store) -> Result<u64, StoreError> {
    if !std::path::Path::new("/proc/self").exists() {
        return Ok(0);
    }
    let me = lease::process_name();
    let host = me.rsplit_once(':').map_or(me.as_str(), |(h, _)| h);
    let mut n = 0;
    for table in TABLES {
        for (id, attempt, holder) in lease::running_by(store, table, &format!("{host}:")).await? {
            if holder_is_dead(host, &holder) && lease::release(store, table, id, attempt).await? {
                tracing::warn!(
                    table = table.name,
                    id,
                    "{holder} died while running it: queued again"
                );
                n += 1;
            }
        }
    }
    Ok(n)
}
