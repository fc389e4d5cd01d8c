//! `reprise learn --stop-window W --stop-tol T`: a run that stops early is the prefix of the run
//! without the rule, ending with the mean the stopping iteration's update gave (what
//! docs/results/stop-rule.py assumes when it measures the rule on committed curves); bad values are
//! refused before anything is written; a checkpoint of a run without the rule is not resumed with
//! it; a run killed where its rule holds resumes to the same bytes; `reprise sweep` with the rule
//! stops each cell the same way, and its shards merge only with shards of the same rule.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;
use common::{fails_with, ok, s};
use reprise_sim::learn::StopRule;
use reprise_sim::learn::episodic::State;

fn learn<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "learn",
        "--dataset",
        "B",
        "--target",
        "2",
        "--init",
        "full",
        "--iterations",
        "30",
        "--samples",
        "8",
        "--out",
        out,
    ];
    a.extend_from_slice(extra);
    a
}

fn state(dir: &std::path::Path) -> State {
    State::load(&dir.join("checkpoint.json")).unwrap()
}

#[test]
fn a_stopped_run_is_the_prefix_of_the_run_without_the_rule() {
    let dir = tempfile::tempdir().unwrap();
    let (full_out, stopped_out) = (dir.path().join("full"), dir.path().join("stopped"));
    let (stdout, _) = ok(&learn(s(&full_out), &[]));
    assert!(!stdout.contains("stopped after"), "{stdout}");
    let full = state(&full_out);
    let curve: Vec<f64> = full.records.iter().map(|r| r.reward_of_mean).collect();
    let rule = StopRule {
        window: 3,
        tol: 0.05,
    };
    let t = rule
        .stop_at(&curve)
        .expect("the rule stops this run before its last iteration");

    let (stdout, _) = ok(&learn(
        s(&stopped_out),
        &["--stop-window", "3", "--stop-tol", "0.05"],
    ));
    assert!(
        stdout.contains(&format!(
            "stopped after {} of 30 iterations: \
             the reward of the mean spans less than 0.05 over 3 iterations",
            t + 1
        )),
        "{stdout}"
    );
    let stopped = state(&stopped_out);
    assert_eq!(stopped.records, full.records[..=t]);
    assert_eq!(stopped.final_reward, Some(curve[t + 1]));
    // curve.csv has a row per iteration run, and the learned skill is written
    let rows = std::fs::read_to_string(stopped_out.join("curve.csv")).unwrap();
    assert_eq!(rows.lines().count(), t + 2, "header and {} rows", t + 1);
    // the learned skill records the iterations it ran: a run of that many without the rule is
    // the same run
    let skill = std::fs::read_to_string(stopped_out.join("skill.json")).unwrap();
    let skill: serde_json::Value = serde_json::from_str(&skill).unwrap();
    assert_eq!(skill["provenance"]["iterations"], t + 1, "{skill}");

    // run again with the same arguments: finished, nothing is run again and nothing changes
    let before = common::snapshot(&stopped_out);
    ok(&learn(
        s(&stopped_out),
        &["--stop-window", "3", "--stop-tol", "0.05"],
    ));
    assert_eq!(common::snapshot(&stopped_out), before);
}

#[test]
fn bad_stop_rules_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = s(&out);
    fails_with(
        &learn(o, &["--stop-window", "1", "--stop-tol", "0.1"]),
        "--stop-window must be at least 2, got 1",
    );
    // a negative window is named, by `learn` and by `sweep` (which has subcommands)
    for args in [learn(o, &[]), sweep(&["--out", o])] {
        fails_with(
            &[&args[..], &["--stop-window", "-3", "--stop-tol", "0.1"]].concat(),
            "invalid value '-3' for '--stop-window",
        );
    }
    for tol in ["0", "-0.5", "NaN", "inf"] {
        fails_with(
            &learn(o, &["--stop-window", "5", "--stop-tol", tol]),
            "--stop-tol must be finite and positive",
        );
    }
    fails_with(
        &learn(o, &["--stop-window", "30", "--stop-tol", "0.1"]),
        "--stop-window 30 must be below --iterations 30: the rule could never stop the run",
    );
    // one without the other
    fails_with(&learn(o, &["--stop-window", "5"]), "--stop-tol");
    fails_with(&learn(o, &["--stop-tol", "0.1"]), "--stop-window");
    assert!(!out.exists());
}

#[test]
fn a_checkpoint_without_the_rule_is_not_resumed_with_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = s(&out);
    let mut short = learn(o, &[]);
    short[8] = "4";
    ok(&short);
    let before = common::snapshot(&out);
    let mut with_rule = learn(o, &["--stop-window", "3", "--stop-tol", "0.05"]);
    with_rule[8] = "4";
    fails_with(&with_rule, "belongs to a run with other arguments");
    assert_eq!(common::snapshot(&out), before);
}

/// `reprise sweep` of a tiny plan (one target of B, 20 iterations x 6 samples) with `extra`.
fn sweep<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "sweep",
        "--preset",
        "quick",
        "--dataset",
        "B",
        "--targets",
        "2",
        "--iterations",
        "20",
        "--samples",
        "6",
    ];
    a.extend_from_slice(extra);
    a
}

