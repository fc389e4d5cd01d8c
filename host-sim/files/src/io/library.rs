//! A library folder: the skills a robot has, one skill file each, named `NNN-NAME.json` with `NNN`
//! the skill's id in the library (1, 2, …, in the order they were added) and `NAME` its name made
//! safe for a file name. Other files (figures, notes) are ignored; a `.json` file not named so is
//! refused, so that nothing in the folder is silently left out.
//!
//! [`add`] writes a new file atomically and never replaces one; the caller holds the folder's lock
//! ([`crate::io::lock`]) and has checked the skill against the pusher (`sim::plausible`). What
//! [`check_addition`] refuses — a full library, a skill of another dataset, a skill already there (same
//! checksum) or a duplicate descriptor — leaves the folder as it was.
//!
//! **May use:** `reprise_core` and the crate's shapes.

use crate::io::skill_file::SkillFile;
use crate::{DESCRIPTOR_POINTS, HostDescriptor, HostSkill, LIBRARY_CAPACITY};
use anyhow::{Context, Result, bail, ensure};
use std::path::{Path, PathBuf};

/// The most skills of a library: what one run can use ([`LIBRARY_CAPACITY`]).
pub const MAX_SKILLS: usize = LIBRARY_CAPACITY;
/// Two descriptors closer than this (m, root mean square over the points) describe the same
/// object path: the simulation's repeatability is far below it, and different tasks are metres
/// apart (`D_T`), tens of centimetres per point.
pub const DUPLICATE_RMS_M: f64 = 0.005;

/// Why two skills are one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Duplicate {
    /// The same checksum.
    SameChecksum,
    /// Descriptors this far apart (m, root mean square per point), not [`DUPLICATE_RMS_M`] or more.
    CloseDescriptors(f64),
}

/// Whether the skill `new` is the skill `existing` again, each given as its checksum (`None` for a
/// built-in skill, which has none) and descriptor: the same checksum, or descriptors closer than
/// [`DUPLICATE_RMS_M`]. The one rule of library folders ([`check_addition`]) and of a run's
/// sources.
pub fn duplicate(
    existing: (Option<&str>, &HostDescriptor),
    new: (Option<&str>, &HostDescriptor),
) -> Option<Duplicate> {
    if existing.0.is_some() && existing.0 == new.0 {
        return Some(Duplicate::SameChecksum);
    }
    let d = rms_distance(existing.1, new.1);
    if d >= DUPLICATE_RMS_M {
        None
    } else {
        Some(Duplicate::CloseDescriptors(d))
    }
}

/// One skill of a library folder.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Its id in the library.
    pub id: usize,
    /// Its file.
    pub path: PathBuf,
    /// The file's contents.
    pub file: SkillFile,
    /// The skill.
    pub skill: HostSkill,
}

/// `name` made safe for a file name: ASCII letters, digits and `_` kept, every other run of
/// characters one `-`, at most 48 characters (`skill` when nothing is left).
pub fn slug(name: &str) -> String {
    let mut slug = String::new();
    for c in name.chars() {
        let c = if c.is_ascii_alphanumeric() || c == '_' {
            c
        } else {
            '-'
        };
        if !(c == '-' && (slug.is_empty() || slug.ends_with('-'))) {
            slug.push(c);
        }
        if slug.len() >= 48 {
            break;
        }
    }
    let slug = slug.trim_end_matches('-');
    if slug.is_empty() {
        "skill".into()
    } else {
        slug.into()
    }
}

/// The file name of skill `id` named `name`: `003-learned-A-3-partial-k-2.json`.
pub fn file_name(id: usize, name: &str) -> String {
    format!("{id:03}-{}.json", slug(name))
}

