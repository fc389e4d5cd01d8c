//! `cargo xtask lint-layers`: the two rules of the host side's layering that Cargo cannot see.
//!
//! Every layer but these is a crate, and its `Cargo.toml` says what it may use: the learner
//! (`reprise-learn`), its protocol (`reprise-protocol`), files (`reprise-files`), the pusher
//! (`reprise-pusher`), plotting (`reprise-plot`) and robot files (`reprise-robot`) cannot name
//! anything above them. Checked here, in code and in doc comments alike (rustdoc resolves an
//! intra-doc link, so the documentation would depend on what it names):
//!
//! - Inside `reprise-sim` two folders remain, the experiment (`eval`) and the program (`cmd`), and
//!   `cmd` uses `eval`. No file under `host-sim/src/eval` may hold a path to `cmd` — `crate::cmd`,
//!   or `super::cmd` with any number of `super::` — so that the experiment is a library that the
//!   program, the examples and the tests drive alike. A plain mention of `cmd` in prose is not a
//!   path.
//! - The protocol serves a learner of any shape, but `reprise-files`, which it needs for files,
//!   defines the pusher's shapes at its root: no file under `host-sim/protocol/src` may name
//!   `reprise_files::` other than `reprise_files::io`.

use anyhow::{Context, Result, bail};
use std::path::Path;

/// The uses of `cmd` in `text` (a file of `eval`), as `(line, path)`, one per path.
pub fn uses_of_cmd(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let mut rest = line;
        while let Some(at) = rest.find("::cmd") {
            let after = &rest[at + "::cmd".len()..];
            let ends = after
                .chars()
                .next()
                .is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
            // the path before `::cmd`: `crate`, or `super` (after any `super::`)
            let before = &rest[..at];
            let head = before
                .rsplit(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .next()
                .unwrap_or("");
            let is_path =
                head == "crate" || head.split("::").all(|part| part == "super") && !head.is_empty();
            if ends && is_path {
                found.push((n + 1, format!("{head}::cmd")));
            }
            rest = after;
        }
    }
    found
}

/// The paths into `reprise_files` other than `reprise_files::io` in `text` (a file of the
/// protocol), as `(line, path)`.
pub fn uses_of_shapes(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (n, line) in text.lines().enumerate() {
        for (at, _) in line.match_indices("reprise_files::") {
            let starts = line[..at]
                .chars()
                .next_back()
                .is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
            let next: String = line[at + "reprise_files::".len()..]
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '{')
                .collect();
            if starts && next != "io" {
                found.push((n + 1, format!("reprise_files::{next}")));
            }
        }
    }
    found
}

/// Fail when a file under `eval` (the folder `host-sim/src/eval`) names `cmd`, or one under
/// `protocol` (`host-sim/protocol/src`) names anything of `reprise_files` but its `io`.
///
/// # Errors
/// Naming each file and line; a file that cannot be read.
pub fn lint(eval: &Path, protocol: &Path) -> Result<()> {
    let mut found = Vec::new();
    scan(eval, uses_of_cmd, &mut found)?;
    scan(protocol, uses_of_shapes, &mut found)?;
    found.sort();
    if !found.is_empty() {
        bail!(
            "the host side's layering is broken (the experiment uses the program, or the \
             protocol the pusher's shapes):\n{}",
            found.join("\n")
        );
    }
    Ok(())
}

/// Every `.rs` file under `dir`, its findings by `rule` appended to `found` as `file:line: path`.
fn scan(dir: &Path, rule: fn(&str) -> Vec<(usize, String)>, found: &mut Vec<String>) -> Result<()> {
    let mut folders = vec![dir.to_path_buf()];
    while let Some(dir) = folders.pop() {
        let entries =
            std::fs::read_dir(&dir).with_context(|| format!("cannot read {}", dir.display()))?;
        for entry in entries {
            let path = entry?.path();
            if path.is_dir() {
                folders.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let text = std::fs::read_to_string(&path)
                    .with_context(|| format!("cannot read {}", path.display()))?;
                for (line, use_) in rule(&text) {
                    found.push(format!("{}:{line}: `{use_}`", path.display()));
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_to_cmd_are_found_in_code_and_doc_links() {
        let text = "use crate::cmd::sweep;\n\
                    //! see [`super::super::cmd`]\n\
                    let x = super::cmd::Args::default();\n";
        let found: Vec<String> = uses_of_cmd(text).into_iter().map(|(_, p)| p).collect();
        assert_eq!(found, ["crate::cmd", "super::super::cmd", "super::cmd"]);
        assert_eq!(uses_of_cmd(text)[1].0, 2);
    }

    #[test]
    fn prose_and_other_paths_are_not_uses() {
        let text = "//! and `reprise_core`; not `cmd`.\n\
                    use crate::cmdline::X;\n\
                    use crate::eval::cmd_like;\n\
                    let c = sim::cmd::x;\n";
        assert!(uses_of_cmd(text).is_empty(), "{:?}", uses_of_cmd(text));
    }

    #[test]
    fn the_protocol_may_name_files_but_not_the_shapes() {
        let text = "use reprise_files::io::atomic;\n\
                    use reprise_files::WEIGHTS;\n\
                    //! [`reprise_files::HostSkill`]\n\
                    use reprise_files::{io, JOINTS};\n\
                    use my_reprise_files::X;\n";
        let found: Vec<String> = uses_of_shapes(text).into_iter().map(|(_, p)| p).collect();
        assert_eq!(
            found,
            [
                "reprise_files::WEIGHTS",
                "reprise_files::HostSkill",
                "reprise_files::{io"
            ]
        );
    }

    #[test]
    fn the_host_side_keeps_both_rules() {
        let host = Path::new(env!("CARGO_MANIFEST_DIR")).join("../host-sim");
        lint(&host.join("src/eval"), &host.join("protocol/src"))
            .unwrap_or_else(|e| panic!("{e:#}"));
    }
}
