//! Datasets A and B: ten handcrafted pushing tasks each, scripted demonstrations and the skill library.
//!
//! Both datasets share the ten object paths of [`TASK_TABLE`] (straight pushes in five directions,
//! five quarter-turn arcs), all starting from [`OBJECT_START`]. They differ in the start
//! of the movement, as in the paper (section IV.A):
//!
//! - **A**: the open gripper already encloses the cylinder at `t = 0` (tool point [`HOLD_DISTANCE`]
//!   behind the cylinder centre along the initial push direction); the push lasts the whole 5 s.
//! - **B**: the tool point starts [`STANDOFF`] further back along the initial push direction, so the
//!   movement first approaches the cylinder for [`APPROACH_S`] seconds, then pushes for the rest.
//!
//! **Scripted demonstrations.** The object path `P(s)`, `s in [0, 1]`, is followed with a minimum-jerk
//! time law `s(t)`. At each sample the tool point is put behind the object, `e = P(s) - d u(phi)`,
//! with `phi` the path heading, `u(phi) = (cos phi, sin phi)` and `d` the hold distance, link 3
//! pointing along `phi` (the gripper faces the push direction); the joint angles come from the
//! closed-form inverse kinematics ([`crate::sim::scene::inverse`], elbow `q2 >= 0`), unwrapped for
//! continuity. Each skill has [`DEMOS`] demonstrations varied by a seeded [`Rng`]: path length
//! ±3 %, push duration −0…6 %, lateral contact offset ±3 mm, hold distance ±2 mm, and in B the
//! standoff ±1 cm and approach time ±0.1 s. Each is fitted with 6 basis functions per joint (ridge
//! regression), then `mu_w`, `Sigma_w` by maximum likelihood ([`ProMp::fit`]).
//!
//! **Descriptors.** The skill's task descriptor is the cylinder trajectory obtained by executing its
//! mean `mu_w` in the simulation ([`Scene::rollout`]), at the [`DESCRIPTOR_POINTS`] descriptor samples.
//!
//! **The scene of a dataset** ([`Scene::new`], [`SceneConfig::for_dataset`]): the cylinder at rest at
//! the dataset's start. It is made here, above [`crate::sim::rollout`], which knows nothing of datasets.

use crate::io::skill_file::{Estimator, Provenance, SkillFile};
use crate::sim::rollout::{self, Scene, SceneConfig};
use crate::sim::scene::{self, Elbow, HOLD_DISTANCE};
use crate::{
    DESCRIPTOR_POINTS, DESCRIPTOR_STRIDE, DURATION_S, HostDescriptor, HostProMp, HostSkill, JOINTS,
    TICK_S,
};
use anyhow::{Context, Result, anyhow, bail};
use nalgebra::SVector;
use reprise_core::promp::DEFAULT_RIDGE;
use reprise_core::{CovarianceEstimator, ProMp, Rng, Skill};
use std::sync::Mutex;

/// One of the paper's two handcrafted datasets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Dataset {
    /// The gripper encloses the cylinder at the start.
    A,
    /// The end effector starts at a distance and must first approach the cylinder.
    B,
}

impl Dataset {
    /// Both datasets, in order.
    pub const ALL: [Dataset; 2] = [Dataset::A, Dataset::B];

    /// Where the cylinder starts (the same in both datasets).
    pub fn object_start(self) -> [f64; 2] {
        OBJECT_START
    }

    /// Lower-case name for file names (`"a"`, `"b"`).
    pub fn slug(self) -> &'static str {
        match self {
            Dataset::A => "a",
            Dataset::B => "b",
        }
    }

    fn index(self) -> usize {
        match self {
            Dataset::A => 0,
            Dataset::B => 1,
        }
    }
}

impl core::fmt::Display for Dataset {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Dataset::A => "A",
            Dataset::B => "B",
        })
    }
}

/// An unknown dataset name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown dataset {0:?}: expected A or B")]
pub struct UnknownDataset(pub String);

impl core::str::FromStr for Dataset {
    type Err = UnknownDataset;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "A" | "a" => Ok(Dataset::A),
            "B" | "b" => Ok(Dataset::B),
            other => Err(UnknownDataset(other.to_string())),
        }
    }
}

