-- Leases: a running job belongs to the worker whose lease has not run out. `attempt` counts the
-- claims; a worker's writes (progress, result, failure) only land while it holds the current
-- attempt. Times in milliseconds since 1970 by the database's clock, the one clock every worker
-- shares.
ALTER TABLE jobs ADD COLUMN attempt          INTEGER NOT NULL DEFAULT 0;
ALTER TABLE jobs ADD COLUMN lease_expires_ms INTEGER;
ALTER TABLE jobs ADD COLUMN claimed_by       TEXT;

-- Settled beds shared between workers: the core's binary of the settled world, keyed by the
-- SHA-256 (hex) of the bed spec's canonical JSON.
CREATE TABLE beds (
    spec_hash  TEXT PRIMARY KEY,
    bytes      BLOB NOT NULL,
    created_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);
