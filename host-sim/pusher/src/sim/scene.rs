//! The planar pusher: geometry, masses, limits and solver settings of the Rapier scene, with the
//! arm's forward and inverse kinematics.
//!
//! Top-down 2-D, zero gravity. A fixed base at the origin carries three revolute joints; link 3 ends in
//! an open two-finger gripper that never closes. A dynamic disc (the cylinder) slides on the table,
//! its table friction modelled by linear and angular damping. Every value lives here once and is
//! described in `docs/simulation.md`.
//!
//! **Joint convention.** `q1` is measured from the `+y` axis (counter-clockwise positive), `q2` and `q3`
//! relative to the previous link, so the absolute link angles are `theta1 = pi/2 + q1`,
//! `theta2 = theta1 + q2`, `theta3 = theta2 + q3`. The *end effector* `e` is the tool point: the centre
//! of the palm's inner face, at distance [`LINK_LENGTHS`]`[2]` from joint 3 along link 3. The cylinder
//! sits between the fingers in front of it, so `||e - o|| >= OBJECT_RADIUS` whenever it is held.

use crate::JOINTS;

/// Link lengths (m): joint 1 → joint 2, joint 2 → joint 3, joint 3 → tool point (palm face).
pub const LINK_LENGTHS: [f64; JOINTS] = [0.45, 0.45, 0.20];
/// Width of links 1 and 2 and of link 3's bar (m).
pub const LINK_WIDTH: f64 = 0.04;
/// Joint limits `[min, max]` (rad): the robot profile's ([`reprise_core::PLANAR_PUSHER`]). The
/// simulated arm is commanded by the controller's own replay, which limits every setpoint to the
/// profile's range, speed and acceleration (`sim::rollout`).
pub const JOINT_LIMITS: [[f64; 2]; JOINTS] = reprise_core::PLANAR_PUSHER.position_limits;
/// Cylinder (disc) radius (m).
pub const OBJECT_RADIUS: f64 = 0.04;
/// Cylinder mass (kg).
pub const OBJECT_MASS: f64 = 0.3;
/// Table friction on the cylinder as linear damping (1/s): a free slide decays with time constant 1/3 s.
pub const OBJECT_LINEAR_DAMPING: f64 = 3.0;
/// Table friction on the cylinder's spin as angular damping (1/s).
pub const OBJECT_ANGULAR_DAMPING: f64 = 3.0;
/// Contact friction coefficient between the gripper and the cylinder.
pub const CONTACT_FRICTION: f64 = 0.3;
/// Palm thickness (m), behind the tool point.
pub const PALM_THICKNESS: f64 = 0.012;
/// Finger length (m), in front of the palm face.
pub const FINGER_LENGTH: f64 = 0.075;
/// Finger thickness (m).
pub const FINGER_THICKNESS: f64 = 0.012;
/// Clearance (m) between the held cylinder and each finger: the inner gap is `2 (r + clearance)`.
pub const GRIPPER_CLEARANCE: f64 = 0.008;
/// Inner gap between the two open fingers (m).
pub const GRIPPER_GAP: f64 = 2.0 * (OBJECT_RADIUS + GRIPPER_CLEARANCE);
/// Distance from the tool point to the centre of a cylinder resting against the palm (m), plus 5 mm.
pub const HOLD_DISTANCE: f64 = OBJECT_RADIUS + 0.005;
/// Rapier solver iterations per step (the main cost knob, see `docs/simulation.md`).
pub const SOLVER_ITERATIONS: usize = 1;
/// Rapier internal stabilisation iterations per step: 0 (the default 1 costs ≈ 0.2 ms per rollout and
/// changed neither tracking nor pushing measurably here).
pub const STABILIZATION_ITERATIONS: usize = 0;
/// Rapier length unit (m): contact slop and prediction distances scale with it.
pub const LENGTH_UNIT: f64 = 0.1;
/// The table: the cylinder must stay inside `x in [-TABLE_X, TABLE_X]`, `y in [TABLE_Y[0], TABLE_Y[1]]`.
pub const TABLE_X: f64 = 1.5;
/// The table's `y` range (m).
pub const TABLE_Y: [f64; 2] = [-0.5, 1.5];
/// Longest distance between two points on the table (m): bounds every per-point distance.
pub const TABLE_DIAGONAL: f64 = 3.605_551_275_463_989; // sqrt(3^2 + 2^2)

/// The arm's reach: the tool point is at most this far from the base (m).
pub const REACH: f64 = LINK_LENGTHS[0] + LINK_LENGTHS[1] + LINK_LENGTHS[2];

/// Whether a point lies on the table.
pub fn on_table(p: [f64; 2]) -> bool {
    p[0].abs() <= TABLE_X && p[1] >= TABLE_Y[0] && p[1] <= TABLE_Y[1]
}

/// Absolute link angles `theta_i` of a joint configuration.
pub fn link_angles(q: &[f64; JOINTS]) -> [f64; JOINTS] {
    let t1 = core::f64::consts::FRAC_PI_2 + q[0];
    let t2 = t1 + q[1];
    [t1, t2, t2 + q[2]]
}

