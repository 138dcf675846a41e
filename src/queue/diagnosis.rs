//! A diagnosis as a [`Study`] ([`super::study`]): its simulations queued as items of
//! `diagnosis_sims`, run by this worker's rayon pool and by every idle worker of the cluster
//! ([`super::sims::QueueSimulator`]), their beds from the file cache, the store or settling, as
//! for jobs ([`super::beds`]); the report stored once. A diagnosis claimed again (its worker died
//! or shut down) reads the simulations already done instead of running them.

use serde::Deserialize;

use super::sims::{DiagnosisSims, QueueSimulator};
use super::study::{Study, StudyWork};
use super::worker::{run_one, Outcome, Queue, Ran};
use crate::diagnosis::{diagnose, DiagnosisError, MeasuredData, Settings};
use crate::store::studies::StudyTable;
use crate::store::{diagnoses, StoreError};

/// What `POST /api/diagnoses` stores: the data set and the settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Request {
    /// The measured data set.
    pub measured: MeasuredData,
    /// How to run.
    #[serde(default)]
    pub settings: Settings,
}

/// A diagnosis as a [`Study`].
pub(crate) struct Diagnosis;

impl Study for Diagnosis {
    const NAME: &'static str = "diagnosis";
    const TABLE: &'static StudyTable = &diagnoses::DIAGNOSES;
    type Request = Request;
    type Sims = DiagnosisSims;

    fn run(
        request: Request,
        sim: QueueSimulator,
        progress: &(dyn Fn(f64) + Sync),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Ran<String> {
        match diagnose(&request.measured, &request.settings, &sim, progress, stop) {
            Ok(report) => Ran::Done(serde_json::to_string(&report).expect("report serialises")),
            Err(DiagnosisError::Cancelled) => Ran::Stopped,
            Err(e) => Ran::Failed(e.to_string()),
        }
    }

    fn outcome(id: i64) -> Outcome {
        Outcome::Diagnosed(id)
    }
}

/// The diagnoses of the `diagnoses` table as leased work.
pub(crate) type DiagnosisWork = StudyWork<Diagnosis>;

/// Claims the oldest claimable diagnosis and runs it to its end.
pub async fn run_next_diagnosis(q: &Queue) -> Result<Outcome, StoreError> {
    run_one::<DiagnosisWork>(q).await
}
