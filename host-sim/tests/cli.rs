//! End-to-end tests of the `reprise` program: learning improves the reward, a run killed with
//! SIGKILL resumes bit-identically, sharded sweeps merge bit-identically, bad input fails cleanly.
#![allow(clippy::unwrap_used)] // test helpers

mod common;

use std::path::Path;
use std::process::{Command, Output};

fn reprise() -> Command {
    Command::new(env!("CARGO_BIN_EXE_reprise"))
}

fn ok(out: Output) -> String {
    assert!(
        out.status.success(),
        "reprise failed: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn fails_with(args: &[&str], needle: &str) {
    let out = reprise().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(
        err.contains(needle),
        "{args:?}: error {err:?} should mention {needle:?}"
    );
}

fn learn_args<'a>(out: &'a str, iterations: &'a str) -> Vec<&'a str> {
    vec![
        "learn",
        "--dataset",
        "A",
        "--target",
        "3",
        "--init",
        "partial",
        "--k",
        "2",
        "--samples",
        "12",
        "--iterations",
        iterations,
        "--seed",
        "5",
        "--out",
        out,
    ]
}

fn curve(dir: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(dir.join("curve.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

#[test]
fn learning_improves_the_reward() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    ok(reprise().args(learn_args(d, "12")).output().unwrap());
    let c = curve(dir.path());
    assert_eq!(c.len(), 12);
    // Seeds 5-8 of this run improve the reward of the mean by 0.16, 0.45, 0.15 and 0.15 (from
    // -0.84) by iteration 12, and hold it over the last four iterations: demand half the smallest.
    let first = c[0][2];
    for r in &c[8..] {
        assert!(
            r[2] > first + 0.075,
            "reward of the mean did not improve enough: {first} -> {} at iteration {}",
            r[2],
            r[0]
        );
    }
    for f in [
        "skill.json",
        "curve.svg",
        "workspace.svg",
        "checkpoint.json",
    ] {
        assert!(dir.path().join(f).exists(), "{f} missing");
    }
    // nothing half-written is left behind
    for e in std::fs::read_dir(dir.path()).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(!name.ends_with(".tmp"), "temporary file {name} left behind");
    }
    // the learned skill is a valid skill file
    reprise_sim::io::skill_file::SkillFile::load(&dir.path().join("skill.json")).unwrap();
}

/// Killed with SIGKILL right after the checkpoint of iteration 3 (the run pauses there through the
/// test hook `REPRISE_TEST_PAUSE_AFTER` and says so), then resumed: the outputs equal those of an
/// uninterrupted run byte for byte. No polling, no clock: the kill point is fixed.
#[test]
fn resume_after_kill_is_bit_identical() {
    use std::os::unix::process::ExitStatusExt;
    let whole = tempfile::tempdir().unwrap();
    ok(reprise()
        .args(learn_args(whole.path().to_str().unwrap(), "16"))
        .output()
        .unwrap());

    let killed = tempfile::tempdir().unwrap();
    let kd = killed.path().to_str().unwrap();
    let mut child = common::paused_after(&learn_args(kd, "16"), 3);
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(9), "not killed: {status}");
    let ck =
        reprise_sim::learn::episodic::State::load(&killed.path().join("checkpoint.json")).unwrap();
    assert_eq!(
        ck.records.len(),
        3,
        "the checkpoint is not that of iteration 3"
    );
    assert!(
        !killed.path().join("curve.csv").exists(),
        "the killed run already finished"
    );

    ok(reprise().args(learn_args(kd, "16")).output().unwrap());
    for f in ["checkpoint.json", "curve.csv", "skill.json"] {
        assert_eq!(
            std::fs::read(whole.path().join(f)).unwrap(),
            std::fs::read(killed.path().join(f)).unwrap(),
            "{f} differs between the uninterrupted and the resumed run"
        );
    }
}

fn sweep_args(out: &str) -> Vec<&str> {
    vec![
        "sweep",
        "--preset",
        "quick",
        "--dataset",
        "A",
        "--targets",
        "2",
        "--iterations",
        "2",
        "--samples",
        "6",
        "--out",
        out,
    ]
}

#[test]
fn sharded_sweep_merges_bit_identically() {
    let whole = tempfile::tempdir().unwrap();
    ok(reprise()
        .args(sweep_args(whole.path().to_str().unwrap()))
        .output()
        .unwrap());

    let root = tempfile::tempdir().unwrap();
    let shards: Vec<String> = (1..=3)
        .map(|i| {
            root.path()
                .join(format!("s{i}"))
                .to_str()
                .unwrap()
                .to_string()
        })
        .collect();
    let children: Vec<_> = shards
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let mut a = sweep_args(s);
            let shard = format!("{}/3", i + 1);
            a.extend(["--shard", shard.as_str()]);
            reprise().args(&a).spawn().unwrap()
        })
        .collect();
    for mut c in children {
        assert!(c.wait().unwrap().success());
    }
    // merge the shard folders; then their packs alone (sweep.json and results.jsonl.gz, what is
    // committed); then one shard as cells and two as packs
    let merge = |name: &str, dirs: &[String]| -> std::path::PathBuf {
        let out = root.path().join(name);
        let mut a = vec!["sweep", "merge", "--out", out.to_str().unwrap()];
        a.extend(dirs.iter().map(String::as_str));
        ok(reprise().args(&a).output().unwrap());
        out
    };
    let merged = merge("merged", &shards);
    let packs: Vec<String> = shards
        .iter()
        .enumerate()
        .map(|(i, s)| {
            ok(reprise().args(["sweep", "pack", s]).output().unwrap());
            let p = root.path().join(format!("p{}", i + 1));
            std::fs::create_dir_all(&p).unwrap();
            for f in ["sweep.json", "results.jsonl.gz"] {
                std::fs::copy(Path::new(s).join(f), p.join(f)).unwrap();
            }
            p.to_str().unwrap().to_string()
        })
        .collect();
    let from_packs = merge("from-packs", &packs);
    let mixed = merge(
        "mixed",
        &[shards[0].clone(), packs[1].clone(), packs[2].clone()],
    );
    let top_files = |d: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap())
            .filter(|e| e.path().is_file())
            .map(|e| e.file_name().into_string().unwrap())
            .collect();
        v.sort();
        v
    };
    let files = top_files(whole.path());
    for f in [
        "runs.csv",
        "summary.csv",
        "settings.csv",
        "fig2-large-library-A.svg",
        "fig5-qualitative-A.svg",
    ] {
        assert!(files.iter().any(|g| g == f), "no {f} in {files:?}");
    }
    for other in [&merged, &from_packs, &mixed] {
        assert_eq!(top_files(other), files);
        for f in &files {
            assert_eq!(
                std::fs::read(whole.path().join(f)).unwrap(),
                std::fs::read(other.join(f)).unwrap(),
                "{f} differs between the unsharded sweep and {}",
                other.display()
            );
        }
    }
    // merging an incomplete set of shards is refused
    let partial = root.path().join("partial");
    fails_with(
        &[
            "sweep",
            "merge",
            "--out",
            partial.to_str().unwrap(),
            &shards[0],
        ],
        "is in none of the shard folders",
    );
}

