//! Rollouts: execute a weight vector in the Rapier scene and record what happened.
//!
//! A [`Scene`] holds a prepared Rapier world for one dataset (arm at rest, cylinder at the dataset's
//! start). Each rollout clones the world's sets (a few microseconds), places the arm at the movement's
//! start pose `q(0)` with its start velocity, and runs [`TICKS`] control ticks of [`TICK_S`]: at tick
//! `k` (`k = 0 … TICKS-1`) the joint motors get the ProMP mean position and velocity at phase
//! `z = (k + 1) / TICKS` — the state to reach at the end of that tick — then the world takes one step of
//! `TICK_S`. After the step the joint angles, tool point and cylinder centre are read and recorded.
//!
//! The descriptor-rate samples [`Rollout::object`] and [`Rollout::effector`] are the states after
//! ticks `(i + 1) DESCRIPTOR_STRIDE - 1`, `i = 0 … DESCRIPTOR_POINTS-1`, so the last one is the final
//! state at `t = 5 s`.
//!
//! A non-finite state or a cylinder off the table ends the rollout as failed ([`Failure`]); the
//! remaining samples repeat the last finite state, so no NaN ever reaches the learner.
//! [`Scene::rollout_batch`] runs rollouts in parallel with rayon; each one is independent and
//! deterministic, so results are bit-identical for any thread count and returned in input order.
//!
//! This module knows nothing of datasets: the scene of a dataset (`Scene::new`,
//! `SceneConfig::for_dataset`) is made in [`crate::sim::dataset`].

use crate::sim::scene::{self, JOINT_LIMITS};
use crate::{
    BASIS, DESCRIPTOR_POINTS, DESCRIPTOR_STRIDE, DURATION_S, JOINTS, TICK_S, TICKS, WEIGHTS,
};
use nalgebra::SVector;
use rapier2d::prelude::*;
use rayon::prelude::*;
use reprise_core::Basis;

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
}

