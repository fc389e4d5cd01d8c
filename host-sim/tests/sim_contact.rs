//! The contact bounds that let a rollout leave links (and whole steps) out of the physics: the
//! analytic arm-to-cylinder gap equals parry's distance query, the sweep bound holds along the
//! joint-space path, and rollouts that skip agree with the reference that steps everything.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use proptest::prelude::*;
use rapier2d::parry;
use rapier2d::prelude::*;
use reprise_core::Rng;
use reprise_sim::sim::dataset::{self, Dataset};
use reprise_sim::sim::rollout::{Scene, SceneConfig};
use reprise_sim::sim::scene::{self, ARM_PARTS, ArmPose, JOINT_LIMITS, OBJECT_RADIUS};
use reprise_sim::{DESCRIPTOR_POINTS, JOINTS};

#[path = "../../core/src/testing.rs"]
mod testing;

/// 256 cases from a fixed seed (`REPRISE_PROPTEST_SEED` runs fresh ones).
fn config(seed: u32) -> ProptestConfig {
    testing::seeded(256, u64::from(seed))
}

fn q_strategy() -> impl Strategy<Value = [f64; JOINTS]> {
    (
        JOINT_LIMITS[0][0]..JOINT_LIMITS[0][1],
        JOINT_LIMITS[1][0]..JOINT_LIMITS[1][1],
        JOINT_LIMITS[2][0]..JOINT_LIMITS[2][1],
    )
        .prop_map(|(a, b, c)| [a, b, c])
}

/// parry's distance between link `i`'s boxes (at `pose`) and the cylinder at `o`, in f64.
fn parry_gap(pose: &ArmPose, i: usize, o: [f64; 2]) -> f64 {
    let ball = parry::shape::Ball::new(OBJECT_RADIUS as f32);
    let ball_pose = Pose::from_translation(Vector::new(o[0] as f32, o[1] as f32));
    let mut best = f64::INFINITY;
    for part in ARM_PARTS.iter().filter(|p| p.link == i) {
        let (s, c) = pose.sin_cos[i];
        let origin = pose.points[i];
        let centre = [
            origin[0] + c * part.centre[0] - s * part.centre[1],
            origin[1] + s * part.centre[0] + c * part.centre[1],
        ];
        let cuboid =
            parry::shape::Cuboid::new(Vector::new(part.half[0] as f32, part.half[1] as f32));
        let box_pose = Pose::new(
            Vector::new(centre[0] as f32, centre[1] as f32),
            pose.angles[i] as f32,
        );
        let d = parry::query::distance(&box_pose, &cuboid, &ball_pose, &ball).unwrap();
        best = best.min(f64::from(d));
    }
    best
}

proptest! {
    #![proptest_config(config(11))]

    /// Outside contact, the analytic gap is parry's distance (up to f32 rounding); in contact both
    /// say so.
    #[test]
    fn gap_equals_parry_distance(q in q_strategy(), ox in -1.2f64..1.2, oy in -0.4f64..1.2) {
        let pose = ArmPose::new(&q);
        let gaps = pose.gaps([ox, oy]);
        for (i, gap) in gaps.iter().enumerate() {
            let reference = parry_gap(&pose, i, [ox, oy]);
            if reference > 1e-4 {
                prop_assert!((gap - reference).abs() < 2e-5, "link {i}: {gap} vs parry {reference}");
            } else {
                prop_assert!(*gap < 2e-5, "link {i}: {gap} but parry says contact");
            }
        }
    }

    /// No point of a link moves farther than its sweep bound while the joints move along the
    /// straight joint-space line of one tick (checked at 64 intermediate configurations, on the
    /// corners of every part, which bound the motion of the whole box).
    #[test]
    fn sweep_bound_holds_along_the_tick(from in q_strategy(), dq in proptest::array::uniform3(-0.09f64..0.09)) {
        let to = [from[0] + dq[0], from[1] + dq[1], from[2] + dq[2]];
        let bounds = scene::sweep_bounds(&from, &to, &scene::lever_arms());
        let corners = |q: &[f64; JOINTS]| -> Vec<(usize, [f64; 2])> {
            let pose = ArmPose::new(q);
            let mut out = Vec::new();
            for part in &ARM_PARTS {
                let (s, c) = pose.sin_cos[part.link];
                let o = pose.points[part.link];
                for (sx, sy) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
                    let x = part.centre[0] + sx * part.half[0];
                    let y = part.centre[1] + sy * part.half[1];
                    out.push((part.link, [o[0] + c * x - s * y, o[1] + s * x + c * y]));
                }
            }
            out
        };
        let start = corners(&from);
        for n in 1..=64 {
            let t = f64::from(n) / 64.0;
            let q = [from[0] + t * dq[0], from[1] + t * dq[1], from[2] + t * dq[2]];
            for ((link, p0), (_, p)) in start.iter().zip(corners(&q)) {
                let moved = ((p[0] - p0[0]).powi(2) + (p[1] - p0[1]).powi(2)).sqrt();
                prop_assert!(moved <= bounds[*link] + 1e-12, "link {link}: moved {moved} > bound {}", bounds[*link]);
            }
        }
    }
}

/// Rollouts that leave free links and free steps out agree with the reference that steps every
/// link every tick, for every library skill of both datasets and perturbations of them (the wild
/// ones often miss the cylinder). What may differ is the rest rule: a free cylinder slower than
/// `REST_SPEED` stops at once instead of sliding at most `REST_SPEED / damping` = 0.33 mm further.
/// So the executed cylinder paths agree within 0.5 mm for the skills and moderate perturbations, and
/// within 2 mm for wild samples (a cylinder put to rest can be hit again later), while the skipping
/// rollouts run fewer physics steps.
#[test]
fn skipping_agrees_with_stepping_everything() {
    let mut rng = Rng::from_seed(0x5C1B);
    let rest_slide = reprise_sim::sim::rollout::REST_SPEED / scene::OBJECT_LINEAR_DAMPING;
    assert!(rest_slide < 0.5e-3);
    for d in Dataset::ALL {
        let lib = dataset::library_ref(d).unwrap();
        let fast = Scene::new(d);
        let reference = Scene::with_config(SceneConfig {
            skip_free: false,
            ..SceneConfig::for_dataset(d)
        });
        let (mut steps_fast, mut steps_ref) = (0, 0);
        for skill in lib {
            for (sigma, tolerance) in [(0.0, 0.5e-3), (0.05, 0.5e-3), (0.3, 2e-3)] {
                let mut w = *skill.promp.mean();
                for x in w.iter_mut() {
                    *x += sigma * rng.gaussian();
                }
                let a = fast.rollout(&w);
                let b = reference.rollout(&w);
                assert_eq!(a.failed, b.failed, "{d}: failure differs");
                assert_eq!(b.physics_steps, reprise_sim::TICKS);
                steps_fast += a.physics_steps;
                steps_ref += b.physics_steps;
                let worst = (0..DESCRIPTOR_POINTS)
                    .map(|i| {
                        ((a.object[i][0] - b.object[i][0]).powi(2)
                            + (a.object[i][1] - b.object[i][1]).powi(2))
                        .sqrt()
                    })
                    .fold(0.0, f64::max);
                assert!(
                    worst <= tolerance,
                    "{d}, perturbation {sigma}: the cylinder paths differ by {worst} m"
                );
            }
        }
        assert!(
            steps_fast < steps_ref,
            "{d}: {steps_fast} steps vs {steps_ref}"
        );
    }
}
