-- The condition of a job as indexed columns, copied from its scenario (the source of truth, kept
-- as JSON): the comparison and the sweeps select jobs by condition in SQL instead of reading
-- every scenario. Filled on insert by src/store/jobs.rs from the typed scenario; rows of earlier
-- versions are back-filled here from their JSON. `seed` is the bed fill's seed (run.seed), NULL
-- if it does not fit a signed 64-bit integer.
ALTER TABLE jobs
    ADD COLUMN preset          TEXT,
    ADD COLUMN mode            TEXT,
    ADD COLUMN vertical_load_n DOUBLE PRECISION,
    ADD COLUMN pull_n          DOUBLE PRECISION,
    ADD COLUMN slip            DOUBLE PRECISION,
    ADD COLUMN seed            BIGINT;

UPDATE jobs SET
    preset          = scenario::jsonb #>> '{preset}',
    mode            = scenario::jsonb #>> '{wheel,mode}',
    vertical_load_n = (scenario::jsonb #>> '{wheel,vertical_load_n}')::double precision,
    pull_n          = (scenario::jsonb #>> '{wheel,pull_n}')::double precision,
    slip            = (scenario::jsonb #>> '{wheel,slip}')::double precision,
    seed            = CASE WHEN (scenario::jsonb #>> '{run,seed}')::numeric
                                BETWEEN -9223372036854775808 AND 9223372036854775807
                           THEN (scenario::jsonb #>> '{run,seed}')::numeric::bigint END;

CREATE INDEX jobs_by_condition ON jobs (preset, vertical_load_n, pull_n, lug_id, status);