impl SceneConfig {
    /// The scene of a dataset.
    pub fn for_dataset(dataset: Dataset) -> Self {
        Self {
            object_start: dataset.object_start(),
            object_velocity: [0.0, 0.0],
            solver_iterations: scene::SOLVER_ITERATIONS,
            skip_free: true,
        }
    }
}

impl Scene {
    /// The scene of a dataset.
    pub fn new(dataset: Dataset) -> Self {
        Self::with_config(SceneConfig::for_dataset(dataset))
    }
}

/// Cylinder start position in both datasets (m).
pub const OBJECT_START: [f64; 2] = [0.0, 0.65];
/// Dataset B: extra distance (m) between the tool point at `t = 0` and its hold position.
pub const STANDOFF: f64 = 0.15;
/// Dataset B: duration of the approach (s); the push takes the remaining time.
pub const APPROACH_S: f64 = 1.5;
/// Demonstrations per skill.
pub const DEMOS: usize = 5;
/// Samples per demonstration (evenly spaced phases over the 5 s).
pub const DEMO_SAMPLES: usize = 251;
/// Observation variance `sigma_y^2` of the library ProMPs (rad²).
pub const OBS_VAR: f64 = 1e-4;
/// Seed of the demonstration variations.
pub const DEMO_SEED: u64 = 0x5EED_DE30;

/// How the heading of an object path changes along it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Constant heading.
    Straight,
    /// Heading turns linearly by `turn_deg` (a circular arc).
    Arc {
        /// Total turn (degrees, counter-clockwise positive).
        turn_deg: f64,
    },
    /// Heading oscillates `heading + amplitude sin(2 pi s)`: an S-curve.
    S {
        /// Heading amplitude (degrees).
        amplitude_deg: f64,
    },
}

/// A pushing task: the desired cylinder path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Task {
    /// Task number, 1..=10 (skill index + 1).
    pub id: usize,
    /// Short name.
    pub name: &'static str,
    /// Initial heading of the path (degrees from `+x`, counter-clockwise).
    pub heading_deg: f64,
    /// Path length (m).
    pub length: f64,
    /// How the heading changes.
    pub shape: Shape,
}

/// The ten tasks, shared by both datasets.
pub const TASK_TABLE: [Task; 10] = [
    task(1, "straight up", 90.0, 0.25, Shape::Straight),
    task(2, "straight left", 180.0, 0.30, Shape::Straight),
    task(3, "straight right", 0.0, 0.30, Shape::Straight),
    task(4, "diagonal up-left", 135.0, 0.30, Shape::Straight),
    task(5, "diagonal up-right", 45.0, 0.30, Shape::Straight),
    task(
        6,
        "arc up, turning left",
        90.0,
        0.30,
        Shape::Arc { turn_deg: 90.0 },
    ),
    task(
        7,
        "arc up, turning right",
        90.0,
        0.30,
        Shape::Arc { turn_deg: -90.0 },
    ),
    task(
        8,
        "arc left, turning up",
        180.0,
        0.30,
        Shape::Arc { turn_deg: -90.0 },
    ),
    task(
        9,
        "arc right, turning up",
        0.0,
        0.30,
        Shape::Arc { turn_deg: 90.0 },
    ),
    task(
        10,
        "arc up-right, turning left",
        30.0,
        0.30,
        Shape::Arc { turn_deg: 90.0 },
    ),
];

const fn task(id: usize, name: &'static str, heading_deg: f64, length: f64, shape: Shape) -> Task {
    Task {
        id,
        name,
        heading_deg,
        length,
        shape,
    }
}

/// The ten tasks of a dataset (index `i` is task `i + 1`, skill `i` of the library).
pub fn tasks(_dataset: Dataset) -> &'static [Task] {
    &TASK_TABLE
}

/// Task `id` (1..=10).
///
/// # Errors
/// When `id` is not a task number.
pub fn task_by_id(dataset: Dataset, id: usize) -> Result<&'static Task> {
    tasks(dataset)
        .iter()
        .find(|t| t.id == id)
        .ok_or_else(|| anyhow!("unknown task {id} of dataset {dataset}: expected 1..=10"))
}

const PATH_KNOTS: usize = 512;

