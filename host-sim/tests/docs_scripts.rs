//! The analysis scripts of `docs/results` (Python, numpy) give what the docs record. Each script is
//! run from the repository's root on the committed data, and its output must equal, byte for byte,
//! the committed file that records it; the tables a page (`docs/results.md`,
//! `docs/results/details.md`) copies from an output must stand there as the script prints them
//! (bold and indentation aside). The report, `docs/results.md`, holds no other table, and every
//! decimal figure or percentage of its text stands in a recorded output. So a figure of the report
//! cannot drift from the data it is read from, and a change of the committed data that would alter
//! one fails here. If it fails on purpose, rerun the script the message names and commit its
//! output (and the page's copy of its tables and figures).
//!
//! Needs `python3` with numpy: `cargo xtask ci` installs both when they are missing.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use std::path::{Path, PathBuf};
use std::process::Command;

/// The report.
const REPORT: &str = "docs/results.md";
/// The tables the report rests on.
const DETAILS: &str = "docs/results/details.md";

/// One recorded run of a script: its file under `docs/results`, its arguments, the file (under
/// `docs/results`) holding its output, and which of its tables (counted from 0) each page (a path
/// from the repository's root) copies.
struct Recorded {
    script: &'static str,
    args: &'static [&'static str],
    output: &'static str,
    tables_in: &'static [(&'static str, &'static [usize])],
}

const RECORDED: &[Recorded] = &[
    Recorded {
        script: "goals-ci.py",
        args: &[],
        output: "goals-ci.md",
        tables_in: &[(DETAILS, &[0, 1, 3])],
    },
    Recorded {
        script: "small-pairs.py",
        args: &["docs/results/paper/small"],
        output: "small-pairs.md",
        tables_in: &[],
    },
    Recorded {
        script: "small-pairs.py",
        args: &["docs/results/paper/small-200", "60"],
        output: "small-200-pairs.md",
        tables_in: &[],
    },
    Recorded {
        script: "small-pairs.py",
        args: &["docs/results/paper/small-200-r2"],
        output: "small-200-r2-pairs.md",
        tables_in: &[(DETAILS, &[0, 3])],
    },
    Recorded {
        script: "same-prefix.py",
        args: &["docs/results/paper/large-60", "docs/results/paper/large"],
        output: "same-prefix-large.txt",
        tables_in: &[],
    },
    Recorded {
        script: "same-prefix.py",
        args: &[
            "docs/results/paper/ablation-60",
            "docs/results/paper/ablation",
        ],
        output: "same-prefix-ablation.txt",
        tables_in: &[],
    },
    Recorded {
        script: "same-prefix.py",
        args: &["docs/results/paper/small-200", "docs/results/paper/small"],
        output: "same-prefix-small.txt",
        tables_in: &[],
    },
    Recorded {
        script: "ablation-table.py",
        args: &[],
        output: "ablation-table.md",
        tables_in: &[(REPORT, &[0])],
    },
    Recorded {
        script: "summary-table.py",
        args: &["docs/results/paper/large/summary.csv"],
        output: "summary-table-large.md",
        tables_in: &[(DETAILS, &[0])],
    },
    Recorded {
        script: "tune-wide.py",
        args: &[],
        output: "tune-wide.txt",
        tables_in: &[(DETAILS, &[0])],
    },
    Recorded {
        script: "tune-tables.py",
        args: &[],
        output: "tune-tables.md",
        tables_in: &[(DETAILS, &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9])],
    },
    Recorded {
        script: "before-after.py",
        args: &[],
        output: "before-after.md",
        tables_in: &[(DETAILS, &[0, 1, 2])],
    },
    Recorded {
        script: "stop-rule.py",
        args: &[],
        output: "stop-rule.md",
        tables_in: &[(DETAILS, &[0, 1, 2, 4, 5, 6])],
    },
    Recorded {
        script: "tune-mu-r.py",
        args: &[],
        output: "tune-mu-r.md",
        tables_in: &[(DETAILS, &[0])],
    },
    Recorded {
        script: "tune-edges.py",
        args: &[],
        output: "tune-edges.md",
        tables_in: &[(DETAILS, &[0, 1])],
    },
    Recorded {
        script: "cmaes.py",
        args: &[],
        output: "cmaes.md",
        tables_in: &[],
    },
    Recorded {
        script: "claims.py",
        args: &[],
        output: "claims.md",
        tables_in: &[(REPORT, &[0, 1, 3, 4])],
    },
];

