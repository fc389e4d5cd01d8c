//! `reprise serve`: learning driven by another process, over the ask/tell protocol of
//! [`crate::learn::protocol`] on stdin/stdout (JSON lines; `docs/api.md` has the reference and a
//! transcript).
//!
//! ```text
//! reprise serve --out DIR [--iterations I] [--samples S] [--epsilon E] [--seed X]
//!               [--encoding numbers|base64] [--stop-window W --stop-tol T]
//!               ( --skill SKILL.json [--skill-scale s]
//!               | --dataset A|B --target N --init baseline|partial|full [--k K] [--library ...] [--scale s]
//!               | --client-init
//!               | --robot ROBOT.toml (--skill SKILL.json | --client-init) )
//! ```
//!
//! The initial search distribution comes from a skill file (its mean and covariance, or with
//! `--skill-scale s` its full transfer `s / max(Sigma) Sigma`), from a dataset target's k-NN transfer exactly
//! as `reprise learn` makes it, or from the client's `init` message (any ProMP shape up to
//! [`crate::learn::protocol::MAX_DIMENSION`] weights). DIR receives `serve.json` (what the run is),
//! `checkpoint.json` after every tell, and at the end `skill.json` and `curve.csv`. Started again on
//! the same DIR with the same arguments, it resumes. Nothing but protocol messages is written to
//! stdout; stderr says what the server does.
//!
//! With `--robot` (a robot file, `host-sim/robots/*.toml`) the run learns a skill of that robot:
//! `--skill` names a skill file of the robot's shape that the robot replays (checked as `reprise
//! export --robot` checks it: shape, basis width, whole ticks, limits), or the client's `init` must
//! have the robot's joints, basis functions per joint and width and last a whole number of its
//! ticks within its longest movement; each refusal names both values. `serve.json` records the
//! robot's name and checksum, so a restart with another robot file is refused. The learned skill
//! is checked against the robot's profile as `reprise export --robot` checks it: a refused one is
//! kept in `skill.json`, and the run fails naming the limit.
//!
//! With `--stop-window W --stop-tol T` the final ask comes as soon as the rewards of the mean of
//! the last `W` iterations span less than `T` ([`crate::learn::StopRule`]), as with `reprise
//! learn`.

use crate::eval::experiment::{self, Init, REPS_FLOOR, Setup};
use crate::io::lock::OutputLock;
use crate::io::skill_file::{Provenance, SkillFile};
use crate::io::skill_shapes::Shape;
use crate::learn::Config;
use crate::learn::protocol::{self, Encoding, Outcome, PROTOCOL, RunSpec, VERSION, Wire};
use crate::sim::dataset::Dataset;
use crate::sim::plausible;
use crate::{BASIS, DESCRIPTOR_POINTS, HostLibrary, HostSkill, JOINTS, WEIGHTS};
use anyhow::{Context, Result};
use reprise_core::{TransferInit, transfer};
use reprise_robot::Robot;
use std::path::{Path, PathBuf};

