//! Demonstrations and object paths from files: `reprise skill fit` fits CSV demonstrations exactly
//! as the library is fitted, `reprise skill show` summarises and draws a skill, and `reprise learn
//! --target-path` learns an object path given as CSV instead of one of the ten built-in tasks.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;
use common::{fails_with, ok, s};
use reprise_core::PLANAR_PUSHER;
use reprise_sim::io::csv;
use reprise_sim::io::skill_file::{Provenance, SkillFile};
use reprise_sim::sim::dataset::{self, Dataset};
use reprise_sim::sim::fit::{DescriptorSource, fit_demonstrations};
use std::path::Path;

fn assert_close(a: &reprise_sim::HostSkill, b: &reprise_sim::HostSkill, what: &str) {
    let dm = (a.promp.mean() - b.promp.mean()).amax();
    let dc = (a.promp.cov() - b.promp.cov()).amax();
    assert!(dm <= 1e-12, "{what}: mean differs by {dm:e}");
    assert!(dc <= 1e-12, "{what}: covariance differs by {dc:e}");
    assert_eq!(a.promp.basis(), b.promp.basis(), "{what}: basis");
    assert_eq!(
        a.promp.obs_var(),
        b.promp.obs_var(),
        "{what}: observation variance"
    );
    let dd = a
        .descriptor
        .iter()
        .zip(&b.descriptor)
        .map(|(p, q)| (p[0] - q[0]).abs().max((p[1] - q[1]).abs()))
        .fold(0.0, f64::max);
    assert!(dd <= 1e-9, "{what}: descriptor differs by {dd:e} m");
}

/// The built-in demonstrations written out by Reprise and fitted back give
/// the built-in library skill to 1e-12, for every task of both datasets.
#[test]
fn written_demonstrations_fit_back_to_the_library_skills() {
    let dir = tempfile::tempdir().unwrap();
    for d in Dataset::ALL {
        let library = dataset::library_ref(d).unwrap();
        for task in 1..=10 {
            let demos: Vec<csv::Demonstration> = dataset::demonstration_tables(d, task)
                .unwrap()
                .iter()
                .enumerate()
                .map(|(i, (t, q))| {
                    let p = dir.path().join(format!("{d}-{task}-{i}.csv"));
                    csv::write_demo(&p, t, q).unwrap();
                    csv::read_demo(&p, &PLANAR_PUSHER, reprise_sim::BASIS).unwrap()
                })
                .collect();
            let (file, skill) =
                fit_demonstrations(d, "x", &demos, DescriptorSource::ExecuteMean).unwrap();
            assert_close(&skill, &library[task - 1], &format!("{d}-{task}"));
            assert_eq!(file.dataset.as_deref(), Some(d.to_string().as_str()));
        }
    }
}

/// The same through the command line: `skill demos`, `skill fit`, `skill show`.
#[test]
fn skill_fit_and_show_on_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let demos = dir.path().join("demos");
    ok(&[
        "skill",
        "demos",
        "--dataset",
        "B",
        "--task",
        "6",
        "--out",
        s(&demos),
    ]);
    let files: Vec<String> = (1..=5)
        .map(|i| s(&demos.join(format!("demo-{i}.csv"))).to_string())
        .collect();
    let out = dir.path().join("b6.json");
    let mut args = vec![
        "skill",
        "fit",
        "--dataset",
        "B",
        "--out",
        s(&out),
        "--demos",
    ];
    args.extend(files.iter().map(String::as_str));
    let (stdout, _) = ok(&args);
    assert!(stdout.contains("to 5 demonstrations"), "{stdout}");
    let (file, skill) = SkillFile::load(&out).unwrap();
    assert_close(
        &skill,
        &dataset::library_ref(Dataset::B).unwrap()[5],
        "B-6 via CLI",
    );
    match file.provenance {
        Some(Provenance::Demonstrations { demos, descriptor }) => {
            assert_eq!(demos, files);
            assert_eq!(descriptor, "executed mean");
        }
        other => panic!("provenance {other:?}"),
    }
    let figs = dir.path().join("figs");
    let (stdout, _) = ok(&["skill", "show", s(&out), "--out", s(&figs)]);
    for needle in [
        "dataset B",
        "fitted to 5 demonstrations",
        "inverse-Wishart",
        "admitted for the pusher",
        "joint 3: mean from",
    ] {
        assert!(stdout.contains(needle), "{needle:?} missing from {stdout}");
    }
    for j in 1..=3 {
        let svg = std::fs::read_to_string(figs.join(format!("b6-q{j}.svg"))).unwrap();
        assert!(
            svg.contains("5 demonstrations"),
            "figure q{j} lacks the demonstrations"
        );
    }
}

/// Bad demonstrations are refused naming file, row and column, and nothing is written.
/// `reprise skill fit --dataset A --out OUT --demos DEMOS...` must fail mentioning `needle`.
fn fit_fails(out: &std::path::Path, demos: &[&std::path::Path], needle: &str) -> String {
    let mut args = vec!["skill", "fit", "--dataset", "A", "--out", s(out), "--demos"];
    args.extend(demos.iter().map(|d| s(d)));
    fails_with(&args, needle)
}

