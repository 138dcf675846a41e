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

-- the comparison: the latest done, finite job of each lug under one condition, and the list of
-- conditions, both read from this index
CREATE INDEX jobs_by_condition_key ON jobs (condition_key, status, figures_finite, lug_id, id);
CREATE INDEX jobs_without_condition_key ON jobs (id) WHERE condition_key IS NULL;
CREATE INDEX jobs_with_unread_figures ON jobs (id) WHERE status = 'done' AND figures_finite IS NULL;
