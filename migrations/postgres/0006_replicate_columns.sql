-- A job's replicate: which bed of its condition it ran on, and whether its wheel held the pull.
--
-- `bed_seed`: the scenario's `run.seed` (the bed fill's seed), set on insert by src/store/jobs.rs
-- like `condition_key`. A seed is a u64; it is stored as the signed 64-bit integer of the same
-- bits (two's complement), so that every seed has a value (`seed` of 0003 is NULL above
-- 2^63 - 1) and the replicates of a condition, one per (lug, bed seed), can be told apart
-- whatever their seeds.
--
-- `pull_held`: result.json's `pull_held` (TRUE when the key is missing, as a result recorded
-- before it was judged reads), copied when the job finishes with the comparison's figures; FALSE
-- too when the result does not read (then `figures_finite` is FALSE and the job is in no
-- comparison). NULL only while not read: a done job with NULL has not been read by this version.
--
-- Both are back-filled from Rust when the store opens (src/store/backfill.rs), found through the
-- two partial indexes.
ALTER TABLE jobs
    ADD COLUMN bed_seed  BIGINT,
    ADD COLUMN pull_held BOOLEAN;

CREATE INDEX jobs_without_bed_seed ON jobs (id) WHERE bed_seed IS NULL;
CREATE INDEX jobs_with_unread_pull_held ON jobs (id) WHERE status = 'done' AND pull_held IS NULL;

-- the comparison's replicates: every done, finite job of a condition, the latest of each
-- (lug, bed seed), read from this index alone; it serves the latest-per-lug table and the
-- conditions' summaries as the index it replaces did
DROP INDEX jobs_by_condition_key;
CREATE INDEX jobs_by_condition_replicate
    ON jobs (condition_key, status, figures_finite, lug_id, bed_seed, id);
