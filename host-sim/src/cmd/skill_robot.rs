//! `reprise skill fit --robot` and `reprise skill show --robot`: skills of any robot file's shape
//! (`host-sim/robots/*.toml`, [`reprise_robot::Robot`]), checked against that robot.
//!
//! ```text
//! reprise skill fit --robot ROBOT.toml --demos FILE.csv... --out SKILL.json [--name NAME] [--descriptor PATH.csv]
//! reprise skill show --robot ROBOT.toml SKILL.json
//! ```
//!
//! `fit` reads demonstrations of the robot's `J` joints (`t,q1,…,qJ`, every angle within the
//! robot's range, at least two samples per basis function), refuses one given twice as the
//! pusher's fit does ([`csv::first_duplicate`]), and fits the robot's ProMP (`J` x `B` basis
//! functions of the robot's width) exactly as the pusher's skills are fitted: each demonstration
//! resampled to [`DEMO_SAMPLES`] phases, ridge weights ([`DEFAULT_RIDGE`]), the covariance by
//! [`LIBRARY_ESTIMATOR`], observation variance [`OBS_VAR`]. The movement lasts the demonstrations'
//! mean duration rounded to a whole number of the robot's ticks, which must lie within its longest
//! movement. A robot has no scene to execute the mean in: the descriptor is the points of
//! `--descriptor` as they are (an object path, any number of points), or none. The skill is
//! written only if the robot would replay it: its blob passes the robot's profile as `reprise
//! export --robot` checks it ([`super::export::file_blob`]), or the refusal names the joint, the
//! time and the value.

use crate::io::csv::{self, Demonstration};
use crate::io::skill_file::{Estimator, Provenance, SkillFile};
use crate::io::skill_shapes::{self, Shape};
use crate::sim::dataset::{DEMO_SAMPLES, LIBRARY_ESTIMATOR, OBS_VAR};
use anyhow::{Context, Result, anyhow, ensure};
use nalgebra::SVector;
use reprise_core::ProMp;
use reprise_core::promp::DEFAULT_RIDGE;
use reprise_robot::Robot;
use std::path::{Path, PathBuf};

/// What `skill fit --robot` is given.
pub(super) struct FitRequest<'a> {
    /// The robot file.
    pub robot: &'a Path,
    /// The demonstration files.
    pub demos: &'a [PathBuf],
    /// The skill file to write.
    pub out: &'a Path,
    /// The skill's name.
    pub name: String,
    /// An object path to take as the descriptor.
    pub descriptor: Option<&'a Path>,
}

/// `skill fit --robot`: see the module docs.
///
/// # Errors
/// An unreadable or invalid robot file, a shape this program does not fit (1-8 joints, 4-16 basis
/// functions), a demonstration the robot refuses (naming file, row and column), one given twice, a
/// movement longer than the robot's longest, a fitted mean the robot would not replay, or an
/// unwritable output. Nothing is written on refusal.
pub(super) fn fit(req: &FitRequest<'_>) -> Result<()> {
    let inputs: Vec<&Path> = std::iter::once(req.robot)
        .chain(req.demos.iter().map(PathBuf::as_path))
        .chain(req.descriptor)
        .collect();
    crate::io::refuse_output_is_input("--out", req.out, &inputs)?;
    let robot = Robot::read(req.robot)?;
    let (j, b) = (robot.joints.len(), robot.skill.basis_per_joint);
    let file =
        reprise_robot::by_shape!(weights: j, b, fit_shape(&robot, req)).with_context(|| {
            format!(
                "robot file {}: {j} joints x {b} basis functions is not a shape this program fits \
                 (1-8 joints, 4-16 basis functions)",
                req.robot.display()
            )
        })??;
    file.save(req.out)?;
    say!(
        "fitted {:?} for robot {} ({j} joints x {b} basis functions, {} s) to {} demonstrations; \
         wrote {} ({})",
        file.name,
        robot.name,
        file.duration_s,
        req.demos.len(),
        req.out.display(),
        file.checksum
    )?;
    Ok(())
}

