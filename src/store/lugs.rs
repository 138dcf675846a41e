//! Lug sections in the store. A row holds a polygon that [`LugShape::new`] accepted.

use serde::Serialize;
use sqlx::FromRow;

use super::{Store, StoreError};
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
        sqlx::query("INSERT OR IGNORE INTO lugs (name, description, vertices_m, builtin) VALUES (?, ?, ?, 1)")
            .bind(name)
            .bind(format!("built-in section {name} (see the README)"))
            .bind(serde_json::to_string(shape.vertices_m()).expect("serialises"))
            .execute(store.pool())
            .await?;
    }
    Ok(())
}

/// Stores a validated section; a taken name is a conflict.
pub async fn insert(store: &Store, shape: &LugShape, description: &str) -> Result<Lug, StoreError> {
    let res = sqlx::query("INSERT INTO lugs (name, description, vertices_m) VALUES (?, ?, ?)")
        .bind(shape.name())
        .bind(description)
        .bind(serde_json::to_string(shape.vertices_m()).expect("serialises"))
        .execute(store.pool())
        .await;
    match res {
        Ok(r) => get(store, r.last_insert_rowid())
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
    let row: Option<Row> =
        sqlx::query_as(concat!("SELECT ", columns!(), " FROM lugs WHERE id = ?"))
            .bind(id)
            .fetch_optional(store.pool())
            .await?;
    row.map(Lug::try_from).transpose()
}

/// All lugs, by id.
pub async fn list(store: &Store) -> Result<Vec<Lug>, StoreError> {
    let rows: Vec<Row> = sqlx::query_as(concat!("SELECT ", columns!(), " FROM lugs ORDER BY id"))
        .fetch_all(store.pool())
        .await?;
    rows.into_iter().map(Lug::try_from).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn builtins_exist_from_the_first_start_and_names_are_unique() {
        let store = Store::open("sqlite::memory:").await.unwrap();
        let all = list(&store).await.unwrap();
        assert_eq!(
            all.iter().map(|l| l.name.as_str()).collect::<Vec<_>>(),
            BUILTIN
        );
        assert!(all.iter().all(|l| l.builtin));
        let wedge = LugShape::new("wedge", &[[-0.005, 0.0], [0.005, 0.0], [0.0, 0.02]]).unwrap();
        let lug = insert(&store, &wedge, "a wedge").await.unwrap();
        assert_eq!(lug.id, 5);
        assert_eq!(lug.shape().unwrap(), wedge);
        assert!(matches!(
            insert(&store, &wedge, "").await,
            Err(StoreError::Conflict(_))
        ));
        assert_eq!(get(&store, 99).await.unwrap(), None);
        // reopening the same store does not duplicate the built-ins
        ensure_builtins(&store).await.unwrap();
        assert_eq!(list(&store).await.unwrap().len(), 5);
    }
}
