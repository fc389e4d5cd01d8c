//! `reprise serve`, the ask/tell protocol, end to end: the Python client with its toy objective,
//! resuming after either side went away (with the same samples, to the same result), every kind of
//! bad message refused by name without losing anything, and a pusher run driven from outside that
//! equals `reprise learn` bit for bit.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use reprise_sim::HostWeights;
use reprise_sim::eval::experiment::SimObjective;
use reprise_sim::io::skill_shapes;
use reprise_sim::learn::episodic::Objective;
use reprise_sim::sim::dataset::{self, Dataset};
use serde_json::{Value, json};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};

fn reprise() -> &'static str {
    env!("CARGO_BIN_EXE_reprise")
}

fn client_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../clients/python")
}

/// `python3`, or a failure that says what is missing.
fn python3() -> Command {
    let ok = Command::new("python3")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        ok,
        "python3 is needed to test the Python client (clients/python): install it (Debian: apt-get install python3)"
    );
    Command::new("python3")
}

fn toy(out: &Path, extra: &[&str]) -> String {
    let o = python3()
        .arg(client_dir().join("toy_via_point.py"))
        .args(["--reprise", reprise(), "--out", out.to_str().unwrap()])
        .args(extra)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "toy_via_point.py failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    stdout
}

fn returns_of(stdout: &str) -> (f64, f64) {
    // "return of the initial mean X, of the learned mean Y; skill in ..."
    let num = |after: &str| -> f64 {
        let rest = &stdout[stdout.find(after).unwrap() + after.len()..];
        rest.split([',', ';'])
            .next()
            .unwrap()
            .trim()
            .parse()
            .unwrap()
    };
    (num("initial mean "), num("learned mean "))
}

#[test]
fn the_python_client_learns_the_toy_via_point() {
    let dir = tempfile::tempdir().unwrap();
    let (start, learned) = returns_of(&toy(dir.path(), &[]));
    assert!(
        learned > 0.5 * start,
        "the toy did not improve: {start} -> {learned}"
    );
    // the skill file of the client's shape, with the client's descriptor (5 hand points)
    let (_, skill) = skill_shapes::load::<2, 4, 8, 5>(&dir.path().join("skill.json")).unwrap();
    assert!(skill.descriptor.iter().flatten().all(|v| v.is_finite()));
    let curve = std::fs::read_to_string(dir.path().join("curve.csv")).unwrap();
    assert_eq!(curve.lines().count(), 41);
}

#[test]
fn the_python_client_resumes_where_it_stopped() {
    let whole = tempfile::tempdir().unwrap();
    toy(whole.path(), &["--iterations", "12"]);
    let parts = tempfile::tempdir().unwrap();
    let out = toy(parts.path(), &["--iterations", "12", "--stop-after", "5"]);
    assert!(out.contains("stopped after 5 tells"), "{out}");
    assert!(!parts.path().join("skill.json").exists());
    toy(parts.path(), &["--iterations", "12", "--stop-after", "0"]);
    toy(parts.path(), &["--iterations", "12"]);
    same_outputs(
        whole.path(),
        parts.path(),
        "differs between the whole and the resumed run",
    );
}

#[test]
fn base64_vectors_give_the_very_same_run() {
    let numbers = tempfile::tempdir().unwrap();
    toy(numbers.path(), &["--iterations", "8"]);
    let b64 = tempfile::tempdir().unwrap();
    toy(b64.path(), &["--iterations", "8", "--encoding", "base64"]);
    same_outputs(numbers.path(), b64.path(), "differs between the encodings");
}

/// A `reprise serve` driven line by line.
struct Driver {
    child: Child,
    stdin: ChildStdin,
    stdout: BufReader<ChildStdout>,
    hello: Value,
}

impl Driver {
    fn start(args: &[&str]) -> Self {
        let mut child = Command::new(reprise())
            .arg("serve")
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let stdin = child.stdin.take().unwrap();
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let hello = read(&mut stdout);
        assert_eq!(hello["type"], "hello", "{hello}");
        Self {
            child,
            stdin,
            stdout,
            hello,
        }
    }

    fn send(&mut self, line: &str) -> Value {
        writeln!(self.stdin, "{line}").unwrap();
        self.stdin.flush().unwrap();
        read(&mut self.stdout)
    }