/// Arguments of `reprise serve`.
#[derive(Debug, clap::Args)]
#[command(group(
    clap::ArgGroup::new("source")
        .required(true)
        .args(["skill", "dataset", "client_init"])
))]
pub struct Args {
    /// Output folder (and the run's identity: a restart on it resumes).
    #[arg(long)]
    pub out: PathBuf,
    /// REPS iterations.
    #[arg(long, default_value_t = experiment::ITERATIONS)]
    pub iterations: usize,
    /// Samples per iteration.
    #[arg(long, default_value_t = experiment::SAMPLES)]
    pub samples: usize,
    /// KL bound epsilon (default: the dataset's, else 0.5).
    #[arg(long, allow_negative_numbers = true)]
    pub epsilon: Option<f64>,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The optional stop rule.
    #[command(flatten)]
    pub stop: super::learn::StopArgs,
    /// The learner: reps (episodic REPS, the paper's) or cma-es (CMA-ES started from the same
    /// distribution; the KL bound does not apply).
    #[arg(long, default_value = "reps")]
    pub learner: crate::learn::Algorithm,
    /// Start from this skill file (the pusher's shape): its mean and covariance.
    #[arg(long)]
    pub skill: Option<PathBuf>,
    /// Start from a transfer for a target task of this dataset, as `reprise learn` does.
    #[arg(long, requires_all = ["target", "init"])]
    pub dataset: Option<Dataset>,
    /// Target task, 1-10 (with --dataset).
    #[arg(long, requires = "dataset")]
    pub target: Option<usize>,
    /// Initial search distribution (with --dataset).
    #[arg(long, value_enum, requires = "dataset")]
    pub init: Option<Init>,
    /// Source skills chosen by k-NN (with --dataset).
    #[arg(long, default_value_t = 2, requires = "dataset")]
    pub k: usize,
    /// Source library (with --dataset): `all`, task ids, skill JSON files and/or library folders.
    #[arg(long, num_args = 1.., default_values_t = [super::learn::LibrarySpec::All], requires = "dataset")]
    pub library: Vec<super::learn::LibrarySpec>,
    /// The transfer's covariance scale s (with --dataset; default per dataset and initialisation),
    /// as `reprise learn --scale`.
    #[arg(long, allow_negative_numbers = true, conflicts_with = "client_init")]
    pub scale: Option<f64>,
    /// The skill's covariance rescaled to `s / max(Sigma) Sigma`, its full transfer (with --skill;
    /// without it the skill's own covariance).
    #[arg(long, allow_negative_numbers = true)]
    pub skill_scale: Option<f64>,
    /// The client sends the initial distribution and the skill's shape (`init` message).
    #[arg(long)]
    pub client_init: bool,
    /// A robot file (`host-sim/robots/*.toml`): learn a skill of that robot's shape, from a skill
    /// file of that shape (--skill) or the client's init (--client-init), checked against the
    /// robot. Not with --dataset (a dataset is the pusher's scene), --scale or --skill-scale.
    #[arg(long, conflicts_with_all = ["dataset", "scale", "skill_scale"])]
    pub robot: Option<PathBuf>,
    /// How `ask` carries samples and mean: JSON numbers, or base64 of little-endian f64 (faster
    /// for a Python client to decode).
    #[arg(long, default_value = "numbers")]
    pub encoding: Encoding,
}

/// The largest magnitude of an entry of a client's initial mean: a sample drawn at the covariance
/// floor's standard deviation (`sqrt(REPS_FLOOR)`, 1e-4) still differs from it in its last 10 bits
/// (around 1e308 every sample would equal the mean).
pub fn max_client_mean() -> f64 {
    REPS_FLOOR.sqrt() / (f64::EPSILON * 1024.0)
}

/// A client's `init` as `reprise learn` bounds a start: its largest variance within the scales
/// `--scale` takes ([`experiment::check_scale_of`]), its mean's entries within
/// [`max_client_mean`], its duration within the robot profile's longest movement
/// ([`reprise_core::PLANAR_PUSHER`]'s `max_ticks` ticks of [`crate::TICK_S`]).
///
/// # Errors
/// Naming the field and the bound.
pub fn check_client_start(init: &protocol::InitMsg) -> Result<()> {
    check_start_values(init)?;
    let longest = f64::from(reprise_core::PLANAR_PUSHER.max_ticks) * crate::TICK_S;
    anyhow::ensure!(
        init.shape.duration_s <= longest,
        "`duration_s` is {} s, longer than the robot profile's longest movement, {longest} s \
         ({} ticks of {} s)",
        crate::io::short(init.shape.duration_s),
        reprise_core::PLANAR_PUSHER.max_ticks,
        crate::TICK_S
    );
    Ok(())
}

