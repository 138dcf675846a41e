-- Sim-to-real gap diagnoses, queued and claimed like jobs (same status, progress and lease
-- columns, see src/store/lease.rs). `request` is {"measured": …, "settings": …} as JSON; `report`
-- is report.json (schema lugdem.diagnosis/1), written once, with the status `done`.
CREATE TABLE diagnoses (
    id               INTEGER PRIMARY KEY AUTOINCREMENT,
    request          TEXT    NOT NULL,
    status           TEXT    NOT NULL DEFAULT 'queued'
                     CHECK (status IN ('queued', 'running', 'done', 'failed', 'cancelled')),
    progress         REAL    NOT NULL DEFAULT 0,
    error            TEXT,
    report           TEXT,
    created_at       TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    started_at       TEXT,
    finished_at      TEXT,
    attempt          INTEGER NOT NULL DEFAULT 0,
    lease_expires_ms INTEGER,
    claimed_by       TEXT
);
CREATE INDEX diagnoses_by_status ON diagnoses (status, id);
