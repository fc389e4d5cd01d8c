//! What the pusher accepts from a file: a skill file is well-formed when
//! `io::skill_file` loads it (shapes, finite numbers, a positive-definite covariance, the checksum);
//! anyone can recompute a checksum, so before a skill is used here it must also be **plausible**
//! for this robot and this scene. [`admit`] checks, in order, and each refusal names the field:
//!
//! | check | field |
//! |---|---|
//! | the skill says which dataset's scene it was made in, and it is the expected one | `dataset` |
//! | the movement lasts the pusher's 5 s (1250 ticks of 4 ms): another duration would be replayed at another speed | `duration_s` |
//! | the basis is the host's (6 Gaussians, width 0.2); another width is **re-projected** onto it when the mean trajectory moves by at most [`REPROJECT_TOLERANCE_RAD`], and refused otherwise — never reinterpreted | `basis_width` |
//! | the mean trajectory stays within the robot profile's range and speed, exactly as `reprise export` and the firmware check it ([`crate::io::blob::blob_of`]) | `mean` |
//! | every descriptor point lies on the table | `descriptor[i]` |
//! | the descriptor is a path the cylinder can take: it starts at rest at the scene's start, and no point is further from the one before (from the start for the first) than [`max_object_speed`] allows in the 40 ms between them | `descriptor[i]` |
//!
//! The speed bound is physics, not a fit to the library: a point of the arm moves at most
//! `sum_j max_speed_j r_j` (the profile's joint speeds, `r_j` the arm's length beyond joint `j`,
//! gripper included), and a push by a far heavier body sends the cylinder off at most twice as
//! fast (an elastic collision). So it refuses a path that no movement of this arm can cause (a
//! jump, a path starting elsewhere: another task's descriptor put on a skill), not a merely
//! unlikely one; that a descriptor is *this* movement's effect only a rollout can tell, and a
//! recorded path (`skill fit --descriptor`) may differ from the simulated one.
//!
//! The file size is capped by `io::skill_file` ([`crate::io::skill_file::MAX_FILE_BYTES`]).
//! [`check_path`] checks a target path (`reprise learn --target-path`) against the table, naming
//! the file's row, and `reprise learn` checks its resampled descriptor with [`check_motion`] as
//! a skill's.
//!
//! **May use:** the crate root, [`crate::io`], [`crate::sim::dataset`], [`crate::sim::rollout`],
//! [`crate::sim::scene`].

use crate::io::blob::{self, DEFAULT_VELOCITY_LIMIT};
use crate::io::skill_file::{Provenance, SkillFile};
use crate::sim::dataset::{Dataset, OBJECT_START};
use crate::sim::{rollout, scene};
use crate::{BASIS, DURATION_S, HostDescriptor, HostProMp, HostSkill, JOINTS, WEIGHTS};
use anyhow::{Context, Result, anyhow, bail, ensure};
use nalgebra::{SMatrix, SVector};
use reprise_core::promp::{self, DEFAULT_RIDGE};
use reprise_core::{Basis, ProMp};
use std::path::Path;

/// The largest change of the mean trajectory (rad) that re-projecting a skill of another basis
/// width onto the host's basis may make: the simulation's tracking error bound for library skills.
pub const REPROJECT_TOLERANCE_RAD: f64 = 0.01;
/// Phases at which a re-projection is fitted and its change measured.
const REPROJECT_PHASES: usize = 501;

/// A skill admitted for the pusher.
#[derive(Debug, Clone, PartialEq)]
pub struct Admitted {
    /// Its file (a new one, with [`Provenance::Reprojected`], when it was re-projected).
    pub file: SkillFile,
    /// The skill on the host's basis.
    pub skill: HostSkill,
    /// The dataset it belongs to.
    pub dataset: Dataset,
    /// What was done to it, for the user (a re-projection), if anything.
    pub note: Option<String>,
}

/// Load a skill file and [`admit`] it.
///
/// # Errors
/// As [`SkillFile::load`] and [`admit`], naming the file.
pub fn load(path: &Path, dataset: Option<Dataset>) -> Result<Admitted> {
    let (file, skill) = SkillFile::load(path)?;
    admit(file, &skill, dataset).with_context(|| format!("skill file {}", path.display()))
}

