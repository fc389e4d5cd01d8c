//! `reprise skill`: skills from demonstrations, and what a skill file holds.
//!
//! ```text
//! reprise skill fit --dataset A|B --demos FILE.csv... --out SKILL.json [--name NAME] [--descriptor PATH.csv]
//! reprise skill fit --robot ROBOT.toml --demos FILE.csv... --out SKILL.json [--name NAME] [--descriptor PATH.csv]
//! reprise skill show SKILL.json [--demos FILE.csv...] [--out DIR]
//! reprise skill show --robot ROBOT.toml SKILL.json
//! reprise skill demos --dataset A|B --task N --out DIR      (the built-in scripted demonstrations as CSV)
//! reprise skill builtin --dataset A|B --task N --out SKILL.json   (a built-in library skill as a file)
//! ```
//!
//! `fit` reads demonstrations (`t,q1,q2,q3` CSV, `docs/formats.md`), refusing ragged rows,
//! non-monotonic time, NaN, too few samples and joint angles outside the robot profile (naming file,
//! row and column), fits the ProMP as the library skills are fitted
//! ([`crate::sim::fit::fit_demonstrations`]) and computes the descriptor by executing the mean
//! in the dataset's scene (or reads `--descriptor`); the skill must pass `sim::plausible`. `show`
//! prints a summary and writes `NAME-q1.svg`, `NAME-q2.svg`, `NAME-q3.svg`: each joint's mean ±2σ
//! over time with the demonstrations (those named in the skill's provenance, or `--demos`) on top.
//! With `--robot`, both work for any robot file's shape instead ([`super::skill_robot`]).

use crate::io::csv::{self, Demonstration};
use crate::io::skill_file::{Estimator, Provenance, SkillFile};
use crate::plot::{self, PALETTE, Series};
use crate::sim::dataset::{self, Dataset};
use crate::sim::fit::{self, DescriptorSource};
use crate::sim::plausible;
use crate::{DURATION_S, HostSkill, JOINTS};
use anyhow::{Context, Result, ensure};
use reprise_core::PLANAR_PUSHER;
use std::path::{Path, PathBuf};

/// Arguments of `reprise skill`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to do.
    #[command(subcommand)]
    pub command: Sub,
}

/// The subcommands of `reprise skill`.
#[derive(Debug, clap::Subcommand)]
pub enum Sub {
    /// Fit a skill to demonstrations (CSV `t,q1,q2,q3`; `t,q1,…,qJ` with --robot).
    Fit {
        /// The dataset whose scene the demonstrations were made in (the pusher's).
        #[arg(long, required_unless_present = "robot")]
        dataset: Option<Dataset>,
        /// A robot file (`host-sim/robots/*.toml`): fit a skill of that robot's shape, checked
        /// against its limits, instead of a skill of the pusher in a dataset's scene.
        #[arg(long, conflicts_with = "dataset")]
        robot: Option<PathBuf>,
        /// Demonstration files.
        #[arg(long, required = true, num_args = 1..)]
        demos: Vec<PathBuf>,
        /// The skill file to write.
        #[arg(long)]
        out: PathBuf,
        /// The skill's name (default: the output file's stem).
        #[arg(long)]
        name: Option<String>,
        /// The descriptor as an object path (CSV `x,y` or `t,x,y`) instead of executing the mean.
        #[arg(long)]
        descriptor: Option<PathBuf>,
    },
    /// Print a summary of a skill and write a figure of each joint's mean ±2σ.
    Show {
        /// The skill file.
        skill: PathBuf,
        /// A robot file (`host-sim/robots/*.toml`): read a skill of that robot's shape and check it
        /// against its limits, as `reprise export --robot` does (no figure).
        #[arg(long, conflicts_with = "demos")]
        robot: Option<PathBuf>,
        /// Demonstrations to draw (default: those named in the skill's provenance, if readable).
        #[arg(long, num_args = 1..)]
        demos: Vec<PathBuf>,
        /// Folder of the figures.
        #[arg(long, default_value = ".")]
        out: PathBuf,
    },
    /// Write the scripted demonstrations of a built-in task as CSV files.
    Demos {
        /// Dataset.
        #[arg(long)]
        dataset: Dataset,
        /// Task, 1-10.
        #[arg(long)]
        task: usize,
        /// Output folder (`demo-1.csv` … `demo-5.csv`).
        #[arg(long)]
        out: PathBuf,
    },
    /// Write a built-in library skill as a skill file.
    Builtin {
        /// Dataset.
        #[arg(long)]
        dataset: Dataset,
        /// Task, 1-10.
        #[arg(long)]
        task: usize,
        /// The skill file to write.
        #[arg(long)]
        out: PathBuf,
    },
}

