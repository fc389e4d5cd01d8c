//! Rollouts: execute a weight vector in the Rapier scene and record what happened.
//!
//! **The arm is the controller's robot.** A rollout commands exactly the setpoints that the joint
//! controller would: the weights become a skill blob (`f32`, [`reprise_core::blob`]) and the
//! firmware's own [`reprise_core::Replay`] turns it into one setpoint per tick, limited to the robot
//! profile [`reprise_core::PLANAR_PUSHER_F32`] (range, speed 3 rad/s, acceleration 3 rad/s²). Tick `k`
//! (`k = 0 … TICKS-1`) commands the mean movement at phase `z = (k + 1) / TICKS`, the pose to reach
//! at the end of that tick; the arm starts at the replay's start pose. Weights the controller cannot
//! represent (beyond `1e6` rad or non-finite in `f32`) are refused like the firmware refuses such a
//! blob: a failed rollout ([`Failure::Refused`]).
//!
//! **Position control.** The links are kinematic bodies that Rapier moves exactly to the commanded
//! pose each step (their velocities follow from the pose change): an ideally stiff position servo.
//! The cylinder is the only dynamic body; Rapier resolves its contacts with the gripper.
//!
//! **Leaving the free parts out.** A link whose gap to the cylinder exceeds Rapier's contact
//! prediction distance plus [`CONTACT_SAFETY`], its own sweep bound for the tick
//! ([`crate::sim::scene::sweep_bounds`]) and how far the cylinder can travel in the tick has its
//! body and collider disabled (Rapier skips it); while the cylinder rests and no link can reach, no
//! physics step runs at all. A free cylinder slower than [`REST_SPEED`] is put to rest. With
//! [`SceneConfig::skip_free`] off, every link is stepped every tick (the tests' reference).
//!
//! After each tick the commanded joint angles, the tool point (forward kinematics) and the cylinder
//! centre are recorded. The descriptor-rate samples [`Rollout::object`] and [`Rollout::effector`] are
//! the states after ticks `(i + 1) DESCRIPTOR_STRIDE - 1`, `i = 0 … DESCRIPTOR_POINTS-1`, so the last
//! one is the final state at `t = 5 s`.
//!
//! A non-finite state or a cylinder off the table ends the rollout as failed ([`Failure`]); the
//! remaining samples repeat the last finite state, so no NaN ever reaches the learner.
//! [`Scene::rollout_batch`] runs rollouts in parallel with rayon; each one is independent and
//! deterministic, so results are bit-identical for any thread count and returned in input order.

use crate::sim::scene::{self, JOINT_LIMITS};
use crate::{
    BASIS, DESCRIPTOR_POINTS, DESCRIPTOR_STRIDE, DURATION_S, JOINTS, TICK_S, TICKS, WEIGHTS,
};
use nalgebra::SVector;
use rapier2d::prelude::*;
use rayon::prelude::*;
use reprise_core::blob::SkillBlob;
use reprise_core::{Basis, PLANAR_PUSHER_F32, Replay};

/// Why a rollout was cut short.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Failure {
    /// The weight vector holds a NaN or infinity (at this index); nothing was simulated.
    NonFiniteWeights {
        /// Index of the first non-finite weight.
        index: usize,
    },
    /// A body's position or angle became non-finite during this tick.
    NonFiniteState {
        /// The tick.
        tick: usize,
    },
    /// The cylinder left the table during this tick.
    OffTable {
        /// The tick.
        tick: usize,
    },
    /// The controller cannot represent the weights (a weight beyond `1e6` rad, or non-finite once
    /// rounded to `f32`): the firmware would refuse such a blob, so nothing was simulated.
    Refused {
        /// The blob error's code ([`reprise_core::BlobError::code`]).
        code: u8,
    },
}

impl core::fmt::Display for Failure {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NonFiniteWeights { index } => write!(f, "weight {index} is not finite"),
            Self::NonFiniteState { tick } => {
                write!(f, "physics blow-up (non-finite state) at tick {tick}")
            }
            Self::OffTable { tick } => write!(f, "cylinder left the table at tick {tick}"),
            Self::Refused { code } => write!(
                f,
                "the controller refuses these weights (blob error code {code}): not simulated"
            ),
        }
    }
}