/// Check a loaded skill against the robot profile and the scene (see the module docs), expecting
/// `dataset` when given.
///
/// # Errors
/// The first failed check, naming the field.
pub fn admit(file: SkillFile, skill: &HostSkill, dataset: Option<Dataset>) -> Result<Admitted> {
    let Some(name) = &file.dataset else {
        bail!(
            "field `dataset` is missing (a version-{} file): the pusher cannot tell which \
             dataset's scene the skill was made in; refit it from its demonstrations \
             (`reprise skill fit --dataset A|B --demos FILE...`) or learn it again \
             (`reprise learn`)",
            file.version
        );
    };
    let own: Dataset = name.parse().map_err(|e| anyhow!("field `dataset`: {e}"))?;
    // the name as the program writes it: a library compares the names as written
    ensure!(
        own.to_string() == *name,
        "field `dataset` is {name:?}: write it as {own}"
    );
    if let Some(d) = dataset {
        ensure!(
            own == d,
            "field `dataset` is {own}, but this library is dataset {d}: a skill made in one \
             dataset's scene is not a source for the other's"
        );
    }
    let duration = skill.promp.basis().duration();
    ensure!(
        (duration - DURATION_S).abs() <= 1e-9,
        "field `duration_s` is {duration} s, but the pusher's movements last {DURATION_S} s \
         ({} ticks of {} ms): executed here the skill would run at another speed; refit it from \
         demonstrations",
        crate::TICKS,
        crate::TICK_S * 1e3
    );
    let host = rollout::basis();
    let (file, skill, note) = if skill.promp.basis().width() == host.width() {
        (file, skill.clone(), None)
    } else {
        let (promp, change) = reproject(&skill.promp, &host)?;
        let width = skill.promp.basis().width();
        let reprojected = HostSkill {
            promp,
            descriptor: skill.descriptor,
        };
        let estimator = file
            .estimator
            .unwrap_or(crate::io::skill_file::Estimator::Reps);
        let new = SkillFile::from_skill(&file.name, &reprojected, estimator)
            .in_dataset(name)
            .with_provenance(Provenance::Reprojected {
                from: file.source(),
                basis_width: width,
                max_change_rad: change,
            });
        let note = format!(
            "re-projected from basis width {width} onto the host's {} (the mean trajectory moved \
             by at most {change:.2e} rad)",
            host.width()
        );
        (new, reprojected, Some(note))
    };
    blob::blob_of(&skill.promp, DEFAULT_VELOCITY_LIMIT).context("field `mean`")?;
    check_descriptor(&skill.descriptor, "descriptor")?;
    check_motion(&skill.descriptor, "descriptor")?;
    Ok(Admitted {
        file,
        skill,
        dataset: own,
        note,
    })
}

/// The fastest the cylinder can move (m/s), from the robot profile and the arm's lengths (see the
/// module docs): 13.3 m/s for the pusher, 0.53 m in the 40 ms between descriptor points.
pub fn max_object_speed() -> f64 {
    let gripper = scene::FINGER_LENGTH + scene::PALM_THICKNESS;
    let fastest_point: f64 = (0..JOINTS)
        .map(|j| {
            let beyond: f64 = scene::LINK_LENGTHS[j..].iter().sum();
            reprise_core::PLANAR_PUSHER.max_speed[j] * (beyond + gripper)
        })
        .sum();
    2.0 * fastest_point
}

/// A descriptor the cylinder can follow: from the scene's start ([`OBJECT_START`]) at rest
/// at time 0, each point within [`max_object_speed`] of the one before over the time between them
/// ([`crate::io::csv::descriptor_time`]); `field` names it in the message.
///
/// # Errors
/// Naming the first point too far from the one before.
pub fn check_motion(d: &HostDescriptor, field: &str) -> Result<()> {
    let step = max_object_speed() * crate::io::csv::descriptor_time(0);
    for (i, p) in d.iter().enumerate() {
        let before = i.checked_sub(1).map_or(OBJECT_START, |b| d[b]);
        let dist = (p[0] - before[0]).hypot(p[1] - before[1]);
        ensure!(
            dist <= step,
            "field `{field}[{i}]` is ({}, {}) m, {dist:.3} m from {} 40 ms before: faster than \
             this arm can push the cylinder ({step:.2} m in 40 ms at most)",
            p[0],
            p[1],
            i.checked_sub(1)
                .map_or("the cylinder's start".to_string(), |b| format!("point {b}"))
        );
    }
    Ok(())
}

