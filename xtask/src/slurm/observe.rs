//! Watching the checkpoints of one shard folder while its task runs, is requeued and resumes.
//!
//! A thread calls [`observe`] every few milliseconds; it keeps the latest state of every
//! `cells/*/checkpoint.json` (record count, finished or not, inode and modification time, so that a
//! rewrite is seen even when the content is the same), when each record count was first reached,
//! and any count that went down (a restart from scratch).

use std::collections::BTreeMap;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Whether polling at most `max_gap` apart would have caught a restart from scratch of a cell
/// killed after `records` iterations, each taking at least `iteration` (as observed, so uncertain
/// by one gap): a restart rewrites the checkpoint with 1, …, `records` - 1 records, for
/// `records - 1` iterations.
pub fn restart_would_be_seen(max_gap: Duration, records: usize, iteration: Duration) -> bool {
    let window = iteration.saturating_sub(max_gap) * (records.saturating_sub(1) as u32);
    records >= 2 && max_gap < window
}

/// A checkpoint as the observer last saw it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Seen {
    /// Finished iterations (`records`).
    pub records: usize,
    /// Whether the run is done (`final_reward` is set).
    pub finished: bool,
    /// The file's inode: an atomic rewrite makes a new one.
    pub ino: u64,
    /// Its modification time, in nanoseconds.
    pub mtime_ns: i64,
}

/// What the observer of one shard folder saw.
#[derive(Debug, Default)]
pub struct Observations {
    /// The latest state per cell.
    pub latest: BTreeMap<String, Seen>,
    /// When each cell's record count first reached each value.
    pub reached: BTreeMap<String, Vec<(usize, Instant)>>,
    /// Cells whose record count went down, with the values.
    pub went_back: Vec<String>,
    /// Poll instants.
    pub polls: Vec<Instant>,
}

/// One look at every `cells/*/checkpoint.json` of a shard folder.
pub fn observe(shard: &Path, obs: &Mutex<Observations>) {
    let now = Instant::now();
    let mut found: Vec<(String, PathBuf, u64, i64)> = Vec::new();
    if let Ok(entries) = std::fs::read_dir(shard.join("cells")) {
        for e in entries.flatten() {
            let path = e.path().join("checkpoint.json");
            if let Ok(m) = std::fs::metadata(&path) {
                let mtime = m.mtime() * 1_000_000_000 + m.mtime_nsec();
                found.push((
                    e.file_name().to_string_lossy().into_owned(),
                    path,
                    m.ino(),
                    mtime,
                ));
            }
        }
    }
    let Ok(mut o) = obs.lock() else { return };
    o.polls.push(now);
    for (cell, path, ino, mtime_ns) in found {
        let unchanged = o
            .latest
            .get(&cell)
            .is_some_and(|s| s.ino == ino && s.mtime_ns == mtime_ns);
        if unchanged {
            continue;
        }
        // The checkpoint is replaced atomically (rename), so a read sees a whole file.
        let Some(v) = std::fs::read_to_string(&path)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        else {
            continue;
        };
        let records = v["records"].as_array().map_or(0, Vec::len);
        let seen = Seen {
            records,
            finished: !v["final_reward"].is_null(),
            ino,
            mtime_ns,
        };
        if let Some(before) = o.latest.get(&cell).map(|s| s.records)
            && before > records
        {
            o.went_back
                .push(format!("{cell}: {before} -> {records} records"));
        }
        let reached = o.reached.entry(cell.clone()).or_default();
        if reached.last().is_none_or(|&(r, _)| r < records) {
            reached.push((records, now));
        }
        o.latest.insert(cell, seen);
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn checkpoint(dir: &Path, cell: &str, records: usize, finished: bool) {
        let cdir = dir.join("cells").join(cell);
        std::fs::create_dir_all(&cdir).unwrap();
        let recs = vec![serde_json::json!({"iteration": 0}); records];
        let v = serde_json::json!({"records": recs, "final_reward": finished.then_some(-0.5)});
        // a new file renamed into place, as the sweep does
        let tmp = cdir.join(".tmp");
        std::fs::write(&tmp, v.to_string()).unwrap();
        std::fs::rename(&tmp, cdir.join("checkpoint.json")).unwrap();
    }

    #[test]
    fn rewrites_and_restarts_are_seen() {
        let dir = std::env::temp_dir().join(format!("xtask-observe-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let obs = Mutex::new(Observations::default());
        observe(&dir, &obs); // no folder yet: nothing seen
        checkpoint(&dir, "a", 3, true);
        checkpoint(&dir, "b", 1, false);
        observe(&dir, &obs);
        checkpoint(&dir, "b", 2, false);
        observe(&dir, &obs);
        let before = obs.lock().unwrap().latest["a"];
        checkpoint(&dir, "a", 3, true); // same content, rewritten
        checkpoint(&dir, "b", 1, false); // started over
        observe(&dir, &obs);
        let o = obs.into_inner().unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(o.polls.len(), 4);
        assert_eq!(o.latest["b"].records, 1);
        assert!(o.latest["a"].finished && !o.latest["b"].finished);
        assert_ne!(
            o.latest["a"], before,
            "a rewrite with the same content must be seen"
        );
        assert_eq!(o.went_back, ["b: 2 -> 1 records"]);
        assert_eq!(
            o.reached["b"].iter().map(|r| r.0).collect::<Vec<_>>(),
            [1, 2]
        );
    }

    #[test]
    fn a_restart_is_visible_only_to_fine_enough_polling() {
        let ms = Duration::from_millis;
        assert!(restart_would_be_seen(ms(10), 2, ms(200)));
        assert!(restart_would_be_seen(ms(50), 3, ms(200)));
        // the observed iteration may be one gap longer than the real one
        assert!(!restart_would_be_seen(ms(150), 3, ms(200)));
        assert!(!restart_would_be_seen(ms(150), 2, ms(200)));
        // with one record, a restart's first checkpoint equals the old one
        assert!(!restart_would_be_seen(ms(1), 1, ms(200)));
        assert!(!restart_would_be_seen(ms(300), 5, ms(200)));
    }
}