/// Forward kinematics: the base, the three joints' successors and the tool point, `[p0, p1, p2, e]`,
/// where `p0` is the base (joint 1), `p1` joint 2, `p2` joint 3 and `e` the tool point.
pub fn forward(q: &[f64; JOINTS]) -> [[f64; 2]; 4] {
    ArmPose::new(q).points
}

/// The tool point (end effector) of a joint configuration.
pub fn tool_point(q: &[f64; JOINTS]) -> [f64; 2] {
    forward(q)[3]
}

/// Which way the elbow (joint 2) bends in [`inverse`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Elbow {
    /// `q2 >= 0`.
    Positive,
    /// `q2 <= 0`.
    Negative,
}

/// Inverse kinematics: the joint angles that put the tool point at `p` with link 3 pointing along
/// `phi` (absolute angle, rad). Returns `None` when the wrist point is out of reach.
///
/// The wrist `w = p - L3 (cos phi, sin phi)` is solved as a two-link arm (law of cosines); `q3` takes the
/// remaining angle. Angles are wrapped to `(-pi, pi]`; use [`unwrap_near`] to keep a path continuous.
pub fn inverse(p: [f64; 2], phi: f64, elbow: Elbow) -> Option<[f64; JOINTS]> {
    let [l1, l2, l3] = LINK_LENGTHS;
    let w = [p[0] - l3 * phi.cos(), p[1] - l3 * phi.sin()];
    let d2 = w[0] * w[0] + w[1] * w[1];
    let c2 = (d2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    if !(-1.0..=1.0).contains(&c2) {
        return None;
    }
    let mut q2 = c2.acos();
    if elbow == Elbow::Negative {
        q2 = -q2;
    }
    let t1 = w[1].atan2(w[0]) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
    let q1 = wrap(t1 - core::f64::consts::FRAC_PI_2);
    let q3 = wrap(phi - t1 - q2);
    Some([q1, q2, q3])
}

/// Wrap an angle to `(-pi, pi]`.
pub fn wrap(a: f64) -> f64 {
    let tau = core::f64::consts::TAU;
    let r = a - tau * (a / tau).round();
    if r <= -core::f64::consts::PI {
        r + tau
    } else {
        r
    }
}

/// `a` shifted by a multiple of `2 pi` to lie within `pi` of `reference`.
pub fn unwrap_near(a: f64, reference: f64) -> f64 {
    reference + wrap(a - reference)
}

/// Whether a configuration respects [`JOINT_LIMITS`].
pub fn within_limits(q: &[f64; JOINTS]) -> bool {
    q.iter()
        .zip(JOINT_LIMITS.iter())
        .all(|(v, [lo, hi])| *v >= *lo && *v <= *hi)
}

/// One rectangular part of the arm, in the frame of its link (origin at the link's joint, `x`
/// along the link).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmPart {
    /// The link carrying the part (0, 1, 2).
    pub link: usize,
    /// Half extents along the link's `x` and `y` (m).
    pub half: [f64; 2],
    /// Centre in the link's frame (m).
    pub centre: [f64; 2],
}

/// The arm's collision shapes: the bars of links 1 and 2 (joint to joint), and link 3's bar, palm
/// and two fingers. Rapier's colliders (one compound collider per link) and the contact-gap bound
/// ([`ArmPose::gaps`]) both use this list.
pub const ARM_PARTS: [ArmPart; 6] = {
    let l = LINK_LENGTHS;
    let bar_len = l[2] - PALM_THICKNESS;
    let palm_half_w = GRIPPER_GAP / 2.0 + FINGER_THICKNESS;
    let finger_y = GRIPPER_GAP / 2.0 + FINGER_THICKNESS / 2.0;
    let hw = LINK_WIDTH / 2.0;
    [
        ArmPart {
            link: 0,
            half: [l[0] / 2.0, hw],
            centre: [l[0] / 2.0, 0.0],
        },
        ArmPart {
            link: 1,
            half: [l[1] / 2.0, hw],
            centre: [l[1] / 2.0, 0.0],
        },
        ArmPart {
            link: 2,
            half: [bar_len / 2.0, hw],
            centre: [bar_len / 2.0, 0.0],
        },
        ArmPart {
            link: 2,
            half: [PALM_THICKNESS / 2.0, palm_half_w],
            centre: [l[2] - PALM_THICKNESS / 2.0, 0.0],
        },
        ArmPart {
            link: 2,
            half: [FINGER_LENGTH / 2.0, FINGER_THICKNESS / 2.0],
            centre: [l[2] + FINGER_LENGTH / 2.0, finger_y],
        },
        ArmPart {
            link: 2,
            half: [FINGER_LENGTH / 2.0, FINGER_THICKNESS / 2.0],
            centre: [l[2] + FINGER_LENGTH / 2.0, -finger_y],
        },
    ]
};

