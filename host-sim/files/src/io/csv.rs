//! Demonstrations and object paths as CSV (the formats of `docs/formats.md`).
//!
//! - A **demonstration** ([`read_demo`]): a header `t,q1,…,qJ` (`J` the robot profile's joints:
//!   [`JOINTS`] = 3 for the pusher), then one row per sample: the time in seconds and the joint
//!   angles in radians. Any number of samples (at least two per basis function of the skill it is
//!   for: [`MIN_DEMO_SAMPLES`] for the pusher's) and any duration; time
//!   strictly increasing. It is resampled to
//!   phase, `z = (t - t_0) / (t_N - t_0)`, at `n` evenly spaced phases ([`Demonstration::resampled`],
//!   linear interpolation), the form `reprise_core::ProMp::fit` takes.
//! - An **object path** ([`read_path`]): a header `x,y` (points evenly spaced in time over the
//!   movement, the first at its start, the last at its end) or `t,x,y` (times in seconds from the
//!   movement's start, strictly increasing, at most its duration; before the first time the first
//!   point holds, after the last the last). It is resampled to the descriptor's
//!   [`DESCRIPTOR_POINTS`] times, `(i + 1) 40 ms` ([`ObjectPath::descriptor`]).
//!
//! Fields are separated by commas, spaces around them are ignored, empty lines and lines starting
//! with `#` are skipped. Rows are counted as lines of the file (the header is row 1 when nothing
//! precedes it) and columns from 1, so that every refusal names the file, the row and the column:
//! a ragged row, a field that is not a number or not finite, time that does not increase, too few
//! samples, a joint angle outside the robot profile's range. Files longer than [`MAX_FILE_BYTES`]
//! or with more than [`MAX_ROWS`] rows are refused before they are parsed.
//!
//! Written by [`write_demo`] and [`write_path`] with `f64`'s shortest round-trip form, so that a
//! file Reprise wrote reads back bit-exactly.
//!
//! **May use:** `reprise_core` (the robot profile) and the crate's shapes.

use crate::{DESCRIPTOR_POINTS, DESCRIPTOR_STRIDE, DURATION_S, HostDescriptor, JOINTS, TICK_S};
use anyhow::{Result, bail, ensure};
use nalgebra::SVector;
use reprise_core::RobotProfile;
use std::fmt::Write as _;
use std::path::Path;

/// The longest CSV file this program reads (bytes).
pub const MAX_FILE_BYTES: u64 = 64 << 20;
/// The most data rows of a CSV file.
pub const MAX_ROWS: usize = 1_000_000;
/// The fewest samples of a demonstration for a skill of `basis` basis functions per joint: two per
/// basis function.
pub const fn min_demo_samples(basis: usize) -> usize {
    2 * basis
}

/// The fewest samples of a demonstration for the pusher's skills ([`min_demo_samples`] of
/// [`crate::BASIS`]).
pub const MIN_DEMO_SAMPLES: usize = min_demo_samples(crate::BASIS);

/// A table of numbers read from a CSV file: each row with its line number.
struct Table {
    header: Vec<String>,
    rows: Vec<(usize, Vec<f64>)>,
}

fn read_table(path: &Path, what: &str) -> Result<Table> {
    let text = crate::io::read_capped(path, MAX_FILE_BYTES, what)?;
    let name = path.display();
    ensure!(
        !text.contains('\r') || text.contains('\n'),
        "{what} {name}: its line endings are CR only (old Mac style), so it reads as one line; \
         save it with LF or CRLF line endings"
    );
    let mut header: Option<Vec<String>> = None;
    let mut rows = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let row = n + 1;
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() == 1 {
            for (sep, what_sep) in [('\t', "tabs"), (';', "semicolons")] {
                ensure!(
                    !line.contains(sep),
                    "{what} {name} row {row}: the fields are separated by {what_sep}; this \
                     format separates them by commas (`t,q1,q2,q3`, `x,y`, docs/formats.md)"
                );
            }
        }
        let Some(h) = &header else {
            header = Some(fields.iter().map(|f| f.to_ascii_lowercase()).collect());
            continue;
        };
        ensure!(
            fields.len() == h.len(),
            "{what} {name} row {row}: {} columns, but the header (`{}`) has {}",
            fields.len(),
            h.join(","),
            h.len()
        );
        ensure!(
            rows.len() < MAX_ROWS,
            "{what} {name} row {row}: more than {MAX_ROWS} rows"
        );
        let mut values = Vec::with_capacity(fields.len());
        for (c, f) in fields.iter().enumerate() {
            let col = c + 1;
            let v: f64 = f.parse().map_err(|_| {
                anyhow::anyhow!(
                    "{what} {name} row {row} column {col} (`{}`): {f:?} is not a number",
                    h[c]
                )
            })?;
            ensure!(
                v.is_finite(),
                "{what} {name} row {row} column {col} (`{}`): {f} is not finite",
                h[c]
            );
            values.push(v);
        }
        rows.push((row, values));
    }
    let Some(header) = header else {
        bail!("{what} {name} is empty: it needs a header row and data rows");
    };
    Ok(Table { header, rows })
}