    fn refused(&mut self, line: &str, needle: &str) {
        let r = self.send(line);
        assert_eq!(r["type"], "error", "{line} was not refused: {r}");
        let m = r["message"].as_str().unwrap();
        assert!(m.contains(needle), "{line}: {m:?} does not say {needle:?}");
    }

    fn kill(mut self) {
        self.child.kill().unwrap();
        self.child.wait().unwrap();
    }

    fn finish(mut self) {
        drop(self.stdin);
        assert!(self.child.wait().unwrap().success());
    }
}

/// The outputs of two served runs, `checkpoint.json`, `skill.json` and `curve.csv`, are the same
/// bytes (`what`: how they differ otherwise).
fn same_outputs(a: &Path, b: &Path, what: &str) {
    for f in ["checkpoint.json", "skill.json", "curve.csv"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} {what}"
        );
    }
}

fn read(stdout: &mut BufReader<ChildStdout>) -> Value {
    let mut line = String::new();
    stdout.read_line(&mut line).unwrap();
    serde_json::from_str(&line).unwrap_or_else(|e| panic!("{e}: {line:?}"))
}

fn f(w: &[f64]) -> f64 {
    -w.iter()
        .enumerate()
        .map(|(i, x)| (x - 0.1 * i as f64).powi(2))
        .sum::<f64>()
}

/// The tell of an ask under `f`.
fn answer(ask: &Value) -> String {
    let returns: Vec<f64> = ask["samples"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let w: Vec<f64> = serde_json::from_value(s.clone()).unwrap();
            f(&w)
        })
        .collect();
    let mean: Vec<f64> = serde_json::from_value(ask["mean"].clone()).unwrap();
    json!({"type": "tell", "iteration": ask["iteration"], "returns": returns, "mean_return": f(&mean)})
        .to_string()
}

const INIT: &str = r#"{"type":"init","mean":[0,0,0],"cov":[[0.5,0,0],[0,0.5,0],[0,0,0.5]],"joints":1,"basis_per_joint":3,"duration_s":2}"#;

fn args(out: &Path) -> Vec<String> {
    [
        "--out",
        out.to_str().unwrap(),
        "--client-init",
        "--iterations",
        "6",
        "--samples",
        "5",
    ]
    .map(String::from)
    .to_vec()
}

fn start(out: &Path) -> Driver {
    let a = args(out);
    Driver::start(&a.iter().map(String::as_str).collect::<Vec<_>>())
}

/// Tell until done; returns the done message.
fn run_to_done(d: &mut Driver, mut msg: Value) -> Value {
    while msg["type"] == "ask" {
        msg = d.send(&answer(&msg));
    }
    assert_eq!(msg["type"], "done", "{msg}");
    msg
}

fn uninterrupted() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let mut d = start(dir.path());
    let first = d.send(INIT);
    run_to_done(&mut d, first);
    d.finish();
    dir
}

