//! Which recordings to keep: a budget of total size and age for the recordings folder, so that
//! a dog used every day does not fill the laptop's disk. The oldest recordings go first; the
//! current run's recording is never removed (even when it alone is over the budget).

use std::path::Path;
use std::time::Duration;

use crate::recorder::{Recording, list};

/// Default total size of the recordings folder: 2 GB (a few weeks of daily use at zstd's
/// ≈ 10 MB an hour).
pub const DEFAULT_MAX_BYTES: u64 = 2_000_000_000;
/// Default age after which a recording is removed: 30 days.
pub const DEFAULT_MAX_AGE: Duration = Duration::from_secs(30 * 24 * 3600);
/// How often a running server applies the budget.
pub const PRUNE_EVERY: Duration = Duration::from_secs(600);

/// The recordings folder's budget.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Budget {
    /// Most bytes all recordings together may take.
    pub max_bytes: u64,
    /// Oldest a recording may be (by its last write).
    pub max_age: Duration,
}

impl Default for Budget {
    fn default() -> Self {
        Budget { max_bytes: DEFAULT_MAX_BYTES, max_age: DEFAULT_MAX_AGE }
    }
}

impl std::str::FromStr for Budget {
    type Err = String;

    /// `SIZE`, `AGE` or `SIZE,AGE`: a size in `MB` or `GB` (decimal, as disks are sold), an age
    /// in `d` (days) or `h` (hours); what is not given keeps its default. E.g. `500MB,7d`.
    fn from_str(text: &str) -> Result<Budget, String> {
        let mut budget = Budget::default();
        for part in text.split(',').map(str::trim) {
            let (number, unit) = part.split_at(part.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(part.len()));
            let value: f64 =
                number.trim().parse().map_err(|_| format!("{part:?}: expected e.g. 500MB, 2GB, 7d or 12h"))?;
            if !(value.is_finite() && value > 0.0) {
                return Err(format!("{part:?}: must be positive"));
            }
            match unit.to_ascii_lowercase().as_str() {
                "mb" => budget.max_bytes = (value * 1e6) as u64,
                "gb" => budget.max_bytes = (value * 1e9) as u64,
                "d" => budget.max_age = Duration::from_secs_f64(value * 86_400.0),
                "h" => budget.max_age = Duration::from_secs_f64(value * 3_600.0),
                _ => return Err(format!("{part:?}: the unit must be MB, GB, d or h")),
            }
        }
        Ok(budget)
    }
}

/// Which of `recordings` (newest first, as [`list`] gives them) to remove at `now_ms`: every
/// one older than the budget's age, then the oldest until the rest fit its size. `current` is
/// never chosen.
pub fn to_remove<'a>(recordings: &'a [Recording], current: &str, budget: Budget, now_ms: i64) -> Vec<&'a Recording> {
    let oldest_kept = now_ms - budget.max_age.as_millis() as i64;
    let mut total: u64 = recordings.iter().map(|r| r.bytes).sum();
    let mut chosen = Vec::new();
    for recording in recordings.iter().rev().filter(|r| r.name != current) {
        if recording.modified_ms < oldest_kept || total > budget.max_bytes {
            total -= recording.bytes;
            chosen.push(recording);
        }
    }
    chosen
}

/// Apply `budget` to the recordings in `dir`, keeping `current`; returns how many were removed.
/// A file that cannot be removed is logged and skipped.
pub fn prune(dir: &Path, current: &str, budget: Budget) -> usize {
    let now_ms = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_millis() as i64);
    let recordings = list(dir);
    let mut removed = 0;
    for recording in to_remove(&recordings, current, budget, now_ms) {
        match std::fs::remove_file(dir.join(&recording.name)) {
            Ok(()) => {
                tracing::info!(name = recording.name, bytes = recording.bytes, "old recording removed (budget)");
                removed += 1;
            }
            Err(e) => tracing::warn!(name = recording.name, "cannot remove an old recording: {e}"),
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    fn recording(name: &str, bytes: u64, modified_ms: i64) -> Recording {
        Recording { name: name.into(), bytes, modified_ms }
    }

    #[test]
    fn budgets_parse_with_units_and_defaults() {
        assert_eq!("500MB,7d".parse(), Ok(Budget { max_bytes: 500_000_000, max_age: Duration::from_secs(7 * 86_400) }));
        assert_eq!("2gb".parse(), Ok(Budget { max_bytes: 2_000_000_000, max_age: DEFAULT_MAX_AGE }));
        assert_eq!("12h".parse(), Ok(Budget { max_bytes: DEFAULT_MAX_BYTES, max_age: Duration::from_secs(12 * 3600) }));
        for bad in ["", "500", "5TB", "-1GB", "0d", "GB", "1GB,,2d"] {
            assert!(bad.parse::<Budget>().is_err(), "{bad:?} is refused");
        }
    }

    #[test]
    fn the_oldest_go_first_and_the_current_run_stays() {
        let day = 86_400_000;
        let now = 100 * day;
        // Newest first, as `list` gives them.
        let all = [
            recording("session-5.mcap", 600, now),
            recording("session-4.mcap", 300, now - day),
            recording("session-3.mcap", 300, now - 2 * day),
            recording("session-2.mcap", 300, now - 3 * day),
            recording("session-1.mcap", 300, now - 40 * day),
        ];
        let names = |chosen: Vec<&Recording>| chosen.iter().map(|r| r.name.clone()).collect::<Vec<_>>();
        let budget = Budget { max_bytes: 1_300, max_age: DEFAULT_MAX_AGE };
        // session-1 is too old; then 1,500 bytes are left, over 1,300: session-2 goes too.
        assert_eq!(names(to_remove(&all, "session-5.mcap", budget, now)), ["session-1.mcap", "session-2.mcap"]);
        // The current run is kept even when it alone is over the budget.
        let tiny = Budget { max_bytes: 100, max_age: DEFAULT_MAX_AGE };
        assert_eq!(to_remove(&all, "session-5.mcap", tiny, now).len(), 4);
        let roomy = Budget { max_bytes: u64::MAX, max_age: Duration::from_secs(365 * 86_400) };
        assert!(to_remove(&all, "session-5.mcap", roomy, now).is_empty());
    }

    #[test]
    fn pruning_a_folder_removes_files_and_keeps_the_current_one() {
        let dir = std::env::temp_dir().join(format!("pawlink-retention-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (name, bytes) in [("session-1.mcap", 5_000), ("session-2.mcap", 5_000), ("notes.txt", 50_000)] {
            std::fs::write(dir.join(name), vec![0u8; bytes]).unwrap();
        }
        let budget = Budget { max_bytes: 6_000, max_age: DEFAULT_MAX_AGE };
        assert_eq!(prune(&dir, "session-2.mcap", budget), 1);
        assert!(!dir.join("session-1.mcap").exists());
        assert!(dir.join("session-2.mcap").exists(), "the current run's recording stays");
        assert!(dir.join("notes.txt").exists(), "only recordings are touched");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
