-- The condition of a job as indexed columns, copied from its scenario (the source of truth, kept
-- as JSON): the comparison and the sweeps select jobs by condition in SQL instead of reading
-- every scenario. Filled on insert by src/store/jobs.rs from the typed scenario; rows of earlier
-- versions are back-filled here from their JSON. `seed` is the bed fill's seed (run.seed), NULL
-- if it does not fit a signed 64-bit integer.
ALTER TABLE jobs ADD COLUMN preset          TEXT;
ALTER TABLE jobs ADD COLUMN mode            TEXT;
ALTER TABLE jobs ADD COLUMN vertical_load_n REAL;
ALTER TABLE jobs ADD COLUMN pull_n          REAL;
ALTER TABLE jobs ADD COLUMN slip            REAL;
ALTER TABLE jobs ADD COLUMN seed            BIGINT;

UPDATE jobs SET
    preset          = json_extract(scenario, '$.preset'),
    mode            = json_extract(scenario, '$.wheel.mode'),
    vertical_load_n = json_extract(scenario, '$.wheel.vertical_load_n'),
    pull_n          = json_extract(scenario, '$.wheel.pull_n'),
    slip            = json_extract(scenario, '$.wheel.slip'),
    seed            = CASE WHEN json_type(scenario, '$.run.seed') = 'integer'
                           THEN json_extract(scenario, '$.run.seed') END;

CREATE INDEX jobs_by_condition ON jobs (preset, vertical_load_n, pull_n, lug_id, status);
