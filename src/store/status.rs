//! The status of a row of queued work (jobs and diagnoses share it): an enum in Rust, the same
//! snake_case word as TEXT in the database (where a `CHECK` constraint holds it to these five) and
//! in the API's JSON, so a typo in a handler is a compile error instead of a filter that matches
//! nothing.

use serde::{Deserialize, Serialize};

/// Where a row of queued work is in its life: queued → running → done | failed, queued | running →
/// cancelled, and running → queued again when its lease runs out or its worker hands it back.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Waiting for a worker.
    Queued,
    /// Claimed by a worker under a lease.
    Running,
    /// Ended with its result (or report) stored.
    Done,
    /// Ended with an error message.
    Failed,
    /// Cancelled before it ended.
    Cancelled,
}

impl Status {
    /// Every status, in the order of a row's life.
    pub const ALL: [Status; 5] = [
        Status::Queued,
        Status::Running,
        Status::Done,
        Status::Failed,
        Status::Cancelled,
    ];

    /// The word stored in the `status` column and shown in the API.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Queued => "queued",
            Status::Running => "running",
            Status::Done => "done",
            Status::Failed => "failed",
            Status::Cancelled => "cancelled",
        }
    }

    /// The status stored as `word`; None for a word no version of lugdem writes.
    pub fn parse(word: &str) -> Option<Status> {
        Status::ALL.into_iter().find(|s| s.as_str() == word)
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_status_reads_back_from_its_word_and_serialises_as_it() {
        for s in Status::ALL {
            assert_eq!(Status::parse(s.as_str()), Some(s));
            assert_eq!(serde_json::to_value(s).unwrap(), s.as_str());
        }
        assert_eq!(Status::parse("Done"), None);
    }
}
