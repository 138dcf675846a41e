-- A job's condition as one key, and the comparison's figures of its result, as columns.
--
-- `condition_key`: SHA-256 (hex) of the job's scenario without its lug and bed seed, in canonical
-- JSON (src/wheel/condition.rs); `condition_description` says what sets it apart, for people.
-- Both are set on insert by src/store/jobs.rs.
--
-- The figures are copied from result.json when the job finishes (src/store/jobs.rs `finish`): a
-- single lug's thrust, rolling resistance, tractive force and efficiency, the steady slip and
-- sinkage. `figures_finite` is TRUE when all six are finite numbers (then all six are set), FALSE
-- when one is not (a null in the JSON, or a result that does not read; the comparison leaves the
-- job out), NULL while not read yet.
--
-- SQL cannot hash, so rows of earlier versions are back-filled from Rust when the store opens
-- (src/store/backfill.rs), found through the two partial indexes.
--
-- `conditions` sums up the done jobs of each condition, so that listing the conditions reads one
-- row per condition however many jobs there are: written with each finished job (in its
-- transaction) and recomputed from `jobs` whenever the store opens.
ALTER TABLE jobs
    ADD COLUMN condition_key            TEXT,
    ADD COLUMN condition_description    TEXT,
    ADD COLUMN lug_thrust_n             DOUBLE PRECISION,
    ADD COLUMN lug_rolling_resistance_n DOUBLE PRECISION,
    ADD COLUMN lug_tractive_force_n     DOUBLE PRECISION,
    ADD COLUMN lug_tractive_efficiency  DOUBLE PRECISION,
    ADD COLUMN steady_slip              DOUBLE PRECISION,
    ADD COLUMN steady_sinkage_m         DOUBLE PRECISION,
    ADD COLUMN figures_finite           BOOLEAN;

-- the comparison's table: the latest done, finite job of each lug under one condition, read from
-- this index alone
CREATE INDEX jobs_by_condition_key ON jobs (condition_key, status, figures_finite, lug_id, id);
CREATE INDEX jobs_without_condition_key ON jobs (id) WHERE condition_key IS NULL;
CREATE INDEX jobs_with_unread_figures ON jobs (id) WHERE status = 'done' AND figures_finite IS NULL;

CREATE TABLE conditions (
    condition_key   TEXT PRIMARY KEY,
    -- as in `jobs` (the same for every job of a condition)
    description     TEXT,
    preset          TEXT,
    mode            TEXT,
    vertical_load_n DOUBLE PRECISION,
    pull_n          DOUBLE PRECISION,
    slip            DOUBLE PRECISION,
    -- lugs with a done job, done jobs, done jobs whose figures are not all finite
    lugs            BIGINT NOT NULL,
    jobs            BIGINT NOT NULL,
    left_out        BIGINT NOT NULL
);
