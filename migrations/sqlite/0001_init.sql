-- Lug sections, DEM jobs and their results.
CREATE TABLE lugs (
    id          INTEGER PRIMARY KEY AUTOINCREMENT,
    name        TEXT    NOT NULL UNIQUE,
    description TEXT    NOT NULL DEFAULT '',
    -- JSON array of [x, y] in metres, lug frame (x along the rim, y radially outward)
    vertices_m  TEXT    NOT NULL,
    builtin     INTEGER NOT NULL DEFAULT 0,
    created_at  TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

CREATE TABLE jobs (
    id          INTEGER PRIMARY KEY AUTOINCREMENT,
    -- SHA-256 of the canonical scenario JSON: an identical spec is one job
    spec_hash   TEXT    NOT NULL UNIQUE,
    -- the full scenario (lugdem::wheel::spec::Scenario) as JSON
    scenario    TEXT    NOT NULL,
    lug_id      INTEGER NOT NULL REFERENCES lugs (id),
    status      TEXT    NOT NULL DEFAULT 'queued'
                CHECK (status IN ('queued', 'running', 'done', 'failed', 'cancelled')),
    progress    REAL    NOT NULL DEFAULT 0,
    error       TEXT,
    created_at  TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    started_at  TEXT,
    finished_at TEXT
);
CREATE INDEX jobs_by_status ON jobs (status, id);
CREATE INDEX jobs_by_lug ON jobs (lug_id);

CREATE TABLE results (
    job_id         INTEGER PRIMARY KEY REFERENCES jobs (id),
    -- result.json of lugdem run
    result         TEXT NOT NULL,
    lug_forces_csv TEXT NOT NULL
);
