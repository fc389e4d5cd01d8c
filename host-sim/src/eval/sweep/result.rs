//! The compact result of a finished sweep cell, `cells/<id>/result.json`, and the pack of a
//! folder's results, `results.jsonl.gz`: everything `aggregate` and `merge` read, small enough to
//! commit (the checkpoints, which hold every iteration's covariance, stay for resuming only).
//!
//! A result is one line of JSON (fields in this order; `f64` values are written so that they read
//! back bit-exactly):
//!
//! ```json
//! {"format":"reprise-sweep-cell","version":1,"cell":"A-t03-full-s5.10-r0",
//!  "fingerprint":"{…the cell's setup as JSON…} v0.1.0 a=… b=…",
//!  "reward_of_mean":[one per iteration],"mean_reward":[…],"failed":[…],
//!  "final_reward":-0.41,"init_mean":[18],"init_std":[18],"final_mean":[18],
//!  "checksum":"fnv1a64:0123456789abcdef"}
//! ```
//!
//! - `fingerprint`: the learning run's fingerprint ([`crate::eval::experiment::Setup::fingerprint`]:
//!   its setup with the seed, the program version and the reward constants). A sweep accepts a result
//!   only where the plan's cell of that id has exactly this fingerprint.
//! - per iteration `i` (0-based): `reward_of_mean[i]`, the reward of the search mean the samples of
//!   iteration `i` were drawn from (so `reward_of_mean[0]` is the start); `mean_reward[i]`, the mean
//!   reward of its samples; `failed[i]`, its failed rollouts (samples and mean).
//! - `final_reward`: the reward of the mean after the last update; `final_mean`, that mean (the
//!   learned skill's weights, for Figure 5); `init_mean` and `init_std`, the initial search mean and
//!   the square roots of the initial covariance's diagonal (Figure 5's bars).
//! - `checksum`: FNV-1a (64 bit) of the same line with `"checksum":""`, so that an edited or
//!   damaged file is refused (a recomputed checksum is caught by the fingerprint check, which is
//!   what makes a result trustworthy, or by the checks of [`CellResult::parse`]).
//!
//! The pack is the gzip stream (flate2, best compression, no file name, time stamp 0: the same
//! results give the same bytes) of the results' lines, each followed by `\n`, in the plan's order;
//! a line of the pack is byte for byte its cell's `result.json`.
//!
//! A run that a stop rule ended early ([`crate::learn::StopRule`], `reprise sweep --stop-window
//! --stop-tol`) has fewer iterations than the plan; its `final_reward` is that of the mean its last
//! update gave, as for a run of the full budget.
//!
//! **Uses:** [`crate::learn::episodic`] (the state a result is made of), [`crate::learn::stop`]
//! (to check where a stopped run ended), [`crate::io::atomic`]; nothing of `eval::sweep`, which
//! uses this module.

use crate::WEIGHTS;
use crate::learn::episodic::State;
use crate::learn::stop::StopRule;
use anyhow::{Context, Result, bail, ensure};
use serde::{Deserialize, Serialize};
use std::io::{Read, Write};
use std::path::Path;

/// The `format` field of every cell result.
pub const FORMAT: &str = "reprise-sweep-cell";
/// The version this program writes and reads.
pub const VERSION: u32 = 1;
/// The file name of a cell's result, in its folder `cells/<id>/`.
pub const RESULT_FILE: &str = "result.json";
/// The file name of a folder's pack.
pub const PACK_FILE: &str = "results.jsonl.gz";
/// The largest pack this program unpacks (bytes after decompression): far above the paper-scale
/// protocol's 7 MB, far below a memory problem.
pub const MAX_UNPACKED: u64 = 1 << 30;

