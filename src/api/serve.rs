//! Serving the router on a socket with bounded costs per connection: what `lugdem serve` runs
//! instead of `axum::serve`, which reads a request's head and body for as long as the client
//! likes and accepts as many connections as there are file descriptors (about 20,000 idle or
//! half-sent connections once used them all up, and `/healthz` stopped answering).
//!
//! The rules, each with its flag on `lugdem serve` (see [`TransportLimits`]):
//!
//! * **Header timeout** (`--header-timeout-s`, 10 s): a request's head (request line and headers)
//!   must arrive within it, counted from when the connection is accepted or, on a kept-alive
//!   connection, from when the previous answer was written. So this is also the **idle
//!   keep-alive timeout**: a connection that sends nothing is closed after it (hyper's
//!   `header_read_timeout`).
//! * **Body timeout** (`--body-timeout-s`, 30 s): the whole body must arrive within it, counted
//!   from the end of the head (tower-http's `DeadlineBody`: a hard deadline, so a client trickling
//!   a byte a second cannot hold the request either). A body late for it is answered 408.
//! * **Connection limit** (`--max-connections`, 1024): the accept loop takes a permit of a
//!   semaphore before each `accept`, and a connection gives its permit back when it closes. At
//!   the limit, new connections wait in the kernel's listen backlog, unaccepted and costing the
//!   process no file descriptor, until a connection closes (at the latest an idle one, after the
//!   header timeout); a client that has a connection is answered as usual, `/healthz` included.
//! * **An answer before the body is read** (the 413 of a body over the limit, a 401): the unread
//!   rest of the body is read and discarded, at most [`DISCARD_MAX_BYTES`] and within the body
//!   timeout, before the answer goes out. A client that writes its whole body before reading,
//!   as most do, then reads the JSON error instead of a connection reset; a larger body is cut
//!   once the bound is reached.
//! * **Shutdown**: when `shutdown` resolves the listener closes, idle connections are closed,
//!   requests in flight are finished, and [`serve`] returns once they are, or after the header
//!   and body timeouts have passed again, whichever is first.

use std::future::Future;
use std::pin::Pin;
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll};
use std::time::Duration;

use axum::body::{Body, Bytes};
use axum::extract::{Request, State};
use axum::middleware::Next;
use axum::response::Response;
use axum::Router;
use http_body::{Frame, SizeHint};
use http_body_util::BodyExt;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::server::graceful::GracefulShutdown;
use hyper_util::service::TowerToHyperService;
use thiserror::Error;
use tokio::net::TcpListener;
use tokio::sync::Semaphore;
use tower_http::timeout::DeadlineBody;

/// Most bytes of an unread body read and discarded before an early answer (1 MiB): more than the
/// largest body an endpoint accepts, so that a client over the limit by any plausible amount
/// reads its 413.
pub const DISCARD_MAX_BYTES: usize = 1024 * 1024;

/// The transport's bounds (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransportLimits {
    /// Time for a request's head, and for an idle kept-alive connection. Default 10 s.
    pub header_timeout: Duration,
    /// Time for a request's whole body. Default 30 s.
    pub body_timeout: Duration,
    /// Most connections open at once. Default 1024.
    pub max_connections: usize,
    /// Most bytes of an unread body discarded before an early answer. Default
    /// [`DISCARD_MAX_BYTES`].
    pub discard_max_bytes: usize,
}

impl Default for TransportLimits {
    fn default() -> Self {
        TransportLimits {
            header_timeout: Duration::from_secs(10),
            body_timeout: Duration::from_secs(30),
            max_connections: 1024,
            discard_max_bytes: DISCARD_MAX_BYTES,
        }
    }
}

/// A bound outside what the server accepts.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LimitError {
    /// A timeout (s) outside 0.1 s to 1 h.
    #[error("--{flag} must be between 0.1 and 3600 s (got {got})")]
    Timeout {
        /// The flag.
        flag: &'static str,
        /// The value given.
        got: f64,
    },
    /// A connection limit outside 1 to 1,000,000.
    #[error("--max-connections must be between 1 and 1000000 (got {0})")]
    Connections(usize),
}

impl TransportLimits {
    /// The limits of `lugdem serve`'s flags, checked.
    pub fn new(
        header_timeout_s: f64,
        body_timeout_s: f64,
        max_connections: usize,
    ) -> Result<TransportLimits, LimitError> {
        let secs = |flag, s: f64| {
            if (0.1..=3600.0).contains(&s) {
                Ok(Duration::from_secs_f64(s))
            } else {
                Err(LimitError::Timeout { flag, got: s })
            }
        };
        if !(1..=1_000_000).contains(&max_connections) {
            return Err(LimitError::Connections(max_connections));
        }
        Ok(TransportLimits {
            header_timeout: secs("header-timeout-s", header_timeout_s)?,
            body_timeout: secs("body-timeout-s", body_timeout_s)?,
            max_connections,
            discard_max_bytes: DISCARD_MAX_BYTES,
        })
    }
}

