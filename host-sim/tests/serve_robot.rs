//! `reprise serve --robot FILE` learns a skill of a robot file's shape: from the client's `init`
//! (which must have the robot's joints, basis functions per joint and width, and last a whole
//! number of its ticks within its longest movement; every refusal names both values and the run
//! goes on) or from a skill file of the robot's shape that the robot replays. The learned skill
//! exports for the robot; a restart with another robot file is refused; `--robot` is not taken
//! with `--dataset` (the pusher's scene).
#![allow(clippy::unwrap_used)]

use nalgebra::{SMatrix, SVector};
use reprise_core::{Basis, ProMp, Skill};
use reprise_sim::io::skill_file::Estimator;
use reprise_sim::io::skill_shapes;
use serde_json::{Value, json};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};

fn reprise() -> Command {
    Command::new(env!("CARGO_BIN_EXE_reprise"))
}

fn robot(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("robots")
        .join(format!("{name}.toml"))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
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
        Self::spawn(args, Stdio::null())
    }

    /// [`Driver::start`] with the server's stderr going to `stderr`.
    fn spawn(args: &[&str], stderr: Stdio) -> Self {
        let mut child = reprise()
            .arg("serve")
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(stderr)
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

    fn refused(&mut self, line: &str, needles: &[&str]) {
        let r = self.send(line);
        assert_eq!(r["type"], "error", "{line} was not refused: {r}");
        let m = r["message"].as_str().unwrap();
        for n in needles {
            assert!(m.contains(n), "{line}: {m:?} does not say {n:?}");
        }
    }

    /// Tell until done (returns `-sum (w_i - 0.05 i)^2`); the done message.
    fn run_to_done(&mut self, mut msg: Value) -> Value {
        let f = |w: &[f64]| -> f64 {
            -w.iter()
                .enumerate()
                .map(|(i, x)| (x - 0.05 * i as f64).powi(2))
                .sum::<f64>()
        };
        while msg["type"] == "ask" {
            let returns: Vec<f64> = msg["samples"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| f(&serde_json::from_value::<Vec<f64>>(v.clone()).unwrap()))
                .collect();
            let mean: Vec<f64> = serde_json::from_value(msg["mean"].clone()).unwrap();
            let tell = json!({"type": "tell", "iteration": msg["iteration"], "returns": returns,
                              "mean_return": f(&mean)});
            msg = self.send(&tell.to_string());
        }
        assert_eq!(msg["type"], "done", "{msg}");
        msg
    }

    fn finish(mut self) {
        drop(self.stdin);
        assert!(self.child.wait().unwrap().success());
    }
}

fn read(stdout: &mut BufReader<ChildStdout>) -> Value {
    let mut line = String::new();
    stdout.read_line(&mut line).unwrap();
    serde_json::from_str(&line).unwrap_or_else(|e| panic!("{e}: {line:?}"))
}

/// An `init` of `joints` x `basis` weights (zero mean, variance 0.01), basis width `width`,
/// lasting `duration_s`.
fn init(joints: usize, basis: usize, width: f64, duration_s: f64) -> String {
    let d = joints * basis;
    let cov: Vec<Vec<f64>> = (0..d)
        .map(|r| (0..d).map(|c| if r == c { 0.01 } else { 0.0 }).collect())
        .collect();
    json!({"type": "init", "mean": vec![0.0; d], "cov": cov, "joints": joints,
           "basis_per_joint": basis, "basis_width": width, "duration_s": duration_s})
    .to_string()
}

fn args<'a>(out: &'a Path, robot: &'a Path, source: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "--out",
        s(out),
        "--robot",
        s(robot),
        "--iterations",
        "4",
        "--samples",
        "6",
    ];
    a.extend_from_slice(source);
    a
}