/// The compact result of one finished cell (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellResult {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// The cell's id.
    pub cell: String,
    /// The learning run's fingerprint.
    pub fingerprint: String,
    /// Reward of the search mean per iteration (before its update).
    pub reward_of_mean: Vec<f64>,
    /// Mean reward of the samples per iteration.
    pub mean_reward: Vec<f64>,
    /// Failed rollouts per iteration (samples and mean).
    pub failed: Vec<usize>,
    /// Reward of the final mean.
    pub final_reward: f64,
    /// The initial search mean.
    pub init_mean: Vec<f64>,
    /// The initial search standard deviation per parameter.
    pub init_std: Vec<f64>,
    /// The final search mean.
    pub final_mean: Vec<f64>,
    /// `fnv1a64:` and 16 hex digits.
    pub checksum: String,
}

impl CellResult {
    /// The result of cell `cell` from the final state of its run.
    ///
    /// # Errors
    /// When the run is not finished or the state has the wrong shape.
    pub fn from_state(cell: &str, state: &State) -> Result<Self> {
        let final_reward = state
            .final_reward
            .with_context(|| format!("cell {cell} has not finished"))?;
        ensure!(
            state.init_cov.len() == WEIGHTS && state.init_cov.iter().all(|r| r.len() == WEIGHTS),
            "cell {cell}: the checkpoint's initial covariance is not {WEIGHTS} x {WEIGHTS}"
        );
        let mut r = Self {
            format: FORMAT.into(),
            version: VERSION,
            cell: cell.into(),
            fingerprint: state.fingerprint.clone(),
            reward_of_mean: state.records.iter().map(|r| r.reward_of_mean).collect(),
            mean_reward: state.records.iter().map(|r| r.mean_reward).collect(),
            failed: state.records.iter().map(|r| r.failed).collect(),
            final_reward,
            init_mean: state.init_mean.clone(),
            init_std: (0..WEIGHTS).map(|i| state.init_cov[i][i].sqrt()).collect(),
            final_mean: state.mean.clone(),
            checksum: String::new(),
        };
        r.checksum = r.compute_checksum()?;
        r.check_shape()
            .with_context(|| format!("cell {cell}: the finished state"))?;
        Ok(r)
    }

    /// Iterations of the run.
    pub fn iterations(&self) -> usize {
        self.reward_of_mean.len()
    }

    /// The checksum of the result's content (the line with an empty `checksum`).
    ///
    /// # Errors
    /// When the result cannot be serialised (never for finite values).
    pub fn compute_checksum(&self) -> Result<String> {
        let mut blank = self.clone();
        blank.checksum.clear();
        let text = serde_json::to_string(&blank).context("cannot serialise a cell result")?;
        Ok(format!(
            "fnv1a64:{:016x}",
            crate::io::fnv1a64(text.as_bytes())
        ))
    }

    /// The result as its one line of JSON (no newline).
    ///
    /// # Errors
    /// When the result cannot be serialised.
    pub fn to_line(&self) -> Result<String> {
        serde_json::to_string(self).context("cannot serialise a cell result")
    }

    /// Parse and check one result line (or `result.json`'s text): format, version, checksum,
    /// shapes, finite values. Whether it belongs to a plan is [`CellResult::check_identity`]'s job.
    ///
    /// # Errors
    /// Naming what is wrong.
    pub fn parse(text: &str) -> Result<Self> {
        let v: serde_json::Value =
            serde_json::from_str(text.trim_end_matches('\n')).context("not valid JSON")?;
        let format = v.get("format").and_then(serde_json::Value::as_str);
        ensure!(
            format == Some(FORMAT),
            "not a sweep cell result (format {:?}, expected {FORMAT:?})",
            format.unwrap_or("missing")
        );
        let version = v.get("version").and_then(serde_json::Value::as_u64);
        ensure!(
            version == Some(u64::from(VERSION)),
            "a cell result of version {}; this program reads version {VERSION} (run the sweep with \
             the program that wrote it, or run the cell again)",
            version.map_or("missing".to_string(), |x| x.to_string())
        );
        let r: Self = serde_json::from_value(v).context("malformed cell result")?;
        let want = r.compute_checksum()?;
        ensure!(
            r.checksum == want,
            "checksum mismatch (the file says {}, its content gives {want}): the result was \
             edited or damaged",
            r.checksum
        );
        r.check_shape()?;
        Ok(r)
    }