/// Run `reprise skill`.
///
/// # Errors
/// As each subcommand.
pub fn run(args: Args) -> Result<()> {
    match args.command {
        Sub::Fit {
            robot: Some(robot),
            demos,
            out,
            name,
            descriptor,
            ..
        } => super::skill_robot::fit(&super::skill_robot::FitRequest {
            robot: &robot,
            demos: &demos,
            name: name.unwrap_or_else(|| stem(&out)),
            out: &out,
            descriptor: descriptor.as_deref(),
        }),
        Sub::Fit {
            dataset: Some(dataset),
            demos,
            out,
            name,
            descriptor,
            ..
        } => fit(dataset, &demos, &out, name, descriptor.as_deref()),
        Sub::Fit { .. } => anyhow::bail!("skill fit needs --dataset or --robot"),
        Sub::Show {
            skill,
            robot: Some(robot),
            ..
        } => super::skill_robot::show(&skill, &robot),
        Sub::Show {
            skill, demos, out, ..
        } => show(&skill, &demos, &out),
        Sub::Demos { dataset, task, out } => write_demos(dataset, task, &out),
        Sub::Builtin { dataset, task, out } => {
            let file = dataset::skill_file(dataset, task)?;
            file.save(&out)?;
            say!("wrote {} ({}, {})", out.display(), file.name, file.checksum)?;
            Ok(())
        }
    }
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map_or_else(|| "skill".into(), |s| s.to_string_lossy().into_owned())
}

fn fit(
    dataset: Dataset,
    demos: &[PathBuf],
    out: &Path,
    name: Option<String>,
    descriptor: Option<&Path>,
) -> Result<()> {
    let inputs: Vec<&Path> = demos
        .iter()
        .map(PathBuf::as_path)
        .chain(descriptor)
        .collect();
    crate::io::refuse_output_is_input("--out", out, &inputs)?;
    let demos: Vec<Demonstration> = demos
        .iter()
        .map(|p| csv::read_demo(p, &PLANAR_PUSHER, crate::BASIS))
        .collect::<Result<_>>()?;
    let how = match descriptor {
        Some(p) => {
            let path = csv::read_path(p).context("--descriptor")?;
            plausible::check_path(&path).context("--descriptor")?;
            DescriptorSource::Path(path)
        }
        None => DescriptorSource::ExecuteMean,
    };
    let name = name.unwrap_or_else(|| stem(out));
    let (file, _) = fit::fit_demonstrations(dataset, &name, &demos, how)?;
    file.save(out)?;
    let durations: Vec<String> = demos
        .iter()
        .map(|d| format!("{:.3}", d.duration()))
        .collect();
    say!(
        "fitted {name:?} (dataset {dataset}) to {} demonstrations (durations {} s, resampled to \
         phase over the pusher's {DURATION_S} s movement); wrote {} ({})",
        demos.len(),
        durations.join(", "),
        out.display(),
        file.checksum
    )?;
    Ok(())
}

fn write_demos(dataset: Dataset, task: usize, out: &Path) -> Result<()> {
    let tables = dataset::demonstration_tables(dataset, task)?;
    // on failure, the files and folders made here are removed again: no partial set is left
    let mut created = crate::io::Created::dir_all(out)?;
    for (i, (t, q)) in tables.iter().enumerate() {
        let path = out.join(format!("demo-{}.csv", i + 1));
        created.file(&path);
        csv::write_demo(&path, t, q)?;
    }
    created.keep();
    say!(
        "wrote {} demonstrations of {} to {} (demo-1.csv … demo-{}.csv)",
        tables.len(),
        dataset::skill_name(dataset, task),
        out.display(),
        tables.len()
    )?;
    Ok(())
}

