//! The API's one error type: every failure becomes `{"error": {"code", "message", "field"?}}` with a
//! 4xx status; an unreachable database (restarting, say) is a 503 `database_unavailable`; other
//! store and internal errors are logged and answered with a plain 500 that echoes nothing.
//!
//! Bodies are read by [`object_body`] through [`crate::strict_json`]: an object at the top, an
//! object wherever the request type has a struct (never an array read by position), no unknown
//! key at any depth, and the refusal names the field by its path (`settings.evaluations`,
//! `measured.points[0].slip`). A body over the limit is a 413 stating it; one that does not
//! arrive within the server's body timeout is a 408.

use axum::extract::rejection::{BytesRejection, FailedToBufferBody, JsonRejection, QueryRejection};
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde_json::json;

use crate::store::StoreError;

/// The documented shape of every error answer.
#[derive(utoipa::ToSchema)]
#[allow(dead_code)]
pub struct ErrorBody {
    /// The error.
    error: ErrorDetail,
}

/// See [`ErrorBody`].
#[derive(utoipa::ToSchema)]
#[allow(dead_code)]
pub struct ErrorDetail {
    /// Machine-readable code, e.g. `invalid_lug`, `unknown_lug`, `queue_full`.
    code: String,
    /// What was wrong, for people.
    message: String,
    /// The offending field, dotted (`wheel.pull_n`, `vertices_m[2]`), when there is one.
    field: Option<String>,
}

/// An error answer.
#[derive(Debug)]
pub struct ApiError {
    status: StatusCode,
    code: &'static str,
    message: String,
    field: Option<String>,
}

impl ApiError {
    /// 400/422-style input error naming the field.
    pub fn invalid(
        code: &'static str,
        message: impl Into<String>,
        field: Option<String>,
    ) -> ApiError {
        ApiError {
            status: StatusCode::UNPROCESSABLE_ENTITY,
            code,
            message: message.into(),
            field,
        }
    }

    /// 404.
    pub fn not_found(what: &str) -> ApiError {
        ApiError {
            status: StatusCode::NOT_FOUND,
            code: "not_found",
            message: format!("{what} not found"),
            field: None,
        }
    }

    /// 405: the path exists, the method does not.
    pub fn method_not_allowed() -> ApiError {
        ApiError {
            status: StatusCode::METHOD_NOT_ALLOWED,
            code: "method_not_allowed",
            message: "this path does not take that method (see /api/openapi.json)".into(),
            field: None,
        }
    }

    /// 401: a write without the API token.
    pub fn unauthorized() -> ApiError {
        ApiError {
            status: StatusCode::UNAUTHORIZED,
            code: "unauthorized",
            message: "this server needs `Authorization: Bearer <token>` for writes".into(),
            field: None,
        }
    }

    /// 429: the queue is full.
    pub fn too_busy() -> ApiError {
        ApiError {
            status: StatusCode::TOO_MANY_REQUESTS,
            code: "queue_full",
            message: "the job queue is full; retry later".into(),
            field: None,
        }
    }

    /// A query string that does not read (an unknown key, a wrong type): 422 naming the key when
    /// serde does.
    pub fn from_query(r: QueryRejection) -> ApiError {
        let message = r.body_text();
        let field = rejected_field(&message);
        ApiError::invalid("invalid_query", message, field)
    }

    /// An answer of any 4xx `status` with its own `code` (`lug_in_use`, `not_available`, …).
    pub fn with_code(
        status: StatusCode,
        code: &'static str,
        message: impl Into<String>,
        field: Option<String>,
    ) -> ApiError {
        ApiError {
            status,
            code,
            message: message.into(),
            field,
        }
    }

    /// 409.
    pub fn conflict(message: impl Into<String>, field: Option<String>) -> ApiError {
        ApiError {
            status: StatusCode::CONFLICT,
            code: "conflict",
            message: message.into(),
            field,
        }
    }
}