impl core::fmt::Display for Failure {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NonFiniteWeights { index } => write!(f, "weight {index} is not finite"),
            Self::NonFiniteState { tick } => {
                write!(f, "physics blow-up (non-finite state) at tick {tick}")
            }
            Self::OffTable { tick } => write!(f, "cylinder left the table at tick {tick}"),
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
    /// Largest `|q_measured - q_target|` over joints and simulated ticks (rad).
    pub max_tracking_error: f64,
    /// Root-mean-square tracking error over joints and simulated ticks (rad).
    pub rms_tracking_error: f64,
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

/// 64-bit FNV-1a over little-endian words.
#[derive(Debug, Clone, Copy)]
pub struct Fnv(u64);

impl Fnv {
    /// The FNV offset basis.
    pub fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    /// Mix in one 64-bit word, byte by byte.
    pub fn add(&mut self, word: u64) {
        for b in word.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// The digest.
    pub fn finish(&self) -> u64 {
        self.0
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
    soft_bodies: SoftBodySet,
}

/// A prepared world for a dataset: clone-per-rollout, thread-safe to share.
#[derive(Clone)]
pub struct Scene {
    sets: Sets,
    links: [RigidBodyHandle; JOINTS],
    object: RigidBodyHandle,
    joints: [ImpulseJointHandle; JOINTS],
    params: IntegrationParameters,
    basis: Basis<f64, BASIS>,
    config: SceneConfig,
}

/// The standard basis of every rollout: `Basis::<f64, 6>::with_default_width(DURATION_S)`.
pub fn basis() -> Basis<f64, BASIS> {
    match Basis::<f64, BASIS>::with_default_width(DURATION_S) {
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

impl Scene {
    /// A scene with explicit parameters.
    pub fn with_config(config: SceneConfig) -> Self {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut impulse_joints = ImpulseJointSet::new();
        let arm_groups = InteractionGroups::new(ARM_GROUP, OBJECT_GROUP, InteractionTestMode::And);
        let object_groups =
            InteractionGroups::new(OBJECT_GROUP, ARM_GROUP, InteractionTestMode::And);

        // The base is rotated by pi/2 so that q1 = 0 points along +y and every joint angle stays
        // inside (-pi, pi], where Rapier measures revolute angles.
        let base = bodies.insert(RigidBodyBuilder::fixed().rotation(core::f32::consts::FRAC_PI_2));
        let q0 = [0.0; JOINTS];
        let pts = scene::forward(&q0);
        let th = scene::link_angles(&q0);
        let mut links = [base; JOINTS];
        for i in 0..JOINTS {
            let body = RigidBodyBuilder::dynamic()
                .translation(v(pts[i][0], pts[i][1]))
                .rotation(th[i] as f32)
                .can_sleep(false)
                .build();
            links[i] = bodies.insert(body);
        }
        let l = scene::LINK_LENGTHS;
        let hw = (scene::LINK_WIDTH / 2.0) as f32;
        // Links 1 and 2: one bar each, from joint to joint.
        for i in 0..2 {
            let c = ColliderBuilder::cuboid((l[i] / 2.0) as f32, hw)
                .translation(v(l[i] / 2.0, 0.0))
                .mass(scene::LINK_MASSES[i] as f32)
                .collision_groups(arm_groups)
                .friction(scene::CONTACT_FRICTION as f32)
                .build();
            colliders.insert_with_parent(c, links[i], &mut bodies);
        }
        // Link 3: bar, palm and two fingers; the masses add up to LINK_MASSES[2].
        let m3 = scene::LINK_MASSES[2];
        let bar_len = l[2] - scene::PALM_THICKNESS;
        let palm_half_w = scene::GRIPPER_GAP / 2.0 + scene::FINGER_THICKNESS;
        let finger_y = scene::GRIPPER_GAP / 2.0 + scene::FINGER_THICKNESS / 2.0;
        let parts = [
            // (half extents, centre, mass share)
            (
                [bar_len / 2.0, scene::LINK_WIDTH / 2.0],
                [bar_len / 2.0, 0.0],
                0.5,
            ),
            (
                [scene::PALM_THICKNESS / 2.0, palm_half_w],
                [l[2] - scene::PALM_THICKNESS / 2.0, 0.0],
                0.2,
            ),
            (
                [scene::FINGER_LENGTH / 2.0, scene::FINGER_THICKNESS / 2.0],
                [l[2] + scene::FINGER_LENGTH / 2.0, finger_y],
                0.15,
            ),
            (
                [scene::FINGER_LENGTH / 2.0, scene::FINGER_THICKNESS / 2.0],
                [l[2] + scene::FINGER_LENGTH / 2.0, -finger_y],
                0.15,
            ),
        ];
        for (half, centre, share) in parts {
            let c = ColliderBuilder::cuboid(half[0] as f32, half[1] as f32)
                .translation(v(centre[0], centre[1]))
                .mass((m3 * share) as f32)
                .collision_groups(arm_groups)
                .friction(scene::CONTACT_FRICTION as f32)
                .build();
            colliders.insert_with_parent(c, links[2], &mut bodies);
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

        let mut joints = [ImpulseJointHandle::invalid(); JOINTS];
        let mut parent = base;
        let mut anchor = 0.0;
        for i in 0..JOINTS {
            let joint = RevoluteJointBuilder::new()
                .local_anchor1(v(anchor, 0.0))
                .local_anchor2(v(0.0, 0.0))
                .contacts_enabled(false)
                .limits([JOINT_LIMITS[i][0] as f32, JOINT_LIMITS[i][1] as f32])
                .motor(
                    0.0,
                    0.0,
                    scene::MOTOR_STIFFNESS as f32,
                    scene::MOTOR_DAMPING as f32,
                )
                .build();
            joints[i] = impulse_joints.insert(parent, links[i], joint, true);
            parent = links[i];
            anchor = l[i];
        }

        let params = IntegrationParameters {
            dt: TICK_S as f32,
            num_solver_iterations: config.solver_iterations.max(1),
            length_unit: scene::LENGTH_UNIT as f32,
            num_internal_stabilization_iterations: scene::STABILIZATION_ITERATIONS,
            ..IntegrationParameters::default()
        };
        Self {
            sets: Sets {
                bodies,
                colliders,
                impulse_joints,
                multibody_joints: MultibodyJointSet::new(),
                islands: IslandManager::new(),
                broad_phase: DefaultBroadPhase::default(),
                narrow_phase: NarrowPhase::new(),
                soft_bodies: SoftBodySet::new(),
            },
            links,
            object,
            joints,
            params,
            basis: basis(),
            config,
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

    /// The joint targets `(q, qdot)` of weights `w` at phase `z`: positions clamped to the joint
    /// limits, velocities (the feed-forward) to `±MAX_JOINT_SPEED`; a non-finite value (only
    /// possible for absurd weights, whose sums overflow) becomes 0.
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
            qd[j] = if v.is_nan() {
                0.0
            } else {
                v.clamp(-scene::MAX_JOINT_SPEED, scene::MAX_JOINT_SPEED)
            };
        }
        (q, qd)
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
                    failure: Some(Failure::NonFiniteWeights { index }),
                    max_tracking_error: 0.0,
                    rms_tracking_error: 0.0,
                }
            }
        }
    }

    /// Execute a batch in parallel (rayon's current pool); results in input order, bit-identical
    /// for any thread count.
    pub fn rollout_batch(&self, ws: &[SVector<f64, WEIGHTS>]) -> Vec<Rollout> {
        ws.par_iter().map(|w| self.rollout(w)).collect()
    }

    fn simulate(&self, w: &SVector<f64, WEIGHTS>) -> Rollout {
        let mut sets = self.sets.clone();
        let (q0, qd0) = self.targets(w, 0.0);
        self.place_arm(&mut sets.bodies, &q0, &qd0);
        let mut pipeline = PhysicsPipeline::new();
        let mut ccd = CCDSolver::new();
        let gravity = Vector::ZERO;

        let mut ticks = Vec::with_capacity(TICKS);
        let mut object = Vec::with_capacity(DESCRIPTOR_POINTS);
        let mut effector = Vec::with_capacity(DESCRIPTOR_POINTS);
        let mut failure = None;
        let mut max_err = 0.0f64;
        let mut sum_sq = 0.0f64;
        let mut simulated = 0usize;
        let mut last = TickState {
            joints: q0,
            effector: scene::tool_point(&q0),
            object: self.config.object_start,
        };
        for k in 0..TICKS {
            if failure.is_none() {
                let z = (k + 1) as f64 / TICKS as f64;
                let (q, qd) = self.targets(w, z);
                for j in 0..JOINTS {
                    if let Some(joint) = sets.impulse_joints.get_mut(self.joints[j], false) {
                        joint.data.set_motor(
                            JointAxis::AngX,
                            q[j] as f32,
                            qd[j] as f32,
                            scene::MOTOR_STIFFNESS as f32,
                            scene::MOTOR_DAMPING as f32,
                        );
                    }
                }
                pipeline.step(
                    gravity,
                    &self.params,
                    &mut sets.islands,
                    &mut sets.broad_phase,
                    &mut sets.narrow_phase,
                    &mut sets.bodies,
                    &mut sets.colliders,
                    &mut sets.impulse_joints,
                    &mut sets.multibody_joints,
                    &mut sets.soft_bodies,
                    &mut ccd,
                    &(),
                    &(),
                );
                match self.read_state(&sets.bodies, &q) {
                    Some(state) => {
                        if !scene::on_table(state.object) {
                            failure = Some(Failure::OffTable { tick: k });
                        } else {
                            for (measured, target) in state.joints.iter().zip(&q) {
                                let e = (measured - target).abs();
                                max_err = max_err.max(e);
                                sum_sq += e * e;
                            }
                            simulated += 1;
                            last = state;
                        }
                    }
                    None => failure = Some(Failure::NonFiniteState { tick: k }),
                }
            }
            ticks.push(last);
            if (k + 1) % DESCRIPTOR_STRIDE == 0 {
                object.push(last.object);
                effector.push(last.effector);
            }
        }
        let rms = if simulated > 0 {
            (sum_sq / (simulated * JOINTS) as f64).sqrt()
        } else {
            0.0
        };
        Rollout {
            object,
            effector,
            ticks,
            failed: failure.is_some(),
            failure,
            max_tracking_error: max_err,
            rms_tracking_error: rms,
        }
    }

    /// Put the links at the pose `q` moving with joint velocities `qd`.
    fn place_arm(&self, bodies: &mut RigidBodySet, q: &[f64; JOINTS], qd: &[f64; JOINTS]) {
        let pts = scene::forward(q);
        let th = scene::link_angles(q);
        let mut omega = 0.0;
        let mut origin_vel = [0.0f64; 2];
        for i in 0..JOINTS {
            omega += qd[i];
            if let Some(body) = bodies.get_mut(self.links[i]) {
                body.set_position(Pose::new(v(pts[i][0], pts[i][1]), th[i] as f32), false);
                let com = body.local_center_of_mass();
                let (s, c) = th[i].sin_cos();
                let r = [
                    c * com.x as f64 - s * com.y as f64,
                    s * com.x as f64 + c * com.y as f64,
                ];
                let vel = [origin_vel[0] - omega * r[1], origin_vel[1] + omega * r[0]];
                body.set_linvel(v(vel[0], vel[1]), false);
                body.set_angvel(omega as f32, false);
            }
            let l = scene::LINK_LENGTHS[i];
            origin_vel = [
                origin_vel[0] - omega * l * th[i].sin(),
                origin_vel[1] + omega * l * th[i].cos(),
            ];
        }
    }

    /// Joint angles (unwrapped near the targets), tool point and cylinder; `None` if non-finite.
    fn read_state(&self, bodies: &RigidBodySet, targets: &[f64; JOINTS]) -> Option<TickState> {
        let mut th = [0.0f64; JOINTS];
        let mut tip = [0.0f64; 2];
        for (i, (angle, handle)) in th.iter_mut().zip(&self.links).enumerate() {
            let b = bodies.get(*handle)?;
            let a = b.rotation().angle() as f64;
            *angle = a;
            if i == JOINTS - 1 {
                let p = b.translation();
                let l = scene::LINK_LENGTHS[i];
                tip = [p.x as f64 + l * a.cos(), p.y as f64 + l * a.sin()];
            }
        }
        let mut joints = [0.0; JOINTS];
        let mut prev = core::f64::consts::FRAC_PI_2;
        for i in 0..JOINTS {
            joints[i] = scene::unwrap_near(th[i] - prev, targets[i]);
            prev = th[i];
        }
        let o = bodies.get(self.object)?.translation();
        let object = [o.x as f64, o.y as f64];
        let ok = joints
            .iter()
            .chain(tip.iter())
            .chain(object.iter())
            .all(|x| x.is_finite());
        ok.then_some(TickState {
            joints,
            effector: tip,
            object,
        })
    }
}