/// Bad input to [`Scene::try_rollout`].
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum RolloutError {
    /// A weight is NaN or infinite.
    #[error("weight {index} of the ProMP is not finite")]
    NonFiniteWeights {
        /// Index of the first non-finite weight.
        index: usize,
    },
}

/// One recorded tick: measured joint angles, tool point and cylinder centre after the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickState {
    /// Joint angles (rad).
    pub joints: [f64; JOINTS],
    /// Tool point (m).
    pub effector: [f64; 2],
    /// Cylinder centre (m).
    pub object: [f64; 2],
}

/// What one rollout produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Rollout {
    /// Cylinder centre at the [`DESCRIPTOR_POINTS`] descriptor samples (m).
    pub object: Vec<[f64; 2]>,
    /// Tool point at the descriptor samples (m).
    pub effector: Vec<[f64; 2]>,
    /// Every tick ([`TICKS`] entries): measured joints, tool point and cylinder.
    pub ticks: Vec<TickState>,
    /// Whether the rollout failed (blow-up, cylinder off the table, non-finite weights).
    pub failed: bool,
    /// Why it failed, if it did.
    pub failure: Option<Failure>,
    /// Largest `|sin(theta_measured - theta_commanded)|` of the links Rapier moved, over the
    /// simulated ticks: how far Rapier's kinematic links sit from the commanded pose (`f32` rounding).
    pub max_tracking_error: f64,
    /// Ticks that ran a Rapier step (the others had no contact possible and a resting cylinder).
    pub physics_steps: usize,
}

impl Rollout {
    /// A 64-bit FNV-1a digest of every recorded `f64`'s bit pattern (ticks: joints, tool point,
    /// cylinder; then the failure flag and the maximum tracking error): equal digests mean
    /// bit-identical rollouts.
    pub fn digest(&self) -> u64 {
        let mut h = Fnv::new();
        for t in &self.ticks {
            for x in t.joints.iter().chain(&t.effector).chain(&t.object) {
                h.add(x.to_bits());
            }
        }
        h.add(u64::from(self.failed));
        h.add(self.max_tracking_error.to_bits());
        h.finish()
    }

    /// Measured joint angles at every tick ([`TICKS`] entries).
    pub fn joints_per_tick(&self) -> Vec<[f64; JOINTS]> {
        self.ticks.iter().map(|t| t.joints).collect()
    }

    /// Tool point at every tick.
    pub fn effector_per_tick(&self) -> Vec<[f64; 2]> {
        self.ticks.iter().map(|t| t.effector).collect()
    }

    /// Cylinder centre at every tick.
    pub fn object_per_tick(&self) -> Vec<[f64; 2]> {
        self.ticks.iter().map(|t| t.object).collect()
    }

    /// The cylinder trajectory as a task descriptor.
    pub fn descriptor(&self) -> crate::HostDescriptor {
        let mut d = [[0.0; 2]; DESCRIPTOR_POINTS];
        for (slot, p) in d.iter_mut().zip(self.object.iter()) {
            *slot = *p;
        }
        d
    }
}

/// 64-bit FNV-1a over little-endian words (the core's [`reprise_core::Fnv1a64`]).
#[derive(Debug, Clone, Copy)]
pub struct Fnv(reprise_core::Fnv1a64);

impl Fnv {
    /// The FNV offset basis.
    pub fn new() -> Self {
        Self(reprise_core::Fnv1a64::new())
    }

    /// Mix in one 64-bit word, byte by byte.
    pub fn add(&mut self, word: u64) {
        self.0.write(&word.to_le_bytes());
    }

    /// The digest.
    pub fn finish(&self) -> u64 {
        self.0.digest()
    }
}

impl Default for Fnv {
    fn default() -> Self {
        Self::new()
    }
}

/// Tunable scene parameters (defaults: the documented scene of `docs/simulation.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneConfig {
    /// Cylinder start position (m).
    pub object_start: [f64; 2],
    /// Cylinder start velocity (m/s); zero in the datasets, tests use it to provoke a blow-up.
    pub object_velocity: [f64; 2],
    /// Solver iterations per step.
    pub solver_iterations: usize,
    /// Leave out of the physics step what provably cannot touch the cylinder during the tick: links
    /// farther than their bound, and whole steps while the cylinder rests out of reach
    /// (`docs/simulation.md`). `false` steps every link every tick (the reference the tests compare
    /// with).
    pub skip_free: bool,
}

