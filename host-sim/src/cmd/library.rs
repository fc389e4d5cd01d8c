//! `reprise library`: a library folder that grows (`io::library`).
//!
//! ```text
//! reprise library add DIR SKILL.json     validate (robot profile, basis, dataset, duplicates) and add atomically
//! reprise library list DIR               ids, names, datasets, sources, and the descriptors' distances
//! ```
//!
//! `add` admits the skill for the pusher (`sim::plausible`: the robot profile, its dataset's scene,
//! the host's basis — re-projected when another width allows it —, the table), then, holding the
//! folder's lock, checks it against the library (its dataset, capacity, same checksum, a duplicate
//! descriptor) and writes `NNN-NAME.json` atomically; every refusal leaves the folder exactly as
//! it was (a folder that did not exist is not left behind). Learning from the library:
//! `reprise learn --library DIR`.

use crate::io::library::{self, Entry};
use crate::io::lock::OutputLock;
use crate::io::skill_file::{Provenance, Source};
use crate::sim::plausible;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// Arguments of `reprise library`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to do.
    #[command(subcommand)]
    pub command: Sub,
}

/// The subcommands of `reprise library`.
#[derive(Debug, clap::Subcommand)]
pub enum Sub {
    /// Validate a skill file and add it to the library folder DIR (created when missing).
    Add {
        /// The library folder.
        dir: PathBuf,
        /// The skill file.
        skill: PathBuf,
    },
    /// List the skills of a library folder.
    List {
        /// The library folder.
        dir: PathBuf,
    },
}

/// Run `reprise library`.
///
/// # Errors
/// As [`add`] and [`list`].
pub fn run(args: Args) -> Result<()> {
    match args.command {
        Sub::Add { dir, skill } => {
            let e = add(&dir, &skill)?;
            say!(
                "added {} to library {} as skill {} ({})",
                skill.display(),
                dir.display(),
                e.id,
                e.path.display()
            )?;
            Ok(())
        }
        Sub::List { dir } => list(&dir),
    }
}

/// Admit `skill` and add it to the library `dir` (see the module docs).
///
/// # Errors
/// A skill the pusher refuses, one the library refuses, a locked or unwritable folder.
pub fn add(dir: &Path, skill: &Path) -> Result<Entry> {
    let admitted = plausible::load(skill, None)?;
    if let Some(note) = &admitted.note {
        eprintln!("note: skill file {}: {note}", skill.display());
    }
    let created = !dir.exists();
    if created {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create library {}", dir.display()))?;
    }
    let result = OutputLock::acquire(dir, "reprise library add").and_then(|lock| {
        let added = library::add(dir, &admitted.file, &admitted.skill);
        drop(lock);
        added
    });
    if result.is_err() && created {
        // nothing was added: leave no folder behind
        let _ = std::fs::remove_dir(dir);
    }
    result
}

/// The origin of a skill in words, sources by their library ids where they are in the library.
fn origin(file_provenance: Option<&Provenance>, entries: &[Entry]) -> String {
    let id_of = |s: &Source| {
        entries
            .iter()
            .find(|e| e.file.checksum == s.checksum)
            .map_or_else(|| s.name.clone(), |e| e.id.to_string())
    };
    match file_provenance {
        Some(Provenance::Demonstrations { demos, .. }) => match demos.as_slice() {
            [one] => one.clone(),
            many => format!("{} demonstrations", many.len()),
        },
        Some(Provenance::Learned {
            target,
            init,
            sources,
            iterations,
            samples,
            ..
        }) => format!(
            "learned {target}, {init} from [{}], {iterations}x{samples}",
            sources.iter().map(id_of).collect::<Vec<_>>().join(", ")
        ),
        Some(Provenance::Reprojected { from, .. }) => format!("re-projected {}", id_of(from)),
        None => "-".into(),
    }
}

/// Print the library `dir`.
///
/// # Errors
/// As [`library::list`].
pub fn list(dir: &Path) -> Result<()> {
    anyhow::ensure!(dir.is_dir(), "library {} is not a folder", dir.display());
    let entries = library::list(dir)?;
    say!("library {}: {} skills", dir.display(), entries.len())?;
    say!(
        "{:>3}  {:<36} {:<3} {:<44} nearest (D_T, m)",
        "id",
        "name",
        "ds",
        "origin"
    )?;
    for e in &entries {
        let nearest = entries
            .iter()
            .filter(|o| o.id != e.id)
            .map(|o| {
                (
                    o.id,
                    reprise_core::transfer::distance(&e.skill.descriptor, &o.skill.descriptor),
                )
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or("-".to_string(), |(id, d)| format!("{id} ({d:.3})"));
        say!(
            "{:>3}  {:<36} {:<3} {:<44} {nearest}",
            e.id,
            e.file.name,
            e.file.dataset.as_deref().unwrap_or("-"),
            origin(e.file.provenance.as_ref(), &entries)
        )?;
    }
    if entries.len() > 1 {
        say!("descriptor distances D_T = ||T_i - T_j||_2 (m):")?;
        print!("{:>5}", "");
        for e in &entries {
            print!("{:>7}", e.id);
        }
        say!()?;
        for a in &entries {
            print!("{:>5}", a.id);
            for b in &entries {
                print!(
                    "{:>7.3}",
                    reprise_core::transfer::distance(&a.skill.descriptor, &b.skill.descriptor)
                );
            }
            say!()?;
        }
    }
    Ok(())
}