#[test]
fn every_bad_message_is_refused_by_name_and_nothing_is_lost() {
    let whole = uninterrupted();
    let dir = tempfile::tempdir().unwrap();
    let mut d = start(dir.path());
    assert_eq!(d.hello["needs_init"], true);
    d.refused(r#"{"type":"ask"}"#, "send init first");
    d.refused(r#"{"type":"init","mean":[0,0],"cov":[[1,0],[0,1]],"joints":1,"basis_per_joint":3,"duration_s":2}"#, "1 x 3 = 3 but there are 2 weights");
    d.refused(r#"{"type":"init","mean":[0,0,0],"cov":[[1,2,0],[2,1,0],[0,0,1]],"joints":1,"basis_per_joint":3,"duration_s":2}"#, "not positive definite");
    d.refused(r#"{"type":"init","mean":[0,0,0],"cov":[[1,0,0],[0.5,1,0],[0,0,1]],"joints":1,"basis_per_joint":3,"duration_s":2}"#, "not symmetric");
    d.refused(r#"{"type":"init","mean":[0,NaN,0],"cov":[[1,0,0],[0,1,0],[0,0,1]],"joints":1,"basis_per_joint":3,"duration_s":2}"#, "`mean[1]` is NaN");
    let ask = d.send(INIT);
    assert_eq!(ask["type"], "ask");
    assert_eq!(ask["iteration"], 0);
    let good = answer(&ask);
    let mut v: Value = serde_json::from_str(&good).unwrap();
    let with = |f: &dyn Fn(&mut Value)| {
        let mut w = v.clone();
        f(&mut w);
        w.to_string()
    };
    d.refused("{\"type\":\"tell\",", "not valid JSON");
    d.refused("[1, 2]", "not a JSON object");
    d.refused(r#"{"iteration":0}"#, "no field `type`");
    d.refused(r#"{"type":"returns"}"#, "unknown message type \"returns\"");
    d.refused(
        &with(&|w| w["returns"].as_array_mut().unwrap().truncate(4)),
        "4 returns for 5 samples",
    );
    d.refused(
        &with(&|w| w["returns"].as_array_mut().unwrap().push(json!(0.0))),
        "6 returns for 5 samples",
    );
    d.refused(
        &with(&|w| w["returns"][0] = json!("__NAN__")).replace("\"__NAN__\"", "NaN"),
        "returns[0] is NaN",
    );
    // Python writes Infinity / -Infinity for non-finite floats
    let inf = with(&|w| w["returns"][3] = json!("__INF__")).replace("\"__INF__\"", "-Infinity");
    d.refused(&inf, "returns[3] is -inf");
    d.refused(
        &with(&|w| w["mean_return"] = json!("__X__")).replace("\"__X__\"", "Infinity"),
        "the return of the mean is inf",
    );
    d.refused(
        &with(&|w| w["returns"][2] = json!("high")),
        "`returns[2]` is not a number",
    );
    d.refused(
        &with(&|w| w["iteration"] = json!(1)),
        "returns for iteration 1, but iteration 0 is pending",
    );
    d.refused(
        &with(&|w| w["iteration"] = json!(-1)),
        "`iteration` is not a non-negative integer",
    );
    d.refused(
        &with(&|w| w["mean_retrun"] = json!(0)),
        "unknown field `mean_retrun`",
    );
    d.refused(
        &with(&|w| w["descriptor"] = json!([[0, 0]])),
        "a descriptor belongs to the final tell",
    );
    d.refused(
        &with(&|w| w["failed"] = json!(7)),
        "7 failed evaluations of 6",
    );
    // returns as base64 of little-endian f64: a NaN is named by its index, bad base64 refused
    let b64 = |xs: &[f64]| reprise_sim::io::base64::encode_f64(xs.iter().copied());
    let mut rs: Vec<f64> = serde_json::from_value(v["returns"].clone()).unwrap();
    rs[4] = f64::NAN;
    d.refused(
        &with(&|w| w["returns"] = json!(b64(&rs))),
        "returns[4] is NaN",
    );
    d.refused(
        &with(&|w| w["returns"] = json!(b64(&rs[..3]))),
        "3 returns for 5 samples",
    );
    d.refused(
        &with(&|w| w["returns"] = json!("AAAA*AAA")),
        "`returns`: base64",
    );
    d.refused(
        r#"{"type":"init","mean":[1,0,0],"cov":[[0.5,0,0],[0,0.5,0],[0,0,0.5]],"joints":1,"basis_per_joint":3,"duration_s":2}"#,
        "another initial distribution",
    );
    // blank lines are skipped; the pending ask is unchanged by all of the above
    assert_eq!(d.send(&format!("\n{}", r#"{"type":"ask"}"#)), ask);
    v["failed"] = json!(1);
    let next = d.send(&v.to_string());
    assert_eq!(next["iteration"], 1);
    // the run goes on to the very result of a run without bad messages (but the failure count)
    let done = run_to_done(&mut d, next);
    d.finish();
    let done_whole: Value = serde_json::from_str(
        &std::fs::read_to_string(whole.path().join("checkpoint.json")).unwrap(),
    )
    .unwrap();
    let mine: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("checkpoint.json")).unwrap())
            .unwrap();
    assert_eq!(mine["records"][0]["failed"], 1);
    assert_eq!(mine["mean"], done_whole["mean"]);
    assert_eq!(mine["cov"], done_whole["cov"]);
    assert_eq!(done["final_return"], json!(mine["final_reward"]));
}

#[test]
fn a_restarted_server_resumes_and_asks_the_same_samples() {
    let whole = uninterrupted();
    let dir = tempfile::tempdir().unwrap();
    let mut d = start(dir.path());
    let mut msg = d.send(INIT);
    for _ in 0..2 {
        msg = d.send(&answer(&msg));
    }
    assert_eq!(msg["iteration"], 2);
    // the server dies (SIGKILL) while the client evaluates iteration 2
    d.kill();
    let mut d = start(dir.path());
    assert_eq!(d.hello["needs_init"], false);
    assert_eq!(d.hello["iterations_done"], 2);
    // the client, restarted too, re-asks: the same samples, bit for bit
    assert_eq!(d.send(r#"{"type":"ask"}"#), msg);
    // a client that always sends its init first gets the pending ask as well
    assert_eq!(d.send(INIT), msg);
    // ... and one that kept its returns tells them straight away
    let next = d.send(&answer(&msg));
    d.kill();
    let mut d = start(dir.path());
    assert_eq!(d.send(r#"{"type":"ask"}"#), next);
    run_to_done(&mut d, next);
    d.finish();
    same_outputs(
        whole.path(),
        dir.path(),
        "differs between the whole and the restarted run",
    );
    // a finished run answers done; other arguments on its folder are refused
    let mut d = start(dir.path());
    assert_eq!(d.hello["finished"], true);
    assert_eq!(d.send(r#"{"type":"ask"}"#)["type"], "done");
    d.finish();
    let out = dir.path().to_str().unwrap();
    let other = [
        "--out",
        out,
        "--client-init",
        "--iterations",
        "7",
        "--samples",
        "5",
    ];
    serve_refuses(&other, "differ from these arguments");
}

/// One server per folder: a second `reprise serve` on the folder of a running one is refused at
/// once, naming the holder, and writes nothing there (two servers on one folder could each answer
/// a tell of the same iteration, and the checkpoint would keep only one). The first run goes on to
/// the same outputs as a run alone. Run sizes past the limits and `--scale` with `--client-init`
/// are refused before anything is written.
#[test]
fn a_folder_has_one_server_and_run_sizes_are_checked() {
    let whole = uninterrupted();
    let dir = tempfile::tempdir().unwrap();
    let mut d = start(dir.path());
    let msg = d.send(INIT);
    let before = std::fs::read(dir.path().join("checkpoint.json")).unwrap();
    let a = args(dir.path());
    serve_refuses(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        "is in use by another reprise process (held by pid",
    );
    assert_eq!(
        std::fs::read(dir.path().join("checkpoint.json")).unwrap(),
        before
    );
    run_to_done(&mut d, msg);
    d.finish();
    same_outputs(whole.path(), dir.path(), "differs from the run alone");

    let fresh = tempfile::tempdir().unwrap();
    let out = fresh.path().join("out");
    let o = out.to_str().unwrap();
    let init = ["--out", o, "--client-init"];
    serve_refuses(
        &[&init[..], &["--samples", "1000000000000"]].concat(),
        "--samples must be between 2 and 10000, got 1000000000000",
    );
    serve_refuses(
        &[&init[..], &["--iterations", "30000"]].concat(),
        "--iterations must be between 1 and 20000, got 30000",
    );
    serve_refuses(
        &[&init[..], &["--scale", "5"]].concat(),
        "cannot be used with",
    );
    assert!(!out.exists(), "a refused serve wrote {o}");
}

/// `reprise serve ARGS` fails before its hello, saying `needle` on stderr.
fn serve_refuses(args: &[&str], needle: &str) {
    let o = Command::new(reprise())
        .arg("serve")
        .args(args)
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert!(!o.status.success(), "serve {args:?} ran");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(needle),
        "serve {args:?}: {err:?} does not say {needle:?}"
    );
}

/// With `--stop-window W --stop-tol T` the final ask comes as soon as the rule holds: the served
/// run is the prefix of the run without the rule, and its final return is that run's reward of
/// the mean one iteration later.
#[test]
fn a_stop_rule_ends_a_served_run_early_as_the_prefix_of_the_full_run() {
    let serve = |out: &Path, extra: &[&str]| {
        let mut a: Vec<&str> = vec![
            "--out",
            out.to_str().unwrap(),
            "--client-init",
            "--iterations",
            "40",
            "--samples",
            "5",
        ];
        a.extend_from_slice(extra);
        let mut d = Driver::start(&a);
        let first = d.send(INIT);
        let done = run_to_done(&mut d, first);
        d.finish();
        let state = reprise_sim::learn::State::load(&out.join("checkpoint.json")).unwrap();
        (done, state)
    };
    let dir = tempfile::tempdir().unwrap();
    let (full_done, full) = serve(&dir.path().join("full"), &[]);
    assert_eq!(full_done["iterations"], 40);
    let rule = reprise_sim::learn::StopRule {
        window: 3,
        tol: 0.01,
    };
    let curve: Vec<f64> = full.records.iter().map(|r| r.reward_of_mean).collect();
    let t = rule.stop_at(&curve).expect("the rule stops this run");
    let out = dir.path().join("stopped");
    let (done, stopped) = serve(&out, &["--stop-window", "3", "--stop-tol", "0.01"]);
    assert_eq!(done["iterations"], t + 1, "{done}");
    assert_eq!(done["final_return"], json!(curve[t + 1]), "{done}");
    assert_eq!(stopped.records, full.records[..=t]);
    assert!(out.join("skill.json").exists());
    // a bad rule is refused before the server says hello
    let bad = ["--stop-window", "3", "--stop-tol", "-1"];
    let o = out.to_str().unwrap();
    serve_refuses(
        &[&["--out", o, "--client-init"][..], &bad].concat(),
        "--stop-tol must be finite and positive",
    );
}

/// The pusher objective, evaluated by an outside client (this test) on the samples it is sent.
fn pusher_client(out: &Path, init_args: &[&str]) -> Value {
    pusher_client_for(out, "2", init_args)
}

/// [`pusher_client`] for `iterations` iterations.
fn pusher_client_for(out: &Path, iterations: &str, init_args: &[&str]) -> Value {
    let mut a = vec![
        "--out",
        out.to_str().unwrap(),
        "--iterations",
        iterations,
        "--samples",
        "6",
    ];
    a.extend_from_slice(init_args);
    let mut d = Driver::start(&a);
    assert_eq!(d.hello["needs_init"], false);
    assert_eq!(d.hello["dimension"], 18);
    let objective = SimObjective::new(
        Dataset::A,
        dataset::library_ref(Dataset::A).unwrap()[2].descriptor,
    );
    let mut msg = d.send(r#"{"type":"ask"}"#);
    while msg["type"] == "ask" {
        let ws: Vec<HostWeights> = msg["samples"]
            .as_array()
            .unwrap()
            .iter()
            .chain([&msg["mean"]])
            .map(|s| {
                let v: Vec<f64> = serde_json::from_value(s.clone()).unwrap();
                HostWeights::from_iterator(v)
            })
            .collect();
        let outcomes = objective.evaluate(&ws);
        let (mean, samples) = outcomes.split_last().unwrap();
        let mut tell = json!({
            "type": "tell",
            "iteration": msg["iteration"],
            "returns": samples.iter().map(|o| -o.cost).collect::<Vec<_>>(),
            "mean_return": -mean.cost,
            "failed": outcomes.iter().filter(|o| o.failed).count(),
        });
        if msg["final"] == true {
            let last = objective.scene().rollout(ws.last().unwrap());
            tell["descriptor"] = json!(last.descriptor().to_vec());
        }
        msg = d.send(&tell.to_string());
    }
    d.finish();
    msg
}

/// The dataset target both pusher runs learn.
const A3_FULL_K2: [&str; 8] = [
    "--dataset",
    "A",
    "--target",
    "3",
    "--init",
    "full",
    "--k",
    "2",
];

/// A run folder's skill.json but for its name (and so its checksum).
fn skill_but_name(d: &Path) -> Value {
    let mut v: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("skill.json")).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("name");
    v.as_object_mut().unwrap().remove("checksum");
    v
}

#[test]
fn a_pusher_run_driven_from_outside_equals_reprise_learn() {
    let learned = tempfile::tempdir().unwrap();
    let o = Command::new(reprise())
        .arg("learn")
        .args(A3_FULL_K2)
        .args([
            "--iterations",
            "2",
            "--samples",
            "6",
            "--out",
            learned.path().to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let served = tempfile::tempdir().unwrap();
    let done = pusher_client(served.path(), &A3_FULL_K2);
    assert_eq!(done["type"], "done");
    // the same samples, returns and updates: curve.csv byte for byte
    assert_eq!(
        std::fs::read(learned.path().join("curve.csv")).unwrap(),
        std::fs::read(served.path().join("curve.csv")).unwrap()
    );
    // the same skill but for its name
    assert!(
        skill_but_name(learned.path()) == skill_but_name(served.path()),
        "skill.json of learn and serve differ beyond the name"
    );
    // and the skill loads as a pusher skill, so `reprise export` takes it
    let (_, s) =
        reprise_sim::io::skill_file::SkillFile::load(&served.path().join("skill.json")).unwrap();
    assert!(s.promp.mean().iter().all(|x| x.is_finite()));
}

/// A dataset target's served run with a stop rule is `reprise learn`'s with the same rule, and its
/// skill records the iterations it ran; a bad rule is refused in this mode too.
#[test]
fn a_served_dataset_run_with_a_stop_rule_equals_reprise_learn_with_it() {
    let run = A3_FULL_K2;
    let rule = ["--stop-window", "3", "--stop-tol", "0.05"];
    let learned = tempfile::tempdir().unwrap();
    let o = Command::new(reprise())
        .arg("learn")
        .args(run)
        .args(rule)
        .args(["--iterations", "30", "--samples", "6", "--out"])
        .arg(learned.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let served = tempfile::tempdir().unwrap();
    let done = pusher_client_for(served.path(), "30", &[&run[..], &rule[..]].concat());
    let ran = done["iterations"].as_u64().unwrap();
    assert!(ran < 30, "the rule did not stop the run: {done}");
    let file = |d: &Path, name: &str| std::fs::read(d.join(name)).unwrap();
    assert_eq!(
        file(learned.path(), "curve.csv"),
        file(served.path(), "curve.csv")
    );
    let s = skill_but_name(served.path());
    assert_eq!(
        s,
        skill_but_name(learned.path()),
        "skill.json of learn and serve differ"
    );
    assert_eq!(s["provenance"]["iterations"], ran, "{s}");
    // serve.json records the rule, so a restart with another rule is refused
    let spec = String::from_utf8(file(served.path(), "serve.json")).unwrap();
    assert!(spec.contains("\"stop\""), "{spec}");
    let o = served.path().to_str().unwrap();
    let sized = ["--iterations", "30", "--samples", "6"];
    let other_rule = ["--stop-window", "4", "--stop-tol", "0.05"];
    serve_refuses(
        &[&["--out", o][..], &sized, &run, &other_rule].concat(),
        "stop rule",
    );
    // a bad rule is refused before hello
    let other = served.path().join("other");
    let bad = ["--stop-window", "0", "--stop-tol", "0.05"];
    serve_refuses(
        &[&["--out", other.to_str().unwrap()][..], &run, &bad].concat(),
        "--stop-window must be at least 2, got 0",
    );
    assert!(!served.path().join("other").exists());
}

#[test]
fn a_skill_file_starts_a_served_run() {
    let lib = tempfile::tempdir().unwrap();
    let path = lib.path().join("a5.json");
    let skill = &dataset::library_ref(Dataset::A).unwrap()[4];
    reprise_sim::io::skill_file::SkillFile::from_skill(
        "A-5",
        skill,
        reprise_sim::eval::experiment::library_estimator(),
    )
    .save(&path)
    .unwrap();
    let served = tempfile::tempdir().unwrap();
    let done = pusher_client(
        served.path(),
        &["--skill", path.to_str().unwrap(), "--skill-scale", "0.2"],
    );
    assert_eq!(done["type"], "done");
    let spec = std::fs::read_to_string(served.path().join("serve.json")).unwrap();
    assert!(spec.contains("full transfer s = 0.2"), "{spec}");
    // the learned skill started from A-5's mean
    let ck: Value = serde_json::from_str(
        &std::fs::read_to_string(served.path().join("checkpoint.json")).unwrap(),
    )
    .unwrap();
    let init: Vec<f64> = serde_json::from_value(ck["init_mean"].clone()).unwrap();
    assert_eq!(init, skill.promp.mean().iter().copied().collect::<Vec<_>>());
    // `--scale` is the transfer's s of a dataset run only: with a skill it is refused, naming the
    // option that rescales the skill, before anything is written; `--skill-scale` needs a skill
    let out = served.path().join("other");
    let o = out.to_str().unwrap();
    serve_refuses(
        &[
            "--out",
            o,
            "--skill",
            path.to_str().unwrap(),
            "--scale",
            "0.2",
        ],
        "give --skill-scale 0.2",
    );
    serve_refuses(
        &[
            "--out",
            o,
            "--skill",
            path.to_str().unwrap(),
            "--skill-scale",
            "1e9",
        ],
        "--skill-scale must be between",
    );
    serve_refuses(
        &[
            "--out",
            o,
            "--dataset",
            "A",
            "--target",
            "3",
            "--init",
            "full",
            "--skill-scale",
            "0.2",
        ],
        "a --dataset run's transfer takes --scale",
    );
    assert!(!out.exists(), "a refused serve wrote {o}");
}