/// The provenance and estimator lines of `skill show`.
pub(super) fn describe(file: &SkillFile) -> Vec<String> {
    let mut lines = Vec::new();
    lines.push(match &file.provenance {
        Some(Provenance::Demonstrations { demos, descriptor }) => format!(
            "provenance: fitted to {} demonstrations ({}); descriptor: {descriptor}",
            demos.len(),
            demos.join(", ")
        ),
        Some(Provenance::Learned {
            target,
            init,
            k,
            sources,
            iterations,
            samples,
            seed,
            final_reward,
            learner,
            ..
        }) => format!(
            "provenance: learned for {target} by {init} transfer (k = {k}) from {}; {}{iterations} \
             iterations x {samples} samples, seed {seed}; final reward {final_reward:.4}",
            if sources.is_empty() {
                "no sources".to_string()
            } else {
                sources
                    .iter()
                    .map(|s| format!("{} ({})", s.name, s.checksum))
                    .collect::<Vec<_>>()
                    .join(", ")
            },
            if learner.is_reps() {
                String::new()
            } else {
                format!("{learner}, ")
            }
        ),
        Some(Provenance::Reprojected {
            from,
            basis_width,
            max_change_rad,
        }) => format!(
            "provenance: re-projected from {} ({}), basis width {basis_width}, mean moved by at \
             most {max_change_rad:.2e} rad",
            from.name, from.checksum
        ),
        None => "provenance: not recorded".into(),
    });
    lines.push(match &file.estimator {
        Some(Estimator::MaximumLikelihood { floor }) => {
            format!("covariance: maximum likelihood, floor {floor}")
        }
        Some(Estimator::InverseWishart {
            prior_weight,
            prior_variance,
        }) => format!(
            "covariance: inverse-Wishart posterior mean (prior weight {prior_weight}, prior \
             variance {prior_variance} rad²)"
        ),
        Some(Estimator::Reps) => "covariance: the final REPS search distribution".into(),
        None => "covariance: estimator not recorded (version 1)".into(),
    });
    lines
}

/// Per joint at one time: the mean position (rad) and two standard deviations.
type MeanBand = [(f64, f64); JOINTS];

/// The times, the mean position (rad) and ±2σ of every joint at `n` phases, and the peak speed
/// per joint.
fn trajectory(skill: &HostSkill, n: usize) -> (Vec<f64>, Vec<MeanBand>, [f64; JOINTS]) {
    let p = &skill.promp;
    let mut speed = [0.0f64; JOINTS];
    let mut rows = Vec::with_capacity(n);
    let times = (0..n)
        .map(|k| p.basis().duration() * k as f64 / (n - 1) as f64)
        .collect();
    for k in 0..n {
        let z = k as f64 / (n - 1) as f64;
        let m = p.mean_at(z);
        let v = p.variance_at(z);
        rows.push(core::array::from_fn(|j| {
            speed[j] = speed[j].max(m.velocity[j].abs());
            (m.position[j], 2.0 * v[(j, j)].max(0.0).sqrt())
        }));
    }
    (times, rows, speed)
}

fn show(path: &Path, demos: &[PathBuf], out: &Path) -> Result<()> {
    let (file, skill) = SkillFile::load(path)?;
    let (times, rows, speed) = trajectory(&skill, 501);
    say_summary(path, &file, &skill, &rows, &speed)?;
    let demos = demonstrations_to_draw(&file, demos)?;
    let written = joint_figures(&file, &skill, &demos, (&times, &rows), out)?;
    ensure!(!written.is_empty(), "no figure written");
    say!("  figures: {}", written.join(", "))?;
    Ok(())
}

