//! The shipped robots as examples for a firmware: each robot file with a blob and the digest the
//! host's replay gives for it (`reprise_core::tick::digest`, the code of `reprise replay
//! --digest`), and the C source that compiles both into a C firmware (`firmware-example/c`,
//! whose `robot_data.h` declares it). `cargo xtask qemu` and the host C test
//! (`tests/tests/c_interface.rs`) run every example.
//!
//! | robot file | shape | blob |
//! |---|---|---|
//! | `planar-pusher.toml` | 3 x 6 | the committed `firmware-example/skill.bin` (a learned skill) |
//! | `panda-7dof.toml` | 7 x 8 | [`Robot::exercise_blob`], 3000 ticks (3 s) |
//! | `single-axis.toml` | 1 x 10 | [`Robot::exercise_blob`], 2000 ticks (2 s) |

use crate::{Robot, RobotError};
use reprise_core::blob::{self, SkillBlob, encoded_len};
use reprise_core::{Fnv1a64, SetpointSink, SubTicks, tick};
use std::fmt::Write as _;
use std::path::Path;

/// The digests of [`examples`] in their order (pusher, 7-joint arm, single axis): what the host's
/// replay, the Rust firmware and the C firmware print for them (`cargo xtask qemu` and `cargo xtask
/// qemu-c` check their firmware against these; a test checks the host's).
pub const PINNED_DIGESTS: [&str; 3] = ["281900f54d02d97b", "3e2f0e12963fcf9c", "e99761b5f5f4dec5"];

/// The sub-tick digests of [`examples`] in their order ([`Example::subtick_digest`], at
/// [`SUBTICK_RATE`]): what the host's `SubTicks` and the C firmware's inner loop print for them
/// (`cargo xtask qemu-c` checks its firmware against these; a test checks the host's).
pub const PINNED_SUBTICK_DIGESTS: [&str; 3] =
    ["5e23513e48f33c20", "8163121eb03a5bf7", "15ddfaf6b50a7a38"];

/// One robot and a blob for it.
#[derive(Debug, Clone)]
pub struct Example {
    /// The robot.
    pub robot: Robot,
    /// The blob's bytes.
    pub blob: Vec<u8>,
    /// The host replay's digest of the blob under the robot's profile.
    pub digest: u64,
    /// `J x B`, as `REPRISE_SHAPES` names it.
    pub shape: String,
    /// The digest of the movement's sub-tick setpoints at [`SUBTICK_RATE`] per tick
    /// ([`reprise_core::SubTicks`]), what the C interface's sub-tick calls must give.
    pub subtick_digest: u64,
}

/// The inner rate of [`Example::subtick_digest`]: 4 setpoints per tick (a 1 kHz loop under the
/// pusher's 250 Hz skill, 4 kHz under the 1 kHz robots), within every shipped robot's largest.
pub const SUBTICK_RATE: u16 = 4;

impl Example {
    /// The C source of this example: the robot's name and profile, the blob and the inner rate
    /// ([`SUBTICK_RATE`]), as `firmware-example/c/robot_data.h` declares them.
    pub fn c_source(&self) -> String {
        let mut s = format!(
            "/* Written by `cargo xtask qemu-c` from host-sim/robots/{}.toml: do not edit. */\n\
             #include \"robot_data.h\"\n\n\
             const char robot_name[] = \"{}\";\n\n\
             const reprise_profile_t robot_profile = {};\n\n\
             const size_t robot_blob_len = {};\n\n\
             const uint32_t robot_subtick_rate = {SUBTICK_RATE};\n\n\
             const uint8_t robot_blob[] = {{",
            self.robot.name,
            self.robot.name,
            self.robot.c_profile(),
            self.blob.len()
        );
        for (i, b) in self.blob.iter().enumerate() {
            if i % 12 == 0 {
                s.push_str("\n   ");
            }
            let _ = write!(s, " 0x{b:02x},");
        }
        s.push_str("\n};\n");
        s
    }
}

fn example<const J: usize, const B: usize>(
    robot: Robot,
    skill: &SkillBlob<J, B>,
    path: &str,
) -> Result<Example, RobotError> {
    let profile = robot.profile::<J>(path)?.to_f32();
    // The blob must pass the profile's load-time check, as a controller would check it.
    reprise_core::Replay::new(skill, &profile).map_err(|e| RobotError::Invalid {
        path: path.to_string(),
        field: "blob".into(),
        why: format!("refused by the robot's profile: {e}"),
    })?;
    let mut bytes = vec![0u8; encoded_len(J, B)];
    skill.encode(&mut bytes).map_err(|e| RobotError::Invalid {
        path: path.to_string(),
        field: "blob".into(),
        why: e.to_string(),
    })?;
    let mut inner =
        SubTicks::new(skill, &profile, SUBTICK_RATE).map_err(|e| RobotError::Invalid {
            path: path.to_string(),
            field: "blob".into(),
            why: format!("no sub-ticks at rate {SUBTICK_RATE}: {e}"),
        })?;
    let mut sub = Fnv1a64::new();
    while let Some(sp) = inner.next() {
        sub.setpoint(&sp);
    }
    Ok(Example {
        robot,
        blob: bytes,
        digest: tick::digest(skill, &profile),
        shape: format!("{J}x{B}"),
        subtick_digest: sub.digest(),
    })
}

/// The three shipped examples, from the robot files in `robots_dir` and the pusher's blob.
///
/// # Errors
/// A robot file that does not read, a blob of another shape, or a blob its profile refuses.
pub fn examples(robots_dir: &Path, pusher_blob: &[u8]) -> Result<Vec<Example>, RobotError> {
    let read = |name: &str| {
        let path = robots_dir.join(format!("{name}.toml"));
        Robot::read(&path).map(|r| (r, path.display().to_string()))
    };
    let (pusher, p) = read("planar-pusher")?;
    let skill = blob::decode::<3, 6>(pusher_blob).map_err(|e| RobotError::Invalid {
        path: p.clone(),
        field: "blob".into(),
        why: format!("the pusher's blob does not decode: {e}"),
    })?;
    let pusher = example(pusher, &skill, &p)?;
    let (panda, p) = read("panda-7dof")?;
    let skill = panda.exercise_blob::<7, 8>(3000, 1.0, &p)?;
    let panda = example(panda, &skill, &p)?;
    let (axis, p) = read("single-axis")?;
    let skill = axis.exercise_blob::<1, 10>(2000, 1.0, &p)?;
    let axis = example(axis, &skill, &p)?;
    Ok(vec![pusher, panda, axis])
}