#[test]
fn bad_inputs_fail_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("out");
    let d = d.to_str().unwrap();
    let base = |target: &str, k: &str| {
        vec![
            "learn",
            "--dataset",
            "A",
            "--target",
            target,
            "--init",
            "full",
            "--k",
            k,
            "--iterations",
            "1",
            "--out",
            d,
        ]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>()
    };
    let run = |args: Vec<String>, needle: &str| {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        fails_with(&a, needle);
    };
    run(base("11", "2"), "--target 11 is outside 1-10");
    run(base("0", "2"), "--target 0 is outside 1-10");
    run(
        base("3", "10"),
        "--k 10 must be between 1 and the library size 9",
    );
    let mut lib = base("3", "1");
    lib.extend(["--library".into(), "3".into(), "4".into()]);
    run(lib, "never in its own source library");
    fails_with(
        &[
            "learn",
            "--dataset",
            "C",
            "--target",
            "1",
            "--init",
            "full",
            "--out",
            d,
        ],
        "C",
    );
    // nothing was written for the failed runs
    assert!(!Path::new(d).exists() || std::fs::read_dir(d).unwrap().next().is_none());
    // an unwritable output folder
    fails_with(
        &[
            "learn",
            "--dataset",
            "A",
            "--target",
            "1",
            "--init",
            "full",
            "--iterations",
            "1",
            "--out",
            "/proc/reprise-out",
        ],
        "cannot create output folder /proc/reprise-out",
    );
}