    fn check_shape(&self) -> Result<()> {
        let n = self.reward_of_mean.len();
        ensure!(n >= 1, "a cell result without iterations");
        ensure!(
            self.mean_reward.len() == n && self.failed.len() == n,
            "`reward_of_mean`, `mean_reward` and `failed` have {n}, {} and {} entries",
            self.mean_reward.len(),
            self.failed.len()
        );
        for (name, v) in [
            ("init_mean", &self.init_mean),
            ("init_std", &self.init_std),
            ("final_mean", &self.final_mean),
        ] {
            ensure!(
                v.len() == WEIGHTS,
                "`{name}` has {} entries, expected {WEIGHTS}",
                v.len()
            );
        }
        let finite = |name: &str, v: &[f64]| -> Result<()> {
            match v.iter().position(|x| !x.is_finite()) {
                Some(i) => bail!("`{name}`[{i}] is not finite"),
                None => Ok(()),
            }
        };
        finite("reward_of_mean", &self.reward_of_mean)?;
        finite("mean_reward", &self.mean_reward)?;
        finite("final_reward", &[self.final_reward])?;
        finite("init_mean", &self.init_mean)?;
        finite("init_std", &self.init_std)?;
        finite("final_mean", &self.final_mean)?;
        ensure!(
            self.init_std.iter().all(|s| *s >= 0.0),
            "`init_std` has a negative entry"
        );
        Ok(())
    }

    /// Check that this is the result of the plan's cell `cell`, whose run has `fingerprint`,
    /// `iterations` iterations (with a stop rule: at most that many, ending exactly where the rule
    /// ends the run) and `samples` samples per iteration.
    ///
    /// # Errors
    /// Another cell's result (a copy), another fingerprint (edited, another version or seed), or
    /// counts that do not fit.
    pub fn check_identity(
        &self,
        cell: &str,
        fingerprint: &str,
        iterations: usize,
        samples: usize,
        stop: Option<StopRule>,
    ) -> Result<()> {
        ensure!(
            self.cell == cell,
            "holds the result of cell {}, not of cell {cell} (copied from another cell's folder?)",
            self.cell
        );
        ensure!(
            self.fingerprint == fingerprint,
            "the result of cell {cell} was computed with other settings or by another program \
             version than the plan's cell:\n  result: {}\n  plan:   {fingerprint}",
            self.fingerprint
        );
        let n = self.iterations();
        match stop {
            None => ensure!(
                n == iterations,
                "the result of cell {cell} has {n} iterations, the plan {iterations}"
            ),
            Some(rule) => {
                ensure!(
                    n <= iterations,
                    "the result of cell {cell} has {n} iterations, the plan at most {iterations}"
                );
                if let Some(t) = rule.stop_at(&self.reward_of_mean) {
                    bail!(
                        "the result of cell {cell} goes on after iteration {}, where its stop \
                         rule ({rule}) ends the run",
                        t + 1
                    );
                }
                ensure!(
                    n == iterations || rule.stops(&self.reward_of_mean),
                    "the result of cell {cell} ends after {n} of the plan's {iterations} \
                     iterations, where its stop rule ({rule}) does not end the run"
                );
            }
        }
        if let Some(i) = self.failed.iter().position(|&f| f > samples + 1) {
            bail!(
                "the result of cell {cell} counts {} failed rollouts in iteration {i}, more than \
                 its {} rollouts",
                self.failed[i],
                samples + 1
            );
        }
        Ok(())
    }
}

/// Write `result` as `dir/result.json` (its line and a newline), atomically.
///
/// # Errors
/// When the file cannot be written.
pub fn write(dir: &Path, result: &CellResult) -> Result<()> {
    let mut line = result.to_line()?;
    line.push('\n');
    crate::io::atomic::write(&dir.join(RESULT_FILE), line.as_bytes())
}