/// The world's state sets, cloned per rollout (`PhysicsWorld` itself is not `Clone`).
#[derive(Clone)]
struct Sets {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    islands: IslandManager,
    broad_phase: DefaultBroadPhase,
    narrow_phase: NarrowPhase,
}

impl Sets {
    /// One Rapier step of these sets (no hooks, no events).
    fn step(
        &mut self,
        pipeline: &mut PhysicsPipeline,
        ccd: &mut CCDSolver,
        gravity: Vector,
        params: &IntegrationParameters,
    ) {
        pipeline.step(
            gravity,
            params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            ccd,
            &(),
            &(),
        );
    }
}

/// Extra clearance (m) on top of Rapier's contact prediction distance before a link may leave the
/// physics step: covers the `f32` rounding of Rapier's poses and its AABB loosening.
pub const CONTACT_SAFETY: f64 = 1e-3;
/// Below this speed (m/s) a cylinder that no part of the arm can touch is put to rest: it would
/// have slid at most `REST_SPEED / OBJECT_LINEAR_DAMPING` = 0.33 mm further.
pub const REST_SPEED: f64 = 1e-3;
/// Below this spin (rad/s) a free cylinder is put to rest (with [`REST_SPEED`]).
pub const REST_SPIN: f64 = 0.05;

/// A prepared world for a dataset: clone-per-rollout, thread-safe to share.
#[derive(Clone)]
pub struct Scene {
    sets: Sets,
    links: [RigidBodyHandle; JOINTS],
    link_colliders: [ColliderHandle; JOINTS],
    object: RigidBodyHandle,
    params: IntegrationParameters,
    basis: Basis<f64, BASIS>,
    config: SceneConfig,
    levers: [[f64; JOINTS]; JOINTS],
    /// Rapier's largest penetration-recovery travel in one step (m).
    recovery: f64,
}

thread_local! {
    /// This thread's physics pipeline, reused by every rollout on the thread ([`warmed_pipeline`]).
    static PIPELINE: core::cell::RefCell<PhysicsPipeline> =
        core::cell::RefCell::new(warmed_pipeline());
}

/// A physics pipeline whose solver scratch buffers all hold an allocation.
///
/// Rapier's solver resets its constraint buffers every step with `ptr::write_bytes`, also when they
/// are empty. An empty `Vec` that never allocated points at a dangling address in page 0, and
/// glibc's AVX-512 `memset` stores to that address with an all-zero mask: the CPU suppresses the
/// fault with a microcode assist on every such call. The pusher has no joints, so in a fresh
/// pipeline two joint-constraint buffers stay empty for ever, and those two zero-length `memset`s
/// were 18 % of a rollout's time (`perf`, `docs/simulation.md`). One step of a throwaway world with
/// a joint and a contact gives every buffer an allocation, which `clear` keeps; the pipeline holds
/// nothing else between steps, so rollouts stay bit-identical.
fn warmed_pipeline() -> PhysicsPipeline {
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let mut joints = ImpulseJointSet::new();
    let ground = bodies.insert(RigidBodyBuilder::fixed().build());
    colliders.insert_with_parent(
        ColliderBuilder::cuboid(1.0, 0.1).build(),
        ground,
        &mut bodies,
    );
    let a = bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(v(0.0, 0.15))
            .build(),
    );
    colliders.insert_with_parent(ColliderBuilder::ball(0.1).build(), a, &mut bodies);
    let b = bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(v(0.25, 0.15))
            .build(),
    );
    colliders.insert_with_parent(ColliderBuilder::ball(0.1).build(), b, &mut bodies);
    joints.insert(a, b, RevoluteJointBuilder::new().build(), true);
    let mut world = Sets {
        bodies,
        colliders,
        impulse_joints: joints,
        multibody_joints: MultibodyJointSet::new(),
        islands: IslandManager::new(),
        broad_phase: DefaultBroadPhase::new(),
        narrow_phase: NarrowPhase::new(),
    };
    let mut pipeline = PhysicsPipeline::new();
    let mut ccd = CCDSolver::new();
    let params = IntegrationParameters::default();
    for _ in 0..2 {
        world.step(&mut pipeline, &mut ccd, Vector::new(0.0, -9.81), &params);
    }
    pipeline
}

