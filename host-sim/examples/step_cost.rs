//! The fixed cost of one Rapier step on the smallest worlds a pusher rollout steps: a lone cylinder
//! sliding on the table (`ball`), and the gripper as one kinematic compound collider pushing it
//! (`push`). Count instructions with callgrind (repeatable, unlike wall time on a shared machine):
//!
//! ```text
//! cargo build --release -p reprise-sim --example step_cost
//! valgrind --tool=callgrind --toggle-collect='step_cost::run' target/release/examples/step_cost push 1100
//! valgrind --tool=callgrind --toggle-collect='step_cost::run' target/release/examples/step_cost push 100
//! ```
//!
//! The difference of the two totals over 1000 is the cost of one step (`docs/simulation.md` records
//! it per Rapier release: it is why the workspace pins rapier2d 0.34). Prints the cylinder's final
//! height, so that a run that stopped pushing is noticed.

use rapier2d::prelude::*;

/// The gripper's parts (palm bar, palm, two fingers) relative to its body, as in the scene.
fn gripper() -> Collider {
    ColliderBuilder::compound(vec![
        (
            Pose::from_translation(Vector::new(0.0, 0.0)),
            SharedShape::cuboid(0.1, 0.02),
        ),
        (
            Pose::from_translation(Vector::new(0.0, 0.02)),
            SharedShape::cuboid(0.01, 0.06),
        ),
        (
            Pose::from_translation(Vector::new(0.05, 0.05)),
            SharedShape::cuboid(0.04, 0.006),
        ),
        (
            Pose::from_translation(Vector::new(-0.05, 0.05)),
            SharedShape::cuboid(0.04, 0.006),
        ),
    ])
    .build()
}

/// `steps` steps of the world `kind`; returns the cylinder's final height (m).
#[inline(never)]
fn run(kind: &str, steps: usize) -> f32 {
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let cylinder = bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(0.0, 0.65))
            .linvel(Vector::new(0.0, 0.1))
            .linear_damping(3.0)
            .can_sleep(false)
            .build(),
    );
    colliders.insert_with_parent(ColliderBuilder::ball(0.04).build(), cylinder, &mut bodies);
    let pusher = (kind == "push").then(|| {
        let body = bodies.insert(
            RigidBodyBuilder::kinematic_position_based()
                .translation(Vector::new(0.0, 0.5895))
                .can_sleep(false)
                .build(),
        );
        colliders.insert_with_parent(gripper(), body, &mut bodies);
        body
    });
    let params = IntegrationParameters {
        dt: 0.004,
        num_solver_iterations: 1,
        length_unit: 0.1,
        num_internal_stabilization_iterations: 0,
        ..IntegrationParameters::default()
    };
    let mut islands = IslandManager::new();
    let mut broad_phase = DefaultBroadPhase::default();
    let mut narrow_phase = NarrowPhase::new();
    let mut impulse_joints = ImpulseJointSet::new();
    let mut multibody_joints = MultibodyJointSet::new();
    let mut ccd = CCDSolver::new();
    let mut pipeline = PhysicsPipeline::new();
    for _ in 0..steps {
        if let Some(body) = pusher.and_then(|h| bodies.get_mut(h)) {
            let mut pose = *body.position();
            pose.translation.x += 0.0001;
            pose.translation.y += 0.0003;
            body.set_next_kinematic_position(pose);
        }
        pipeline.step(
            Vector::ZERO,
            &params,
            &mut islands,
            &mut broad_phase,
            &mut narrow_phase,
            &mut bodies,
            &mut colliders,
            &mut impulse_joints,
            &mut multibody_joints,
            &mut ccd,
            &(),
            &(),
        );
    }
    bodies.get(cylinder).map_or(f32::NAN, |b| b.translation().y)
}

fn main() {
    let kind = std::env::args().nth(1).unwrap_or_else(|| "push".into());
    let steps = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000);
    println!(
        "{kind}: cylinder at y = {} m after {steps} steps",
        run(&kind, steps)
    );
}
