//! The API in the test's own process: the router of `lugdem serve` on a store, called through
//! `tower::ServiceExt::oneshot` (no socket), with a [`Queue`] on the same store whose step
//! functions (`run_next_job`, `run_next`) play the worker.

use std::sync::Arc;

use axum::body::Body;
use axum::http::{Request, StatusCode};
use http_body_util::BodyExt;
use lugdem::api::{app, AppState};
use lugdem::queue::Queue;
use lugdem::store::Store;
use lugdem::wheel::cost::Ceilings;
use serde_json::Value;
use tokio::sync::Notify;
use tower::ServiceExt;

/// The router's state and a worker's queue on one store, with a settled-bed cache of its own.
pub struct TestApp {
    pub state: AppState,
    pub queue: Queue,
    _cache: tempfile::TempDir,
}

/// The API on the database `url`, with a queue limit of `capacity` jobs and no token.
pub async fn spawn_app(url: &str, capacity: i64) -> TestApp {
    spawn_app_with_token(url, capacity, None).await
}

/// As [`spawn_app`], writes needing `token` when it is given.
pub async fn spawn_app_with_token(url: &str, capacity: i64, token: Option<&str>) -> TestApp {
    let store = Store::open(url)
        .await
        .unwrap_or_else(|e| panic!("{url}: {e}"));
    let wake = Arc::new(Notify::new());
    let cache = tempfile::tempdir().unwrap();
    TestApp {
        state: AppState {
            store: store.clone(),
            wake: wake.clone(),
            queue_capacity: capacity,
            api_token: token.map(str::to_string),
            ceilings: Ceilings::default(),
        },
        queue: Queue::new(store, cache.path().to_path_buf(), wake),
        _cache: cache,
    }
}

impl TestApp {
    /// (status, body as JSON or null, body as text) of a request.
    pub async fn call(
        &self,
        method: &str,
        uri: &str,
        body: Option<&str>,
    ) -> (StatusCode, Value, String) {
        self.call_with(method, uri, body, None).await
    }

    /// As [`TestApp::call`] with an `Authorization` header.
    pub async fn call_with(
        &self,
        method: &str,
        uri: &str,
        body: Option<&str>,
        auth: Option<&str>,
    ) -> (StatusCode, Value, String) {
        let mut req = Request::builder().method(method).uri(uri);
        if let Some(a) = auth {
            req = req.header("authorization", a);
        }
        if body.is_some() {
            req = req.header("content-type", "application/json");
        }
        let req = req
            .body(
                body.map(|b| Body::from(b.to_string()))
                    .unwrap_or_else(Body::empty),
            )
            .unwrap();
        let resp = app(self.state.clone()).oneshot(req).await.unwrap();
        let status = resp.status();
        let bytes = resp.into_body().collect().await.unwrap().to_bytes();
        let text = String::from_utf8_lossy(&bytes).to_string();
        (
            status,
            serde_json::from_str(&text).unwrap_or(Value::Null),
            text,
        )
    }
}
