//! The analysis scripts of `docs/results` (Python, numpy) give what the docs record. Each script is
//! run from the repository's root on the committed data, and its output must equal, byte for byte,
//! the committed file that records it; the tables `docs/results.md` copies from an output must
//! stand there as the script prints them (bold and indentation aside). So a table of the page
//! cannot drift from the data it is read from, and a change of the committed data that would alter
//! a table fails here. If it fails on purpose, rerun the script the message names and commit its
//! output (and the page's copy of its tables).
//!
//! Needs `python3` with numpy: `cargo xtask ci` installs both when they are missing.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use std::path::{Path, PathBuf};
use std::process::Command;

/// One recorded run of a script: its file under `docs/results`, its arguments, the file (under
/// `docs/results`) holding its output, and which of its tables (counted from 0) docs/results.md
/// copies.
struct Recorded {
    script: &'static str,
    args: &'static [&'static str],
    output: &'static str,
    tables_in_results_md: &'static [usize],
}

const RECORDED: &[Recorded] = &[
    Recorded {
        script: "goals-ci.py",
        args: &[],
        output: "goals-ci.md",
        tables_in_results_md: &[0, 1, 3],
    },
    Recorded {
        script: "small-pairs.py",
        args: &["docs/results/paper/small"],
        output: "small-pairs.md",
        tables_in_results_md: &[0],
    },
    Recorded {
        script: "small-pairs.py",
        args: &["docs/results/paper/small-200", "60"],
        output: "small-200-pairs.md",
        tables_in_results_md: &[0, 1, 2],
    },
    Recorded {
        script: "small-pairs.py",
        args: &["docs/results/paper/small-200-r2"],
        output: "small-200-r2-pairs.md",
        tables_in_results_md: &[0],
    },
    Recorded {
        script: "same-prefix.py",
        args: &["docs/results/paper/large-60", "docs/results/paper/large"],
        output: "same-prefix-large.txt",
        tables_in_results_md: &[],
    },
    Recorded {
        script: "same-prefix.py",
        args: &[
            "docs/results/paper/ablation-60",
            "docs/results/paper/ablation",
        ],
        output: "same-prefix-ablation.txt",
        tables_in_results_md: &[],
    },
    Recorded {
        script: "same-prefix.py",
        args: &["docs/results/paper/small-200", "docs/results/paper/small"],
        output: "same-prefix-small.txt",
        tables_in_results_md: &[],
    },
    Recorded {
        script: "ablation-table.py",
        args: &[],
        output: "ablation-table.md",
        tables_in_results_md: &[0],
    },
    Recorded {
        script: "summary-table.py",
        args: &["docs/results/paper/large/summary.csv"],
        output: "summary-table-large.md",
        tables_in_results_md: &[0],
    },
    Recorded {
        script: "tune-wide.py",
        args: &[],
        output: "tune-wide.txt",
        tables_in_results_md: &[0],
    },
    Recorded {
        script: "tune-tables.py",
        args: &[],
        output: "tune-tables.md",
        tables_in_results_md: &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9],
    },
    Recorded {
        script: "before-after.py",
        args: &[],
        output: "before-after.md",
        tables_in_results_md: &[0, 1, 2],
    },
    Recorded {
        script: "stop-rule.py",
        args: &[],
        output: "stop-rule.md",
        tables_in_results_md: &[0, 1, 2, 4, 5, 6],
    },
    Recorded {
        script: "tune-mu-r.py",
        args: &[],
        output: "tune-mu-r.md",
        tables_in_results_md: &[0],
    },
    Recorded {
        script: "tune-edges.py",
        args: &[],
        output: "tune-edges.md",
        tables_in_results_md: &[0, 1],
    },
    Recorded {
        script: "claims.py",
        args: &[],
        output: "claims.md",
        tables_in_results_md: &[],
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

#[test]
fn every_recorded_script_output_is_what_the_script_prints_and_results_md_copies_its_tables() {
    let page = std::fs::read_to_string(root().join("docs/results.md"))
        .unwrap()
        .replace("**", "");
    // a table inside a list item is indented
    let page: Vec<&str> = page.lines().map(str::trim_start).collect();
    for r in RECORDED {
        let shown = r.command();
        let printed = run(r);
        let recorded = std::fs::read_to_string(root().join("docs/results").join(r.output)).unwrap();
        assert!(
            printed == recorded,
            "`{shown}` no longer prints docs/results/{}",
            r.output
        );
        let found = tables(&printed);
        for &i in r.tables_in_results_md {
            assert!(i < found.len(), "`{shown}` prints no table {i}");
            assert!(
                stands_in(&found[i], &page),
                "docs/results.md does not carry table {i} of `{shown}` as it prints it:\n{}",
                found[i].join("\n")
            );
        }
    }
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