/// Check that column 0 (time) strictly increases.
fn check_time(table: &Table, what: &str, path: &Path) -> Result<()> {
    for pair in table.rows.windows(2) {
        let ((_, a), (row, b)) = (&pair[0], &pair[1]);
        ensure!(
            b[0] > a[0],
            "{what} {} row {row} column 1 (`t`): time {} s does not come after the previous \
             row's {} s (time must increase strictly)",
            path.display(),
            crate::io::short(b[0]),
            crate::io::short(a[0])
        );
    }
    Ok(())
}

/// The header of a demonstration of the pusher: `t,q1,q2,q3`.
pub fn demo_header() -> String {
    demo_header_of(JOINTS)
}

/// The header of a demonstration of `joints` joints: `t,q1,…,qJ`.
pub fn demo_header_of(joints: usize) -> String {
    let mut h = String::from("t");
    for j in 1..=joints {
        let _ = write!(h, ",q{j}");
    }
    h
}

/// A recorded demonstration of `J` joints (the pusher's 3 unless said): sample times (s) and joint
/// angles (rad).
#[derive(Debug, Clone, PartialEq)]
pub struct Demonstration<const J: usize = JOINTS> {
    /// Where it was read from.
    pub path: String,
    /// Sample times, strictly increasing.
    pub times: Vec<f64>,
    /// Joint angles per sample.
    pub joints: Vec<[f64; J]>,
}

/// How close (rad, at every resampled phase and joint) two demonstrations are when they are the
/// same movement given twice.
pub const DUPLICATE_TOL: f64 = 1e-9;

/// The first demonstration given twice, as `(earlier, later)` indices: a copy, or a copy with its
/// time column shifted or rescaled, would count as independent evidence and narrow a fitted
/// covariance. Two demonstrations are the same movement when their joint samples are equal
/// whatever their times, or when their resampled positions (`resampled[i]`, one per
/// demonstration) agree to within [`DUPLICATE_TOL`] (a shifted time column moves the phases by
/// rounding only).
pub fn first_duplicate<const J: usize>(
    demos: &[Demonstration<J>],
    resampled: &[Vec<SVector<f64, J>>],
) -> Option<(usize, usize)> {
    let same = |i: usize, j: usize| {
        demos[i].joints == demos[j].joints
            || resampled[i]
                .iter()
                .zip(&resampled[j])
                .all(|(a, b)| (a - b).amax() <= DUPLICATE_TOL)
    };
    (0..demos.len().min(resampled.len())).find_map(|i| (0..i).find(|&j| same(i, j)).map(|j| (j, i)))
}

/// Refuse demonstrations of which one is given twice ([`first_duplicate`]), naming both.
///
/// # Errors
/// The first pair that is the same movement.
pub fn refuse_duplicates<const J: usize>(
    demos: &[Demonstration<J>],
    resampled: &[Vec<SVector<f64, J>>],
) -> Result<()> {
    if let Some((a, z)) = first_duplicate(demos, resampled) {
        bail!(
            "demonstrations {} and {} ({} and {}) are the same movement: give each demonstration \
             once (a repeated one would count as independent evidence and narrow the skill's \
             covariance)",
            a + 1,
            z + 1,
            demos[a].path,
            demos[z].path
        );
    }
    Ok(())
}

