//! Robot description files: what a controller knows of its robot, as data.
//!
//! A file names the joints with their position range, largest speed and acceleration, the control
//! tick, the longest movement and the shape of the robot's skills (basis functions per joint and
//! their width). It reads into a [`Robot`], checked against the core's own rules: the limits
//! [`RobotProfile::is_valid`] requires, a width the blob format takes (`blob::MIN_WIDTH` to
//! `blob::MAX_WIDTH`), 1 to [`MAX_JOINTS`] joints and 2 to [`MAX_BASIS`] basis functions. Every
//! refusal names the file's field (and the joint).
//!
//! ```toml
//! name = "single-axis"
//! tick_us = 1000          # the control tick (us)
//! max_ticks = 30000       # the longest movement accepted (ticks)
//! range_tolerance = 0.0   # rad a mean movement may leave the range (then clamped)
//!
//! [skill]
//! basis_per_joint = 10
//! width = 0.111111        # phase units
//!
//! [[joint]]
//! name = "axis"
//! position = [-3.14159, 3.14159]  # rad
//! max_speed = 4.0                 # rad/s
//! max_acceleration = 20.0         # rad/s^2
//! ```
//!
//! The shipped robots are in `host-sim/robots/`: the simulation's planar pusher (equal to
//! [`reprise_core::PLANAR_PUSHER`]), a 7-joint arm with the Panda's published limits and a single
//! axis. [`Robot::c_profile`] writes a robot as the C initialiser of the C interface's
//! `reprise_profile_t` (`core/capi`).

pub mod examples;

/// Call the const-generic function `$f::<J, B>(args…)` for the runtime shape `joints` x `basis`:
/// `Some(result)` for every shape of 1 to [`MAX_JOINTS`] joints and 4 to [`MAX_BASIS`] basis
/// functions per joint, `None` for any other. The one dispatch from a robot file's shape to the
/// core's fixed-size types.
///
/// With `weights:` before the shape it calls `$f::<J, B, D>(args…)` with `D = J B`, the third
/// parameter of the core's ProMP types (`ProMp<T, J, B, D>`), which stable Rust cannot compute
/// from `J` and `B` inside a generic function.
///
/// ```
/// fn weights<const J: usize, const B: usize>(scale: usize) -> usize { J * B * scale }
/// assert_eq!(reprise_robot::by_shape!(7, 8, weights(2)), Some(112));
/// assert_eq!(reprise_robot::by_shape!(9, 8, weights(2)), None);
/// assert_eq!(reprise_robot::by_shape!(3, 3, weights(2)), None);
/// fn shape<const J: usize, const B: usize, const D: usize>() -> [usize; 3] { [J, B, D] }
/// assert_eq!(reprise_robot::by_shape!(weights: 3, 6, shape()), Some([3, 6, 18]));
/// assert_eq!(reprise_robot::by_shape!(weights: 8, 16, shape()), Some([8, 16, 128]));
/// assert_eq!(reprise_robot::by_shape!(weights: 0, 6, shape()), None);
/// ```
#[macro_export]
macro_rules! by_shape {
    (weights: $joints:expr, $basis:expr, $f:ident ( $($arg:expr),* $(,)? )) => {
        $crate::by_shape!(@joints [jbd] $joints, $basis, $f, ($($arg),*))
    };
    ($joints:expr, $basis:expr, $f:ident ( $($arg:expr),* $(,)? )) => {
        $crate::by_shape!(@joints [jb] $joints, $basis, $f, ($($arg),*))
    };
    (@joints [$m:ident] $joints:expr, $basis:expr, $f:ident, $args:tt) => {
        match $joints {
            1 => $crate::by_shape!(@basis [$m] 1, $basis, $f, $args),
            2 => $crate::by_shape!(@basis [$m] 2, $basis, $f, $args),
            3 => $crate::by_shape!(@basis [$m] 3, $basis, $f, $args),
            4 => $crate::by_shape!(@basis [$m] 4, $basis, $f, $args),
            5 => $crate::by_shape!(@basis [$m] 5, $basis, $f, $args),
            6 => $crate::by_shape!(@basis [$m] 6, $basis, $f, $args),
            7 => $crate::by_shape!(@basis [$m] 7, $basis, $f, $args),
            8 => $crate::by_shape!(@basis [$m] 8, $basis, $f, $args),
            _ => None,
        }
    };
    (@basis [$m:ident] $j:literal, $basis:expr, $f:ident, $args:tt) => {
        match $basis {
            4 => Some($crate::by_shape!(@call [$m] $j, 4, $f, $args)),
            5 => Some($crate::by_shape!(@call [$m] $j, 5, $f, $args)),
            6 => Some($crate::by_shape!(@call [$m] $j, 6, $f, $args)),
            7 => Some($crate::by_shape!(@call [$m] $j, 7, $f, $args)),
            8 => Some($crate::by_shape!(@call [$m] $j, 8, $f, $args)),
            9 => Some($crate::by_shape!(@call [$m] $j, 9, $f, $args)),
            10 => Some($crate::by_shape!(@call [$m] $j, 10, $f, $args)),
            11 => Some($crate::by_shape!(@call [$m] $j, 11, $f, $args)),
            12 => Some($crate::by_shape!(@call [$m] $j, 12, $f, $args)),
            13 => Some($crate::by_shape!(@call [$m] $j, 13, $f, $args)),
            14 => Some($crate::by_shape!(@call [$m] $j, 14, $f, $args)),
            15 => Some($crate::by_shape!(@call [$m] $j, 15, $f, $args)),
            16 => Some($crate::by_shape!(@call [$m] $j, 16, $f, $args)),
            _ => None,
        }
    };
    (@call [jb] $j:literal, $b:literal, $f:ident, ($($arg:expr),*)) => {
        $f::<$j, $b>($($arg),*)
    };
    (@call [jbd] $j:literal, $b:literal, $f:ident, ($($arg:expr),*)) => {
        $f::<$j, $b, { $j * $b }>($($arg),*)
    };
}