/// The standard basis of the host: 6 functions per joint over the 5 s movement, default width.
pub fn basis() -> Basis<f64, BASIS> {
    match Basis::with_default_width(DURATION_S) {
        Ok(b) => b,
        // DURATION_S = 5 s and BASIS = 6 are valid constants: this branch is unreachable.
        Err(_) => unreachable!("the standard basis is valid"),
    }
}

const ARM_GROUP: Group = Group::GROUP_1;
const OBJECT_GROUP: Group = Group::GROUP_2;

fn v(x: f64, y: f64) -> Vector {
    Vector::new(x as f32, y as f32)
}

/// The Rapier pose of link `i`: its joint's position and absolute angle.
fn link_pose(pose: &scene::ArmPose, i: usize) -> Pose {
    let p = pose.points[i];
    Pose::new(v(p[0], p[1]), pose.angles[i] as f32)
}

impl Scene {
    /// A scene with explicit parameters.
    pub fn with_config(config: SceneConfig) -> Self {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let arm_groups = InteractionGroups::new(ARM_GROUP, OBJECT_GROUP, InteractionTestMode::And);
        let object_groups =
            InteractionGroups::new(OBJECT_GROUP, ARM_GROUP, InteractionTestMode::And);

        // The links are position-controlled: kinematic bodies that Rapier moves exactly to the
        // commanded pose each step (their velocities follow from the pose change), so the arm
        // pushes the cylinder like an ideally stiff position servo. Each link is one compound
        // collider of its parts.
        let rest = scene::ArmPose::new(&[0.0; JOINTS]);
        let mut links = [RigidBodyHandle::invalid(); JOINTS];
        let mut link_colliders = [ColliderHandle::invalid(); JOINTS];
        for i in 0..JOINTS {
            let body = RigidBodyBuilder::kinematic_position_based()
                .pose(link_pose(&rest, i))
                .can_sleep(false)
                .build();
            links[i] = bodies.insert(body);
            let parts: Vec<(Pose, SharedShape)> = scene::ARM_PARTS
                .iter()
                .filter(|p| p.link == i)
                .map(|p| {
                    (
                        Pose::from_translation(v(p.centre[0], p.centre[1])),
                        SharedShape::cuboid(p.half[0] as f32, p.half[1] as f32),
                    )
                })
                .collect();
            let c = ColliderBuilder::compound(parts)
                .collision_groups(arm_groups)
                .friction(scene::CONTACT_FRICTION as f32)
                .build();
            link_colliders[i] = colliders.insert_with_parent(c, links[i], &mut bodies);
        }
        let object = bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(v(config.object_start[0], config.object_start[1]))
                .linvel(v(config.object_velocity[0], config.object_velocity[1]))
                .linear_damping(scene::OBJECT_LINEAR_DAMPING as f32)
                .angular_damping(scene::OBJECT_ANGULAR_DAMPING as f32)
                .can_sleep(false)
                .build(),
        );
        colliders.insert_with_parent(
            ColliderBuilder::ball(scene::OBJECT_RADIUS as f32)
                .mass(scene::OBJECT_MASS as f32)
                .collision_groups(object_groups)
                .friction(scene::CONTACT_FRICTION as f32)
                .build(),
            object,
            &mut bodies,
        );