#[test]
fn a_client_init_of_the_robots_shape_is_served_and_others_are_refused_naming_both() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let axis = robot("single-axis");
    let mut d = Driver::start(&args(&out, &axis, &["--client-init"]));
    assert_eq!(d.hello["needs_init"], true);
    d.refused(&init(2, 5, 0.125, 2.0), &["`joints` is 2", "has 1"]);
    d.refused(
        &init(1, 8, 0.125, 2.0),
        &["`basis_per_joint` is 8", "has 10"],
    );
    d.refused(
        &init(1, 10, 0.2, 2.0),
        &["`basis_width` is 0.2", "has 0.125"],
    );
    d.refused(
        &init(1, 10, 0.125, 2.0005),
        &["not a whole number", "0.001 s ticks"],
    );
    d.refused(
        &init(1, 10, 0.125, 31.0),
        &["31000 ticks", "at most 30000 ticks"],
    );
    let ask = d.send(&init(1, 10, 0.125, 2.0));
    assert_eq!(ask["type"], "ask", "{ask}");
    assert_eq!(ask["samples"][0].as_array().unwrap().len(), 10);
    d.run_to_done(ask);
    d.finish();
    let spec: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("serve.json")).unwrap()).unwrap();
    let tag = spec["robot"].as_str().unwrap();
    assert!(tag.starts_with("single-axis (fnv1a64:"), "{tag}");
    // the learned skill is the robot's: it exports for it
    let blob = tmp.path().join("skill.bin");
    let o = reprise()
        .args(["export", "--robot", s(&axis), "--skill"])
        .arg(out.join("skill.json"))
        .args(["--out", s(&blob)])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // a restart with an edited robot file is another run: refused, the folder unchanged
    let edited = tmp.path().join("single-axis.toml");
    std::fs::write(
        &edited,
        std::fs::read_to_string(&axis)
            .unwrap()
            .replace("max_speed = 4.0", "max_speed = 3.5"),
    )
    .unwrap();
    let before = std::fs::read(out.join("checkpoint.json")).unwrap();
    let o = reprise()
        .arg("serve")
        .args(args(&out, &edited, &["--client-init"]))
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("robot file"));
    assert_eq!(std::fs::read(out.join("checkpoint.json")).unwrap(), before);
}

/// A run whose learned skill the robot would refuse (its mean holds the axis at 5 rad, beyond its
/// range of ±3.14159 rad) ends in an error naming the skill, the robot file and the limit; the
/// skill file is kept, and `export --robot` refuses it too.
#[test]
fn a_learned_skill_beyond_the_robots_limits_fails_the_run_and_is_kept() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let axis = robot("single-axis");
    let mut d = Driver::spawn(&args(&out, &axis, &["--client-init"]), Stdio::piped());
    let mut start: Value = serde_json::from_str(&init(1, 10, 0.125, 2.0)).unwrap();
    start["mean"] = json!(vec![5.0; 10]);
    let ask = d.send(&start.to_string());
    d.run_to_done(ask);
    drop(d.stdin);
    let o = d.child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "the run succeeded: {err}");
    for needle in ["skill.json (kept)", "single-axis.toml", "refused"] {
        assert!(err.contains(needle), "{err:?} does not say {needle:?}");
    }
    assert!(out.join("skill.json").is_file());
    let o = reprise()
        .args(["export", "--robot", s(&axis), "--skill"])
        .arg(out.join("skill.json"))
        .args(["--out", s(&tmp.path().join("skill.bin"))])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(!tmp.path().join("skill.bin").exists());
}

/// A skill file of the single axis: a constant position of 0.2 rad over 2 s.
fn axis_skill(path: &Path) {
    let basis = Basis::<f64, 10>::new(0.125, 2.0).unwrap();
    let promp =
        ProMp::<f64, 1, 10, 10>::new(basis, SVector::repeat(0.2), SMatrix::identity() * 1e-2, 0.0)
            .unwrap();
    let skill = Skill {
        promp,
        descriptor: [[0.0, 0.0], [0.1, 0.0]],
    };
    skill_shapes::from_skill("axis hold", &skill, Estimator::Reps)
        .save(path)
        .unwrap();
}

#[test]
fn a_skill_file_of_the_robots_shape_starts_a_run_and_one_of_another_robot_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let skill = tmp.path().join("axis.json");
    axis_skill(&skill);
    let out = tmp.path().join("run");
    let axis = robot("single-axis");
    let mut d = Driver::start(&args(&out, &axis, &["--skill", s(&skill)]));
    assert_eq!(d.hello["dimension"], 10);
    let ask = d.send(r#"{"type":"ask"}"#);
    assert_eq!(ask["mean"].as_array().unwrap().len(), 10);
    assert!(
        ask["mean"]
            .as_array()
            .unwrap()
            .iter()
            .all(|m| m.as_f64() == Some(0.2))
    );
    d.run_to_done(ask);
    d.finish();
    let (file, _) = skill_shapes::load::<1, 10, 10, 2>(&out.join("skill.json")).unwrap();
    assert_eq!(file.duration_s, 2.0);
    // the axis's skill for the 7-joint arm: refused before anything is written
    let other = tmp.path().join("other");
    let o = reprise()
        .arg("serve")
        .args(args(&other, &robot("panda-7dof"), &["--skill", s(&skill)]))
        .stdin(Stdio::null())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("has 1 joints") && err.contains("has 7"),
        "{err}"
    );
    assert!(
        !other.exists(),
        "a refused serve created {}",
        other.display()
    );
    // a dataset is the pusher's scene
    let o = reprise()
        .arg("serve")
        .args(args(
            &other,
            &axis,
            &["--dataset", "A", "--target", "1", "--init", "full"],
        ))
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot be used with"));
    assert!(!other.exists());
}
