//! `cargo xtask slurm`: the Slurm job array of `docs/sweep.md`, submitted to a real Slurm.
//!
//! 1. Installs `slurm-wlm` and `munge` (Debian's packages) when a program is missing, and builds the
//!    `reprise` binary ([`build_reprise`]); a copy in the cluster folder's `bin/` is
//!    what the jobs find on `PATH`.
//! 2. Starts a private one-node cluster from a fresh folder in the temporary directory ([`Cluster`]):
//!    `munged` as the munge user with its own key and socket, then `slurmctld` and `slurmd` in the
//!    foreground as children of this process, configured by [`cluster::slurm_conf`] (state, spool, pid and log
//!    files in the folder; the clients find it through `SLURM_CONF`). Nothing outside the folder is
//!    written beyond the packages.
//! 3. Takes the job-array script from `docs/sweep.md` (the first fenced block under
//!    [`SCRIPT_HEADING`]) and submits it unchanged with `sbatch` on a tiny plan ([`PLAN`], 7 cells):
//!    the plan and the output root come in through the variables the script documents, the array size
//!    and the cores per task through `sbatch` options (which override `#SBATCH` lines).
//! 4. Imitates a preemption: while task 1 runs, with one cell finished and one half done, it
//!    `scontrol requeue`s the task. A thread polls that task's checkpoints all along; the requeued
//!    task must resume: the finished cell's checkpoint is never rewritten, the half-done cell's record
//!    count never goes back (a restart from scratch would rewrite it with 1, 2, … records; the check
//!    also verifies that the polling was fine enough to see that, see [`restart_would_be_seen`]).
//! 5. Waits for the array (`squeue` until empty: without accounting there is no `sacct`), checks
//!    every task `COMPLETED` and every shard folder holding exactly its cells, runs
//!    `reprise sweep merge` over the shard folders and the same plan unsharded, and compares every
//!    output file (`runs.csv`, `summary.csv`, `settings.csv`, the figures, `sweep.json`) byte for
//!    byte.
//! 6. Failure mode: a second array ([`FAIL_PLAN`], 2 tasks) in which one cell's output folder cannot
//!    be created (a regular file stands in its place: unwritable even for root) makes task 2 fail
//!    partway; `merge` must then refuse, naming exactly that cell, and write no summary. Then what a
//!    lab would do: the obstacle removed, task 2 is submitted alone (`--array=2` with `SWEEP_SHARDS`)
//!    and the merge succeeds.
//! 7. Cancels its jobs, stops every daemon it started by its PID and removes the folder, also when a
//!    step fails (the [`Cluster`] guard's `Drop`).

mod cluster;
mod observe;

use crate::{cargo, root};
use anyhow::{Context, Result, ensure};
use cluster::{Cluster, TaskRecord, ensure_slurm, show, tail, wait_until};
use observe::{Observations, Seen, observe, restart_would_be_seen};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The section of `docs/sweep.md` whose first fenced block is the job-array script.
pub const SCRIPT_HEADING: &str = "### Slurm job array";
/// REPS iterations per cell of the tiny plan.
const ITERATIONS: usize = 6;
/// The tiny plan: target 1 of dataset A, the quick preset's 7 cells.
pub const PLAN: &str = "--preset quick --dataset A --targets 1 --iterations 6";
/// Tasks of the array (7 cells: 3, 2 and 2 per task).
const TASKS: usize = 3;
/// The failure-mode plan: the same cells, one iteration each.
pub const FAIL_PLAN: &str = "--preset quick --dataset A --targets 1 --iterations 1";
/// Tasks of the failure-mode array.
const FAIL_TASKS: usize = 2;
/// How often the checkpoint observer looks.
const OBSERVE_EVERY: Duration = Duration::from_millis(5);