/// Every point of `d` on the table; `field` names it in the message.
///
/// # Errors
/// Naming the first point off the table.
pub fn check_descriptor(d: &HostDescriptor, field: &str) -> Result<()> {
    if let Some(i) = d.iter().position(|p| !scene::on_table(*p)) {
        bail!(
            "field `{field}[{i}]` is ({}, {}) m, off the table (x in [-{x}, {x}], y in [{}, {}] m)",
            d[i][0],
            d[i][1],
            scene::TABLE_Y[0],
            scene::TABLE_Y[1],
            x = scene::TABLE_X
        );
    }
    Ok(())
}

/// A target path's points on the table (`reprise learn --target-path`).
///
/// # Errors
/// Naming the file and the first point off the table.
pub fn check_path(path: &crate::io::csv::ObjectPath) -> Result<()> {
    if let Some(i) = path.points.iter().position(|p| !scene::on_table(*p)) {
        bail!(
            "object path {} row {}: the point ({}, {}) m is off the table (x in [-{x}, {x}], y in \
             [{}, {}] m)",
            path.path,
            path.rows.get(i).map_or(i + 2, |r| *r),
            path.points[i][0],
            path.points[i][1],
            scene::TABLE_Y[0],
            scene::TABLE_Y[1],
            x = scene::TABLE_X
        );
    }
    Ok(())
}