/// A client's `init` for a robot file's skill: the values as [`check_client_start`] bounds them,
/// the robot's joints, basis functions per joint and basis width, and a duration of a whole
/// number of the robot's ticks within its longest movement.
///
/// # Errors
/// Naming the field, its value and the robot's.
pub fn check_robot_start(init: &protocol::InitMsg, robot: &RobotRun) -> Result<()> {
    check_start_values(init)?;
    let (r, name) = (&robot.robot, robot.path.display());
    let shape = &init.shape;
    use reprise_robot::ShapeDifference as S;
    if let Some(d) = r.shape_difference(shape.joints, shape.basis_per_joint, shape.basis_width) {
        let (field, ours, theirs) = match d {
            S::Joints { skill, robot } => ("joints", skill.to_string(), robot.to_string()),
            S::Basis { skill, robot } => ("basis_per_joint", skill.to_string(), robot.to_string()),
            S::Width { skill, robot } => {
                ("basis_width", crate::io::short(skill), robot.to_string())
            }
        };
        anyhow::bail!(
            "`{field}` is {ours}; robot file {name} ({}) has {theirs}",
            r.name
        );
    }
    let ticks = crate::io::blob::ticks_of(shape.duration_s, r.tick_us)
        .with_context(|| format!("`duration_s`, for robot file {name} ({})", r.name))?;
    anyhow::ensure!(
        ticks <= r.max_ticks,
        "`duration_s` is {} s, {ticks} ticks; robot file {name} ({}) moves for at most {} ticks",
        crate::io::short(shape.duration_s),
        r.name,
        r.max_ticks
    );
    Ok(())
}

/// The bounds of [`check_client_start`] every start meets: its largest variance within the scales
/// `--scale` takes, its mean's entries within [`max_client_mean`].
fn check_start_values(init: &protocol::InitMsg) -> Result<()> {
    let scale = init
        .cov
        .iter()
        .enumerate()
        .filter_map(|(i, row)| row.get(i).copied())
        .fold(0.0, f64::max);
    experiment::check_scale_of("the largest variance of `cov` (the start's scale)", scale)?;
    let bound = max_client_mean();
    if let Some((i, m)) = init.mean.iter().enumerate().find(|(_, m)| m.abs() > bound) {
        anyhow::bail!(
            "`mean[{i}]` is {}, beyond ±{} (at that magnitude samples drawn at the covariance \
             floor's standard deviation, 1e-4, would not differ from the mean)",
            crate::io::short(*m),
            crate::io::short(bound.round())
        );
    }
    Ok(())
}

/// A final tell's descriptor for a skill of the pusher: on the table and a path the cylinder can
/// take, as `library add` ([`plausible::admit`]) requires of a skill's descriptor.
///
/// # Errors
/// Naming the point.
pub fn check_descriptor(d: &[[f64; 2]]) -> Result<()> {
    let d: crate::HostDescriptor = d.try_into().map_err(|_| {
        anyhow::anyhow!(
            "the descriptor has {} points, the pusher's has {DESCRIPTOR_POINTS}",
            d.len()
        )
    })?;
    plausible::check_descriptor(&d, "descriptor")?;
    plausible::check_motion(&d, "descriptor")
}

/// A robot file read for `serve --robot`: the robot, where it was read, and what `serve.json`
/// records of it (its name and the FNV-1a 64 checksum of its bytes).
pub struct RobotRun {
    /// The robot.
    pub robot: Robot,
    /// The robot file.
    pub path: PathBuf,
    /// `NAME (fnv1a64:…)`.
    pub tag: String,
}

impl RobotRun {
    /// Read and check a robot file.
    ///
    /// # Errors
    /// As [`Robot::read`]: an unreadable file, or a field that is wrong (naming it).
    pub fn read(path: &Path) -> Result<Self> {
        let text = crate::io::read_capped(path, reprise_robot::MAX_FILE_BYTES, "robot file")?;
        let robot = Robot::parse(&text, &path.display().to_string())?;
        let mut h = reprise_core::Fnv1a64::new();
        h.write(text.as_bytes());
        let tag = format!("{} (fnv1a64:{:016x})", robot.name, h.digest());
        Ok(Self {
            robot,
            path: path.to_path_buf(),
            tag,
        })
    }
}

fn spec(config: Config, source: String, name: String) -> RunSpec {
    RunSpec {
        protocol: PROTOCOL.into(),
        version: VERSION,
        program: env!("CARGO_PKG_VERSION").into(),
        config,
        source,
        name,
        shape: None,
        dimension: None,
        descriptor_points: None,
        default_descriptor: Vec::new(),
        dataset: None,
        provenance: None,
        robot: None,
    }
}