impl Task {
    /// Path heading (rad) at path parameter `s in [0, 1]`, scaled by `length_scale` only in position.
    pub fn heading(&self, s: f64) -> f64 {
        let h0 = self.heading_deg.to_radians();
        match self.shape {
            Shape::Straight => h0,
            Shape::Arc { turn_deg } => h0 + turn_deg.to_radians() * s,
            Shape::S { amplitude_deg } => {
                h0 + amplitude_deg.to_radians() * (core::f64::consts::TAU * s).sin()
            }
        }
    }

    /// Object position on the path at `s in [0, 1]` (m), for a path scaled by `length_scale`.
    /// Integrated with the midpoint rule on `PATH_KNOTS` segments, interpolated linearly.
    pub fn point(&self, s: f64, length_scale: f64) -> [f64; 2] {
        let s = s.clamp(0.0, 1.0);
        let ds = 1.0 / PATH_KNOTS as f64;
        let len = self.length * length_scale;
        let mut p = OBJECT_START;
        let full = ((s / ds).floor() as usize).min(PATH_KNOTS);
        for n in 0..full {
            let h = self.heading((n as f64 + 0.5) * ds);
            p[0] += len * ds * h.cos();
            p[1] += len * ds * h.sin();
        }
        let rest = s - full as f64 * ds;
        if rest > 0.0 {
            let h = self.heading(full as f64 * ds + rest / 2.0);
            p[0] += len * rest * h.cos();
            p[1] += len * rest * h.sin();
        }
        p
    }

    /// The intended (scripted, unvaried) cylinder trajectory at the descriptor samples.
    pub fn intended_descriptor(&self, dataset: Dataset) -> HostDescriptor {
        let plan = Plan::nominal(dataset);
        let mut d = [[0.0; 2]; DESCRIPTOR_POINTS];
        for (i, slot) in d.iter_mut().enumerate() {
            let t = ((i + 1) * DESCRIPTOR_STRIDE) as f64 * TICK_S;
            *slot = self.point(plan.path_param(t), 1.0);
        }
        d
    }
}

/// Minimum-jerk time law `10 x^3 - 15 x^4 + 6 x^5` on `[0, 1]`, clamped outside.
pub fn min_jerk(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * x * (10.0 + x * (-15.0 + 6.0 * x))
}

/// Timing and offsets of one demonstration.
#[derive(Debug, Clone, Copy)]
struct Plan {
    approach_s: f64,
    push_end_s: f64,
    standoff: f64,
    hold: f64,
    lateral: f64,
    length_scale: f64,
}

impl Plan {
    fn nominal(dataset: Dataset) -> Self {
        let (approach_s, standoff) = match dataset {
            Dataset::A => (0.0, 0.0),
            Dataset::B => (APPROACH_S, STANDOFF),
        };
        Plan {
            approach_s,
            push_end_s: DURATION_S,
            standoff,
            hold: HOLD_DISTANCE,
            lateral: 0.0,
            length_scale: 1.0,
        }
    }

    fn varied(dataset: Dataset, rng: &mut Rng) -> Self {
        let mut p = Self::nominal(dataset);
        let sym = |r: &mut Rng| 2.0 * r.uniform() - 1.0;
        p.length_scale = 1.0 + 0.03 * sym(rng);
        p.push_end_s = DURATION_S * (1.0 - 0.06 * rng.uniform());
        p.lateral = 0.003 * sym(rng);
        p.hold = HOLD_DISTANCE + 0.002 * sym(rng);
        if dataset == Dataset::B {
            p.standoff = STANDOFF + 0.01 * sym(rng);
            p.approach_s = APPROACH_S + 0.1 * sym(rng);
        }
        p
    }

    /// Path parameter at time `t`.
    fn path_param(&self, t: f64) -> f64 {
        min_jerk((t - self.approach_s) / (self.push_end_s - self.approach_s))
    }

    /// Extra distance behind the hold position at time `t` (the approach).
    fn backoff(&self, t: f64) -> f64 {
        if self.approach_s <= 0.0 {
            0.0
        } else {
            self.standoff * (1.0 - min_jerk(t / self.approach_s))
        }
    }
}