/// The movement's duration for demonstrations lasting `durations` seconds: their mean rounded to
/// a whole number of the robot's ticks, at least one tick, at most its longest movement.
fn duration(robot: &Robot, durations: &[f64], robot_path: &Path) -> Result<f64> {
    let tick_s = f64::from(robot.tick_us) * 1e-6;
    let mean = durations.iter().sum::<f64>() / durations.len() as f64;
    let ticks = (mean / tick_s).round().max(1.0);
    ensure!(
        ticks <= f64::from(robot.max_ticks),
        "the demonstrations last {} s on average, {ticks} ticks of {tick_s} s; robot file {} ({}) \
         moves for at most {} ticks ({} s)",
        crate::io::short(mean),
        robot_path.display(),
        robot.name,
        robot.max_ticks,
        crate::io::short(f64::from(robot.max_ticks) * tick_s)
    );
    Ok(ticks * tick_s)
}

/// Demonstrations of `J` joints and each resampled to [`DEMO_SAMPLES`] phases.
type Demonstrations<const J: usize> = (Vec<Demonstration<J>>, Vec<Vec<SVector<f64, J>>>);

/// The demonstrations of `req` for the robot, checked (its joints and ranges, two samples per basis
/// function, none given twice), and each resampled to [`DEMO_SAMPLES`] phases.
fn read_demos<const J: usize, const B: usize>(
    robot: &Robot,
    req: &FitRequest<'_>,
) -> Result<Demonstrations<J>> {
    let robot_name = req.robot.display().to_string();
    let profile = robot.profile::<J>(&robot_name)?;
    ensure!(!req.demos.is_empty(), "no demonstrations given");
    let demos: Vec<Demonstration<J>> = req
        .demos
        .iter()
        .map(|p| {
            csv::read_demo(p, &profile, B)
                .with_context(|| format!("for robot file {robot_name} ({})", robot.name))
        })
        .collect::<Result<_>>()?;
    let resampled: Vec<Vec<SVector<f64, J>>> =
        demos.iter().map(|d| d.resampled(DEMO_SAMPLES)).collect();
    csv::refuse_duplicates(&demos, &resampled)?;
    Ok((demos, resampled))
}

fn fit_shape<const J: usize, const B: usize, const D: usize>(
    robot: &Robot,
    req: &FitRequest<'_>,
) -> Result<SkillFile> {
    let robot_name = req.robot.display().to_string();
    let (demos, resampled) = read_demos::<J, B>(robot, req)?;
    let durations: Vec<f64> = demos.iter().map(Demonstration::duration).collect();
    let duration_s = duration(robot, &durations, req.robot)?;
    let basis = robot
        .basis::<B>(duration_s)
        .map_err(|e| anyhow!("robot file {robot_name}: the basis of {duration_s} s: {e}"))?;
    let refs: Vec<&[SVector<f64, J>]> = resampled.iter().map(Vec::as_slice).collect();
    let promp: ProMp<f64, J, B, D> =
        ProMp::fit(basis, &refs, DEFAULT_RIDGE, &LIBRARY_ESTIMATOR, OBS_VAR)
            .map_err(|e| anyhow!("fitting the ProMP to {} demonstrations: {e}", demos.len()))?;
    let (descriptor, how) = match req.descriptor {
        Some(p) => {
            let path = csv::read_path(p).context("--descriptor")?;
            (path.points, path.path)
        }
        None => (Vec::new(), "none (a robot file has no scene)".to_string()),
    };
    let shape = Shape {
        joints: J,
        basis_per_joint: B,
        basis_width: robot.skill.width,
        duration_s,
        obs_var: OBS_VAR,
    };
    let mean = promp.mean().as_slice().to_vec();
    let cov: Vec<Vec<f64>> = promp
        .cov()
        .row_iter()
        .map(|r| r.iter().copied().collect())
        .collect();
    let file = skill_shapes::file(
        &req.name,
        &shape,
        &mean,
        &cov,
        &descriptor,
        Estimator::from(LIBRARY_ESTIMATOR),
    )?
    .with_provenance(Provenance::Demonstrations {
        demos: demos.iter().map(|d| d.path.clone()).collect(),
        descriptor: how,
    });
    super::export::file_blob(robot, req.robot, &file, req.out, None).with_context(|| {
        format!(
            "the fitted skill is refused for robot file {robot_name} ({}); nothing is written",
            robot.name
        )
    })?;
    Ok(file)
}