/// The skills of the library folder `dir`, by id (a missing folder is an empty library).
///
/// # Errors
/// An unreadable folder, a `.json` file not named `NNN-NAME.json`, two files of one id, or a skill
/// file that does not load (naming the file and field).
pub fn list(dir: &Path) -> Result<Vec<Entry>> {
    if !dir.exists() {
        return Ok(Vec::new());
    }
    let mut out: Vec<Entry> = Vec::new();
    let read =
        std::fs::read_dir(dir).with_context(|| format!("cannot read library {}", dir.display()))?;
    for item in read {
        let item = item.with_context(|| format!("cannot read library {}", dir.display()))?;
        let path = item.path();
        let name = item.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') || !name.ends_with(".json") {
            continue;
        }
        let id = name
            .split_once('-')
            .and_then(|(n, _)| (n.len() == 3).then(|| n.parse::<usize>().ok()).flatten())
            .filter(|&id| id >= 1)
            .with_context(|| {
                format!(
                    "library {}: {name} is not named NNN-NAME.json (NNN the skill's id, 001-999)",
                    dir.display()
                )
            })?;
        if let Some(other) = out.iter().find(|e| e.id == id) {
            bail!(
                "library {}: {name} and {} both have id {id}",
                dir.display(),
                other.path.display()
            );
        }
        let (file, skill) = SkillFile::load(&path)?;
        out.push(Entry {
            id,
            path,
            file,
            skill,
        });
    }
    out.sort_by_key(|e| e.id);
    Ok(out)
}

/// Root-mean-square distance per point (m) between two descriptors: `D_T / sqrt(P)`.
pub fn rms_distance(a: &crate::HostDescriptor, b: &crate::HostDescriptor) -> f64 {
    reprise_core::transfer::distance(a, b) / (DESCRIPTOR_POINTS as f64).sqrt()
}

/// Whether `file` may join a library holding `entries`.
///
/// # Errors
/// A full library, a skill of another dataset than the library's, a skill already there (same
/// checksum), or a descriptor within [`DUPLICATE_RMS_M`] of one there; each naming the other skill.
pub fn check_addition(entries: &[Entry], file: &SkillFile, skill: &HostSkill) -> Result<()> {
    ensure!(
        entries.len() < MAX_SKILLS,
        "the library holds {} skills, the most one run can use",
        entries.len()
    );
    for e in entries {
        ensure!(
            e.file.dataset == file.dataset,
            "the skill is of dataset {}, but the library's skill {} ({}) is of dataset {}",
            file.dataset.as_deref().unwrap_or("(none)"),
            e.id,
            e.file.name,
            e.file.dataset.as_deref().unwrap_or("(none)")
        );
        match duplicate(
            (Some(&e.file.checksum), &e.skill.descriptor),
            (Some(&file.checksum), &skill.descriptor),
        ) {
            Some(Duplicate::SameChecksum) => bail!(
                "the skill is already in the library as {} ({})",
                e.id,
                e.path.display()
            ),
            Some(Duplicate::CloseDescriptors(d)) => bail!(
                "the skill's descriptor duplicates that of skill {} ({}): {d:.4} m apart (root \
                 mean square per point), less than {DUPLICATE_RMS_M} m",
                e.id,
                e.file.name
            ),
            None => {}
        }
    }
    Ok(())
}

/// Add `file` to the library folder `dir` (which must exist and be locked by the caller) under the
/// next id, atomically; nothing is written when [`check_addition`] refuses.
///
/// # Errors
/// As [`list`] and [`check_addition`], or when the file cannot be written.
pub fn add(dir: &Path, file: &SkillFile, skill: &HostSkill) -> Result<Entry> {
    let entries = list(dir)?;
    check_addition(&entries, file, skill)
        .with_context(|| format!("cannot add {:?} to library {}", file.name, dir.display()))?;
    let id = entries.last().map_or(1, |e| e.id + 1);
    ensure!(id <= 999, "library {}: no id left", dir.display());
    let path = dir.join(file_name(id, &file.name));
    let mut text = serde_json::to_string_pretty(file).context("cannot serialise skill")?;
    text.push('\n');
    crate::io::atomic::write_new(&path, text.as_bytes())?;
    Ok(Entry {
        id,
        path,
        file: file.clone(),
        skill: skill.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_are_safe() {
        assert_eq!(
            file_name(3, "learned A-3 partial k=2"),
            "003-learned-A-3-partial-k-2.json"
        );
        assert_eq!(file_name(12, "../../etc"), "012-etc.json");
        assert_eq!(file_name(1, "é"), "001-skill.json");
    }
}