/// `promp` on `host`'s basis: per joint, the least-squares fit (ridge [`DEFAULT_RIDGE`]) of its
/// trajectory at `REPROJECT_PHASES` phases; the fit is linear, `w' = A w` per joint, so the
/// covariance becomes `T Sigma T^T` with `T = blockdiag(A, …, A)`. Returns the new ProMP and the
/// largest change of the mean trajectory (rad).
///
/// # Errors
/// When the change exceeds [`REPROJECT_TOLERANCE_RAD`] or the re-projected covariance is not
/// positive definite, naming `basis_width`.
pub fn reproject(promp: &HostProMp, host: &Basis<f64, BASIS>) -> Result<(HostProMp, f64)> {
    let own = promp.basis();
    let last = (REPROJECT_PHASES - 1) as f64;
    // column b of A: the fit of the file's basis function b
    let mut a = SMatrix::<f64, BASIS, BASIS>::zeros();
    for b in 0..BASIS {
        let samples: Vec<SVector<f64, 1>> = (0..REPROJECT_PHASES)
            .map(|n| SVector::<f64, 1>::new(own.eval(n as f64 / last).0[b]))
            .collect();
        let col: SVector<f64, BASIS> =
            promp::fit_weights::<f64, 1, BASIS, BASIS>(host, &samples, DEFAULT_RIDGE)
                .map_err(|e| anyhow!("field `basis_width`: cannot re-project: {e}"))?;
        a.set_column(b, &col);
    }
    let mut t = SMatrix::<f64, WEIGHTS, WEIGHTS>::zeros();
    for j in 0..JOINTS {
        t.fixed_view_mut::<BASIS, BASIS>(j * BASIS, j * BASIS)
            .copy_from(&a);
    }
    let mean = t * promp.mean();
    let mut cov = t * promp.cov() * t.transpose();
    cov = (cov + cov.transpose()) * 0.5;
    let mut change = 0.0f64;
    for n in 0..REPROJECT_PHASES {
        let z = n as f64 / last;
        let before = promp::evaluate::<f64, JOINTS, BASIS, WEIGHTS>(own, promp.mean(), z);
        let after = promp::evaluate::<f64, JOINTS, BASIS, WEIGHTS>(host, &mean, z);
        change = change.max((before.position - after.position).amax());
    }
    ensure!(
        change <= REPROJECT_TOLERANCE_RAD,
        "field `basis_width` is {}: re-projected onto the host's basis (width {}) the mean \
         trajectory would move by up to {change:.3} rad, more than {REPROJECT_TOLERANCE_RAD} rad; \
         refit the skill from its demonstrations",
        own.width(),
        host.width()
    );
    let out = ProMp::new(*host, mean, cov, promp.obs_var()).map_err(|e| {
        anyhow!(
            "field `basis_width` is {}: the re-projected covariance is not usable ({e}); refit \
             the skill from its demonstrations",
            own.width()
        )
    })?;
    Ok((out, change))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bound by hand: 3 rad/s x (1.187 + 0.737 + 0.287 m) x 2 = 13.266 m/s. Every library
    /// skill's descriptor is far inside it (the cylinder's fastest step over both datasets'
    /// twenty skills is under a tenth of it); a jump and a path from elsewhere are refused.
    #[test]
    fn the_cylinder_moves_no_faster_than_the_arm_can_push_it() {
        assert!(
            (max_object_speed() - 13.266).abs() < 1e-9,
            "{}",
            max_object_speed()
        );
        let step = max_object_speed() * 0.04;
        let mut fastest: f64 = 0.0;
        for ds in [Dataset::A, Dataset::B] {
            for s in crate::sim::dataset::library(ds).unwrap() {
                check_motion(&s.descriptor, "descriptor").unwrap();
                let mut before = OBJECT_START;
                for p in s.descriptor {
                    fastest = fastest.max((p[0] - before[0]).hypot(p[1] - before[1]));
                    before = p;
                }
            }
        }
        assert!(fastest < 0.1 * step, "{fastest} m in 40 ms");
        let library = crate::sim::dataset::library(Dataset::A).unwrap();
        let mut jump = library[2].descriptor;
        jump[60][0] += 0.6;
        let e = format!("{:#}", check_motion(&jump, "descriptor").unwrap_err());
        assert!(e.contains("field `descriptor[60]`"), "{e}");
        assert!(e.contains("from point 59 40 ms before"), "{e}");
        let mut elsewhere = library[2].descriptor;
        elsewhere[0] = [0.4, 0.3];
        let e = format!("{:#}", check_motion(&elsewhere, "descriptor").unwrap_err());
        assert!(e.contains("0.532 m from the cylinder's start"), "{e}");
    }

    #[test]
    fn reprojection_onto_the_same_basis_changes_nothing() {
        let host = rollout::basis();
        let mean = SVector::<f64, WEIGHTS>::from_fn(|i, _| 0.05 * i as f64 - 0.3);
        let p = HostProMp::new(host, mean, SMatrix::identity() * 1e-3, 1e-4).unwrap();
        let (q, change) = reproject(&p, &host).unwrap();
        assert!(change < 1e-6, "{change}");
        assert!((q.mean() - p.mean()).amax() < 1e-5);
    }

    #[test]
    fn a_wider_basis_is_reprojected_a_much_narrower_one_refused() {
        let host = rollout::basis();
        let smooth = SVector::<f64, WEIGHTS>::from_fn(|i, _| 0.1 * (i % BASIS) as f64);
        let wide = Basis::new(0.25, DURATION_S).unwrap();
        let p = HostProMp::new(wide, smooth, SMatrix::identity() * 1e-3, 1e-4).unwrap();
        let (_, change) = reproject(&p, &host).unwrap();
        assert!(change <= REPROJECT_TOLERANCE_RAD, "{change}");
        let narrow = Basis::new(0.02, DURATION_S).unwrap();
        let rough = SVector::<f64, WEIGHTS>::from_fn(|i, _| if i % 2 == 0 { 1.0 } else { -1.0 });
        let p = HostProMp::new(narrow, rough, SMatrix::identity() * 1e-3, 1e-4).unwrap();
        let e = format!("{:#}", reproject(&p, &host).unwrap_err());
        assert!(e.contains("field `basis_width` is 0.02"), "{e}");
    }
}