#[test]
fn bad_library_files_are_named() {
    use reprise_sim::io::skill_file::SkillFile;
    use reprise_sim::sim::dataset::{Dataset, library};
    let dir = tempfile::tempdir().unwrap();
    let skills = library(Dataset::A).unwrap();
    let good = SkillFile::from_skill(
        "A-1",
        &skills[0],
        reprise_sim::eval::experiment::library_estimator(),
    )
    .in_dataset("A");
    let write = |name: &str, f: &SkillFile| {
        let p = dir.path().join(name);
        f.save(&p).unwrap();
        p.to_str().unwrap().to_string()
    };
    let mut short = good.clone();
    short.mean.pop();
    short.checksum = short.compute_checksum();
    let mut not_pd = good.clone();
    not_pd.cov[0][1] = 10.0;
    not_pd.cov[1][0] = 10.0;
    not_pd.checksum = not_pd.compute_checksum();
    let mut edited = good.clone();
    edited.mean[3] += 1e-3;
    let inf = dir.path().join("inf.json");
    let text = serde_json::to_string(&good)
        .unwrap()
        .replacen("\"mean\":[", "\"mean\":[1e999,", 1);
    std::fs::write(&inf, text).unwrap();
    let out = dir.path().join("out");
    let cases = [
        (write("short.json", &short), "`mean` has 17 entries"),
        (write("notpd.json", &not_pd), "positive definite"),
        (write("edited.json", &edited), "checksum"),
        (inf.to_str().unwrap().to_string(), "inf.json"),
        (
            "/nonexistent/skill.json".to_string(),
            "/nonexistent/skill.json",
        ),
    ];
    let out_dir = out.to_str().unwrap();
    // learn target 2 of A with full transfer from the library `sources`
    let learn_from = |k: &str, sources: &[&str]| -> Vec<String> {
        let mut a = vec![
            "learn",
            "--dataset",
            "A",
            "--target",
            "2",
            "--init",
            "full",
            "--k",
            k,
            "--library",
        ];
        a.extend(sources);
        a.extend(["--iterations", "1", "--samples", "4", "--out", out_dir]);
        a.into_iter().map(String::from).collect()
    };
    for (path, needle) in cases {
        let args = learn_from("1", &[&path]);
        fails_with(&args.iter().map(String::as_str).collect::<Vec<_>>(), needle);
        assert!(
            !out.exists(),
            "output written for a bad library file {path}"
        );
    }
    // a good file is accepted as a source skill next to task ids
    let good_path = write("good.json", &good);
    ok(reprise()
        .args(learn_from("2", &["3", &good_path]))
        .output()
        .unwrap());
}

/// A reader of standard output that has gone (`reprise … | head`) ends the program quietly with
/// 141, as the shell's SIGPIPE would, not with a panic; what it wrote before stays.
#[test]
fn a_closed_standard_output_ends_the_program_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let skill = dir.path().join("four.json");
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader); // no reader from the start: the first line printed meets a broken pipe
    let out = reprise()
        .args(["skill", "builtin", "--dataset", "A", "--task", "4", "--out"])
        .arg(&skill)
        .stdout(writer)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(141),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(skill.exists());
}