/// `cargo xtask slurm`.
pub fn slurm() -> Result<()> {
    let started = Instant::now();
    let programs = ensure_slurm()?;
    let reprise = build_reprise()?;
    let doc = root().join("docs/sweep.md");
    let markdown =
        std::fs::read_to_string(&doc).with_context(|| format!("cannot read {}", doc.display()))?;
    let script = fenced_block(&markdown, SCRIPT_HEADING)
        .with_context(|| format!("no job-array script in {}", doc.display()))?;
    check_script(&script).with_context(|| format!("the script in {}", doc.display()))?;

    let cluster = Cluster::start(&programs, &reprise)?;
    let up = started.elapsed();
    let script_path = cluster.dir.join("reprise-sweep.sh");
    std::fs::write(&script_path, &script)
        .with_context(|| format!("cannot write {}", script_path.display()))?;

    let run = sharded_run_with_requeue(&cluster, &script_path)?;
    let failing = Instant::now();
    failure_mode(&cluster, &script_path, &run.order)?;
    let failing = failing.elapsed();
    let stopping = Instant::now();
    drop(cluster);
    eprintln!(
        "xtask: slurm passed in {:.1} s: packages, build and cluster start {:.1} s; the array with \
         one requeue {:.1} s (the requeued task waited {:.1} s to run again); the unsharded run, \
         merge and comparison {:.1} s; the failing array, refused merge, re-run and merge {:.1} s; shutdown {:.1} s",
        started.elapsed().as_secs_f64(),
        up.as_secs_f64(),
        run.array.as_secs_f64(),
        run.restart_delay.as_secs_f64(),
        run.unsharded.as_secs_f64(),
        failing.as_secs_f64(),
        stopping.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Build `reprise` and return the path cargo reports for it. The dev profile: its dependencies
/// and the crates of the hot loops are optimised (the workspace's `Cargo.toml`), and `cargo test
/// --workspace` has built it already, so CI does not build the whole tree again with release's
/// LTO; the bits are release's (no fast-math or FMA contraction at any setting), which `cargo
/// xtask lifelong` checks byte for byte against the committed outputs.
///
/// Built with the features that build has: `--workspace`, and with an example, which needs the
/// dev-dependencies, so that their features count too (serde's `alloc`, getrandom's `std`, …).
/// With `-p reprise-sim`, or without the example, the features differ and CI compiled
/// `reprise-sim` and a part of its dependencies again (about two minutes).
pub fn build_reprise() -> Result<PathBuf> {
    // Built once per xtask process: `cargo xtask qemu` replays a dozen blobs, and `ci` runs
    // qemu, lifelong and slurm.
    static BUILT: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    if let Some(path) = BUILT.get() {
        return Ok(path.clone());
    }
    let path = cargo_build_reprise()?;
    Ok(BUILT.get_or_init(|| path).clone())
}

/// [`build_reprise`]'s build.
fn cargo_build_reprise() -> Result<PathBuf> {
    let mut cmd = cargo();
    cmd.current_dir(root())
        .args([
            "build",
            "--workspace",
            "--bin",
            "reprise",
            "--example",
            "pusher_reference",
            "--message-format=json-render-diagnostics",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit());
    eprintln!("xtask: running {cmd:?}");
    let out = cmd
        .output()
        .with_context(|| format!("could not start {cmd:?}"))?;
    ensure!(out.status.success(), "building reprise failed");
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|m| m["reason"] == "compiler-artifact" && m["target"]["name"] == "reprise")
        .find_map(|m| m["executable"].as_str().map(PathBuf::from))
        .context("cargo reported no executable for the reprise binary")
}

/// The fenced code blocks of the section that starts at the line `heading` (up to the next heading
/// of the same or a higher level), in order.
///
/// # Errors
/// When the heading is missing or a block is not closed.
pub fn fenced_blocks(markdown: &str, heading: &str) -> Result<Vec<String>> {
    ensure!(
        markdown.lines().any(|l| l.trim_end() == heading),
        "no heading {heading:?}"
    );
    let level = heading.chars().take_while(|&c| c == '#').count();
    let mut blocks = Vec::new();
    let mut open: Option<String> = None;
    for line in markdown
        .lines()
        .skip_while(|l| l.trim_end() != heading)
        .skip(1)
    {
        match open.take() {
            Some(block) if line.starts_with("```") => blocks.push(block),
            Some(mut block) => {
                block.push_str(line);
                block.push('\n');
                open = Some(block);
            }
            None => {
                let hashes = line.chars().take_while(|&c| c == '#').count();
                if hashes > 0 && hashes <= level && line[hashes..].starts_with(' ') {
                    break;
                }
                if line.starts_with("```") {
                    open = Some(String::new());
                }
            }
        }
    }
    ensure!(
        open.is_none(),
        "a code block under {heading:?} is not closed"
    );
    Ok(blocks)
}

/// The first fenced code block of the section that starts at the line `heading`.
///
/// # Errors
/// When the heading is missing, or its section has no complete fenced block.
pub fn fenced_block(markdown: &str, heading: &str) -> Result<String> {
    fenced_blocks(markdown, heading)?
        .into_iter()
        .next()
        .with_context(|| format!("no code block under {heading:?}"))
}

/// What the test relies on in the documented script: a bash batch script that asks to be requeued,
/// appends to its log, and reads the variables the test sets.
fn check_script(script: &str) -> Result<()> {
    ensure!(
        script.starts_with("#!/bin/bash\n"),
        "it does not start with #!/bin/bash"
    );
    for needle in [
        "#SBATCH --requeue",
        "#SBATCH --open-mode=append",
        "SWEEP_PLAN",
        "SWEEP_OUT",
        "SWEEP_SHARDS",
        "$SCRATCH",
        "--shard",
    ] {
        ensure!(script.contains(needle), "it does not mention {needle}");
    }
    Ok(())
}

/// What the sharded run measured.
struct ShardedRun {
    /// The sweep's cell enumeration (from the unsharded `runs.csv`).
    order: Vec<String>,
    /// Submission to the end of the array.
    array: Duration,
    /// Requeue to the task running again.
    restart_delay: Duration,
    /// The unsharded run, the merge and the comparison.
    unsharded: Duration,
}

/// Steps 3–5: the array on the tiny plan, one requeue, merge, and the byte-for-byte comparison.
fn sharded_run_with_requeue(cluster: &Cluster, script: &Path) -> Result<ShardedRun> {
    let scratch = cluster.dir.join("scratch");
    let submitted = Instant::now();
    let job = cluster.submit(
        script,
        &[
            format!("--array=1-{TASKS}"),
            "--cpus-per-task=1".into(),
            format!(
                "--export=ALL,SWEEP_PLAN={PLAN},SCRATCH={}",
                scratch.display()
            ),
        ],
    )?;
    let shard_root = find_shard_root(cluster, &scratch, &job)?;
    let shard1 = shard_root.join("shard-1");

    let obs = Mutex::new(Observations::default());
    let stop = AtomicBool::new(false);
    let (killed, restart_delay, requeued_at) = std::thread::scope(|s| -> Result<_> {
        s.spawn(|| {
            while !stop.load(Ordering::Relaxed) {
                observe(&shard1, &obs);
                std::thread::sleep(OBSERVE_EVERY);
            }
        });
        let result = requeue_task(cluster, &job, &obs);
        if result.is_err() {
            stop.store(true, Ordering::Relaxed);
            return result;
        }
        let waited = cluster.wait_for_array(&job);
        stop.store(true, Ordering::Relaxed);
        waited?;
        result
    })?;
    let array = submitted.elapsed();
    let obs = obs
        .into_inner()
        .map_err(|_| anyhow::anyhow!("observer lock poisoned"))?;

    check_tasks(cluster, &job)?;
    check_resumed(&killed, &obs, requeued_at)?;

    let unsharded = Instant::now();
    let order = merge_equals_unsharded(cluster, &shard_root)?;
    Ok(ShardedRun {
        order,
        array,
        restart_delay,
        unsharded: unsharded.elapsed(),
    })
}

/// The output root of the array's tasks: the script's default is a folder under `scratch`
/// (`$SCRATCH`), found by its first shard.
fn find_shard_root(cluster: &Cluster, scratch: &Path, job: &str) -> Result<PathBuf> {
    let mut shard_root = None;
    let appeared = wait_until(Duration::from_secs(120), Duration::from_millis(10), || {
        shard_root = std::fs::read_dir(scratch)?
            .flatten()
            .map(|e| e.path())
            .find(|p| p.join("shard-1").is_dir());
        Ok(shard_root.is_some())
    })?;
    shard_root.filter(|_| appeared).with_context(|| {
        format!(
            "task 1 made no shard-1 folder under {} within 2 minutes\n{}",
            scratch.display(),
            tail(&cluster.task_log(job, 1), 15)
        )
    })
}

/// Every task of the array finished; task 1 ran twice, and its log shows the requeue followed by
/// a finished sweep.
fn check_tasks(cluster: &Cluster, job: &str) -> Result<()> {
    let tasks = cluster.tasks(job)?;
    ensure!(
        tasks.len() == TASKS && tasks.iter().all(|t| t.state == "COMPLETED"),
        "not every task of job {job} completed: {tasks:?}\n{}",
        tail(&cluster.task_log(job, 1), 15)
    );
    ensure!(
        tasks[0].restarts == 1,
        "task 1 was requeued once but Slurm counts {} restarts",
        tasks[0].restarts
    );
    let log =
        std::fs::read_to_string(cluster.task_log(job, 1)).context("cannot read task 1's log")?;
    ensure!(
        log.contains("DUE TO JOB REQUEUE")
            && log
                .trim_end()
                .lines()
                .last()
                .is_some_and(|l| l.contains("finished in")),
        "task 1's log does not show the requeue followed by a finished sweep \
         (is --open-mode=append in the script?):\n{log}"
    );
    Ok(())
}

/// The same plan unsharded, and the merge of what the array left under `shard_root`: each shard
/// holds exactly the cells it owns, and the merge equals the unsharded run byte for byte. Returns
/// the sweep's cell enumeration.
fn merge_equals_unsharded(cluster: &Cluster, shard_root: &Path) -> Result<Vec<String>> {
    let whole = cluster.dir.join("whole");
    let mut args: Vec<String> = vec!["sweep".into()];
    args.extend(PLAN.split_whitespace().map(String::from));
    args.extend(["--out".into(), whole.display().to_string()]);
    cluster.reprise(&args)?;
    let runs = std::fs::read_to_string(whole.join("runs.csv")).context("no unsharded runs.csv")?;
    let order = cell_order(&runs)?;
    let shards = shard_dirs(shard_root)?;
    ensure!(
        shards.len() == TASKS,
        "{} holds {} shard folders, expected {TASKS}",
        shard_root.display(),
        shards.len()
    );
    for (i, dir) in shards.iter().enumerate() {
        let mut have: Vec<String> = std::fs::read_dir(dir.join("cells"))
            .with_context(|| format!("{} has no cells", dir.display()))?
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        have.sort();
        let mut want = shard_cells(&order, i + 1, TASKS);
        want.sort();
        ensure!(
            have == want,
            "{} holds cells {have:?}, but shard {}/{TASKS} owns {want:?}",
            dir.display(),
            i + 1
        );
    }
    let merged = cluster.dir.join("merged");
    let mut args: Vec<String> = vec![
        "sweep".into(),
        "merge".into(),
        "--out".into(),
        merged.display().to_string(),
    ];
    args.extend(shards.iter().map(|p| p.display().to_string()));
    cluster.reprise(&args)?;
    let compared = compare_outputs(&whole, &merged)?;
    eprintln!(
        "xtask: the merged array equals the unsharded run byte for byte: {}",
        compared.join(", ")
    );
    Ok(order)
}

/// The checkpoints of the requeued task at the moment it was killed.
struct Killed {
    finished: BTreeMap<String, Seen>,
    partial: (String, Seen),
}

/// Wait for task 1 to be running with one finished and one half-done cell, requeue it, and wait
/// until it is killed and until it runs again.
fn requeue_task(
    cluster: &Cluster,
    job: &str,
    obs: &Mutex<Observations>,
) -> Result<(Killed, Duration, Instant)> {
    let latest = || -> Result<BTreeMap<String, Seen>> {
        Ok(obs
            .lock()
            .map_err(|_| anyhow::anyhow!("observer lock poisoned"))?
            .latest
            .clone())
    };
    let ready = |cells: &BTreeMap<String, Seen>| {
        cells.values().any(|s| s.finished)
            && cells
                .values()
                .any(|s| !s.finished && (2..=ITERATIONS - 2).contains(&s.records))
    };
    let moment = wait_until(Duration::from_secs(180), Duration::from_millis(10), || {
        Ok(ready(&latest()?) && cluster.task_state(job, 1)? == "RUNNING")
    })?;
    ensure!(
        moment,
        "task 1 never ran with a finished and a half-done cell (seen: {:?})",
        latest()?
    );
    let mut cmd = cluster.client("scontrol");
    cmd.args(["requeue", &format!("{job}_1")]);
    eprintln!("xtask: running {} (imitating a preemption)", show(&cmd));
    cluster.capture(cmd)?;
    let requeued_at = Instant::now();
    let killed = wait_until(Duration::from_secs(60), Duration::from_millis(10), || {
        Ok(cluster.task_state(job, 1)? == "PENDING")
    })?;
    ensure!(
        killed,
        "task 1 did not go back to PENDING after the requeue"
    );
    let cells = latest()?;
    let finished: BTreeMap<String, Seen> = cells
        .iter()
        .filter(|(_, s)| s.finished)
        .map(|(c, s)| (c.clone(), *s))
        .collect();
    let partial = cells
        .iter()
        .find(|(_, s)| !s.finished)
        .map(|(c, s)| (c.clone(), *s))
        .context("task 1 had finished its cell before the requeue took effect")?;
    eprintln!(
        "xtask: task 1 killed with {} finished cell(s) and {} at {} of {ITERATIONS} iterations",
        finished.len(),
        partial.0,
        partial.1.records
    );
    let again = wait_until(Duration::from_secs(120), Duration::from_millis(50), || {
        let s = cluster.task_state(job, 1)?;
        Ok(s == "RUNNING" || s.is_empty())
    })?;
    ensure!(
        again,
        "the requeued task 1 did not start again within 2 minutes"
    );
    let delay = requeued_at.elapsed();
    eprintln!(
        "xtask: task 1 running again {:.1} s after the requeue",
        delay.as_secs_f64()
    );
    Ok((Killed { finished, partial }, delay, requeued_at))
}

/// The requeued task resumed: finished cells untouched, the half-done cell never went back, and the
/// polling was fine enough to have seen it go back.
fn check_resumed(killed: &Killed, obs: &Observations, requeued_at: Instant) -> Result<()> {
    ensure!(
        obs.went_back.is_empty(),
        "a checkpoint of task 1 started over after the requeue: {:?}",
        obs.went_back
    );
    for (cell, before) in &killed.finished {
        let after = obs.latest.get(cell).context("a finished cell vanished")?;
        ensure!(
            after == before,
            "the finished cell {cell} was computed again after the requeue ({before:?} -> {after:?})"
        );
    }
    let (cell, at_kill) = &killed.partial;
    let end = obs
        .latest
        .get(cell)
        .context("the half-done cell vanished")?;
    ensure!(
        end.finished && end.records == ITERATIONS,
        "the half-done cell {cell} did not finish: {end:?}"
    );
    // The shortest iteration seen before the requeue, and the longest poll gap after it.
    let iteration = obs
        .reached
        .values()
        .flat_map(|r| r.windows(2))
        .filter(|w| w[1].0 == w[0].0 + 1 && w[1].1 < requeued_at)
        .map(|w| w[1].1 - w[0].1)
        .min()
        .context("no iteration of task 1 was timed before the requeue")?;
    let max_gap = obs
        .polls
        .windows(2)
        .filter(|w| w[0] >= requeued_at)
        .map(|w| w[1] - w[0])
        .max()
        .unwrap_or_default();
    ensure!(
        restart_would_be_seen(max_gap, at_kill.records, iteration),
        "polling too coarse to tell a resume from a restart: gaps up to {max_gap:?}, iterations of \
         {iteration:?}, {} records at the kill",
        at_kill.records
    );
    eprintln!(
        "xtask: the requeued task resumed: {} finished cell(s) not rewritten, {cell} went on from \
         {} records (polled every <= {:.0} ms, iterations >= {:.0} ms)",
        killed.finished.len(),
        at_kill.records,
        max_gap.as_secs_f64() * 1e3,
        iteration.as_secs_f64() * 1e3
    );
    Ok(())
}

/// The cell ids of `runs.csv` in the order of their first row: the sweep's enumeration.
///
/// # Errors
/// When the header has no `cell` column.
pub fn cell_order(runs_csv: &str) -> Result<Vec<String>> {
    let mut lines = runs_csv.lines();
    let header = lines.next().context("runs.csv is empty")?;
    let col = header
        .split(',')
        .position(|c| c == "cell")
        .context("runs.csv has no `cell` column")?;
    let mut order: Vec<String> = Vec::new();
    for line in lines {
        let cell = line
            .split(',')
            .nth(col)
            .with_context(|| format!("runs.csv row {line:?} has no cell"))?;
        if !order.iter().any(|c| c == cell) {
            order.push(cell.to_string());
        }
    }
    Ok(order)
}

/// The cells that shard `index` of `count` runs: positions `index - 1`, `index - 1 + count`, … of
/// the enumeration (what `reprise sweep --shard index/count` documents).
pub fn shard_cells(order: &[String], index: usize, count: usize) -> Vec<String> {
    order
        .iter()
        .enumerate()
        .filter(|(i, _)| i % count == index - 1)
        .map(|(_, c)| c.clone())
        .collect()
}

/// The `shard-N` folders under `root`, ordered by N.
fn shard_dirs(root: &Path) -> Result<Vec<PathBuf>> {
    let mut shards: Vec<(usize, PathBuf)> = std::fs::read_dir(root)
        .with_context(|| format!("cannot read {}", root.display()))?
        .flatten()
        .filter(|e| e.path().is_dir())
        .filter_map(|e| {
            let n = e
                .file_name()
                .to_str()?
                .strip_prefix("shard-")?
                .parse()
                .ok()?;
            Some((n, e.path()))
        })
        .collect();
    shards.sort();
    Ok(shards.into_iter().map(|(_, p)| p).collect())
}

/// Compare every file at the top of `a` with its namesake in `b` (the same set of names on both
/// sides); the names compared.
fn compare_outputs(a: &Path, b: &Path) -> Result<Vec<String>> {
    let files = |d: &Path| -> Result<Vec<String>> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .with_context(|| format!("cannot read {}", d.display()))?
            .flatten()
            .filter(|e| e.path().is_file())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        Ok(v)
    };
    let (fa, fb) = (files(a)?, files(b)?);
    ensure!(fa == fb, "the unsharded run wrote {fa:?}, the merge {fb:?}");
    for want in ["runs.csv", "summary.csv", "settings.csv", "sweep.json"] {
        ensure!(fa.iter().any(|f| f == want), "no {want} in {}", a.display());
    }
    ensure!(
        fa.iter().any(|f| f.ends_with(".svg")),
        "no figure in {}",
        a.display()
    );
    for f in &fa {
        let read = |d: &Path| std::fs::read(d.join(f)).with_context(|| format!("cannot read {f}"));
        ensure!(
            read(a)? == read(b)?,
            "{f} differs between the unsharded run and the merged array"
        );
    }
    Ok(fa)
}

/// Step 6: an array in which task 2 fails partway; `merge` must refuse, naming the missing cell.
fn failure_mode(cluster: &Cluster, script: &Path, order: &[String]) -> Result<()> {
    let out = cluster.dir.join("fail");
    let shard2 = shard_cells(order, 2, FAIL_TASKS);
    let blocked = shard2
        .get(1)
        .context("shard 2 of the failure array has fewer than two cells")?;
    // A regular file where the cell's folder goes: unwritable, even for root.
    let cells = out.join("shard-2").join("cells");
    std::fs::create_dir_all(&cells)
        .with_context(|| format!("cannot create {}", cells.display()))?;
    std::fs::write(cells.join(blocked), b"not a folder")
        .with_context(|| format!("cannot write {}", cells.join(blocked).display()))?;
    let job = cluster.submit(
        script,
        &[
            format!("--array=1-{FAIL_TASKS}"),
            "--cpus-per-task=1".into(),
            format!(
                "--export=ALL,SWEEP_PLAN={FAIL_PLAN},SWEEP_OUT={}",
                out.display()
            ),
        ],
    )?;
    cluster.wait_for_array(&job)?;
    let tasks = cluster.tasks(&job)?;
    let states: Vec<&str> = tasks.iter().map(|t| t.state.as_str()).collect();
    ensure!(
        states == ["COMPLETED", "FAILED"],
        "expected task 1 COMPLETED and task 2 FAILED, got {tasks:?}"
    );
    let log = std::fs::read_to_string(cluster.task_log(&job, 2))
        .context("cannot read the failed task's log")?;
    ensure!(
        log.contains(blocked.as_str()) && log.contains("cannot create"),
        "the failed task's log does not name the cell it could not write:\n{log}"
    );
    merge_refuses_incomplete(cluster, &out, blocked, &tasks[1])?;
    // What a lab does next: remove the cause, run the failed task alone (the shard count then
    // comes from SWEEP_SHARDS, the array being of size 1) and merge again.
    std::fs::remove_file(cells.join(blocked))
        .with_context(|| format!("cannot remove {}", cells.join(blocked).display()))?;
    rerun_failed_task(cluster, script, &out, order)
}

/// `sweep merge` of the failure array's shards under `out` refuses, naming the `blocked` cell
/// of the failed task (`failed`), and writes no summary.
fn merge_refuses_incomplete(
    cluster: &Cluster,
    out: &Path,
    blocked: &str,
    failed: &TaskRecord,
) -> Result<()> {
    let merged = cluster.dir.join("fail-merged");
    let mut cmd = cluster.command(&cluster.bin.join("reprise"));
    cmd.args(["sweep", "merge", "--out"])
        .arg(&merged)
        .args(shard_dirs(out)?);
    eprintln!("xtask: running {} (must refuse)", show(&cmd));
    let res = cmd
        .output()
        .with_context(|| format!("could not start {cmd:?}"))?;
    let err = String::from_utf8_lossy(&res.stderr);
    let expected = format!("cell {blocked} is in none of the shard folders");
    ensure!(
        !res.status.success() && err.contains(&expected),
        "merge of an incomplete array: expected a refusal with {expected:?}, got {} and {err:?}",
        res.status
    );
    ensure!(
        !merged.join("runs.csv").exists() && !merged.join("summary.csv").exists(),
        "merge refused but still wrote a summary into {}",
        merged.display()
    );
    eprintln!(
        "xtask: task 2 failed ({}, exit code {}); merge refused the incomplete array: {}",
        failed.state,
        failed.exit_code,
        err.lines()
            .find(|l| l.contains(&expected))
            .unwrap_or("")
            .trim()
    );

    Ok(())
}

/// The failed task 2 run alone (the shard count then comes from `SWEEP_SHARDS`, the array being
/// of size 1), and the merge of `out` that then holds every cell of `order`.
fn rerun_failed_task(cluster: &Cluster, script: &Path, out: &Path, order: &[String]) -> Result<()> {
    let rerun = cluster.submit(
        script,
        &[
            "--array=2".into(),
            "--cpus-per-task=1".into(),
            format!(
                "--export=ALL,SWEEP_PLAN={FAIL_PLAN},SWEEP_OUT={},SWEEP_SHARDS={FAIL_TASKS}",
                out.display()
            ),
        ],
    )?;
    cluster.wait_for_array(&rerun)?;
    let tasks = cluster.tasks(&rerun)?;
    ensure!(
        tasks.len() == 1 && tasks[0].task == 2 && tasks[0].state == "COMPLETED",
        "the re-run of task 2 did not complete: {tasks:?}\n{}",
        tail(&cluster.task_log(&rerun, 2), 15)
    );
    let merged = cluster.dir.join("fail-merged-again");
    let mut args: Vec<String> = vec![
        "sweep".into(),
        "merge".into(),
        "--out".into(),
        merged.display().to_string(),
    ];
    args.extend(shard_dirs(out)?.iter().map(|p| p.display().to_string()));
    cluster.reprise(&args)?;
    let runs = std::fs::read_to_string(merged.join("runs.csv")).context("no merged runs.csv")?;
    ensure!(
        cell_order(&runs)? == order,
        "the merge after the re-run does not hold every cell in order"
    );
    eprintln!("xtask: task 2 re-run alone (SWEEP_SHARDS={FAIL_TASKS}); the merge then succeeded");
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    const DOC: &str = "# Title\n\n## Shards\n\ntext\n\n```sh\nreprise sweep --shard 1/2\n```\n\n\
                       ### Slurm job array\n\nIntro.\n\n```sh\n#!/bin/bash\n#SBATCH --requeue\necho hi\n```\n\n\
                       ```sh\nreprise sweep merge\n```\n\n## Next\n\n```sh\nother\n```\n";

    #[test]
    fn the_first_block_of_the_section_is_extracted() {
        assert_eq!(
            fenced_block(DOC, "### Slurm job array").unwrap(),
            "#!/bin/bash\n#SBATCH --requeue\necho hi\n"
        );
        assert_eq!(
            fenced_block(DOC, "## Shards").unwrap(),
            "reprise sweep --shard 1/2\n"
        );
    }

    #[test]
    fn a_block_of_another_section_is_not_taken() {
        let doc = "### Slurm job array\n\nno code here\n\n## Next\n\n```sh\nother\n```\n";
        let err = fenced_block(doc, "### Slurm job array").unwrap_err();
        assert!(err.to_string().contains("no code block"), "{err}");
        // a deeper heading does not end the section
        let doc = "### Slurm job array\n\n#### Detail\n\n```sh\nx\n```\n";
        assert_eq!(fenced_block(doc, "### Slurm job array").unwrap(), "x\n");
    }

    #[test]
    fn a_missing_heading_or_an_open_block_is_an_error() {
        let err = fenced_block(DOC, "### Slurm").unwrap_err();
        assert!(err.to_string().contains("no heading"), "{err}");
        let err =
            fenced_block("### Slurm job array\n```sh\nx\n", "### Slurm job array").unwrap_err();
        assert!(err.to_string().contains("not closed"), "{err}");
    }

    #[test]
    fn the_documented_script_is_what_the_test_needs() {
        let md = std::fs::read_to_string(root().join("docs/sweep.md")).unwrap();
        let script = fenced_block(&md, SCRIPT_HEADING).unwrap();
        check_script(&script).unwrap();
        assert!(check_script("#!/bin/sh\n").is_err());
        assert!(check_script(&script.replace("#SBATCH --requeue", "")).is_err());
    }

    #[test]
    fn the_documented_slurm_conf_is_the_generated_one() {
        let md = std::fs::read_to_string(root().join("docs/sweep.md")).unwrap();
        let blocks = fenced_blocks(&md, "### One machine: a laptop or a lab's node").unwrap();
        let conf = cluster::slurm_conf(&cluster::ConfParams {
            host: "mylaptop".into(),
            cpus: 8,
            dir: PathBuf::from("/var/tmp/reprise-slurm"),
            ctld_port: 6817,
            d_port: 6818,
        });
        assert!(
            blocks.contains(&conf),
            "docs/sweep.md does not show the slurm.conf that the xtask generates; it is:\n{conf}"
        );
    }

    #[test]
    fn the_enumeration_is_read_from_runs_csv() {
        let csv = "dataset,target,cell,init\nA,1,c0,p\nA,1,c0,p\nA,1,c1,f\nA,1,c2,b\nA,1,c2,b\n";
        let order = cell_order(csv).unwrap();
        assert_eq!(order, ["c0", "c1", "c2"]);
        assert!(cell_order("dataset,target\nA,1\n").is_err());
        let order: Vec<String> = (0..7).map(|i| format!("c{i}")).collect();
        assert_eq!(shard_cells(&order, 1, 3), ["c0", "c3", "c6"]);
        assert_eq!(shard_cells(&order, 3, 3), ["c2", "c5"]);
        assert_eq!(shard_cells(&order, 2, 2), ["c1", "c3", "c5"]);
    }

    #[test]
    fn the_plan_has_the_iterations_the_checks_expect() {
        assert!(PLAN.ends_with(&format!("--iterations {ITERATIONS}")));
        assert_eq!(
            PLAN.split("--iterations").next(),
            FAIL_PLAN.split("--iterations").next()
        );
    }
}