impl From<StoreError> for ApiError {
    fn from(e: StoreError) -> ApiError {
        match e {
            StoreError::Conflict(what) => {
                ApiError::conflict(format!("{what} already exists"), Some("name".into()))
            }
            other if other.is_unavailable() => {
                tracing::warn!("store unavailable: {other}");
                ApiError {
                    status: StatusCode::SERVICE_UNAVAILABLE,
                    code: "database_unavailable",
                    message: "the database is unreachable (restarting?); retry shortly".into(),
                    field: None,
                }
            }
            other => {
                tracing::error!("store: {other}");
                ApiError {
                    status: StatusCode::INTERNAL_SERVER_ERROR,
                    code: "internal",
                    message: "internal error".into(),
                    field: None,
                }
            }
        }
    }
}

impl From<JsonRejection> for ApiError {
    fn from(r: JsonRejection) -> ApiError {
        let (status, code) = match &r {
            JsonRejection::JsonDataError(_) => (StatusCode::UNPROCESSABLE_ENTITY, "invalid_field"),
            JsonRejection::JsonSyntaxError(_) => (StatusCode::BAD_REQUEST, "malformed_json"),
            JsonRejection::MissingJsonContentType(_) => {
                (StatusCode::UNSUPPORTED_MEDIA_TYPE, "content_type")
            }
            JsonRejection::BytesRejection(BytesRejection::FailedToBufferBody(
                FailedToBufferBody::UnknownBodyError(e),
            )) if timed_out(e) => (StatusCode::REQUEST_TIMEOUT, "body_timeout"),
            JsonRejection::BytesRejection(BytesRejection::FailedToBufferBody(
                FailedToBufferBody::UnknownBodyError(_),
            )) => (StatusCode::BAD_REQUEST, "body_unreadable"),
            JsonRejection::BytesRejection(_) => (StatusCode::PAYLOAD_TOO_LARGE, "body_too_large"),
            _ => (StatusCode::BAD_REQUEST, "bad_request"),
        };
        let message = match status {
            StatusCode::PAYLOAD_TOO_LARGE => format!(
                "the request body is larger than this endpoint accepts: {} KiB ({} KiB for \
                 POST /api/diagnoses)",
                super::BODY_LIMIT / 1024,
                super::DIAGNOSIS_BODY_LIMIT / 1024
            ),
            StatusCode::REQUEST_TIMEOUT => {
                "the request body did not arrive within the server's body timeout".to_string()
            }
            _ => r.body_text(),
        };
        let field = rejected_field(&message);
        ApiError {
            status,
            code,
            message,
            field,
        }
    }
}

/// True when a body error comes from the server's body timeout (tower-http's deadline).
fn timed_out(e: &(dyn std::error::Error + 'static)) -> bool {
    std::iter::successors(Some(e), |e| e.source())
        .any(|e| e.is::<tower_http::timeout::TimeoutError>())
}

/// Reads a JSON body as `T` strictly (see [`crate::strict_json`]): an object, objects wherever `T`
/// has a struct, no unknown key. Answers 422 with the usual error shape otherwise: code
/// `invalid_body` when the body itself is not an object, `invalid_field` naming the field's path
/// when something inside it is refused.
pub fn object_body<T: serde::de::DeserializeOwned>(
    body: Result<axum::Json<serde_json::Value>, JsonRejection>,
) -> Result<T, ApiError> {
    let axum::Json(value) = body?;
    if !value.is_object() {
        return Err(ApiError::invalid(
            "invalid_body",
            format!(
                "the body must be a JSON object of named fields, not {}",
                crate::strict_json::kind(&value)
            ),
            None,
        ));
    }
    crate::strict_json::from_value(value).map_err(|e| {
        let field = e.field().map(str::to_string);
        ApiError::invalid("invalid_field", e.message(), field)
    })
}

/// The field a serde message names: "unknown field `x`" or "…target type: path.to.x: …".
fn rejected_field(message: &str) -> Option<String> {
    if let Some(rest) = message.split("unknown field `").nth(1) {
        return rest.split('`').next().map(str::to_string);
    }
    let rest = message.split("target type: ").nth(1)?;
    let (path, _) = rest.split_once(": ")?;
    (!path.is_empty() && !path.contains(' ')).then(|| path.to_string())
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let mut err = json!({"code": self.code, "message": self.message});
        if let Some(f) = self.field {
            err["field"] = json!(f);
        }
        (self.status, Json(json!({ "error": err }))).into_response()
    }
}