/// `reprise sweep --stop-window W --stop-tol T`: every cell is the prefix of the same cell run
/// without the rule (same id, same seed), its final reward that run's reward of the mean one
/// iteration later; the dry run says its counts are bounds; the folder's plan records the rule, so
/// the plan without it is refused there.
#[test]
fn a_stopped_sweep_cell_is_the_prefix_of_the_cell_without_the_rule() {
    let dir = tempfile::tempdir().unwrap();
    let (full_out, stopped_out) = (dir.path().join("full"), dir.path().join("stopped"));
    let (full, stopped) = (s(&full_out), s(&stopped_out));
    let rule_args = ["--stop-window", "3", "--stop-tol", "0.05"];
    ok(&sweep(&["--out", full]));
    let (stdout, _) = ok(&sweep(&[&rule_args[..], &["--dry-run"]].concat()));
    assert!(
        stdout.contains("(at most: the stop rule ends runs early"),
        "{stdout}"
    );
    let (stdout, _) = ok(&sweep(&[&rule_args[..], &["--out", stopped]].concat()));
    assert!(
        stdout.contains("each run stopping when the reward of the mean spans less than 0.05"),
        "{stdout}"
    );
    let rule = StopRule {
        window: 3,
        tol: 0.05,
    };
    let cells = common::cells_of(&full_out);
    assert_eq!(cells, common::cells_of(&stopped_out));
    let mut stopped_early = 0;
    for cell in &cells {
        let full = common::load(&common::result_path(&full_out, cell));
        let stopped = common::load(&common::result_path(&stopped_out, cell));
        assert_ne!(full.fingerprint, stopped.fingerprint, "{cell}");
        match rule.stop_at(&full.reward_of_mean) {
            Some(t) => {
                stopped_early += 1;
                assert_eq!(stopped.reward_of_mean, full.reward_of_mean[..=t], "{cell}");
                assert_eq!(stopped.mean_reward, full.mean_reward[..=t], "{cell}");
                assert_eq!(stopped.final_reward, full.reward_of_mean[t + 1], "{cell}");
            }
            None => {
                assert_eq!(stopped.reward_of_mean, full.reward_of_mean, "{cell}");
                assert_eq!(stopped.final_reward, full.final_reward, "{cell}");
            }
        }
    }
    assert!(stopped_early > 0, "the rule stops no cell of this plan");
    // the outputs were written from the stopped results, a row per setting
    let summary = std::fs::read_to_string(stopped_out.join("summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 1 + 7, "{summary}");
    // the folder belongs to the plan with the rule
    let before = common::snapshot(&stopped_out);
    fails_with(&sweep(&["--out", stopped]), "holds another sweep");
    assert_eq!(common::snapshot(&stopped_out), before);
}

/// A run with the rule killed with SIGKILL right after the checkpoint of the iteration where the
/// rule holds (before the final mean is evaluated and the outputs are written), then resumed: the
/// outputs equal those of the uninterrupted run with the rule byte for byte.
#[test]
fn a_stopped_run_killed_where_it_stops_resumes_bit_identical() {
    use std::os::unix::process::ExitStatusExt;
    let dir = tempfile::tempdir().unwrap();
    let (whole_out, killed_out) = (dir.path().join("whole"), dir.path().join("killed"));
    let rule_args = ["--stop-window", "3", "--stop-tol", "0.05"];
    ok(&learn(s(&whole_out), &rule_args));
    let ran = state(&whole_out).records.len();
    assert!(ran < 30, "the rule stops this run early");

    let mut child = common::paused_after(&learn(s(&killed_out), &rule_args), ran as u32);
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(9), "not killed: {status}");
    let killed = state(&killed_out);
    assert_eq!(killed.records.len(), ran);
    assert_eq!(
        killed.final_reward, None,
        "the killed run already evaluated its final mean"
    );
    assert!(!killed_out.join("skill.json").exists());

    ok(&learn(s(&killed_out), &rule_args));
    for f in ["checkpoint.json", "curve.csv", "skill.json"] {
        assert_eq!(
            std::fs::read(whole_out.join(f)).unwrap(),
            std::fs::read(killed_out.join(f)).unwrap(),
            "{f} differs between the uninterrupted and the resumed run"
        );
    }
}

/// The shards of one plan merge only when they ran with the same rule: a shard with the rule and
/// one without (or with another window) are refused, and nothing is written; the shards of the
/// plan with the rule merge into what the unsharded run with the rule wrote.
#[test]
fn shards_merge_only_under_the_same_rule() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name);
    let rule_args = ["--stop-window", "3", "--stop-tol", "0.05"];
    let other_rule = ["--stop-window", "4", "--stop-tol", "0.05"];
    ok(&sweep(
        &[&rule_args[..], &["--out", s(&p("whole"))]].concat(),
    ));
    for (name, shard, rule) in [
        ("r1", "1/2", &rule_args[..]),
        ("r2", "2/2", &rule_args[..]),
        ("n2", "2/2", &[][..]),
        ("o2", "2/2", &other_rule[..]),
    ] {
        ok(&sweep(
            &[rule, &["--shard", shard, "--out", s(&p(name))]].concat(),
        ));
    }
    let merge = |out: &str, shards: [&str; 2]| -> Vec<String> {
        let mut a = vec!["sweep".to_string(), "merge".into(), "--out".into()];
        a.push(s(&p(out)).to_string());
        a.extend(shards.iter().map(|sh| s(&p(sh)).to_string()));
        a
    };
    for (other, its_plan) in [
        ("n2", "6 samples) than"),
        ("o2", "spans less than 0.05 over 4 iterations) than"),
    ] {
        let args = merge("bad", ["r1", other]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let said = fails_with(&args, "was made with another plan");
        assert!(said.contains(its_plan), "{said}");
        assert!(
            said.trim_end()
                .ends_with("spans less than 0.05 over 3 iterations)"),
            "{said}"
        );
        assert!(!p("bad").exists(), "a refused merge wrote {other}");
    }
    let args = merge("merged", ["r1", "r2"]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    ok(&args);
    for f in ["summary.csv", "runs.csv"] {
        assert_eq!(
            std::fs::read(p("whole").join(f)).unwrap(),
            std::fs::read(p("merged").join(f)).unwrap(),
            "{f}: the merge of the shards with the rule is not the unsharded run's"
        );
    }
}