use reprise_core::blob::{self, SkillBlob};
use reprise_core::{Basis, RobotProfile};
use serde::Deserialize;
use std::fmt::Write as _;
use std::path::Path;

/// The most joints a robot file may name (the C interface's `REPRISE_MAX_JOINTS`).
pub const MAX_JOINTS: usize = 8;
/// The most basis functions per joint (the C interface's `REPRISE_MAX_BASIS`).
pub const MAX_BASIS: usize = 16;
/// The largest robot file read (bytes).
pub const MAX_FILE_BYTES: u64 = 64 << 10;

/// How a skill's shape differs from a robot's ([`Robot::shape_difference`]): the skill's value and
/// the robot's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShapeDifference {
    /// The number of joints.
    Joints {
        /// The skill's.
        skill: usize,
        /// The robot's.
        robot: usize,
    },
    /// The basis functions per joint.
    Basis {
        /// The skill's.
        skill: usize,
        /// The robot's.
        robot: usize,
    },
    /// The basis width (phase units).
    Width {
        /// The skill's.
        skill: f64,
        /// The robot's.
        robot: f64,
    },
}

/// Why a robot file is refused.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// The file cannot be read.
    #[error("cannot read robot file {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not a regular file, or too large.
    #[error("robot file {path}: {why}")]
    NotAFile {
        /// The file.
        path: String,
        /// Why.
        why: String,
    },
    /// The file is not TOML of the expected fields.
    #[error("robot file {path}: {message}")]
    Syntax {
        /// The file.
        path: String,
        /// The parser's message (with line and column).
        message: String,
    },
    /// A value is out of its range.
    #[error("robot file {path}: {field}: {why}")]
    Invalid {
        /// The file.
        path: String,
        /// The field, e.g. `joint[2].max_speed`.
        field: String,
        /// What is wrong, with the value and the bound.
        why: String,
    },
    /// The robot has another number of joints than the code asks for.
    #[error("robot file {path} names {joints} joints; {expected} are expected here")]
    Joints {
        /// The file.
        path: String,
        /// Joints in the file.
        joints: usize,
        /// Joints expected.
        expected: usize,
    },
}