impl Recorded {
    /// The command line, as the docs give it.
    fn command(&self) -> String {
        format!(
            "python3 docs/results/{} {}",
            self.script,
            self.args.join(" ")
        )
        .trim_end()
        .to_string()
    }
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The markdown tables of `text`: each a run of consecutive lines starting with `|`.
fn tables(text: &str) -> Vec<Vec<&str>> {
    let mut out: Vec<Vec<&str>> = Vec::new();
    let mut open = false;
    for line in text.lines() {
        if line.starts_with('|') {
            if !open {
                out.push(Vec::new());
                open = true;
            }
            out.last_mut().unwrap().push(line);
        } else {
            open = false;
        }
    }
    out
}

/// Whether `table` stands in `page` as consecutive lines.
fn stands_in(table: &[&str], page: &[&str]) -> bool {
    page.windows(table.len()).any(|w| w == table)
}

fn run(r: &Recorded) -> String {
    let out = Command::new("python3")
        .arg(Path::new("docs/results").join(r.script))
        .args(r.args)
        .current_dir(root())
        // the scripts import docs/results/common.py: leave no __pycache__ in the checkout
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .output()
        .expect("python3 does not run (`cargo xtask ci` installs it)");
    assert!(
        out.status.success(),
        "`{}` failed (it needs numpy: `cargo xtask ci` installs it):\n{}",
        r.command(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The lines of a page as the tables are compared: bold removed (a page may bold a cell), and
/// indentation (a table inside a list item is indented).
fn comparable(text: &str) -> Vec<String> {
    text.lines()
        .map(|l| l.trim_start().replace("**", ""))
        .collect()
}

/// Every recorded script's output, in `RECORDED`'s order, the scripts run in parallel.
fn run_all() -> Vec<String> {
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let out: Vec<std::sync::Mutex<Option<String>>> = RECORDED
        .iter()
        .map(|_| std::sync::Mutex::new(None))
        .collect();
    std::thread::scope(|scope| {
        for _ in 0..workers.min(RECORDED.len()) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(r) = RECORDED.get(i) else { break };
                    *out[i].lock().unwrap() = Some(run(r));
                }
            });
        }
    });
    out.into_iter()
        .map(|m| m.into_inner().unwrap().unwrap())
        .collect()
}