/// The pusher's skill shape, with the basis of `skill`. The learned skill's observation variance
/// is 0, as `reprise learn` writes it.
fn host_shape(skill: &HostSkill) -> Shape {
    let b = skill.promp.basis();
    Shape {
        joints: JOINTS,
        basis_per_joint: BASIS,
        basis_width: b.width(),
        duration_s: b.duration(),
        obs_var: 0.0,
    }
}

fn host_spec(mut s: RunSpec, shape: Shape, descriptor: &[[f64; 2]]) -> RunSpec {
    s.shape = Some(shape);
    s.dimension = Some(WEIGHTS);
    s.descriptor_points = Some(DESCRIPTOR_POINTS);
    s.default_descriptor = descriptor.to_vec();
    s
}

impl Args {
    fn config(&self, epsilon: f64) -> Result<Config> {
        experiment::check_run_size(self.iterations, self.samples)?;
        let c = Config {
            iterations: self.iterations,
            samples: self.samples,
            epsilon,
            floor: REPS_FLOOR,
            seed: self.seed,
            stop: self.stop.rule(),
            learner: self.learner,
        };
        c.validate()?;
        Ok(c)
    }

    /// A run from a skill file.
    fn run_of_skill(
        &self,
        path: &std::path::Path,
    ) -> Result<(RunSpec, TransferInit<f64, WEIGHTS>)> {
        if let Some(s) = self.scale {
            anyhow::bail!(
                "--scale is the transfer's s of a --dataset run; to rescale the skill's covariance \
                 to s / max(Sigma) Sigma give --skill-scale {s}"
            );
        }
        let (file, skill) = SkillFile::load(path).context("--skill")?;
        let config = self.config(self.epsilon.unwrap_or(0.5))?;
        let (init, how) = match self.skill_scale {
            None => (
                TransferInit {
                    mean: *skill.promp.mean(),
                    cov: *skill.promp.cov(),
                },
                "its mean and covariance".to_string(),
            ),
            Some(s) => {
                experiment::check_scale_of("--skill-scale", s)?;
                let mut lib = HostLibrary::new();
                lib.push(skill.clone())
                    .map_err(|e| anyhow::anyhow!("--skill: {e}"))?;
                let init = transfer::full(&lib, &[0], s, transfer::Combine::Mixture)
                    .map_err(|e| anyhow::anyhow!("--skill with --skill-scale {s}: {e}"))?;
                (init, format!("full transfer s = {s}"))
            }
        };
        let source = format!("skill file {} ({}), {how}", path.display(), file.checksum);
        let name = format!("served from {} seed={}", file.name, self.seed);
        let s = host_spec(
            spec(config, source, name),
            host_shape(&skill),
            &skill.descriptor,
        );
        Ok((s, init))
    }

    /// Serve a run from a skill file of a robot file's shape (`--robot` with `--skill`): the skill
    /// is checked as `reprise export --robot` checks it (shape, values, checksum, limits), then
    /// served in its `D = J B` weights.
    fn serve_robot_skill(
        &self,
        robot: &RobotRun,
        path: &Path,
        wire: &mut Wire<'_>,
    ) -> Result<Outcome> {
        let file = crate::io::skill_shapes::read(path).context("--skill")?;
        super::export::file_blob(&robot.robot, &robot.path, &file, path, None).with_context(
            || {
                format!(
                    "--skill {} is not a skill robot {} replays",
                    path.display(),
                    robot.tag
                )
            },
        )?;
        let d = file.mean.len();
        reprise_learn::dimensions!(d, serve_robot_weights(self, robot, &file, path, wire))
            .unwrap_or_else(|| {
                Err(anyhow::anyhow!(
                    "--skill {}: {d} weights; this server takes 1 to {}",
                    path.display(),
                    protocol::MAX_DIMENSION
                ))
            })
    }