        let params = IntegrationParameters {
            dt: TICK_S as f32,
            num_solver_iterations: config.solver_iterations.max(1),
            length_unit: scene::LENGTH_UNIT as f32,
            num_internal_stabilization_iterations: scene::STABILIZATION_ITERATIONS,
            ..IntegrationParameters::default()
        };
        let basis = basis();
        Self {
            sets: Sets {
                bodies,
                colliders,
                impulse_joints: ImpulseJointSet::new(),
                multibody_joints: MultibodyJointSet::new(),
                islands: IslandManager::new(),
                // Four leaves at most: the incremental re-balancing of the broad-phase tree costs
                // more than it could save.
                broad_phase: DefaultBroadPhase::with_optimization_strategy(
                    rapier2d::geometry::BvhOptimizationStrategy::None,
                ),
                narrow_phase: NarrowPhase::new(),
            },
            links,
            link_colliders,
            object,
            params,
            basis,
            config,
            levers: scene::lever_arms(),
            recovery: f64::from(params.max_corrective_velocity() * params.dt),
        }
    }

    /// The scene's parameters.
    pub fn config(&self) -> &SceneConfig {
        &self.config
    }

    /// The basis the rollouts evaluate the weights with.
    pub fn basis(&self) -> &Basis<f64, BASIS> {
        &self.basis
    }

    /// The ProMP's joint positions and velocities of weights `w` at phase `z` (`f64`, before the
    /// controller's limiter): positions clamped to the joint limits; a NaN (only possible for absurd
    /// weights, whose sums overflow) becomes 0.
    pub fn targets(&self, w: &SVector<f64, WEIGHTS>, z: f64) -> ([f64; JOINTS], [f64; JOINTS]) {
        let s = reprise_core::promp::evaluate::<f64, JOINTS, BASIS, WEIGHTS>(&self.basis, w, z);
        let mut q = [0.0; JOINTS];
        let mut qd = [0.0; JOINTS];
        for j in 0..JOINTS {
            let (p, v) = (s.position[j], s.velocity[j]);
            q[j] = if p.is_nan() {
                0.0
            } else {
                p.clamp(JOINT_LIMITS[j][0], JOINT_LIMITS[j][1])
            };
            qd[j] = if v.is_nan() { 0.0 } else { v };
        }
        (q, qd)
    }

    /// The joint controller of weights `w`: the firmware's replay of their blob, limited to the robot
    /// profile; `Err` with the blob error's code when the controller cannot represent them.
    ///
    /// # Errors
    /// The code of the [`reprise_core::BlobError`] of a weight beyond `1e6` rad or non-finite in `f32`.
    pub fn controller(&self, w: &SVector<f64, WEIGHTS>) -> Result<Replay<JOINTS, BASIS>, u8> {
        let profile = &PLANAR_PUSHER_F32;
        let weights = crate::io::blob::blob_weights::<JOINTS, BASIS, WEIGHTS>(w);
        let ticks = u16::try_from(TICKS).map_err(|_| 0u8)?;
        let blob = SkillBlob::new(
            self.basis.width() as f32,
            profile.tick_us,
            ticks,
            profile.position_limits,
            profile.max_speed,
            weights,
        )
        .map_err(|e| e.code())?;
        Ok(Replay::new_unchecked(&blob, profile))
    }

    /// Execute `w`, rejecting non-finite weights.
    ///
    /// # Errors
    /// [`RolloutError::NonFiniteWeights`] when a weight is NaN or infinite.
    pub fn try_rollout(&self, w: &SVector<f64, WEIGHTS>) -> Result<Rollout, RolloutError> {
        if let Some(index) = w.iter().position(|x| !x.is_finite()) {
            return Err(RolloutError::NonFiniteWeights { index });
        }
        Ok(self.simulate(w))
    }

    /// Execute `w`. Non-finite weights give a failed rollout ([`Failure::NonFiniteWeights`]) at the
    /// arm's rest pose; nothing in the result is ever NaN.
    pub fn rollout(&self, w: &SVector<f64, WEIGHTS>) -> Rollout {
        match self.try_rollout(w) {
            Ok(r) => r,
            Err(RolloutError::NonFiniteWeights { index }) => {
                self.not_simulated(Failure::NonFiniteWeights { index })
            }
        }
    }

    /// The failed rollout of weights that were not simulated: the arm at its rest pose.
    fn not_simulated(&self, failure: Failure) -> Rollout {
        let state = TickState {
            joints: [0.0; JOINTS],
            effector: scene::tool_point(&[0.0; JOINTS]),
            object: self.config.object_start,
        };
        Rollout {
            object: vec![state.object; DESCRIPTOR_POINTS],
            effector: vec![state.effector; DESCRIPTOR_POINTS],
            ticks: vec![state; TICKS],
            failed: true,
            failure: Some(failure),
            max_tracking_error: 0.0,
            physics_steps: 0,
        }
    }

    /// Execute a batch in parallel (rayon's current pool); results in input order, bit-identical
    /// for any thread count. Each rollout is its own task (`with_max_len(1)`): rollouts differ in
    /// length (the physics step is skipped while nothing can touch the cylinder), so coarser pieces
    /// would leave one thread idle at the end of a batch.
    pub fn rollout_batch(&self, ws: &[SVector<f64, WEIGHTS>]) -> Vec<Rollout> {
        ws.par_iter()
            .with_max_len(1)
            .map(|w| self.rollout(w))
            .collect()
    }

    fn simulate(&self, w: &SVector<f64, WEIGHTS>) -> Rollout {
        PIPELINE.with_borrow_mut(|pipeline| self.simulate_with(pipeline, w))
    }

    /// [`Scene::simulate`] with the given pipeline, which holds only per-step scratch buffers: the
    /// result does not depend on what the pipeline stepped before (tested).
    fn simulate_with(&self, pipeline: &mut PhysicsPipeline, w: &SVector<f64, WEIGHTS>) -> Rollout {
        let mut controller = match self.controller(w) {
            Ok(c) => c,
            Err(code) => return self.not_simulated(Failure::Refused { code }),
        };
        let mut sets = self.sets.clone();
        let mut q = controller.hold().position.map(f64::from);
        let mut pose = scene::ArmPose::new(&q);
        for (i, handle) in self.links.iter().enumerate() {
            if let Some(body) = sets.bodies.get_mut(*handle) {
                body.set_position(link_pose(&pose, i), false);
            }
        }
        let mut ccd = CCDSolver::new();
        let gravity = Vector::ZERO;
        let margin = f64::from(self.params.prediction_distance()) + CONTACT_SAFETY;
        let dt = TICK_S;

        let mut ticks = Vec::with_capacity(TICKS);
        let mut object = Vec::with_capacity(DESCRIPTOR_POINTS);
        let mut effector = Vec::with_capacity(DESCRIPTOR_POINTS);
        let mut failure = None;
        let mut max_err = 0.0f64;
        let mut steps = 0usize;
        let mut cylinder = self.config.object_start;
        let mut speed = f64::hypot(
            self.config.object_velocity[0],
            self.config.object_velocity[1],
        );
        let mut resting = speed == 0.0;
        // Which links take part in the physics: their colliders are enabled and Rapier moves them.
        // The others cannot reach the cylinder within the tick; their Rapier poses lag behind.
        let mut active = [true; JOINTS];
        let mut last = TickState {
            joints: q,
            effector: pose.tool_point(),
            object: cylinder,
        };
        for k in 0..TICKS {
            if failure.is_none() {
                let next = match controller.tick() {
                    Some(sp) => sp.position.map(f64::from),
                    None => q,
                };
                let next_pose = scene::ArmPose::new(&next);
                let sweep = scene::sweep_bounds(&q, &next, &self.levers);
                // How far the cylinder can travel during this tick: its own speed, plus what a push
                // can give it (at most the fastest link's sweep, and Rapier's penetration recovery).
                let pushed = sweep.iter().copied().fold(0.0, f64::max) + self.recovery;
                let travel = if resting { 0.0 } else { speed * dt } + pushed;
                let gaps = pose.gaps(cylinder);
                let near: [bool; JOINTS] = core::array::from_fn(|i| {
                    !self.config.skip_free || gaps[i] <= margin + sweep[i] + travel
                });
                if near.iter().any(|n| *n) || !resting {
                    self.activate(&mut sets, &mut active, &near, &pose);
                    for (i, handle) in self.links.iter().enumerate() {
                        // Only an active link is touched: `get_mut` marks a body as modified,
                        // which costs Rapier a pass over it in the next step.
                        if !active[i] {
                            continue;
                        }
                        if let Some(body) = sets.bodies.get_mut(*handle) {
                            body.set_next_kinematic_position(link_pose(&next_pose, i));
                        }
                    }
                    sets.step(pipeline, &mut ccd, gravity, &self.params);
                    steps += 1;
                    match self.read_object(&sets.bodies) {
                        Some((o, vel, spin)) if scene::on_table(o) => {
                            for (i, handle) in self.links.iter().enumerate() {
                                if let (true, Some(b)) = (active[i], sets.bodies.get(*handle)) {
                                    let (s, c) = next_pose.sin_cos[i];
                                    let r = b.rotation();
                                    // |sin(measured - commanded)|: the kinematic link's pose error
                                    let e = (f64::from(r.sin()) * c - f64::from(r.cos()) * s).abs();
                                    max_err = max_err.max(e);
                                }
                            }
                            cylinder = o;
                            speed = vel;
                            resting = self.config.skip_free
                                && self.settle(&mut sets.bodies, &next_pose, o, vel, spin, margin);
                            if resting {
                                speed = 0.0;
                            }
                        }
                        Some(_) => failure = Some(Failure::OffTable { tick: k }),
                        None => failure = Some(Failure::NonFiniteState { tick: k }),
                    }
                }
                if failure.is_none() {
                    q = next;
                    pose = next_pose;
                    last = TickState {
                        joints: q,
                        effector: pose.tool_point(),
                        object: cylinder,
                    };
                }
            }
            ticks.push(last);
            if (k + 1) % DESCRIPTOR_STRIDE == 0 {
                object.push(last.object);
                effector.push(last.effector);
            }
        }
        Rollout {
            object,
            effector,
            ticks,
            failed: failure.is_some(),
            failure,
            max_tracking_error: max_err,
            physics_steps: steps,
        }
    }

    /// Bring the links' participation in line with `near`: a link joining the physics is first put
    /// at its current pose `pose`, then its body and collider are enabled; a link leaving it has both
    /// disabled, so Rapier's step skips it (and it is no longer moved).
    fn activate(
        &self,
        sets: &mut Sets,
        active: &mut [bool; JOINTS],
        near: &[bool; JOINTS],
        pose: &scene::ArmPose,
    ) {
        for i in 0..JOINTS {
            if active[i] == near[i] {
                continue;
            }
            if let Some(body) = sets.bodies.get_mut(self.links[i]) {
                if near[i] {
                    body.set_position(link_pose(pose, i), false);
                }
                body.set_enabled(near[i]);
            }
            if let Some(c) = sets.colliders.get_mut(self.link_colliders[i]) {
                c.set_enabled(near[i]);
            }
            active[i] = near[i];
        }
    }

    /// After a step: put a slow cylinder that no part of the arm at `pose` can reach to rest, so
    /// that the following ticks may skip the physics step. Returns whether it now rests.
    fn settle(
        &self,
        bodies: &mut RigidBodySet,
        pose: &scene::ArmPose,
        cylinder: [f64; 2],
        speed: f64,
        spin: f64,
        margin: f64,
    ) -> bool {
        if speed >= REST_SPEED || spin.abs() >= REST_SPIN {
            return false;
        }
        if pose.gaps(cylinder).iter().any(|g| *g <= margin) {
            return false;
        }
        if let (true, Some(body)) = (speed != 0.0 || spin != 0.0, bodies.get_mut(self.object)) {
            body.set_linvel(Vector::ZERO, false);
            body.set_angvel(0.0, false);
        }
        true
    }

    /// The cylinder's centre, speed and spin after a step; `None` if non-finite.
    fn read_object(&self, bodies: &RigidBodySet) -> Option<([f64; 2], f64, f64)> {
        let b = bodies.get(self.object)?;
        let o = b.translation();
        let object = [f64::from(o.x), f64::from(o.y)];
        let speed = f64::from(b.linvel().length());
        let spin = f64::from(b.angvel());
        (object.iter().all(|x| x.is_finite()) && speed.is_finite() && spin.is_finite())
            .then_some((object, speed, spin))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scene with the cylinder at the datasets' start, `sim::dataset::OBJECT_START`, written out:
    /// `sim::dataset` sits above this module (docs/architecture.md), so its tests may not import it.
    fn test_scene() -> Scene {
        Scene::with_config(SceneConfig {
            object_start: [0.0, 0.65],
            object_velocity: [0.0, 0.0],
            solver_iterations: scene::SOLVER_ITERATIONS,
            skip_free: true,
        })
    }

    /// The cylinder's state is read only when its position, speed and spin are all finite: each
    /// one alone, made non-finite, makes the state non-finite (`Failure::NonFiniteState`). After a
    /// Rapier step a non-finite velocity already shows in the position, so no rollout test can
    /// tell the three apart; this one sets them on the bodies directly.
    #[test]
    fn each_non_finite_part_of_the_cylinders_state_is_refused_alone() {
        let scene = test_scene();
        let read = |edit: &dyn Fn(&mut RigidBody)| {
            let mut bodies = scene.sets.bodies.clone();
            edit(bodies.get_mut(scene.object).unwrap());
            scene.read_object(&bodies)
        };
        let (o, speed, spin) = read(&|_| {}).unwrap();
        assert_eq!(o, scene.config.object_start.map(|x| f64::from(x as f32)));
        assert_eq!((speed, spin), (0.0, 0.0));
        for bad in [f32::NAN, f32::INFINITY] {
            let x = read(&|b| b.set_translation(Vector::new(bad, 0.5), false));
            let y = read(&|b| b.set_translation(Vector::new(0.5, bad), false));
            let v = read(&|b| b.set_linvel(Vector::new(bad, 0.0), false));
            let w = read(&|b| b.set_angvel(bad, false));
            assert_eq!([x, y, v, w], [None; 4], "{bad}");
        }
        let moving = read(&|b| {
            b.set_linvel(Vector::new(0.3, 0.4), false);
            b.set_angvel(-2.0, false);
        });
        let (_, speed, spin) = moving.unwrap();
        assert!((speed - 0.5).abs() < 1e-6 && spin == -2.0, "{speed} {spin}");
    }

    /// Every rollout on a thread reuses the thread's pipeline, so what the pipeline stepped before
    /// must not change a rollout: each sweep here, run on a pipeline that has stepped the others
    /// (and through the thread's own one, `rollout`), equals the same sweep on a fresh pipeline, bit
    /// for bit. The sweeps swing the arm across the cylinder (straight ahead of the base at
    /// `q = 0`), so the contact and solver buffers are in use; at least three push it.
    #[test]
    fn a_used_pipeline_gives_a_fresh_pipelines_rollout() {
        let scene = test_scene();
        // Joint-major weights: joint 0 ramps from `from` to `to` over its basis, joint 1 holds
        // `elbow`.
        let sweep = |from: f64, to: f64, elbow: f64| -> SVector<f64, WEIGHTS> {
            SVector::from_fn(|i, _| match i / BASIS {
                0 => from + (to - from) * (i % BASIS) as f64 / (BASIS - 1) as f64,
                1 => elbow,
                _ => 0.0,
            })
        };
        let sweeps = [
            sweep(0.9, -0.9, 0.0),
            sweep(-1.0, 0.8, 0.3),
            sweep(1.2, 0.9, 0.0),
            sweep(0.8, -0.5, -0.2),
            sweep(0.9, -0.9, 0.0),
        ];
        let mut used = warmed_pipeline();
        let mut pushed = 0;
        for w in &sweeps {
            let fresh = scene.simulate_with(&mut PhysicsPipeline::new(), w);
            let reused = scene.simulate_with(&mut used, w);
            let thread = scene.rollout(w);
            assert!(!fresh.failed, "{:?}", fresh.failure);
            assert_eq!(reused.digest(), fresh.digest());
            assert_eq!(thread.digest(), fresh.digest());
            assert_eq!(reused.physics_steps, fresh.physics_steps);
            let end = fresh.object[DESCRIPTOR_POINTS - 1];
            let start = scene.config.object_start;
            if f64::hypot(end[0] - start[0], end[1] - start[1]) > 0.01 {
                pushed += 1;
            }
        }
        assert!(pushed >= 3, "only {pushed} sweeps pushed the cylinder");
    }

    /// `settle` puts a slow cylinder out of the arm's reach to rest: its velocity *and* its spin
    /// become exactly zero, also when only one of them was non-zero (the guard that skips an
    /// already resting cylinder must not skip those).
    #[test]
    fn settling_zeroes_a_lone_slow_velocity_or_spin() {
        let scene = test_scene();
        let margin = f64::from(scene.params.prediction_distance()) + CONTACT_SAFETY;
        let cylinder = scene.config.object_start;
        let pose = [[std::f64::consts::PI, 0.0, 0.0], [0.0; 3], [-1.5, 0.0, 0.0]]
            .iter()
            .map(scene::ArmPose::new)
            .find(|p| p.gaps(cylinder).iter().all(|g| *g > margin))
            .expect("a pose out of the cylinder's reach");
        for (v, w) in [(0.5 * REST_SPEED, 0.0f32), (0.0, 0.5 * REST_SPIN as f32)] {
            let mut bodies = scene.sets.bodies.clone();
            let b = bodies.get_mut(scene.object).unwrap();
            b.set_linvel(Vector::new(v as f32, 0.0), false);
            b.set_angvel(w, false);
            let (speed, spin) = (f64::from(b.linvel().length()), f64::from(b.angvel()));
            assert!(scene.settle(&mut bodies, &pose, cylinder, speed, spin, margin));
            let b = bodies.get(scene.object).unwrap();
            assert_eq!(
                (b.linvel(), b.angvel()),
                (Vector::ZERO, 0.0),
                "from {v} m/s, {w} rad/s"
            );
        }
    }
}
