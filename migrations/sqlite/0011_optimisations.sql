-- Lug section optimisation studies (issue 15), queued and claimed like diagnoses (same status,
-- progress and lease columns, see src/store/lease.rs and src/store/studies.rs). `request` is
-- {"scenario": …, "config": …} as JSON; `report` is study.json (schema lugdem.optimise/1),
-- written once, with the status `done`.
CREATE TABLE optimisations (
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
CREATE INDEX optimisations_by_status ON optimisations (status, id);

-- Each candidate simulation of a study as a leased work item (src/store/sims.rs), as
-- diagnosis_sims are for diagnoses: `key` is the SHA-256 of the scenario's canonical JSON, unique
-- within a study; `result` is the Figures JSON of a done item. Rows go with their study.
CREATE TABLE optimisation_sims (
    id               INTEGER PRIMARY KEY AUTOINCREMENT,
    optimisation_id  INTEGER NOT NULL REFERENCES optimisations (id) ON DELETE CASCADE,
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
    UNIQUE (optimisation_id, key)
);
CREATE INDEX optimisation_sims_by_status ON optimisation_sims (status, id);