/// One joint.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Joint {
    /// Its name.
    pub name: String,
    /// `[min, max]` position (rad).
    pub position: [f64; 2],
    /// Largest speed (rad/s).
    pub max_speed: f64,
    /// Largest acceleration (rad/s²).
    pub max_acceleration: f64,
}

/// The shape of the robot's skills.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkillShape {
    /// Basis functions per joint.
    pub basis_per_joint: usize,
    /// Basis width `h` (phase units).
    pub width: f64,
}

/// A robot description.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    /// Its name.
    pub name: String,
    /// The control tick (us).
    pub tick_us: u16,
    /// The longest movement accepted (ticks).
    pub max_ticks: u16,
    /// How far (rad) a mean movement may leave the range and still be accepted.
    pub range_tolerance: f64,
    /// The skill shape.
    pub skill: SkillShape,
    /// The joints, in order.
    #[serde(rename = "joint")]
    pub joints: Vec<Joint>,
}

impl Robot {
    /// Read and check a robot file.
    ///
    /// # Errors
    /// A file that is not a regular file or larger than [`MAX_FILE_BYTES`], not TOML of the
    /// fields above, or with a value out of range ([`Robot::validate`]).
    pub fn read(path: &Path) -> Result<Self, RobotError> {
        let name = path.display().to_string();
        let read = |source| RobotError::Read {
            path: name.clone(),
            source,
        };
        let meta = std::fs::metadata(path).map_err(read)?;
        if !meta.is_file() {
            return Err(RobotError::NotAFile {
                path: name,
                why: "not a regular file".into(),
            });
        }
        if meta.len() > MAX_FILE_BYTES {
            return Err(RobotError::NotAFile {
                path: name,
                why: format!("{} bytes, more than the {MAX_FILE_BYTES} read", meta.len()),
            });
        }
        let text = std::fs::read_to_string(path).map_err(read)?;
        Self::parse(&text, &name)
    }

