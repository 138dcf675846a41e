-- The simulations of a diagnosis as leased work items (src/store/diagnosis_sims.rs): the worker
-- running a diagnosis queues each batch's scenarios here, and every worker claims and runs them
-- under the same lease columns as jobs (src/store/lease.rs). `key` is the SHA-256 of the
-- scenario's canonical JSON, unique within a diagnosis, so a resumed diagnosis finds its finished
-- simulations; `result` is the SimObservables JSON of a done item. Rows go with their diagnosis.
CREATE TABLE diagnosis_sims (
    id               INTEGER PRIMARY KEY AUTOINCREMENT,
    diagnosis_id     INTEGER NOT NULL REFERENCES diagnoses (id) ON DELETE CASCADE,
    key              TEXT    NOT NULL,
    scenario         TEXT    NOT NULL,
    status           TEXT    NOT NULL DEFAULT 'queued'
                     CHECK (status IN ('queued', 'running', 'done', 'failed', 'cancelled')),
    progress         REAL    NOT NULL DEFAULT 0,
    error            TEXT,
    result           TEXT,
    created_at       TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    started_at       TEXT,
    finished_at      TEXT,
    attempt          INTEGER NOT NULL DEFAULT 0,
    lease_expires_ms INTEGER,
    claimed_by       TEXT,
    UNIQUE (diagnosis_id, key)
);
CREATE INDEX diagnosis_sims_by_status ON diagnosis_sims (status, id);