impl<const J: usize> Demonstration<J> {
    /// `t_N - t_0` (s).
    pub fn duration(&self) -> f64 {
        match (self.times.first(), self.times.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// The demonstration at `n >= 2` evenly spaced phases `z_k = k / (n - 1)`, interpolated
    /// linearly in phase `z = (t - t_0) / (t_N - t_0)`; a sample that falls on a phase is taken
    /// as it is.
    pub fn resampled(&self, n: usize) -> Vec<SVector<f64, J>> {
        let t0 = self.times.first().copied().unwrap_or(0.0);
        let span = self.duration();
        let phases: Vec<f64> = self.times.iter().map(|t| (t - t0) / span).collect();
        let last = (n.max(2) - 1) as f64;
        let mut seg = 0;
        (0..n.max(2))
            .map(|k| {
                let z = k as f64 / last;
                while seg + 2 < phases.len() && phases[seg + 1] <= z {
                    seg += 1;
                }
                let (za, zb) = (phases[seg], phases[seg + 1]);
                let (a, b) = (&self.joints[seg], &self.joints[seg + 1]);
                SVector::<f64, J>::from_fn(|j, _| {
                    if z == za {
                        a[j]
                    } else if z == zb {
                        b[j]
                    } else {
                        let f = ((z - za) / (zb - za)).clamp(0.0, 1.0);
                        a[j] + f * (b[j] - a[j])
                    }
                })
            })
            .collect()
    }
}

/// Read and validate a demonstration of `profile`'s `J` joints for a skill of `basis` basis
/// functions per joint (see the module docs): every joint angle within `profile`'s position range.
///
/// # Errors
/// Naming the file, row and column: a wrong header, a ragged row, a field that is not a finite
/// number, time that does not increase strictly or spans no finite duration, fewer than
/// [`min_demo_samples`] samples, a joint angle outside the robot profile's range.
pub fn read_demo<const J: usize>(
    path: &Path,
    profile: &RobotProfile<f64, J>,
    basis: usize,
) -> Result<Demonstration<J>> {
    let what = "demonstration";
    let table = read_table(path, what)?;
    let name = path.display();
    let expected = demo_header_of(J);
    ensure!(
        table.header.join(",") == expected,
        "{what} {name}: the header is `{}`, expected `{expected}` (time in s, joint angles in rad)",
        table.header.join(",")
    );
    let min = min_demo_samples(basis);
    ensure!(
        table.rows.len() >= min,
        "{what} {name}: {} samples, at least {min} are needed (two per basis function)",
        table.rows.len()
    );
    check_time(&table, what, path)?;
    if let (Some((_, first)), Some((row, last))) = (table.rows.first(), table.rows.last()) {
        let span = last[0] - first[0];
        ensure!(
            span.is_finite(),
            "{what} {name} row {row} column 1 (`t`): the demonstration spans {:?} s from {:?} s to \
             {:?} s, which is not a finite duration",
            span,
            first[0],
            last[0]
        );
    }
    let mut joints = Vec::with_capacity(table.rows.len());
    for (row, v) in &table.rows {
        let mut q = [0.0; J];
        for j in 0..J {
            let [lo, hi] = profile.position_limits[j];
            let x = v[j + 1];
            ensure!(
                (lo..=hi).contains(&x),
                "{what} {name} row {row} column {} (`q{}`): {} rad is outside joint {}'s range \
                 [{lo}, {hi}] rad of the robot profile",
                j + 2,
                j + 1,
                crate::io::short(x),
                j + 1
            );
            q[j] = x;
        }
        joints.push(q);
    }
    Ok(Demonstration {
        path: path.display().to_string(),
        times: table.rows.iter().map(|(_, v)| v[0]).collect(),
        joints,
    })
}

/// Write a demonstration (header [`demo_header`], shortest round-trip numbers) atomically.
///
/// # Errors
/// Mismatched lengths, or when the file cannot be written.
pub fn write_demo(path: &Path, times: &[f64], joints: &[[f64; JOINTS]]) -> Result<()> {
    ensure!(
        times.len() == joints.len(),
        "{} times but {} samples",
        times.len(),
        joints.len()
    );
    let mut s = demo_header();
    s.push('\n');
    for (t, q) in times.iter().zip(joints) {
        let _ = write!(s, "{t}");
        for v in q {
            let _ = write!(s, ",{v}");
        }
        s.push('\n');
    }
    crate::io::atomic::write(path, s.as_bytes())
}

/// The time (s) of descriptor point `i`: the state after tick `10 (i + 1) - 1`, `(i + 1) 40 ms`.
pub fn descriptor_time(i: usize) -> f64 {
    ((i + 1) * DESCRIPTOR_STRIDE) as f64 * TICK_S
}

/// An object path read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectPath {
    /// Where it was read from.
    pub path: String,
    /// Point times (s from the movement's start).
    pub times: Vec<f64>,
    /// Points `(x, y)` (m).
    pub points: Vec<[f64; 2]>,
    /// The file's row (line number, the header's is 1) of each point, for messages.
    pub rows: Vec<usize>,
}

impl ObjectPath {
    /// The path at the descriptor's times ([`descriptor_time`]), interpolated linearly; a point
    /// whose time is a descriptor time is taken as it is.
    pub fn descriptor(&self) -> HostDescriptor {
        let mut d = [[0.0; 2]; DESCRIPTOR_POINTS];
        let mut seg = 0;
        for (i, slot) in d.iter_mut().enumerate() {
            let t = descriptor_time(i);
            let n = self.times.len();
            if n == 1 || t <= self.times[0] {
                *slot = self.points[0];
                continue;
            }
            if t >= self.times[n - 1] {
                *slot = self.points[n - 1];
                continue;
            }
            while seg + 2 < n && self.times[seg + 1] <= t {
                seg += 1;
            }
            let (ta, tb) = (self.times[seg], self.times[seg + 1]);
            let (a, b) = (self.points[seg], self.points[seg + 1]);
            *slot = if t == ta {
                a
            } else if t == tb {
                b
            } else {
                let f = (t - ta) / (tb - ta);
                [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
            };
        }
        d
    }

    /// FNV-1a 64 of the resampled points' bit patterns, `fnv1a64:…`.
    pub fn checksum(&self) -> String {
        let mut h = reprise_core::Fnv1a64::new();
        for v in self.descriptor().iter().flatten() {
            h.write(&v.to_bits().to_le_bytes());
        }
        format!("fnv1a64:{:016x}", h.digest())
    }
}

/// Read and validate an object path (see the module docs).
///
/// # Errors
/// Naming the file, row and column: a wrong header, a ragged row, a field that is not a finite
/// number, time that does not increase strictly or lies outside the movement, fewer than two points.
pub fn read_path(path: &Path) -> Result<ObjectPath> {
    let what = "object path";
    let table = read_table(path, what)?;
    let name = path.display();
    let header = table.header.join(",");
    let timed = match header.as_str() {
        "x,y" => false,
        "t,x,y" => true,
        other => bail!(
            "{what} {name}: the header is `{other}`, expected `x,y` or `t,x,y` (metres, seconds)"
        ),
    };
    ensure!(
        table.rows.len() >= 2,
        "{what} {name}: {} points, at least 2 are needed",
        table.rows.len()
    );
    let n = table.rows.len();
    let times: Vec<f64> = if timed {
        check_time(&table, what, path)?;
        for (row, v) in &table.rows {
            ensure!(
                (0.0..=DURATION_S).contains(&v[0]),
                "{what} {name} row {row} column 1 (`t`): {} s is outside the movement's \
                 0-{DURATION_S} s",
                crate::io::short(v[0])
            );
        }
        table.rows.iter().map(|(_, v)| v[0]).collect()
    } else {
        (0..n)
            .map(|k| DURATION_S * k as f64 / (n - 1) as f64)
            .collect()
    };
    let off = usize::from(timed);
    Ok(ObjectPath {
        path: path.display().to_string(),
        times,
        points: table
            .rows
            .iter()
            .map(|(_, v)| [v[off], v[off + 1]])
            .collect(),
        rows: table.rows.iter().map(|(row, _)| *row).collect(),
    })
}

/// Write a descriptor as a timed object path (`t,x,y` at the descriptor's times) atomically: it
/// reads back ([`read_path`], [`ObjectPath::descriptor`]) bit-exactly.
///
/// # Errors
/// When the file cannot be written.
pub fn write_path(path: &Path, descriptor: &HostDescriptor) -> Result<()> {
    let mut s = String::from("t,x,y\n");
    for (i, p) in descriptor.iter().enumerate() {
        let _ = writeln!(s, "{},{},{}", descriptor_time(i), p[0], p[1]);
    }
    crate::io::atomic::write(path, s.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use reprise_core::PLANAR_PUSHER;

    fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    fn demo_text(rows: usize) -> String {
        let mut s = String::from("t, q1, q2, q3\n");
        for k in 0..rows {
            let _ = writeln!(s, "{}, 0.1, {}, -0.2", 0.5 * k as f64, k as f64 / 100.0);
        }
        s
    }

    fn err(r: Result<impl std::fmt::Debug>) -> String {
        format!("{:#}", r.unwrap_err())
    }

    #[test]
    fn demonstrations_are_refused_naming_file_row_and_column() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let read =
            |name: &str, text: &str| read_demo(&write(d, name, text), &PLANAR_PUSHER, crate::BASIS);
        assert!(read("ok.csv", &demo_text(20)).is_ok());
        // ragged: row 4 (line 4) has two columns
        let e = err(read(
            "ragged.csv",
            &demo_text(20).replacen("1, 0.1, 0.02, -0.2", "1, 0.1", 1),
        ));
        assert!(e.contains("ragged.csv row 4: 2 columns"), "{e}");
        let e = err(read("nan.csv", &demo_text(20).replacen("0.03", "NaN", 1)));
        assert!(
            e.contains("row 5 column 3 (`q2`): NaN is not finite"),
            "{e}"
        );
        let e = err(read("word.csv", &demo_text(20).replacen("0.03", "abc", 1)));
        assert!(
            e.contains("row 5 column 3 (`q2`): \"abc\" is not a number"),
            "{e}"
        );
        let e = err(read(
            "time.csv",
            &demo_text(20).replacen("\n1.5,", "\n0.5,", 1),
        ));
        assert!(e.contains("time.csv row 5 column 1 (`t`)"), "{e}");
        let e = err(read("few.csv", &demo_text(5)));
        assert!(e.contains("5 samples, at least 12"), "{e}");
        let e = err(read("far.csv", &demo_text(20).replacen("0.05", "2.75", 1)));
        assert!(
            e.contains("row 7 column 3 (`q2`): 2.75 rad is outside joint 2's range [-2.7, 2.7]"),
            "{e}"
        );
        let e = err(read("head.csv", &demo_text(20).replacen("q3", "q4", 1)));
        assert!(e.contains("expected `t,q1,q2,q3`"), "{e}");
    }

    #[test]
    fn a_written_demonstration_reads_back_and_resamples_to_itself() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("d.csv");
        let n = 251;
        let times: Vec<f64> = (0..n).map(|k| DURATION_S * k as f64 / 250.0).collect();
        let joints: Vec<[f64; 3]> = (0..n)
            .map(|k| [0.3f64.sin() * k as f64 / 300.0, 1.0 / 3.0, -0.1])
            .collect();
        write_demo(&p, &times, &joints).unwrap();
        let d = read_demo(&p, &PLANAR_PUSHER, crate::BASIS).unwrap();
        assert_eq!(d.times, times);
        assert_eq!(d.joints, joints);
        for (k, q) in d.resampled(n).iter().enumerate() {
            for j in 0..3 {
                assert!((q[j] - joints[k][j]).abs() < 1e-15, "{k} {j}");
            }
        }
        // resampling is linear in phase, whatever the duration
        let slow = Demonstration {
            path: String::new(),
            times: vec![10.0, 12.0, 30.0],
            joints: vec![[0.0; 3], [1.0; 3], [3.0; 3]],
        };
        let r = slow.resampled(3);
        assert_eq!(r[1][0], 1.0 + (0.5 - 0.1) / 0.9 * 2.0);
        assert_eq!(r[2][0], 3.0);
    }

    #[test]
    fn paths_resample_to_the_descriptor_and_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let d: HostDescriptor = core::array::from_fn(|i| [0.01 * i as f64, 0.65 + 1e-3 / 3.0]);
        let p = dir.path().join("p.csv");
        write_path(&p, &d).unwrap();
        assert_eq!(read_path(&p).unwrap().descriptor(), d);
        // two untimed points: a straight line over the movement
        let two = write(dir.path(), "two.csv", "x,y\n0,0.65\n0.5,0.65\n");
        let line = read_path(&two).unwrap().descriptor();
        assert!((line[124][0] - 0.5).abs() < 1e-15);
        assert!((line[61][0] - 0.5 * descriptor_time(61) / DURATION_S).abs() < 1e-12);
        let e = err(read_path(&write(
            dir.path(),
            "late.csv",
            "t,x,y\n0,0,0\n6,1,1\n",
        )));
        assert!(
            e.contains("late.csv row 3 column 1 (`t`): 6 s is outside"),
            "{e}"
        );
        let e = err(read_path(&write(dir.path(), "one.csv", "x,y\n0,0\n")));
        assert!(e.contains("1 points, at least 2"), "{e}");
    }
}