/// What `skill show` prints: the file, its basis, each joint's mean against the robot's limits,
/// the descriptor, and whether the pusher admits it.
fn say_summary(
    path: &Path,
    file: &SkillFile,
    skill: &HostSkill,
    rows: &[MeanBand],
    speed: &[f64; JOINTS],
) -> Result<()> {
    say!(
        "skill {}: {:?}, dataset {}, version {}, {}",
        path.display(),
        file.name,
        file.dataset.as_deref().unwrap_or("not recorded"),
        file.version,
        file.checksum
    )?;
    for l in describe(file) {
        say!("  {l}")?;
    }
    let b = skill.promp.basis();
    say!(
        "  basis: {} Gaussians per joint, width {}, over {} s; observation variance {}",
        crate::BASIS,
        b.width(),
        b.duration(),
        skill.promp.obs_var()
    )?;
    for j in 0..JOINTS {
        let (lo, hi) = rows
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), r| {
                (a.min(r[j].0), c.max(r[j].0))
            });
        let sd = rows.iter().map(|r| r[j].1 / 2.0).fold(0.0, f64::max);
        let [pl, ph] = PLANAR_PUSHER.position_limits[j];
        say!(
            "  joint {}: mean from {:.3} to {:.3} rad (in [{lo:.3}, {hi:.3}], robot range [{pl}, \
             {ph}]), peak speed {:.3} rad/s (max {}), largest σ {sd:.4} rad",
            j + 1,
            rows[0][j].0,
            rows[rows.len() - 1][j].0,
            speed[j],
            PLANAR_PUSHER.max_speed[j]
        )?;
    }
    let d = &skill.descriptor;
    let length: f64 = d
        .windows(2)
        .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
        .sum();
    say!(
        "  descriptor: {} points from ({:.3}, {:.3}) to ({:.3}, {:.3}) m, {length:.3} m long",
        d.len(),
        d[0][0],
        d[0][1],
        d[d.len() - 1][0],
        d[d.len() - 1][1]
    )?;
    let dataset = file
        .dataset
        .as_deref()
        .and_then(|s| s.parse::<Dataset>().ok());
    match plausible::admit(file.clone(), skill, dataset) {
        Ok(a) => say!(
            "  admitted for the pusher (robot profile, dataset scene, basis, table){}",
            a.note.map(|n| format!("; {n}")).unwrap_or_default()
        )?,
        Err(e) => say!("  refused for the pusher: {e:#}")?,
    }
    Ok(())
}

/// The demonstrations to draw: those named, or else the skill's own (its provenance) that exist.
fn demonstrations_to_draw(file: &SkillFile, demos: &[PathBuf]) -> Result<Vec<Demonstration>> {
    let named: Vec<PathBuf> = if demos.is_empty() {
        match &file.provenance {
            Some(Provenance::Demonstrations { demos, .. }) => demos
                .iter()
                .map(PathBuf::from)
                .filter(|p| p.is_file())
                .collect(),
            _ => Vec::new(),
        }
    } else {
        demos.to_vec()
    };
    named
        .iter()
        .map(|p| csv::read_demo(p, &PLANAR_PUSHER, crate::BASIS))
        .collect()
}

/// One figure per joint in `out`: the mean ±2σ over `times` and the demonstrations; their paths.
fn joint_figures(
    file: &SkillFile,
    skill: &HostSkill,
    demos: &[Demonstration],
    (times, rows): (&[f64], &[MeanBand]),
    out: &Path,
) -> Result<Vec<String>> {
    std::fs::create_dir_all(out)
        .with_context(|| format!("cannot create output folder {}", out.display()))?;
    let base = crate::io::library::slug(&file.name);
    let mut written = Vec::new();
    for j in 0..JOINTS {
        let mut series = vec![Series {
            label: "mean ±2σ".into(),
            color: PALETTE[0],
            x: times.to_vec(),
            mean: rows.iter().map(|r| r[j].0).collect(),
            std: Some(rows.iter().map(|r| r[j].1).collect()),
            dashed: false,
        }];
        for (i, demo) in demos.iter().enumerate() {
            let resampled = demo.resampled(251);
            series.push(Series {
                label: if i == 0 {
                    format!("{} demonstrations", demos.len())
                } else {
                    String::new()
                },
                color: PALETTE[1],
                x: (0..resampled.len())
                    .map(|k| skill.promp.basis().duration() * k as f64 / 250.0)
                    .collect(),
                mean: resampled.iter().map(|q| q[j]).collect(),
                std: None,
                dashed: true,
            });
        }
        let fig = out.join(format!("{base}-q{}.svg", j + 1));
        let svg = plot::line_chart_svg(
            &format!("{}: joint {} (mean ±2σ)", file.name, j + 1),
            "time (s; demonstrations in phase)",
            &format!("q{} (rad)", j + 1),
            &series,
            (800, 450),
        )?;
        crate::io::atomic::write(&fig, svg.as_bytes())?;
        written.push(fig.display().to_string());
    }
    Ok(written)
}
