-- The bed-after picture of a job: `bed_after.svg` (src/artefacts/snapshots.rs), the discs after
-- the pass coloured by displacement with the wheel's outline. The store keeps no disc positions,
-- so the worker draws the picture when the run ends and stores its text with the result, in the
-- same transaction (src/store/jobs.rs, `finish_with_picture`). NULL for the results of jobs that
-- finished before this column, and for a picture that could not be drawn or was over the
-- worker's bound (src/queue/job.rs, BED_AFTER_MAX_BYTES): GET /api/jobs/{id}/bed_after.svg then
-- answers 404 `not_available`.
ALTER TABLE results ADD COLUMN bed_after_svg TEXT;
