//! Lug sections in the store. A row holds a polygon that [`LugShape::new`] accepted.

use serde::Serialize;
use sqlx::FromRow;

use super::{on_backend, Store, StoreError};
use crate::wheel::lug::{LugShape, BUILTIN};

/// A stored lug section.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Lug {
    /// Row id.
    pub id: i64,
    /// Unique name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// Vertices in the lug frame (m), counter-clockwise.
    pub vertices_m: Vec<[f64; 2]>,
    /// One of the four built-in sections.
    pub builtin: bool,
    /// Creation time (UTC, ISO 8601).
    pub created_at: String,
}

#[derive(FromRow)]
struct Row {
    id: i64,
    name: String,
    description: String,
    vertices_m: String,
    builtin: bool,
    created_at: String,
}

impl TryFrom<Row> for Lug {
    type Error = StoreError;
    fn try_from(r: Row) -> Result<Lug, StoreError> {
        let vertices_m = serde_json::from_str(&r.vertices_m)
            .map_err(|e| StoreError::Corrupt(format!("lug {}: vertices: {e}", r.id)))?;
        Ok(Lug {
            id: r.id,
            name: r.name,
            description: r.description,
            vertices_m,
            builtin: r.builtin,
            created_at: r.created_at,
        })
    }
}

impl Lug {
    /// The validated section (stored rows were validated on the way in).
    pub fn shape(&self) -> Result<LugShape, StoreError> {
        LugShape::new(self.name.clone(), &self.vertices_m)
            .map_err(|e| StoreError::Corrupt(e.to_string()))
    }
}

/// The columns of [`Row`].
macro_rules! columns {
    () => {
        "id, name, description, vertices_m, builtin, created_at"
    };
}

/// Inserts the built-in sections that are missing.
pub async fn ensure_builtins(store: &Store) -> Result<(), StoreError> {
    for name in BUILTIN {
        let shape = LugShape::builtin(name).expect("built-in exists");
        let description = format!("built-in section {name} (see the README)");
        let vertices = serde_json::to_string(shape.vertices_m()).expect("serialises");
        on_backend!(store, pool => {
            sqlx::query(
                "INSERT INTO lugs (name, description, vertices_m, builtin) \
                 SELECT $1, $2, $3, TRUE WHERE NOT EXISTS (SELECT 1 FROM lugs WHERE name = $1) \
                 ON CONFLICT DO NOTHING",
            )
            .bind(name)
            .bind(&description)
            .bind(&vertices)
            .execute(pool)
            .await?;
        });
    }
    Ok(())
}

/// Stores a validated section; a taken name is a conflict.
pub async fn insert(store: &Store, shape: &LugShape, description: &str) -> Result<Lug, StoreError> {
    let vertices = serde_json::to_string(shape.vertices_m()).expect("serialises");
    let res: Result<i64, sqlx::Error> = on_backend!(store, pool => {
        sqlx::query_scalar(
            "INSERT INTO lugs (name, description, vertices_m) VALUES ($1, $2, $3) RETURNING id",
        )
        .bind(shape.name())
        .bind(description)
        .bind(&vertices)
        .fetch_one(pool)
        .await
    });
    match res {
        Ok(id) => get(store, id)
            .await?
            .ok_or_else(|| StoreError::Corrupt("inserted lug vanished".into())),
        Err(sqlx::Error::Database(e)) if e.is_unique_violation() => Err(StoreError::Conflict(
            format!("a lug named `{}`", shape.name()),
        )),
        Err(e) => Err(e.into()),
    }
}

/// The lug of `id`.
pub async fn get(store: &Store, id: i64) -> Result<Option<Lug>, StoreError> {
    let row: Option<Row> = on_backend!(store, pool => {
        sqlx::query_as(concat!("SELECT ", columns!(), " FROM lugs WHERE id = $1"))
            .bind(id)
            .fetch_optional(pool)
            .await?
    });
    row.map(Lug::try_from).transpose()
}

/// All lugs, by id.
pub async fn list(store: &Store) -> Result<Vec<Lug>, StoreError> {
    let rows: Vec<Row> = on_backend!(store, pool => {
        sqlx::query_as(concat!("SELECT ", columns!(), " FROM lugs ORDER BY id"))
            .fetch_all(pool)
            .await?
    });
    rows.into_iter().map(Lug::try_from).collect()
}