    /// A run from a dataset target's transfer.
    fn run_of_dataset(&self, dataset: Dataset) -> Result<(RunSpec, TransferInit<f64, WEIGHTS>)> {
        let (Some(target), Some(init)) = (self.target, self.init) else {
            anyhow::bail!("--dataset needs --target and --init");
        };
        let (library, library_files) =
            super::learn::parse_library(&self.library, dataset, Some(target))?;
        let base = Setup::defaults(dataset, experiment::Target::Task(target), init, self.k);
        let setup = Setup {
            library,
            library_files,
            iterations: self.iterations,
            samples: self.samples,
            epsilon: self.epsilon.unwrap_or(base.epsilon),
            scale: self.scale.unwrap_or(base.scale),
            seed: self.seed,
            stop: self.stop.rule(),
            learner: self.learner,
            ..base
        };
        setup.validate()?;
        let skills = setup.skills()?;
        let (start, selected) = experiment::initial(&setup, skills)?;
        let target_skill = &skills[target - 1];
        let source = format!(
            "{} (sources {:?})",
            setup.fingerprint(),
            recorded_sources(&selected)
        );
        let name = format!(
            "served {dataset}-{target} {init} k={} seed={}",
            setup.k, setup.seed
        );
        // the learned skill's descriptor, unless the client sends one: the target's
        let mut s = host_spec(
            spec(setup.config(), source, name),
            host_shape(target_skill),
            &target_skill.descriptor,
        );
        // and its dataset and provenance, as `reprise learn` records them
        s.dataset = Some(dataset.to_string());
        s.provenance = Some(Provenance::Learned {
            target: format!("task {target}"),
            init: setup.init.to_string(),
            k: setup.k,
            sources: experiment::sources(&setup, &selected)?,
            iterations: setup.iterations,
            samples: setup.samples,
            learner: setup.learner,
            epsilon: setup.epsilon,
            scale: setup.scale,
            seed: setup.seed,
            // filled in with the run's final return when skill.json is written
            final_reward: 0.0,
        });
        Ok((s, start))
    }
}

fn serve_robot_weights<const D: usize>(
    args: &Args,
    robot: &RobotRun,
    file: &SkillFile,
    path: &Path,
    wire: &mut Wire<'_>,
) -> Result<Outcome> {
    let init = TransferInit {
        mean: nalgebra::SVector::<f64, D>::from_iterator(file.mean.iter().copied()),
        cov: nalgebra::SMatrix::<f64, D, D>::from_fn(|r, c| file.cov[r][c]),
    };
    let config = args.config(args.epsilon.unwrap_or(0.5))?;
    let source = format!(
        "skill file {} ({}), its mean and covariance",
        path.display(),
        file.checksum
    );
    let name = format!("served from {} seed={}", file.name, args.seed);
    let mut s = spec(config, source, name);
    s.shape = Some(Shape {
        joints: file.joints as usize,
        basis_per_joint: file.basis_per_joint as usize,
        basis_width: file.basis_width,
        duration_s: file.duration_s,
        obs_var: 0.0,
    });
    s.dimension = Some(D);
    s.default_descriptor.clone_from(&file.descriptor);
    s.robot = Some(robot.tag.clone());
    experiment::prepare_dir(&args.out)?;
    let _lock = OutputLock::acquire(&args.out, "reprise serve")?;
    protocol::serve(&args.out, s, &init, wire)
}

/// The sources as `serve.json`'s `source` records them, which a restart compares: task ids, and
/// 11, 12, … for the first, second, … skill file. The numbers stay so that the folders of earlier
/// served runs resume; everything else names the sources as [`Setup::source_label`] does.
fn recorded_sources(selected: &[experiment::SourceId]) -> Vec<usize> {
    /// The number of the first skill file.
    const FIRST_FILE: usize = 11;
    selected
        .iter()
        .map(|id| match *id {
            experiment::SourceId::Task(t) => t,
            experiment::SourceId::File(n) => FIRST_FILE + n - 1,
        })
        .collect()
}