/// The arm's pose at one configuration: the joints' positions and the links' absolute angles with
/// their sines and cosines, computed once and shared by the Rapier poses, the tool point and the
/// contact-gap bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmPose {
    /// `[p0, p1, p2, e]`: the base (joint 1), joints 2 and 3, and the tool point (as [`forward`]).
    pub points: [[f64; 2]; 4],
    /// Absolute link angles `theta_i` (as [`link_angles`]).
    pub angles: [f64; JOINTS],
    /// `(sin theta_i, cos theta_i)`.
    pub sin_cos: [(f64, f64); JOINTS],
}

impl ArmPose {
    /// The pose of configuration `q` (bit-identical to [`forward`] and [`link_angles`]).
    pub fn new(q: &[f64; JOINTS]) -> Self {
        let angles = link_angles(q);
        let sin_cos = angles.map(f64::sin_cos);
        let mut points = [[0.0; 2]; 4];
        for i in 0..JOINTS {
            let (s, c) = sin_cos[i];
            points[i + 1] = [
                points[i][0] + LINK_LENGTHS[i] * c,
                points[i][1] + LINK_LENGTHS[i] * s,
            ];
        }
        Self {
            points,
            angles,
            sin_cos,
        }
    }

    /// The tool point (end effector).
    pub fn tool_point(&self) -> [f64; 2] {
        self.points[3]
    }

    /// For each link, the smallest distance (m) between its parts and the surface of the cylinder
    /// centred at `object`; negative when they overlap. Exact for the boxes of [`ARM_PARTS`].
    pub fn gaps(&self, object: [f64; 2]) -> [f64; JOINTS] {
        let mut best = [f64::INFINITY; JOINTS];
        for part in &ARM_PARTS {
            let (s, c) = self.sin_cos[part.link];
            let origin = self.points[part.link];
            // the cylinder centre in the part's frame
            let rel = [object[0] - origin[0], object[1] - origin[1]];
            let local = [
                c * rel[0] + s * rel[1] - part.centre[0],
                -s * rel[0] + c * rel[1] - part.centre[1],
            ];
            let out = [
                (local[0].abs() - part.half[0]).max(0.0),
                (local[1].abs() - part.half[1]).max(0.0),
            ];
            let d = if out[0] > 0.0 || out[1] > 0.0 {
                (out[0] * out[0] + out[1] * out[1]).sqrt()
            } else {
                // inside the box: minus the depth to its nearest face
                -(part.half[0] - local[0].abs()).min(part.half[1] - local[1].abs())
            };
            best[part.link] = best[part.link].min(d - OBJECT_RADIUS);
        }
        best
    }
}

/// `R[i][j]`: the largest distance from joint `j` to any point of link `i`'s parts (m, 0 for
/// `j > i`): the link lengths from joint `j` to link `i`'s joint plus the part's farthest corner from
/// that joint, whatever the configuration (triangle inequality).
pub fn lever_arms() -> [[f64; JOINTS]; JOINTS] {
    let mut r = [[0.0f64; JOINTS]; JOINTS];
    for part in &ARM_PARTS {
        let x = part.centre[0].abs() + part.half[0];
        let y = part.centre[1].abs() + part.half[1];
        let corner = (x * x + y * y).sqrt();
        for j in 0..=part.link {
            let links: f64 = LINK_LENGTHS[j..part.link].iter().sum();
            r[part.link][j] = r[part.link][j].max(links + corner);
        }
    }
    r
}

/// For each link, an upper bound (m) of how far any of its points travels while the joints move
/// from `from` to `to` along a straight line in joint space: `sum_j |to_j - from_j| R[i][j]` (a point
/// at distance `rho` from joint `j` moves at most `rho |dq_j|` when joint `j` turns by `dq_j`); `levers`
/// from [`lever_arms`].
pub fn sweep_bounds(
    from: &[f64; JOINTS],
    to: &[f64; JOINTS],
    levers: &[[f64; JOINTS]; JOINTS],
) -> [f64; JOINTS] {
    let mut out = [0.0; JOINTS];
    for (i, o) in out.iter_mut().enumerate() {
        for j in 0..=i {
            *o += (to[j] - from[j]).abs() * levers[i][j];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_inverts_forward() {
        for (p, phi) in [([0.1, 0.6], 1.2), ([-0.3, 0.7], 3.0), ([0.4, 0.5], -0.3)] {
            for elbow in [Elbow::Positive, Elbow::Negative] {
                let q = inverse(p, phi, elbow).unwrap();
                let e = tool_point(&q);
                assert!((e[0] - p[0]).abs() < 1e-12 && (e[1] - p[1]).abs() < 1e-12);
                let th = link_angles(&q);
                assert!(wrap(th[2] - phi).abs() < 1e-12);
            }
        }
        assert!(inverse([2.0, 0.0], 0.0, Elbow::Positive).is_none());
    }

    #[test]
    fn table_diagonal_matches_table() {
        let dx = 2.0 * TABLE_X;
        let dy = TABLE_Y[1] - TABLE_Y[0];
        assert!(((dx * dx + dy * dy).sqrt() - TABLE_DIAGONAL).abs() < 1e-12);
    }
}