/// The pack of result lines (without newlines), in order.
///
/// # Errors
/// When compression fails (it does not, in memory).
pub fn pack(lines: &[String]) -> Result<Vec<u8>> {
    let mut gz = flate2::GzBuilder::new()
        .mtime(0)
        .write(Vec::new(), flate2::Compression::best());
    for l in lines {
        gz.write_all(l.as_bytes())
            .and_then(|()| gz.write_all(b"\n"))
            .context("cannot compress the results")?;
    }
    gz.finish().context("cannot compress the results")
}

/// The shortest line a pack holds: a result's fixed fields alone (format, version, cell id,
/// fingerprint, checksum) are longer. Refusing shorter lines as they are read bounds the memory
/// of the lines (each at least this long) by the text's, whatever the pack holds.
pub const MIN_LINE_BYTES: usize = 200;

/// The lines of a pack (without newlines): one gzip stream and nothing after it.
///
/// # Errors
/// Not gzip, damaged, with data after its stream (two packs joined), larger than [`MAX_UNPACKED`],
/// not UTF-8, or a line shorter than [`MIN_LINE_BYTES`] (naming it).
pub fn unpack(bytes: &[u8]) -> Result<Vec<String>> {
    let mut text = String::new();
    let mut decoder = flate2::bufread::GzDecoder::new(bytes);
    let n = (&mut decoder)
        .take(MAX_UNPACKED + 1)
        .read_to_string(&mut text)
        .context("not a readable gzip stream of text (damaged or not a pack)")?;
    ensure!(
        n as u64 <= MAX_UNPACKED,
        "unpacks to more than {MAX_UNPACKED} bytes"
    );
    ensure!(
        decoder.into_inner().is_empty(),
        "holds data after its gzip stream (two packs joined, or damage); a pack is one stream"
    );
    let mut lines = Vec::new();
    for (i, line) in text.lines().enumerate() {
        ensure!(
            line.len() >= MIN_LINE_BYTES,
            "line {} is {} bytes, shorter than any cell result ({MIN_LINE_BYTES})",
            i + 1,
            line.len()
        );
        lines.push(line.to_string());
    }
    Ok(lines)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::learn::episodic::IterationRecord;

    fn state(iterations: usize) -> State {
        let rec = |i: usize| IterationRecord {
            iteration: i,
            mean_reward: -1.0 + 0.01 * i as f64,
            reward_of_mean: -0.9 + 0.01 * i as f64,
            best_sample: -0.5,
            eta: 1.0,
            kl: 0.4,
            failed: i % 2,
        };
        State {
            fingerprint: "fp v0".into(),
            init_mean: (0..WEIGHTS).map(|i| i as f64 * 0.1).collect(),
            init_cov: (0..WEIGHTS)
                .map(|r| {
                    (0..WEIGHTS)
                        .map(|c| if r == c { 0.04 } else { 0.0 })
                        .collect()
                })
                .collect(),
            mean: vec![0.3; WEIGHTS],
            cov: vec![vec![0.0; WEIGHTS]; WEIGHTS],
            records: (0..iterations).map(rec).collect(),
            final_reward: Some(-0.1 / 3.0),
            cmaes: None,
        }
    }

    #[test]
    fn a_result_round_trips_bit_exactly() {
        let r = CellResult::from_state("A-t01-full-s2-r0", &state(5)).unwrap();
        assert_eq!(r.init_std[0], 0.2);
        let line = r.to_line().unwrap();
        assert!(!line.contains('\n'));
        let back = CellResult::parse(&line).unwrap();
        assert_eq!(back, r);
        assert_eq!(back.final_reward.to_bits(), (-0.1f64 / 3.0).to_bits());
        back.check_identity("A-t01-full-s2-r0", "fp v0", 5, 4, None)
            .unwrap();
    }

    /// With a stop rule a result may be shorter than the plan, but only where the rule ends the
    /// run: its rewards of the mean (here rising by 0.01 per iteration) decide.
    #[test]
    fn a_stopped_result_must_end_where_its_rule_ends_the_run() {
        let flat = StopRule {
            window: 2,
            tol: 0.02,
        };
        let never = StopRule {
            window: 2,
            tol: 0.005,
        };
        let of = |n| CellResult::from_state("c", &state(n)).unwrap();
        // the rule ends the run after its second iteration
        of(2)
            .check_identity("c", "fp v0", 5, 4, Some(flat))
            .unwrap();
        // a rule that never fires: the whole budget, and only it
        of(5)
            .check_identity("c", "fp v0", 5, 4, Some(never))
            .unwrap();
        let e = |r: CellResult, stop| {
            r.check_identity("c", "fp v0", 5, 4, stop)
                .unwrap_err()
                .to_string()
        };
        assert!(
            e(of(5), Some(flat)).contains("goes on after iteration 2, where its stop rule"),
            "{}",
            e(of(5), Some(flat))
        );
        assert!(e(of(2), Some(never)).contains("ends after 2 of the plan's 5 iterations"));
        assert!(e(of(6), Some(never)).contains("6 iterations, the plan at most 5"));
        // without a rule a short result is refused as before
        assert!(e(of(2), None).contains("2 iterations, the plan 5"));
    }

    #[test]
    fn edits_are_refused() {
        let r = CellResult::from_state("c", &state(3)).unwrap();
        let line = r.to_line().unwrap();
        // an edited value without a new checksum
        let edited = line.replace("\"final_reward\":-0.0", "\"final_reward\":-0.1");
        assert_ne!(edited, line);
        let e = CellResult::parse(&edited).unwrap_err();
        assert!(format!("{e:#}").contains("checksum mismatch"), "{e:#}");
        // an edit with a recomputed checksum is caught by the identity check
        let mut other = r.clone();
        other.fingerprint = "fp v9".into();
        other.checksum = other.compute_checksum().unwrap();
        let other = CellResult::parse(&other.to_line().unwrap()).unwrap();
        let e = other.check_identity("c", "fp v0", 3, 4, None).unwrap_err();
        assert!(e.to_string().contains("other settings"), "{e}");
        let e = r.check_identity("d", "fp v0", 3, 4, None).unwrap_err();
        assert!(e.to_string().contains("not of cell d"), "{e}");
        let e = r.check_identity("c", "fp v0", 4, 4, None).unwrap_err();
        assert!(e.to_string().contains("3 iterations"), "{e}");
        let mut many = r.clone();
        many.failed[1] = 6;
        let e = many.check_identity("c", "fp v0", 3, 4, None).unwrap_err();
        assert!(e.to_string().contains("failed rollouts"), "{e}");
        // wrong shapes, non-finite values, other formats and versions
        let mut short = r.clone();
        short.final_mean.pop();
        short.checksum = short.compute_checksum().unwrap();
        let e = CellResult::parse(&short.to_line().unwrap()).unwrap_err();
        assert!(e.to_string().contains("`final_mean` has 17"), "{e}");
        let e = CellResult::parse(&line.replace("\"version\":1", "\"version\":7")).unwrap_err();
        assert!(e.to_string().contains("version 7"), "{e}");
        let e = CellResult::parse("{\"format\":\"x\"}").unwrap_err();
        assert!(e.to_string().contains("not a sweep cell result"), "{e}");
        let inf = line.replace("\"final_reward\":", "\"final_reward\":1e999,\"x\":");
        assert!(CellResult::parse(&inf).is_err());
    }

    #[test]
    fn a_pack_is_deterministic_and_round_trips() {
        let lines: Vec<String> = (0..4)
            .map(|i| {
                CellResult::from_state(&format!("c{i}"), &state(3 + i))
                    .unwrap()
                    .to_line()
                    .unwrap()
            })
            .collect();
        let a = pack(&lines).unwrap();
        assert_eq!(a, pack(&lines).unwrap());
        assert_eq!(unpack(&a).unwrap(), lines);
        assert!(unpack(b"not gzip").is_err());
        assert!(unpack(&a[..a.len() / 2]).is_err());
    }
}