    /// Parse and check the text of a robot file; `path` names it in errors.
    ///
    /// # Errors
    /// As [`Robot::read`].
    pub fn parse(text: &str, path: &str) -> Result<Self, RobotError> {
        let robot: Self = toml::from_str(text).map_err(|e| RobotError::Syntax {
            path: path.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        robot.validate(path)?;
        Ok(robot)
    }

    /// Check every value: 1 to [`MAX_JOINTS`] joints, 2 to [`MAX_BASIS`] basis functions, a width
    /// the blob format takes, finite limits with `min < max`, positive speeds, accelerations the
    /// limiter can realise in `f32` ([`RobotProfile::is_valid`]), a non-negative tolerance, a
    /// non-zero tick and tick count.
    ///
    /// # Errors
    /// The first value out of range, naming its field.
    pub fn validate(&self, path: &str) -> Result<(), RobotError> {
        let bad = |field: String, why: String| RobotError::Invalid {
            path: path.to_string(),
            field,
            why,
        };
        if !(1..=MAX_JOINTS).contains(&self.joints.len()) {
            return Err(bad(
                "joint".into(),
                format!(
                    "{} joints given; 1 to {MAX_JOINTS} are supported",
                    self.joints.len()
                ),
            ));
        }
        let b = self.skill.basis_per_joint;
        if !(2..=MAX_BASIS).contains(&b) {
            return Err(bad(
                "skill.basis_per_joint".into(),
                format!("{b}; 2 to {MAX_BASIS} are supported"),
            ));
        }
        let w = self.skill.width;
        let (lo, hi) = (f64::from(blob::MIN_WIDTH), f64::from(blob::MAX_WIDTH));
        if !(w.is_finite() && (lo..=hi).contains(&w)) {
            return Err(bad(
                "skill.width".into(),
                format!("{w}; the blob format takes {lo} to {hi}"),
            ));
        }
        if self.tick_us == 0 {
            return Err(bad(
                "tick_us".into(),
                "0; a tick must be at least 1 us".into(),
            ));
        }
        if self.max_ticks == 0 {
            return Err(bad(
                "max_ticks".into(),
                "0; a movement has at least one tick".into(),
            ));
        }
        if !(self.range_tolerance.is_finite() && self.range_tolerance >= 0.0) {
            return Err(bad(
                "range_tolerance".into(),
                format!("{}; must be finite and at least 0", self.range_tolerance),
            ));
        }
        let dt = f64::from(self.tick_us) * 1e-6;
        for (i, j) in self.joints.iter().enumerate() {
            let field = |f: &str| format!("joint[{i}] ({}).{f}", j.name);
            let [min, max] = j.position;
            if !(min.is_finite() && max.is_finite() && min < max) {
                return Err(bad(
                    field("position"),
                    format!("[{min}, {max}]; must be finite with min < max"),
                ));
            }
            if !(j.max_speed.is_finite() && j.max_speed > 0.0) {
                return Err(bad(
                    field("max_speed"),
                    format!("{}; must be finite and positive", j.max_speed),
                ));
            }
            // The limiter's premise (`RobotProfile::is_valid`): one tick's acceleration at least
            // four f32 rounding steps of a position in the range.
            let floor = 4.0 * f64::from(f32::EPSILON) * min.abs().max(max.abs()) / (dt * dt);
            if !(j.max_acceleration.is_finite() && j.max_acceleration >= floor) {
                return Err(bad(
                    field("max_acceleration"),
                    format!(
                        "{}; must be finite and at least {floor:.3e} rad/s^2 at a {} us tick (f32 \
                         positions cannot realise a smaller change of speed per tick)",
                        j.max_acceleration, self.tick_us
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The robot's profile for code built for `J` joints.
    ///
    /// # Errors
    /// [`RobotError::Joints`] when the robot has another number of joints; an invalid profile
    /// (which [`Robot::validate`] already refuses).
    pub fn profile<const J: usize>(&self, path: &str) -> Result<RobotProfile<f64, J>, RobotError> {
        if self.joints.len() != J {
            return Err(RobotError::Joints {
                path: path.to_string(),
                joints: self.joints.len(),
                expected: J,
            });
        }
        let mut p = RobotProfile {
            position_limits: [[0.0; 2]; J],
            max_speed: [0.0; J],
            max_acceleration: [0.0; J],
            range_tolerance: self.range_tolerance,
            tick_us: self.tick_us,
            max_ticks: self.max_ticks,
        };
        for (j, joint) in self.joints.iter().enumerate() {
            p.position_limits[j] = joint.position;
            p.max_speed[j] = joint.max_speed;
            p.max_acceleration[j] = joint.max_acceleration;
        }
        if !p.to_f32().is_valid() {
            return Err(RobotError::Invalid {
                path: path.to_string(),
                field: "joint".into(),
                why: "the limits do not make a valid profile in f32".into(),
            });
        }
        Ok(p)
    }

    /// A bring-up movement for the robot, as a blob of `J` joints and `B` basis functions: every
    /// joint swings about the middle of its range and back to its start, over `ticks` ticks, by a
    /// quarter of its half-range times `amplitude` (0 to 1), the weights those of a sine over the
    /// basis centres. A first test of a controller's wiring, well inside every limit for the
    /// shipped robots at `amplitude` 1 and their default durations.
    ///
    /// # Errors
    /// Another number of joints or basis functions than `J` and `B`, or values the blob format
    /// refuses.
    pub fn exercise_blob<const J: usize, const B: usize>(
        &self,
        ticks: u16,
        amplitude: f64,
        path: &str,
    ) -> Result<SkillBlob<J, B>, RobotError> {
        let profile = self.profile::<J>(path)?.to_f32();
        if self.skill.basis_per_joint != B {
            return Err(RobotError::Invalid {
                path: path.to_string(),
                field: "skill.basis_per_joint".into(),
                why: format!("{}; {B} are expected here", self.skill.basis_per_joint),
            });
        }
        let mut weights = [[0.0f32; B]; J];
        for (j, (row, joint)) in weights.iter_mut().zip(&self.joints).enumerate() {
            let [min, max] = joint.position;
            let (mid, half) = (0.5 * (min + max), 0.5 * (max - min));
            // Neighbouring joints swing in opposite senses, so the arm does not fold one way.
            let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
            for (b, w) in row.iter_mut().enumerate() {
                let c = b as f64 / (B - 1) as f64;
                *w = (mid + sign * 0.25 * half * amplitude * (std::f64::consts::TAU * c).sin())
                    as f32;
            }
        }
        SkillBlob::new(
            self.skill.width as f32,
            self.tick_us,
            ticks,
            profile.position_limits,
            profile.max_speed,
            weights,
        )
        .map_err(|e| RobotError::Invalid {
            path: path.to_string(),
            field: "skill".into(),
            why: format!("the bring-up blob is refused: {e}"),
        })
    }

    /// The first way a skill of `joints` joints and `basis` basis functions per joint of width
    /// `width` differs from the robot's skill shape, in that order; `None` when it is the robot's.
    pub fn shape_difference(
        &self,
        joints: usize,
        basis: usize,
        width: f64,
    ) -> Option<ShapeDifference> {
        if joints != self.joints.len() {
            Some(ShapeDifference::Joints {
                skill: joints,
                robot: self.joints.len(),
            })
        } else if basis != self.skill.basis_per_joint {
            Some(ShapeDifference::Basis {
                skill: basis,
                robot: self.skill.basis_per_joint,
            })
        } else if width != self.skill.width {
            Some(ShapeDifference::Width {
                skill: width,
                robot: self.skill.width,
            })
        } else {
            None
        }
    }

    /// The basis of the robot's skills for a movement of `duration_s` seconds.
    ///
    /// # Errors
    /// A basis the core refuses (a duration that is not finite and positive).
    pub fn basis<const B: usize>(
        &self,
        duration_s: f64,
    ) -> Result<Basis<f64, B>, reprise_core::BasisError> {
        Basis::new(self.skill.width, duration_s)
    }

    /// The robot as a Rust constant expression of type `reprise_core::RobotProfile<f32, J>` (`J`
    /// its joints), every limit rounded to `f32` as [`RobotProfile::to_f32`] rounds it: what the
    /// Rust firmware example compiles in for a robot file (`firmware-example/build.rs`).
    pub fn rust_profile(&self) -> String {
        let list =
            |f: &dyn Fn(&Joint) -> String| self.joints.iter().map(f).collect::<Vec<_>>().join(", ");
        format!(
            "RobotProfile {{\n    \
             position_limits: [{}],\n    \
             max_speed: [{}],\n    \
             max_acceleration: [{}],\n    \
             range_tolerance: {},\n    \
             tick_us: {},\n    \
             max_ticks: {},\n\
             }}",
            list(&|j| format!(
                "[{}, {}]",
                rust_float(j.position[0]),
                rust_float(j.position[1])
            )),
            list(&|j| rust_float(j.max_speed)),
            list(&|j| rust_float(j.max_acceleration)),
            rust_float(self.range_tolerance),
            self.tick_us,
            self.max_ticks
        )
    }

    /// The robot as the C initialiser of a `reprise_profile_t` (`core/capi/include/reprise.h`),
    /// every limit rounded to `f32` as the core's [`RobotProfile::to_f32`] rounds it.
    pub fn c_profile(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "{{");
        let _ = writeln!(s, "    .joints = {},", self.joints.len());
        let _ = writeln!(s, "    .tick_us = {},", self.tick_us);
        let _ = writeln!(s, "    .max_ticks = {},", self.max_ticks);
        let _ = writeln!(
            s,
            "    .range_tolerance = {},",
            c_float(self.range_tolerance)
        );
        let _ = writeln!(s, "    .limits = {{");
        for j in &self.joints {
            let _ = writeln!(
                s,
                "        {{ {}, {}, {}, {} }}, /* {} */",
                c_float(j.position[0]),
                c_float(j.position[1]),
                c_float(j.max_speed),
                c_float(j.max_acceleration),
                j.name
            );
        }
        let _ = write!(s, "    }},\n}}");
        s
    }
}

/// `x` rounded to `f32`, written as a Rust `f32` literal that reads back to the same bits (the
/// shortest round-trip form, with a `.0` where it has no point or exponent).
fn rust_float(x: f64) -> String {
    let f = x as f32;
    let mut s = format!("{f:?}");
    if !s.contains(['.', 'e']) {
        s.push_str(".0");
    }
    s
}

/// `x` rounded to `f32`, written as a C `float` literal that reads back to the same bits (Rust's
/// shortest round-trip form, with a `.0` where it has no point or exponent).
fn c_float(x: f64) -> String {
    let f = x as f32;
    let mut s = format!("{f:?}");
    if !s.contains(['.', 'e', 'i', 'N']) {
        s.push_str(".0");
    }
    s.push('f');
    s
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    const AXIS: &str = r#"
name = "axis"
tick_us = 1000
max_ticks = 100
range_tolerance = 0.0
[skill]
basis_per_joint = 4
width = 0.3
[[joint]]
name = "a"
position = [-1.0, 1.0]
max_speed = 2.0
max_acceleration = 10.0
"#;

    #[test]
    fn a_valid_file_reads_and_gives_its_profile() {
        let r = Robot::parse(AXIS, "axis.toml").unwrap();
        let p = r.profile::<1>("axis.toml").unwrap();
        assert_eq!(p.position_limits, [[-1.0, 1.0]]);
        assert_eq!((p.tick_us, p.max_ticks), (1000, 100));
        let err = r.profile::<3>("axis.toml").unwrap_err().to_string();
        assert!(err.contains("names 1 joints; 3 are expected"), "{err}");
    }

    /// Each bad value is refused, naming its field and the value.
    #[test]
    fn bad_values_are_refused_naming_the_field() {
        for (from, to, field) in [
            (
                "basis_per_joint = 4",
                "basis_per_joint = 17",
                "skill.basis_per_joint: 17",
            ),
            (
                "basis_per_joint = 4",
                "basis_per_joint = 1",
                "skill.basis_per_joint: 1",
            ),
            ("width = 0.3", "width = 0.01", "skill.width: 0.01"),
            ("tick_us = 1000", "tick_us = 0", "tick_us: 0"),
            ("max_ticks = 100", "max_ticks = 0", "max_ticks: 0"),
            (
                "range_tolerance = 0.0",
                "range_tolerance = -1.0",
                "range_tolerance: -1",
            ),
            (
                "[-1.0, 1.0]",
                "[1.0, -1.0]",
                "joint[0] (a).position: [1, -1]",
            ),
            (
                "max_speed = 2.0",
                "max_speed = 0.0",
                "joint[0] (a).max_speed: 0",
            ),
            (
                "max_acceleration = 10.0",
                "max_acceleration = 1e-9",
                "joint[0] (a).max_acceleration: 0.000000001",
            ),
            (
                "max_speed = 2.0",
                "max_speed = nan",
                "joint[0] (a).max_speed: NaN",
            ),
        ] {
            let text = AXIS.replace(from, to);
            assert_ne!(text, AXIS, "{from}");
            let err = Robot::parse(&text, "r.toml").unwrap_err().to_string();
            assert!(err.contains(field), "{from} -> {to}: {err}");
        }
        let err = Robot::parse(&AXIS.replace("tick_us", "tick_ms"), "r.toml")
            .unwrap_err()
            .to_string();
        assert!(err.contains("tick_ms") && err.contains("line"), "{err}");
        let none = AXIS.split("[[joint]]").next().unwrap();
        let err = Robot::parse(none, "r.toml").unwrap_err().to_string();
        assert!(err.contains("joint"), "{err}");
        let joint = format!("[[joint]]{}", AXIS.split_once("[[joint]]").unwrap().1);
        let eight = format!("{none}{}", joint.repeat(8));
        assert_eq!(Robot::parse(&eight, "r.toml").unwrap().joints.len(), 8);
        let err = Robot::parse(&format!("{eight}{joint}"), "r.toml")
            .unwrap_err()
            .to_string();
        assert!(err.contains("9 joints given; 1 to 8"), "{err}");
    }

    /// The C literal of a limit reads back to the `f32` the core uses.
    #[test]
    fn c_floats_read_back_to_the_f32_bits() {
        for x in [0.05, -2.8973, 3.0, 1e-9, 2.175, 0.0, 20.0] {
            let s = c_float(x);
            let back: f32 = s.trim_end_matches('f').parse().unwrap();
            assert_eq!(back.to_bits(), (x as f32).to_bits(), "{s}");
            assert!(s.ends_with('f') && s.contains(['.', 'e']), "{s}");
        }
    }
}