/// Run `reprise serve`.
///
/// # Errors
/// Bad arguments, an unwritable folder, a folder of another run, an edited checkpoint, or a broken
/// stdin/stdout.
pub fn run(args: Args) -> Result<()> {
    if let (Some(s), None) = (args.skill_scale, &args.skill) {
        anyhow::bail!(
            "--skill-scale {s} rescales the covariance of a --skill start; a --dataset run's \
             transfer takes --scale"
        );
    }
    let stdin = std::io::stdin();
    let mut input = stdin.lock();
    let stdout = std::io::stdout();
    let mut output = std::io::BufWriter::new(stdout.lock());
    let mut log = |line: &str| eprintln!("{line}");
    let pusher_descriptor: protocol::DescriptorCheck<'_> = &check_descriptor;
    let mut wire = Wire {
        input: &mut input,
        output: &mut output,
        log: &mut log,
        encoding: args.encoding,
        // a run from a skill file or a dataset learns a skill of the pusher
        check_descriptor: (!args.client_init).then_some(pusher_descriptor),
    };
    // one server per folder: a second one on the same --out could lose an answered tell
    let what = "reprise serve";
    let robot = args.robot.as_deref().map(RobotRun::read).transpose()?;
    let outcome = if args.client_init {
        let config = args.config(args.epsilon.unwrap_or(0.5))?;
        let mut s = spec(config, "client".into(), "served (client init)".into());
        s.robot = robot.as_ref().map(|r| r.tag.clone());
        experiment::prepare_dir(&args.out)?;
        let _lock = OutputLock::acquire(&args.out, what)?;
        match &robot {
            None => protocol::serve_client_init(&args.out, s, &mut wire, &check_client_start)?,
            Some(r) => protocol::serve_client_init(&args.out, s, &mut wire, &|init| {
                check_robot_start(init, r)
            })?,
        }
    } else if let (Some(r), Some(path)) = (&robot, &args.skill) {
        crate::io::refuse_input_in_output_folder(
            "--out",
            &args.out,
            &protocol::RUN_FILES,
            &[path.as_path(), r.path.as_path()],
        )?;
        args.serve_robot_skill(r, path, &mut wire)?
    } else {
        let mut inputs = super::learn::library_inputs(&args.library);
        inputs.extend(args.skill.clone());
        let inputs: Vec<&std::path::Path> = inputs.iter().map(PathBuf::as_path).collect();
        crate::io::refuse_input_in_output_folder(
            "--out",
            &args.out,
            &protocol::RUN_FILES,
            &inputs,
        )?;
        let (s, init) = match (&args.skill, args.dataset) {
            (Some(path), _) => args.run_of_skill(path)?,
            (None, Some(d)) => args.run_of_dataset(d)?,
            (None, None) => anyhow::bail!("give --skill, --dataset or --client-init"),
        };
        experiment::prepare_dir(&args.out)?;
        let _lock = OutputLock::acquire(&args.out, what)?;
        protocol::serve(&args.out, s, &init, &mut wire)?
    };
    match &outcome {
        Outcome::Done {
            skill,
            final_return,
        } => eprintln!(
            "reprise serve: done; reward of the final mean {final_return:.6}, skill in {}",
            skill.display()
        ),
        Outcome::Stopped => eprintln!("reprise serve: stopped by the client; resumable"),
        Outcome::EndOfInput => eprintln!("reprise serve: the client went away; resumable"),
    }
    if let (Outcome::Done { skill, .. }, Some(r)) = (&outcome, &robot) {
        check_learned_skill(skill, r)?;
    }
    Ok(())
}

/// The learned skill of a `--robot` run, checked as `reprise export --robot` checks it: its blob
/// must pass the robot's profile (range, speed, acceleration, duration). A refused skill is kept
/// (it is what was learned, and the checkpoint holds the run), but the run fails, so that no
/// pipeline flashes what the robot would refuse.
///
/// # Errors
/// The profile's refusal, naming the skill file, the robot file and the limit.
fn check_learned_skill(skill: &Path, robot: &RobotRun) -> Result<()> {
    let file = crate::io::skill_shapes::read(skill)?;
    super::export::file_blob(&robot.robot, &robot.path, &file, skill, None).with_context(|| {
        format!(
            "the learned skill {} (kept) is refused by robot file {} ({}): `reprise export \
             --robot` refuses it too",
            skill.display(),
            robot.path.display(),
            robot.robot.name
        )
    })?;
    Ok(())
}