/// The scripted tool pose at time `t`: position and heading of link 3.
fn tool_pose(task: &Task, plan: &Plan, t: f64) -> ([f64; 2], f64) {
    let s = plan.path_param(t);
    let o = task.point(s, plan.length_scale);
    let phi = task.heading(s);
    let (sn, cs) = phi.sin_cos();
    let back = plan.hold + plan.backoff(t);
    (
        [
            o[0] - back * cs - plan.lateral * sn,
            o[1] - back * sn + plan.lateral * cs,
        ],
        phi,
    )
}

/// A scripted joint-space demonstration, [`DEMO_SAMPLES`] samples at evenly spaced phases.
fn demonstration(task: &Task, plan: &Plan) -> Result<Vec<SVector<f64, JOINTS>>> {
    let mut out = Vec::with_capacity(DEMO_SAMPLES);
    let mut prev: Option<[f64; JOINTS]> = None;
    for n in 0..DEMO_SAMPLES {
        let t = DURATION_S * n as f64 / (DEMO_SAMPLES - 1) as f64;
        let (p, phi) = tool_pose(task, plan, t);
        let mut q = scene::inverse(p, phi, Elbow::Positive).ok_or_else(|| {
            anyhow!(
                "task {} ({}): tool point {p:?} out of reach at t = {t:.3} s",
                task.id,
                task.name
            )
        })?;
        if let Some(pq) = prev {
            for j in 0..JOINTS {
                q[j] = scene::unwrap_near(q[j], pq[j]);
            }
        }
        if !scene::within_limits(&q) {
            bail!(
                "task {} ({}): demonstration leaves the joint limits at t = {t:.3} s (q = {q:?})",
                task.id,
                task.name
            );
        }
        prev = Some(q);
        out.push(SVector::<f64, JOINTS>::from(q));
    }
    Ok(out)
}

/// The [`DEMOS`] varied demonstrations of a task (deterministic).
///
/// # Errors
/// When the scripted path leaves the reach or the joint limits (a bug in the task table).
pub fn demonstrations(dataset: Dataset, task: &Task) -> Result<Vec<Vec<SVector<f64, JOINTS>>>> {
    let mut rng = Rng::with_stream(DEMO_SEED, (dataset.index() * 100 + task.id) as u64);
    (0..DEMOS)
        .map(|_| demonstration(task, &Plan::varied(dataset, &mut rng)))
        .collect()
}

/// The covariance estimator of the library skills ([`library_ref`]): the Normal-inverse-Wishart
/// posterior mean (`reprise_core::promp`); its hyperparameters were chosen on the validation tasks,
/// never on the reported targets (`docs/results.md`).
pub const LIBRARY_ESTIMATOR: CovarianceEstimator<f64> = CovarianceEstimator::InverseWishart {
    prior_weight: 8.0,
    prior_variance: 0.01,
};

/// Fit a task's ProMP from its demonstrations with `estimator`.
///
/// # Errors
/// As [`demonstrations`], or when the fit fails.
pub fn fit_promp(
    dataset: Dataset,
    task: &Task,
    estimator: &CovarianceEstimator<f64>,
) -> Result<HostProMp> {
    let demos = demonstrations(dataset, task)?;
    let refs: Vec<&[SVector<f64, JOINTS>]> = demos.iter().map(|d| d.as_slice()).collect();
    ProMp::fit(rollout::basis(), &refs, DEFAULT_RIDGE, estimator, OBS_VAR)
        .map_err(|e| anyhow!("{e}"))
        .with_context(|| format!("fitting the ProMP of task {} of dataset {dataset}", task.id))
}

fn build_library(dataset: Dataset, estimator: &CovarianceEstimator<f64>) -> Result<Vec<HostSkill>> {
    let scene = Scene::new(dataset);
    let promps = tasks(dataset)
        .iter()
        .map(|t| fit_promp(dataset, t, estimator))
        .collect::<Result<Vec<_>>>()?;
    let means: Vec<_> = promps.iter().map(|p| *p.mean()).collect();
    let rollouts = scene.rollout_batch(&means);
    promps
        .into_iter()
        .zip(rollouts)
        .zip(tasks(dataset))
        .map(|((promp, r), t)| {
            if r.failed {
                bail!(
                    "the mean of skill {} of dataset {dataset} fails in the simulation: {}",
                    t.id,
                    r.failure.map(|f| f.to_string()).unwrap_or_default()
                );
            }
            Ok(Skill {
                promp,
                descriptor: r.descriptor(),
            })
        })
        .collect()
}

