//! `lugdem serve`: the HTTP API with its worker pool, on the embedded SQLite store.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result};
use tokio::sync::Notify;

use crate::api::{app, AppState};
use crate::queue::{worker_loop, Queue};
use crate::store::{jobs, Store};

/// Arguments of `lugdem serve`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Address to listen on (loopback by default).
    #[arg(long, env = "LUGDEM_ADDR", default_value = "127.0.0.1:8080")]
    addr: String,
    /// Database URL: sqlite:FILE, or sqlite::memory: for a throwaway store.
    #[arg(long, env = "LUGDEM_DATABASE", default_value = "sqlite:lugdem.db")]
    database: String,
    /// Worker tasks running jobs (default: the number of cores).
    #[arg(long, env = "LUGDEM_WORKERS")]
    workers: Option<usize>,
    /// Most queued jobs before submissions get 429.
    #[arg(long, default_value_t = 100)]
    queue_capacity: i64,
    /// Directory caching settled beds.
    #[arg(long, env = "LUGDEM_CACHE_DIR", default_value = "target/lugdem-cache")]
    cache: PathBuf,
    /// When set, every POST and DELETE needs `Authorization: Bearer <token>`.
    #[arg(long, env = "LUGDEM_API_TOKEN", hide_env_values = true)]
    api_token: Option<String>,
}

pub fn run(args: Args) -> Result<()> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    rt.block_on(serve(args))
}

async fn serve(args: Args) -> Result<()> {
    let store = Store::open(&args.database)
        .await
        .with_context(|| format!("opening {}", args.database))?;
    let requeued = jobs::requeue_interrupted(&store).await?;
    if requeued > 0 {
        tracing::warn!("{requeued} job(s) interrupted by the last shutdown are queued again");
    }
    let wake = Arc::new(Notify::new());
    let workers = args.workers.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    let queue = Queue {
        store: store.clone(),
        cache_dir: args.cache.clone(),
        wake: wake.clone(),
    };
    for _ in 0..workers {
        tokio::spawn(worker_loop(queue.clone()));
    }
    let state = AppState {
        store,
        wake,
        queue_capacity: args.queue_capacity,
        api_token: args.api_token.clone().filter(|t| !t.is_empty()),
    };
    let listener = tokio::net::TcpListener::bind(&args.addr)
        .await
        .with_context(|| format!("binding {}", args.addr))?;
    eprintln!(
        "lugdem listening on http://{} ({} workers, {})",
        listener.local_addr()?,
        workers,
        args.database
    );
    axum::serve(listener, app(state))
        .with_graceful_shutdown(async {
            let _ = tokio::signal::ctrl_c().await;
        })
        .await?;
    Ok(())
}
