//! What cannot be learned from or used later is refused where it is taken: a client's `init` with
//! a huge covariance, mean or duration, a served pusher run's final descriptor off the table, a
//! demonstration given twice with its time column shifted.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;
use common::{ok, s};
use serde_json::{Value, json};
use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, ChildStdout, Stdio};

struct Served {
    child: Child,
    stdin: ChildStdin,
    stdout: BufReader<ChildStdout>,
}

impl Served {
    fn start(args: &[&str]) -> (Self, Value) {
        let mut child = common::reprise()
            .arg("serve")
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let stdin = child.stdin.take().unwrap();
        let stdout = BufReader::new(child.stdout.take().unwrap());
        let mut me = Self {
            child,
            stdin,
            stdout,
        };
        let hello = me.read();
        assert_eq!(hello["type"], "hello", "{hello}");
        (me, hello)
    }

    fn read(&mut self) -> Value {
        let mut line = String::new();
        self.stdout.read_line(&mut line).unwrap();
        serde_json::from_str(&line).unwrap()
    }

    fn send(&mut self, msg: &Value) -> Value {
        writeln!(self.stdin, "{msg}").unwrap();
        self.stdin.flush().unwrap();
        self.read()
    }

    fn refused(&mut self, msg: &Value, needle: &str) {
        let r = self.send(msg);
        assert_eq!(r["type"], "error", "{msg} was not refused: {r}");
        let m = r["message"].as_str().unwrap();
        assert!(m.contains(needle), "{msg}: {m:?} does not say {needle:?}");
    }

    fn stop(mut self) {
        let r = self.send(&json!({"type": "stop"}));
        assert_eq!(r["type"], "stopped", "{r}");
        drop(self.stdin);
        assert!(self.child.wait().unwrap().success());
    }
}

fn init(mean: f64, var: f64, duration: f64) -> Value {
    json!({
        "type": "init",
        "mean": [mean, 0.0, 0.0],
        "cov": [[var, 0.0, 0.0], [0.0, var, 0.0], [0.0, 0.0, var]],
        "joints": 1,
        "basis_per_joint": 3,
        "duration_s": duration,
    })
}

#[test]
fn a_client_init_that_would_wedge_the_run_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let (mut d, hello) = Served::start(&["--client-init", "--out", s(&out), "--iterations", "2"]);
    assert_eq!(hello["needs_init"], true);
    d.refused(
        &init(0.0, 1e308, 2.0),
        "the largest variance of `cov` (the start's scale) must be between 1e-8",
    );
    d.refused(&init(0.0, 1e-12, 2.0), "got 1e-12");
    d.refused(&init(1e308, 0.5, 2.0), "`mean[0]` is 1e308, beyond");
    d.refused(
        &init(0.0, 0.5, 1e308),
        "`duration_s` is 1e308 s, longer than the robot profile's longest movement, 10 s",
    );
    // nothing was taken: the same server still takes a good init
    let r = d.send(&init(0.0, 0.5, 2.0));
    assert_eq!(r["type"], "ask", "{r}");
    d.stop();
}

#[test]
fn a_served_pusher_run_refuses_an_off_table_final_descriptor() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let (mut d, _) = Served::start(&[
        "--dataset",
        "A",
        "--target",
        "3",
        "--init",
        "partial",
        "--k",
        "1",
        "--library",
        "1",
        "--out",
        s(&out),
        "--iterations",
        "1",
        "--samples",
        "2",
    ]);
    let mut ask = d.send(&json!({"type": "ask"}));
    while ask["final"] != true {
        assert_eq!(ask["type"], "ask", "{ask}");
        ask = d.send(&json!({
            "type": "tell",
            "iteration": ask["iteration"],
            "returns": [-1.0, -2.0],
            "mean_return": -1.5,
        }));
    }
    let tell = |descriptor: Vec<[f64; 2]>| {
        json!({
            "type": "tell",
            "iteration": ask["iteration"],
            "returns": [-1.0, -2.0],
            "mean_return": -1.5,
            "descriptor": descriptor,
        })
    };
    d.refused(&tell(vec![[5.0, 5.0]; 125]), "off the table");
    assert!(!out.join("skill.json").exists());
    d.stop();
}

#[test]
fn a_time_shifted_copy_of_a_demonstration_is_the_same_movement() {
    let dir = tempfile::tempdir().unwrap();
    let demos = dir.path().join("demos");
    ok(&[
        "skill",
        "demos",
        "--dataset",
        "A",
        "--task",
        "1",
        "--out",
        s(&demos),
    ]);
    let one = demos.join("demo-1.csv");
    let shifted = dir.path().join("shifted.csv");
    let text = std::fs::read_to_string(&one).unwrap();
    let mut lines = text.lines();
    let mut shifted_text = format!("{}\n", lines.next().unwrap());
    for l in lines {
        let (t, rest) = l.split_once(',').unwrap();
        let t: f64 = t.parse().unwrap();
        shifted_text.push_str(&format!("{},{rest}\n", t + 1000.3));
    }
    std::fs::write(&shifted, shifted_text).unwrap();
    let out = dir.path().join("skill.json");
    let e = common::fails_with(
        &[
            "skill",
            "fit",
            "--dataset",
            "A",
            "--demos",
            s(&one),
            s(&demos.join("demo-2.csv")),
            s(&shifted),
            "--out",
            s(&out),
        ],
        "demonstrations 1 and 3 (",
    );
    assert!(e.contains("are the same movement"), "{e}");
    assert!(!out.exists());
}