/// Libraries built so far, per dataset and estimator (a handful per process; kept for its lifetime).
type Built = Vec<(
    (Dataset, CovarianceEstimator<f64>),
    Result<&'static [HostSkill], String>,
)>;
static LIBRARIES: Mutex<Built> = Mutex::new(Vec::new());

/// The ten library skills of a dataset (index `i` = task `i + 1`) fitted with [`LIBRARY_ESTIMATOR`],
/// built once and cached.
///
/// # Errors
/// When building the library failed (the message is kept and returned on every call).
pub fn library_ref(dataset: Dataset) -> Result<&'static [HostSkill]> {
    library_ref_with(dataset, &LIBRARY_ESTIMATOR)
}

/// The ten library skills of a dataset fitted with `estimator`, built once per process and cached.
/// Only the covariances depend on the estimator: the means, hence the descriptors, are the same.
///
/// # Errors
/// When building the library failed (the message is kept and returned on every call).
pub fn library_ref_with(
    dataset: Dataset,
    estimator: &CovarianceEstimator<f64>,
) -> Result<&'static [HostSkill]> {
    let key = (dataset, *estimator);
    let mut built = LIBRARIES
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let cached = match built.iter().find(|(k, _)| *k == key) {
        Some((_, r)) => r.clone(),
        None => {
            let r = build_library(dataset, estimator)
                .map(|v| &*Vec::leak(v))
                .map_err(|e| format!("{e:#}"));
            built.push((key, r.clone()));
            r
        }
    };
    cached.map_err(|e| anyhow!("{e}"))
}

/// The ten library skills of a dataset (a copy of the cached library of [`LIBRARY_ESTIMATOR`]).
///
/// # Errors
/// As [`library_ref`].
pub fn library(dataset: Dataset) -> Result<Vec<HostSkill>> {
    library_ref(dataset).map(|s| s.to_vec())
}

/// The name of library skill `task` of `dataset` in files and provenance: `A-3`.
pub fn skill_name(dataset: Dataset, task: usize) -> String {
    format!("{dataset}-{task}")
}

/// Library skill `task` of `dataset` as a skill file (`reprise skill builtin`): fitted with
/// [`LIBRARY_ESTIMATOR`] to the task's [`DEMOS`] scripted demonstrations, its descriptor the
/// executed mean. Its checksum names the skill as a source in the provenance of learned skills.
///
/// # Errors
/// When the task does not exist or the library cannot be built.
pub fn skill_file(dataset: Dataset, task: usize) -> Result<SkillFile> {
    let library = library_ref(dataset)?;
    let skill = task
        .checked_sub(1)
        .and_then(|i| library.get(i))
        .with_context(|| format!("dataset {dataset} has no task {task} (1-{})", library.len()))?;
    Ok(SkillFile::from_skill(
        &skill_name(dataset, task),
        skill,
        Estimator::from(LIBRARY_ESTIMATOR),
    )
    .in_dataset(&dataset.to_string())
    .with_provenance(Provenance::Demonstrations {
        demos: vec![format!(
            "built-in {} ({DEMOS} scripted demonstrations)",
            skill_name(dataset, task)
        )],
        descriptor: "executed mean".into(),
    }))
}

/// One demonstration as a table: the sample times (s) and the joint angles (rad) at each.
pub type DemoTable = (Vec<f64>, Vec<[f64; JOINTS]>);

/// The scripted demonstrations of `task` as (times, joint angles) at [`DEMO_SAMPLES`] evenly
/// spaced times over the movement (what `reprise skill demos` writes as CSV).
///
/// # Errors
/// As [`demonstrations`].
pub fn demonstration_tables(dataset: Dataset, task: usize) -> Result<Vec<DemoTable>> {
    let t = task_by_id(dataset, task)?;
    let times: Vec<f64> = (0..DEMO_SAMPLES)
        .map(|n| DURATION_S * n as f64 / (DEMO_SAMPLES - 1) as f64)
        .collect();
    Ok(demonstrations(dataset, t)?
        .into_iter()
        .map(|d| {
            let q = d.iter().map(|v| core::array::from_fn(|j| v[j])).collect();
            (times.clone(), q)
        })
        .collect())
}