/// Serves `app` on `listener` under `limits` until `shutdown` resolves (see the module docs).
pub async fn serve(
    listener: TcpListener,
    app: Router,
    limits: TransportLimits,
    shutdown: impl Future<Output = ()>,
) -> std::io::Result<()> {
    let app = app.layer(axum::middleware::from_fn_with_state(limits, bounded_body));
    let permits = Arc::new(Semaphore::new(limits.max_connections));
    let graceful = GracefulShutdown::new();
    let mut http = hyper::server::conn::http1::Builder::new();
    http.timer(TokioTimer::new())
        .header_read_timeout(limits.header_timeout);
    tokio::pin!(shutdown);
    loop {
        let permit = tokio::select! {
            biased;
            _ = &mut shutdown => break,
            p = permits.clone().acquire_owned() => p.expect("the semaphore is never closed"),
        };
        let stream = tokio::select! {
            biased;
            _ = &mut shutdown => break,
            accepted = listener.accept() => match accepted {
                Ok((stream, _)) => stream,
                Err(e) if is_connection_error(&e) => continue,
                Err(e) => {
                    // out of file descriptors, say: wait rather than spin
                    tracing::warn!("accept: {e}");
                    tokio::time::sleep(Duration::from_millis(100)).await;
                    continue;
                }
            },
        };
        let _ = stream.set_nodelay(true);
        let conn =
            http.serve_connection(TokioIo::new(stream), TowerToHyperService::new(app.clone()));
        let conn = graceful.watch(conn);
        tokio::spawn(async move {
            if let Err(e) = conn.await {
                tracing::debug!("connection closed: {e}");
            }
            drop(permit);
        });
    }
    drop(listener);
    let grace = limits.header_timeout + limits.body_timeout;
    if tokio::time::timeout(grace, graceful.shutdown())
        .await
        .is_err()
    {
        tracing::warn!("connections still open {grace:?} after shutdown began; closing them");
    }
    Ok(())
}

/// An accept error that concerns one connection only (the client gave up): not worth a pause.
fn is_connection_error(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::ConnectionRefused
            | std::io::ErrorKind::ConnectionAborted
            | std::io::ErrorKind::ConnectionReset
    )
}

/// Puts the body under the body timeout and, once the answer is ready, reads and discards what
/// the handler left unread (at most `discard_max_bytes`), so that the client can read the answer.
async fn bounded_body(State(limits): State<TransportLimits>, req: Request, next: Next) -> Response {
    let slot = Arc::new(Mutex::new(None));
    let req = req.map(|body| {
        Body::new(HandBack {
            body: Some(Body::new(DeadlineBody::new(limits.body_timeout, body))),
            slot: slot.clone(),
        })
    });
    let response = next.run(req).await;
    let rest = slot.lock().expect("never poisoned").take();
    if let Some(rest) = rest {
        let discarded = discard(rest, limits.discard_max_bytes).await;
        tracing::debug!("discarded {discarded} unread bytes of a request body");
    }
    response
}

/// Reads `body` until it ends, fails or `max` bytes have been read; returns the bytes read.
async fn discard(mut body: Body, max: usize) -> usize {
    let mut read = 0;
    while read <= max {
        match body.frame().await {
            Some(Ok(frame)) => read += frame.data_ref().map_or(0, Bytes::len),
            _ => break,
        }
    }
    read
}

/// A request body that, dropped before its end (a handler answered without reading it all),
/// hands what is left to `slot` instead of closing it.
struct HandBack {
    body: Option<Body>,
    slot: Arc<Mutex<Option<Body>>>,
}

impl http_body::Body for HandBack {
    type Data = Bytes;
    type Error = axum::Error;

    fn poll_frame(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<Frame<Bytes>, axum::Error>>> {
        match self.get_mut().body.as_mut() {
            Some(body) => Pin::new(body).poll_frame(cx),
            None => Poll::Ready(None),
        }
    }

    fn is_end_stream(&self) -> bool {
        self.body
            .as_ref()
            .is_none_or(http_body::Body::is_end_stream)
    }

    fn size_hint(&self) -> SizeHint {
        self.body
            .as_ref()
            .map_or_else(|| SizeHint::with_exact(0), http_body::Body::size_hint)
    }
}

impl Drop for HandBack {
    fn drop(&mut self) {
        if let Some(body) = self.body.take() {
            if !http_body::Body::is_end_stream(&body) {
                if let Ok(mut slot) = self.slot.lock() {
                    *slot = Some(body);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_outside_their_ranges_are_refused_naming_the_flag() {
        let ok = TransportLimits::new(10.0, 30.0, 1024).unwrap();
        assert_eq!(ok, TransportLimits::default());
        let e = TransportLimits::new(0.0, 30.0, 1024).unwrap_err();
        assert!(e.to_string().contains("--header-timeout-s"), "{e}");
        let e = TransportLimits::new(10.0, f64::NAN, 1024).unwrap_err();
        assert!(e.to_string().contains("--body-timeout-s"), "{e}");
        assert_eq!(
            TransportLimits::new(10.0, 30.0, 0),
            Err(LimitError::Connections(0))
        );
    }
}