#[test]
fn bad_demonstrations_are_refused_naming_file_row_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let demos = dir.path().join("demos");
    ok(&[
        "skill",
        "demos",
        "--dataset",
        "A",
        "--task",
        "2",
        "--out",
        s(&demos),
    ]);
    let text = std::fs::read_to_string(demos.join("demo-1.csv")).unwrap();
    let lines: Vec<String> = text.lines().map(String::from).collect();
    let out = dir.path().join("never.json");
    let case = |name: &str, edit: &dyn Fn(&mut Vec<String>), needle: &str| {
        let mut l = lines.clone();
        edit(&mut l);
        let p = dir.path().join(name);
        std::fs::write(&p, l.join("\n")).unwrap();
        let e = fit_fails(&out, &[&p], needle);
        assert!(e.contains(name), "{e}");
        assert!(!out.exists());
    };
    case(
        "ragged.csv",
        &|l| l[10] = "0.2,1.0".into(),
        "row 11: 2 columns",
    );
    case(
        "nan.csv",
        &|l| {
            let mut f: Vec<String> = l[20].split(',').map(String::from).collect();
            f[2] = "NaN".into();
            l[20] = f.join(",");
        },
        "row 21 column 3 (`q2`): NaN is not finite",
    );
    case(
        "time.csv",
        &|l| {
            let (a, b) = (l[30].clone(), l[31].clone());
            l[30] = b;
            l[31] = a;
        },
        "row 32 column 1 (`t`)",
    );
    case("few.csv", &|l| l.truncate(6), "5 samples, at least 12");
    case(
        "limit.csv",
        &|l| {
            let f: Vec<&str> = l[40].split(',').collect();
            l[40] = format!("{},{},-2.9,{}", f[0], f[1], f[3]);
        },
        "row 41 column 3 (`q2`): -2.9 rad is outside joint 2's range [-2.7, 2.7]",
    );
    case(
        "span.csv",
        &|l| {
            let n = l.len();
            for (i, t) in [(1, "-1.6e308"), (n - 1, "1.6e308")] {
                let f: Vec<&str> = l[i].split(',').collect();
                l[i] = format!("{t},{}", f[1..].join(","));
            }
        },
        "column 1 (`t`): the demonstration spans inf s from -1.6e308 s to 1.6e308 s",
    );
    // a demonstration given twice, as the same file or as a copy, is refused naming both
    let copy = dir.path().join("copy.csv");
    std::fs::copy(demos.join("demo-1.csv"), &copy).unwrap();
    for again in [demos.join("demo-1.csv"), copy] {
        let (one, two) = (demos.join("demo-1.csv"), demos.join("demo-2.csv"));
        let e = fit_fails(&out, &[&one, &two, &again], "demonstrations 1 and 3 (");
        assert!(
            e.contains(&format!("and {}) are the same movement", again.display())),
            "{e}"
        );
        assert!(!out.exists());
    }
}

/// A target given as an object path is learned exactly as the task whose descriptor it is: the
/// same curve, bit for bit.
#[test]
fn a_target_path_is_learned_like_the_task_it_describes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a3.csv");
    let a3 = dataset::library_ref(Dataset::A).unwrap()[2].descriptor;
    csv::write_path(&path, &a3).unwrap();
    let common = [
        "--dataset",
        "A",
        "--init",
        "partial",
        "--k",
        "2",
        "--iterations",
        "3",
        "--samples",
        "6",
        "--seed",
        "4",
        "--library",
        "1",
        "2",
        "4",
        "5",
        "6",
        "7",
        "8",
        "9",
        "10",
    ];
    let by_task = dir.path().join("task");
    let by_path = dir.path().join("path");
    let mut a = vec!["learn", "--target", "3", "--out", s(&by_task)];
    a.extend(common);
    ok(&a);
    let mut b = vec!["learn", "--target-path", s(&path), "--out", s(&by_path)];
    b.extend(common);
    let (stdout, _) = ok(&b);
    assert!(stdout.contains("path"), "{stdout}");
    assert_eq!(
        std::fs::read(by_task.join("curve.csv")).unwrap(),
        std::fs::read(by_path.join("curve.csv")).unwrap()
    );
    // the learned skill says what it was learned for
    let (file, _) = SkillFile::load(&by_path.join("skill.json")).unwrap();
    match file.provenance {
        Some(Provenance::Learned { target, .. }) => {
            assert!(
                target.starts_with("path ") && target.contains("a3.csv"),
                "{target}"
            )
        }
        other => panic!("provenance {other:?}"),
    }
    // a path off the table is refused, naming the point; --target and --target-path exclude
    std::fs::write(dir.path().join("far.csv"), "x,y\n0,0.65\n3,0.65\n").unwrap();
    let far = dir.path().join("far.csv");
    let never = dir.path().join("never");
    let refused = |path: &Path, needle: &str| {
        fails_with(
            &[
                "learn",
                "--dataset",
                "A",
                "--init",
                "partial",
                "--target-path",
                s(path),
                "--out",
                s(&never),
            ],
            needle,
        );
    };
    refused(
        &far,
        "far.csv row 3: the point (3, 0.65) m is off the table",
    );
    // a path on the table that the cylinder cannot take: it starts 1.86 m from the cylinder
    let jump = dir.path().join("jump.csv");
    std::fs::write(&jump, "x,y\n1.5,-0.5\n-1.5,1.5\n").unwrap();
    refused(&jump, "faster than this arm can push the cylinder");
    fails_with(
        &[
            "learn",
            "--dataset",
            "A",
            "--init",
            "partial",
            "--target",
            "3",
            "--target-path",
            s(&path),
            "--out",
            s(&never),
        ],
        "cannot be used with",
    );
    assert!(!never.exists());
}