/// `skill show --robot`: a skill of the robot's shape, against the robot's limits.
pub(super) fn show(path: &Path, robot_path: &Path) -> Result<()> {
    let robot = reprise_robot::Robot::read(robot_path)?;
    let file = crate::io::skill_shapes::read(path)?;
    let (j, b) = (file.joints as usize, file.basis_per_joint as usize);
    reprise_robot::by_shape!(weights: j, b, show_shape(path, &file, &robot, robot_path))
        .with_context(|| {
            format!(
                "skill file {}: {j} joints x {b} basis functions is not a shape this program \
                 reads (1-8 joints, 4-16 basis functions)",
                path.display()
            )
        })?
}

fn show_shape<const J: usize, const B: usize, const D: usize>(
    path: &Path,
    file: &SkillFile,
    robot: &reprise_robot::Robot,
    robot_path: &Path,
) -> Result<()> {
    let promp = crate::io::skill_shapes::to_promp::<J, B, D>(file)
        .with_context(|| format!("skill file {} is invalid", path.display()))?;
    say!(
        "skill {}: {:?}, {J} joints x {B} basis functions, version {}, {}",
        path.display(),
        file.name,
        file.version,
        file.checksum
    )?;
    for l in super::skill::describe(file) {
        say!("  {l}")?;
    }
    let basis = promp.basis();
    say!(
        "  basis: width {}, over {} s; observation variance {}; descriptor of {} points",
        basis.width(),
        basis.duration(),
        promp.obs_var(),
        file.descriptor.len()
    )?;
    let n = 501;
    let mut range = [(f64::INFINITY, f64::NEG_INFINITY); J];
    let mut speed = [0.0f64; J];
    for k in 0..n {
        let m = promp.mean_at(k as f64 / (n - 1) as f64);
        for j in 0..J {
            range[j] = (range[j].0.min(m.position[j]), range[j].1.max(m.position[j]));
            speed[j] = speed[j].max(m.velocity[j].abs());
        }
    }
    let (start, end) = (promp.mean_at(0.0), promp.mean_at(1.0));
    let same_shape = J == robot.joints.len() && B == robot.skill.basis_per_joint;
    for j in 0..J {
        let limits = robot
            .joints
            .get(j)
            .filter(|_| same_shape)
            .map_or_else(String::new, |r| {
                format!(
                    " (robot {}: range [{}, {}], max speed {})",
                    r.name, r.position[0], r.position[1], r.max_speed
                )
            });
        say!(
            "  joint {}: mean from {:.3} to {:.3} rad (in [{:.3}, {:.3}]), peak speed {:.3} rad/s{limits}",
            j + 1,
            start.position[j],
            end.position[j],
            range[j].0,
            range[j].1,
            speed[j],
        )?;
    }
    let verdict = if same_shape {
        match crate::cmd::export::file_blob(robot, robot_path, file, path, None) {
            Ok(bytes) => format!("accepted: its blob is {} bytes", bytes.len()),
            Err(e) => format!("refused: {e:#}"),
        }
    } else {
        format!(
            "refused: the robot is {} joints x {} basis functions",
            robot.joints.len(),
            robot.skill.basis_per_joint
        )
    };
    say!(
        "  for robot {} ({}): {verdict}",
        robot.name,
        robot_path.display()
    )?;
    Ok(())
}