/// The committed output of every recorded script, each once.
fn recorded_outputs() -> Vec<(&'static str, String)> {
    let mut out: Vec<(&'static str, String)> = Vec::new();
    for r in RECORDED {
        if !out.iter().any(|(name, _)| *name == r.output) {
            let text = std::fs::read_to_string(root().join("docs/results").join(r.output)).unwrap();
            out.push((r.output, text));
        }
    }
    out
}

#[test]
fn every_recorded_script_output_is_what_the_script_prints_and_the_pages_copy_its_tables() {
    // The scripts run side by side, as many at a time as there are cores (each is one Python
    // process with numpy): the test takes the time of the slowest few, not of all of them.
    let printed = run_all();
    for (r, printed) in RECORDED.iter().zip(printed) {
        let shown = r.command();
        let recorded = std::fs::read_to_string(root().join("docs/results").join(r.output)).unwrap();
        assert!(
            printed == recorded,
            "`{shown}` no longer prints docs/results/{}",
            r.output
        );
        let found = tables(&printed);
        for (page_path, indices) in r.tables_in {
            let page = comparable(&std::fs::read_to_string(root().join(page_path)).unwrap());
            let page: Vec<&str> = page.iter().map(String::as_str).collect();
            for &i in *indices {
                assert!(i < found.len(), "`{shown}` prints no table {i}");
                let table = comparable(&found[i].join("\n"));
                let table: Vec<&str> = table.iter().map(String::as_str).collect();
                assert!(
                    stands_in(&table, &page),
                    "{page_path} does not carry table {i} of `{shown}` as it prints it:\n{}",
                    found[i].join("\n")
                );
            }
        }
    }
}

#[test]
fn every_table_of_the_report_is_a_table_a_recorded_script_prints() {
    let outputs = recorded_outputs();
    let printed: Vec<Vec<String>> = outputs
        .iter()
        .flat_map(|(_, text)| tables(text))
        .map(|t| comparable(&t.join("\n")))
        .collect();
    let page = std::fs::read_to_string(root().join(REPORT)).unwrap();
    let found = tables(&page);
    assert!(!found.is_empty(), "{REPORT} holds no table");
    for table in found {
        let table = comparable(&table.join("\n"));
        assert!(
            printed.contains(&table),
            "this table of {REPORT} is not one a recorded script prints (a table of the report \
             is copied from a script's output, whole):\n{}",
            table.join("\n")
        );
    }
}

/// The figures of `line` that a reader takes as measured: each number with a decimal point, and
/// each number followed by ` %`, as written (`0.5`, `35.3`, `59.1 %`, `60 %`).
fn figures(line: &str) -> Vec<String> {
    let b = line.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let boundary = i == 0 || !(b[i - 1].is_ascii_digit() || b[i - 1] == b'.');
        if !(b[i].is_ascii_digit() && boundary) {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        if j + 1 < b.len() && b[j] == b'.' && b[j + 1].is_ascii_digit() {
            j += 1;
            while j < b.len() && b[j].is_ascii_digit() {
                j += 1;
            }
        }
        let decimal = line[i..j].contains('.');
        let percent = line[j..].starts_with(" %");
        if percent {
            out.push(format!("{} %", &line[i..j]));
        } else if decimal {
            out.push(line[i..j].to_string());
        }
        i = j;
    }
    out
}

/// Whether `figure` stands in `text` as a whole number (no digit or decimal point around it).
fn stands_as_figure(figure: &str, text: &str) -> bool {
    text.match_indices(figure).any(|(at, _)| {
        let before = text[..at].chars().next_back();
        let after = text[at + figure.len()..].chars().next();
        let after2 = text[at + figure.len()..].chars().nth(1);
        let digit_before = before.is_some_and(|c| c.is_ascii_digit() || c == '.');
        let digit_after = after.is_some_and(|c| c.is_ascii_digit())
            || (after == Some('.') && after2.is_some_and(|c| c.is_ascii_digit()));
        !(digit_before || digit_after)
    })
}

#[test]
fn every_figure_in_the_text_of_the_report_stands_in_a_recorded_output() {
    let outputs: String = recorded_outputs().into_iter().map(|(_, t)| t).collect();
    let page = std::fs::read_to_string(root().join(REPORT)).unwrap();
    let mut fence = false;
    let mut missing = Vec::new();
    let mut checked = 0;
    for line in page.lines() {
        if line.trim_start().starts_with("```") {
            fence = !fence;
            continue;
        }
        if fence || line.trim_start().starts_with('|') {
            continue;
        }
        for f in figures(line) {
            checked += 1;
            if !stands_as_figure(&f, &outputs) {
                missing.push(format!("{f}: {}", line.trim()));
            }
        }
    }
    assert!(
        checked >= 20,
        "only {checked} figures of {REPORT} were checked"
    );
    assert!(
        missing.is_empty(),
        "figures of {REPORT} that no recorded output holds (a figure of the report comes from a \
         script's output):\n{}",
        missing.join("\n")
    );
}

#[test]
fn the_figure_helpers_find_figures_and_where_they_stand() {
    assert_eq!(
        figures("ends at −0.611 (A), saves 59.1 % and 60 %, 200 iterations, k = 2."),
        vec!["0.611", "59.1 %", "60 %"]
    );
    assert!(stands_as_figure("0.61", "| −0.61 |"));
    assert!(!stands_as_figure("0.61", "| −0.611 |"));
    assert!(!stands_as_figure("1.5", "21.5"));
    assert!(!stands_as_figure("59.1 %", "159.1 %"));
}

#[test]
fn the_table_helpers_find_tables_and_their_copies() {
    let text = "intro\n| a |\n|---|\n| 1 |\n\n| b |\n| 2 |\nend";
    let found = tables(text);
    assert_eq!(
        found,
        vec![vec!["| a |", "|---|", "| 1 |"], vec!["| b |", "| 2 |"]]
    );
    let page = ["x", "| a |", "|---|", "| 1 |", "y"];
    assert!(stands_in(&found[0], &page));
    assert!(!stands_in(&found[1], &page));
    // a table must stand whole and in order
    assert!(!stands_in(&["| a |", "| 1 |"], &page));
}
