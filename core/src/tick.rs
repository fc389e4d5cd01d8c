//! The per-tick replay of a skill blob: the code a joint controller runs every control period,
//! on the host (`reprise replay`) and on the Cortex-M4F firmware alike.
//!
//! Tick `k = 0, 1, …, N - 1` commands the mean movement at phase `z = (k + 1) / N`, the state to reach
//! at the end of that tick (the convention of the host simulation, `reprise_sim::sim::rollout`), limited to
//! the robot profile ([`crate::profile`]; see *The limiter* below). After the last tick (`z = 1`) the
//! controller calls [`Replay::hold`], which brings the commanded position to rest within the
//! acceleration limit and then holds it; before the first tick, `hold` gives the start `z = 0`.
//!
//! [`Replay::new`] refuses, at load, a blob that exceeds the profile ([`crate::ProfileError`]):
//! its tick, tick count and limits, then one unclamped pass over the whole movement for the range
//! (with the profile's tolerance) and the speed.
//!
//! # The maths
//!
//! With centres `c_b = b Δ`, `Δ = 1 / (B - 1)`, and width `h` (see [`crate::basis`]), expand the
//! Gaussian's exponent: `-(z - c_b)^2 / (2h^2) = -z^2 / (2h^2) + b z Δ / h^2 - c_b^2 / (2h^2)`. The first
//! term is common to every `b` and cancels in the normalisation `psi_b = b_b / sum_k b_k`, so
//!
//! ```text
//! psi_b(z) = K_b q^b / S(q),   q = exp(z Δ / h^2),   K_b = exp(-c_b^2 / (2 h^2)),   S(q) = sum_b K_b q^b
//! ```
//!
//! and every weighted sum over the basis is a polynomial of degree `B - 1` in `q`, evaluated by Horner's
//! rule (`B - 1` multiplies and adds). Positions are `p_j = P_j(q) / S(q)` with
//! `P_j(q) = sum_b K_b w_jb q^b`. For velocities, the quotient rule of [`crate::basis`] with
//! `a_b = (c_b - z) / h^2` gives, after the `z` terms cancel,
//!
//! ```text
//! dp_j/dt = (1 / (T h^2)) (U_j(q) / S(q) - C(q) p_j),   U_j(q) = sum_b K_b c_b w_jb q^b,
//! C(q) = sum_b K_b c_b q^b / S(q)                       (the psi-weighted mean centre)
//! ```
//!
//! (the factor `1 / (T h^2)` is folded into the coefficients of `U_j` and `C S` once).
//!
//! At uniformly spaced phases `q` obeys the exact recurrence `q_{n+1} = q_n rho`, `rho = exp(Δ / (N h^2))`:
//! one multiply per tick instead of `B` exponentials. The recurrence's `f32` rounding drifts by about
//! one ulp per tick, so every [`RESEED`] ticks `q` is recomputed exactly, `q_n = exp(n Δ / (N h^2))`
//! with `n = k + 1`,
//! with one libm `expf` (amortised: a few instructions per tick). A tick thus costs one multiply for
//! `q`, `2 + 2J` polynomials of `B - 1` multiply-adds, one division and the clamps: measured by
//! `cargo xtask icount`, bounded against an `f64` direct evaluation by the tests (docs/firmware.md).
//!
//! `MIN_WIDTH` in [`crate::blob`] keeps `q^(B-1) <= exp(1/h^2)` and every intermediate inside the
//! `f32` range, and `S(q) >= K_0 = 1`, so the division never fails.
//!
//! # The limiter
//!
//! Per joint, with the tick `dt`, the limits `[lo, hi]`, `V = vmax dt` and `A = amax dt^2` (the
//! intersection of blob and profile for the range and `vmax`, the profile's `amax`), the replay keeps
//! the last commanded position `p` and step `d` (the position change of the last tick). A tick's
//! target `x` (the mean at the tick's phase) becomes the step `x - p`, limited in turn to
//!
//! 1. the range: `x` clamped to `[lo, hi]`;
//! 2. rate and acceleration: `max(d - A, -V) <= step <= min(d + A, V)`;
//! 3. braking: after the step the joint must still be able to stop inside the range with steps that
//!    shrink by at most `A` per tick. Moving up with step `s`, the shortest stop covers
//!    `s + (s - A) + (s - 2A) + …`, i.e. `g(s) = A (m + 1)(m / 2 + f)` with `s = (m + f) A`,
//!    `m = floor(s / A)`; so the step is at most `g^-1(hi - p) = A m / 2 + (hi - p) / (m + 1)` with
//!    `m` the largest integer such that `m (m + 1) / 2 <= (hi - p) / A` (one `sqrtf`, and only when
//!    the cheap sufficient test `s (s + 2A) <= 2A (hi - p)` fails). Moving down, the same with `p - lo`.
//!
//! If nothing limits it, the command is exactly the mean (`x` and its analytic velocity): a feasible
//! movement is not altered at all. Otherwise the position is `p + step` (clamped to the range, which
//! the braking rule keeps from ever cutting in) and the velocity is the step's, `step / dt`, so
//! position and velocity agree. In both cases a velocity pointing out of the range at a limit becomes
//! 0 (no velocity command while the position is pinned there) and velocities are clamped to
//! `[-vmax, vmax]`.
//!
//! The limiter starts from the skill's start state, position `p(0)` and step `v(0) dt` (clamped to
//! the range, to `V` and to what can still brake inside the range), as the simulation places the arm
//! at `q(0)` with its start velocity: the library skills of dataset B start at up to 0.49 rad/s, which
//! from rest would be a jump of 120 rad/s² in the first tick. Bringing the arm to the start state is
//! the controller's approach, not the replay's.
//!
//! # Determinism
//! Only `+ - * /`, comparisons, float-to-integer casts and libm's `expf` and `sqrtf` (bit-identical
//! between x86-64 and the Cortex-M4F; `sqrtf` is correctly rounded) are used, never `mul_add`; rustc does not contract `a * b + c` into a fused multiply-add on its own,
//! so host and firmware produce the same bits. The [`Fnv1a64`] digest of the setpoint stream checks it.

use crate::blob::SkillBlob;
use crate::profile::{ProfileError, RobotProfile};

/// Ticks between two exact recomputations of the recurrence variable `q` (see the module docs).
pub const RESEED: u16 = 32;

/// The relative slack of [`Replay::new`]'s step check, `|p_n - p_(n-1)| <= max_speed dt (1 +
/// STEP_SLACK)`: the rounding of two `f32` positions of a few rad is below 1e-6 rad, this is 1.2e-5
/// rad of a 3 rad/s step of 4 ms. A movement whose sampled speeds keep within `max_speed` makes
/// steps within `max_speed dt` (the mean value theorem), so only motion between the samples, which
/// a blob of few ticks can hide, is refused.
pub const STEP_SLACK: f32 = 1e-3;

/// One tick's command for `J` joints: positions (rad) and velocities (rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint<const J: usize> {
    /// Joint positions (rad).
    pub position: [f32; J],
    /// Joint velocities (rad/s), the velocity feed-forward.
    pub velocity: [f32; J],
}

/// What a joint controller implements to receive the replay's output.
///
/// A real controller forwards [`SetpointSink::setpoint`] to its position loops (with the velocity as
/// feed-forward); the firmware under QEMU folds the setpoints into a digest ([`Fnv1a64`]).
pub trait SetpointSink<const J: usize> {
    /// Command one tick's (clamped) setpoint.
    fn setpoint(&mut self, setpoint: &Setpoint<J>);

    /// No valid skill is available: hold the safe posture. A real controller keeps every joint at its
    /// currently measured position with zero velocity (brakes engaged where it has them) and never
    /// starts the movement. There is no default: a sink without actuators says so by doing
    /// nothing in its own `safe_hold`.
    fn safe_hold(&mut self);
}

/// FNV-1a (64 bit) over the little-endian bit patterns of every setpoint, tick by tick: the `J`
/// positions, then the `J` velocities. Offset basis `0xcbf29ce484222325`, prime `0x100000001b3`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fnv1a64 {
    state: u64,
    count: u32,
}

impl Default for Fnv1a64 {
    fn default() -> Self {
        Self::new()
    }
}

impl Fnv1a64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    /// The empty digest.
    pub const fn new() -> Self {
        Self {
            state: Self::OFFSET,
            count: 0,
        }
    }

    /// Fold raw bytes.
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.state ^= u64::from(b);
            self.state = self.state.wrapping_mul(Self::PRIME);
        }
    }

    /// The digest so far.
    pub const fn digest(&self) -> u64 {
        self.state
    }

    /// Setpoints folded so far.
    pub const fn count(&self) -> u32 {
        self.count
    }
}

impl<const J: usize> SetpointSink<J> for Fnv1a64 {
    fn setpoint(&mut self, sp: &Setpoint<J>) {
        for x in sp.position.iter().chain(&sp.velocity) {
            self.write(&x.to_bits().to_le_bytes());
        }
        self.count = self.count.wrapping_add(1);
    }

    /// A digest drives no actuator: there is nothing to hold.
    fn safe_hold(&mut self) {}
}

/// One power's coefficients of the `2 + 2J` polynomials in `q` (see the module docs), packed densely
/// into groups of four lanes: lane `0` is `S` (`K_b`), lane `1` is `C S` (`K_b c_b`), lanes `2 + 2j`
/// and `3 + 2j` are `P_j` (`K_b w_jb`) and `U_j` (`K_b c_b w_jb`). Horner's rule runs over the first
/// [`GROUPS`]`(J)` groups only; `J` groups always have room (`4J >= 2 + 2J`). Groups of four let the
/// compiler use 4-wide vector instructions on hosts that have them; on the Cortex-M4F they are plain
/// scalar code, with no wasted lanes beyond the last group's padding.
type Lanes<const J: usize> = [[f32; 4]; J];

/// Lane groups in use for `J` joints: `ceil((2 + 2J) / 4)`.
const fn groups(joints: usize) -> usize {
    (2 + 2 * joints).div_ceil(4)
}

/// Horner's rule from the highest power down, all `2 + 2J` polynomials side by side. Not inlined: the
/// result leaves through memory, which is what lets the compiler see the four-lane groups as vectors.
#[inline(never)]
fn horner<const J: usize, const B: usize>(coef: &[Lanes<J>; B], q: f32) -> Lanes<J> {
    let (top, rest) = coef.split_first().unwrap_or((&[[0.0; 4]; J], &[]));
    let mut acc = *top;
    for c in rest {
        for (ga, gc) in acc.iter_mut().zip(c).take(groups(J)) {
            for (a, k) in ga.iter_mut().zip(gc) {
                *a = *a * q + *k;
            }
        }
    }
    acc
}

/// Lane `l` of `lanes` (0 beyond the end).
fn lane<const J: usize>(lanes: &Lanes<J>, l: usize) -> f32 {
    lanes
        .get(l / 4)
        .and_then(|g| g.get(l % 4))
        .copied()
        .unwrap_or(0.0)
}

/// Set lane `l` of `lanes` (ignored beyond the end).
fn set_lane<const J: usize>(lanes: &mut Lanes<J>, l: usize, x: f32) {
    if let Some(slot) = lanes.get_mut(l / 4).and_then(|g| g.get_mut(l % 4)) {
        *slot = x;
    }
}

/// The smaller of `a` and `b`; `a` unless `b < a` (so `a` on a tie and when either is NaN).
///
/// The limiter's minima, maxima and clamps are these three functions and nothing else. Plain
/// comparisons, not `f32::min`/`max`/`clamp`: their NaN rules cost instructions and `clamp`
/// panics on a crossed or NaN bound, and the replay's values are finite by construction.
#[inline(always)]
pub(crate) fn min(a: f32, b: f32) -> f32 {
    if b < a { b } else { a }
}

/// The larger of `a` and `b`; `a` unless `b > a` (see [`min`]).
#[inline(always)]
fn max(a: f32, b: f32) -> f32 {
    if b > a { b } else { a }
}

/// `x` clamped to `[lo, hi]`: `lo` if `x < lo`, else `hi` if `x > hi`, else `x` (so `lo` wins
/// if the bounds cross, and a NaN `x` stays NaN).
#[inline(always)]
pub(crate) fn clamp(x: f32, lo: f32, hi: f32) -> f32 {
    if x < lo { lo } else { min(x, hi) }
}

/// One joint's limits as the limiter uses them (see the module docs).
#[derive(Debug, Clone, Copy)]
struct Axis {
    lo: f32,
    hi: f32,
    vmax: f32,
    /// `V = vmax dt`, the largest step.
    step: f32,
    /// `A = amax dt^2`, the largest change of the step.
    accel: f32,
    /// The deceleration that braking plans with, `A` less two position roundings (see `room`).
    brake_accel: f32,
    /// `2 brake_accel`.
    two_brake: f32,
    /// `1 / brake_accel`.
    inv_brake: f32,
    /// `1 / dt`.
    inv_dt: f32,
    /// `hi - 2 round` and `lo + 2 round`, with `round = epsilon max(|lo|, |hi|)` a bound on the
    /// rounding step of a commanded position: the braking room is measured to these (see `new`).
    hi_room: f32,
    lo_room: f32,
}

/// One joint's limiter state: the last commanded position and step.
#[derive(Debug, Clone, Copy)]
struct AxisState {
    p: f32,
    d: f32,
}

impl Axis {
    /// Commanded positions are `f32`: every realised step is the planned one rounded to the
    /// positions' grid (`round`), so a change of step of exactly `A` may come out up to one grid step
    /// short, tick after tick. Braking therefore plans with `A - 2 round` (which every tick can realise
    /// with a grid step to spare for the rounding of the position itself), and keeps `2 round` of room
    /// from the limit.
    fn new(lo: f32, hi: f32, vmax: f32, amax: f32, dt: f32) -> Self {
        let accel = amax * dt * dt;
        let round = f32::EPSILON * max(hi, -lo);
        let brake_accel = max(0.5 * accel, accel - 2.0 * round);
        Self {
            lo,
            hi,
            vmax,
            step: vmax * dt,
            accel,
            brake_accel,
            two_brake: brake_accel + brake_accel,
            inv_brake: 1.0 / brake_accel,
            inv_dt: 1.0 / dt,
            hi_room: hi - 2.0 * round,
            lo_room: lo + 2.0 * round,
        }
    }

    /// `x` clamped to the range.
    fn clamp(&self, x: f32) -> f32 {
        clamp(x, self.lo, self.hi)
    }

    /// The largest step `s >= 0` from which the joint can still stop within the distance `r`
    /// (`g^-1(r)`, see the module docs). `g^-1` is concave and piecewise linear, the minimum of its
    /// pieces; taking the minimum over the pieces next to the computed `m` makes a rounding error in
    /// `m` harmless.
    fn brake(&self, r: f32) -> f32 {
        if r <= 0.0 {
            return 0.0;
        }
        let rr = r * self.inv_brake;
        // floor of the non-negative root; `as` saturates (never panics).
        let m = ((libm::sqrtf(8.0 * rr + 1.0) - 1.0) * 0.5) as u32;
        let piece = |m: u32| {
            let m = m as f32;
            self.brake_accel * m * 0.5 + r / (m + 1.0)
        };
        let s = min(piece(m), piece(m.saturating_add(1)));
        if m > 0 { min(s, piece(m - 1)) } else { s }
    }

    /// The bounds of the next step from the last step `d`: `max(d - A, -V)`, `min(d + A, V)`.
    fn step_bounds(&self, d: f32) -> (f32, f32) {
        (
            max(d - self.accel, -self.step),
            min(d + self.accel, self.step),
        )
    }

    /// Whether the joint can still stop inside the range after `step` from `p`: the cheap sufficient
    /// test `s (s + 2A) <= 2A r`, and only when it fails the exact `s <= g^-1(r)`.
    fn can_stop(&self, p: f32, step: f32) -> bool {
        if step > 0.0 {
            let r = self.hi_room - p;
            step * (step + self.two_brake) <= self.two_brake * r || step <= self.brake(r)
        } else {
            let r = p - self.lo_room;
            step * (step - self.two_brake) <= self.two_brake * r || -step <= self.brake(r)
        }
    }

    /// One tick of the limiter: target position `x` and velocity `v` in, command out.
    fn limit(&self, st: &mut AxisState, x: f32, v: f32) -> (f32, f32) {
        let (lo_step, hi_step) = self.step_bounds(st.d);
        let step = x - st.p;
        // The common case: the mean keeps every bound (strictly inside the range, so no velocity
        // can point out of it) and is commanded exactly as it is.
        let free = x > self.lo
            && x < self.hi
            && step >= lo_step
            && step <= hi_step
            && self.can_stop(st.p, step);
        let (p, vel) = if free {
            (x, self.clamp_speed(v))
        } else {
            self.constrain(st, x, lo_step, hi_step)
        };
        st.d = p - st.p;
        st.p = p;
        (p, vel)
    }

    /// `v` clamped to `[-vmax, vmax]`.
    fn clamp_speed(&self, v: f32) -> f32 {
        // `clamp(v, -vmax, vmax)` for `vmax >= 0`, upper bound first: 9 fewer instructions per
        // tick on x86-64 (`cargo xtask icount`), the same on the Cortex-M4F.
        max(min(v, self.vmax), -self.vmax)
    }

    /// The limited command when the mean breaks a bound (or touches a limit): the target clamped to
    /// the range, the step to `[lo_step, hi_step]` and to the braking bound (where braking cannot keep
    /// up, the strongest braking `lo_step` or `hi_step`), the position clamped to the range; the
    /// velocity is the step's, zero where it would point out of the range at a limit.
    #[cold]
    #[inline(never)]
    fn constrain(&self, st: &AxisState, x: f32, lo_step: f32, hi_step: f32) -> (f32, f32) {
        let mut step = clamp(self.clamp(x) - st.p, lo_step, hi_step);
        if step > 0.0 {
            let r = self.hi_room - st.p;
            if step * (step + self.two_brake) > self.two_brake * r {
                step = min(step, max(self.brake(r), lo_step));
            }
        } else if step < 0.0 {
            let r = st.p - self.lo_room;
            if step * (step - self.two_brake) > self.two_brake * r {
                step = max(step, min(-self.brake(r), hi_step));
            }
        }
        let p = self.clamp(st.p + step);
        let vel = (p - st.p) * self.inv_dt;
        let vel = if (p >= self.hi && vel > 0.0) || (p <= self.lo && vel < 0.0) {
            0.0
        } else {
            vel
        };
        (p, self.clamp_speed(vel))
    }
}

/// The replay state machine of one skill blob: `J` joints, `B` basis functions per joint.
#[derive(Debug, Clone)]
pub struct Replay<const J: usize, const B: usize> {
    /// The coefficients of power `b` of the `2 + 2J` polynomials, highest power first.
    coef: [Lanes<J>; B],
    /// `Δ / (N h^2)`: `q_n = exp(n alpha)`.
    alpha: f32,
    /// `exp(alpha)`.
    rho: f32,
    axes: [Axis; J],
    state: [AxisState; J],
    /// The start position `p(0)`, clamped to the range.
    start: [f32; J],
    ticks: u16,
    next: u16,
    q: f32,
}

impl<const J: usize, const B: usize> Replay<J, B> {
    /// Precompute the coefficients of `blob` (`B + 1` `expf` calls, once) and the limiter of
    /// `profile` (the intersection of the blob's range and velocity limits with the profile's, the
    /// profile's acceleration and tick), without checking the blob against the profile: for tests
    /// and for a blob already checked; a controller loads with [`Replay::new`].
    pub fn new_unchecked(blob: &SkillBlob<J, B>, profile: &RobotProfile<f32, J>) -> Self {
        // `B - 1` below is at least 1: a blob has 2 to 255 basis functions (asserted at compile
        // time where one is made, `blob::decode` and `SkillBlob::new`)
        let h = blob.width();
        let inv_h2 = 1.0 / (h * h);
        let last = (B - 1) as f32;
        let spacing = 1.0 / last;
        // The velocity's factor 1 / (T h^2) is folded into the `C S` and `U_j` coefficients.
        let vel_scale = inv_h2 / blob.duration_s();
        let mut coef: [Lanes<J>; B] = [[[0.0; 4]; J]; B];
        // Highest power first: the order in which Horner's rule consumes them.
        for (b, lanes) in coef.iter_mut().rev().enumerate() {
            let c = b as f32 / last;
            let k = libm::expf(-(c * c) * inv_h2 * 0.5);
            set_lane(lanes, 0, k);
            set_lane(lanes, 1, vel_scale * k * c);
            for j in 0..J {
                let w = blob
                    .weights()
                    .get(j)
                    .and_then(|row| row.get(b))
                    .copied()
                    .unwrap_or(0.0);
                set_lane(lanes, 2 + 2 * j, k * w);
                set_lane(lanes, 3 + 2 * j, vel_scale * k * c * w);
            }
        }
        let alpha = spacing * inv_h2 / f32::from(blob.ticks());
        let dt = profile.tick_s();
        let mut axes = [Axis::new(0.0, 0.0, 1.0, 1.0, dt); J];
        for (j, axis) in axes.iter_mut().enumerate() {
            let (b, p) = (blob.position_limits()[j], profile.position_limits[j]);
            let vmax = min(profile.max_speed[j], blob.velocity_limits()[j]);
            *axis = Axis::new(
                max(p[0], b[0]),
                min(p[1], b[1]),
                vmax,
                profile.max_acceleration[j],
                dt,
            );
        }
        let mut replay = Self {
            coef,
            alpha,
            rho: libm::expf(alpha),
            axes,
            state: [AxisState { p: 0.0, d: 0.0 }; J],
            start: [0.0; J],
            ticks: blob.ticks(),
            next: 0,
            q: 1.0,
        };
        // The start state: p(0) and the step v(0) dt, clamped to the range and to what can stop.
        let s0 = replay.evaluate(1.0);
        for (j, ((axis, st), start)) in replay
            .axes
            .iter()
            .zip(replay.state.iter_mut())
            .zip(replay.start.iter_mut())
            .enumerate()
        {
            let p = axis.clamp(s0.position[j]);
            // Both pairs of bounds are ordered (`step > 0`, `brake >= 0`), so the order in which
            // `clamp` tests them does not matter.
            let d = clamp(s0.velocity[j] * dt, -axis.step, axis.step);
            let up = axis.brake(axis.hi_room - p);
            let down = -axis.brake(p - axis.lo_room);
            let d = clamp(d, down, up);
            *st = AxisState { p, d };
            *start = p;
        }
        replay
    }

    /// The replay of `blob` under `profile`, after checking the blob against the profile: the header checks
    /// ([`RobotProfile::check_header`]), then one unclamped pass over the movement, sample `n = 0 … N`
    /// at phase `z = n / N`: every position within the range widened by the profile's
    /// `range_tolerance`, every speed at most the profile's `max_speed`, and every step between two
    /// samples at most `max_speed` times the tick (with a slack of [`STEP_SLACK`] for rounding), so
    /// that a blob of few ticks cannot move fast between its samples. Costs `N + 1` evaluations.
    ///
    /// # Errors
    /// The first [`ProfileError`] found (joints in index order, samples in time order).
    pub fn new(
        blob: &SkillBlob<J, B>,
        profile: &RobotProfile<f32, J>,
    ) -> Result<Self, ProfileError> {
        profile.check_header(blob)?;
        let mut pass = Self::new_unchecked(blob, profile);
        let tol = profile.range_tolerance;
        let check = |n: u16, sp: &Setpoint<J>| {
            let time_s = f32::from(n) * profile.tick_s();
            for (joint, ((p, v), (lim, vmax))) in sp
                .position
                .iter()
                .zip(&sp.velocity)
                .zip(profile.position_limits.iter().zip(&profile.max_speed))
                .enumerate()
            {
                if !(*p >= lim[0] - tol && *p <= lim[1] + tol) {
                    return Err(ProfileError::OutOfRange {
                        joint,
                        time_s,
                        position: *p,
                        min: lim[0],
                        max: lim[1],
                        tolerance: tol,
                    });
                }
                if v.abs() > *vmax {
                    return Err(ProfileError::TooFast {
                        joint,
                        time_s,
                        speed: v.abs(),
                        max: *vmax,
                    });
                }
            }
            Ok(())
        };
        let mut prev = pass.evaluate(1.0);
        check(0, &prev)?;
        let inv_dt = 1.0 / profile.tick_s();
        let mut n = 0u16;
        while let Some(sp) = pass.tick_unclamped() {
            n += 1;
            check(n, &sp)?;
            for (joint, ((p, before), vmax)) in sp
                .position
                .iter()
                .zip(&prev.position)
                .zip(&profile.max_speed)
                .enumerate()
            {
                let speed = (p - before).abs() * inv_dt;
                if speed.is_nan() || speed > vmax * (1.0 + STEP_SLACK) {
                    return Err(ProfileError::TooFast {
                        joint,
                        time_s: f32::from(n) * profile.tick_s(),
                        speed,
                        max: *vmax,
                    });
                }
            }
            prev = sp;
        }
        Ok(Self::new_unchecked(blob, profile))
    }

    /// Ticks `N` of the movement.
    pub fn ticks(&self) -> u16 {
        self.ticks
    }

    /// The index of the next tick (`N` once the movement is over).
    pub fn next_tick(&self) -> u16 {
        self.next
    }

    /// `true` once every tick has been evaluated.
    pub fn finished(&self) -> bool {
        self.next >= self.ticks
    }

    /// `true` when the last command left every joint at rest (its last step was 0).
    pub fn at_rest(&self) -> bool {
        self.state.iter().all(|s| s.d == 0.0)
    }

    /// The unclamped mean setpoint of the next tick, advancing the replay without the limiter; `None`
    /// after the last tick. For accuracy tests and the load-time check, not for a controller.
    pub fn tick_unclamped(&mut self) -> Option<Setpoint<J>> {
        if self.next >= self.ticks {
            return None;
        }
        if self.next.is_multiple_of(RESEED) {
            self.q = libm::expf(f32::from(self.next + 1) * self.alpha);
        }
        let q = self.q;
        let out = self.evaluate(q);
        self.q = q * self.rho;
        self.next += 1;
        Some(out)
    }

    /// The unclamped setpoint at `q = exp(z Δ / h^2)` (see the module docs).
    fn evaluate(&self, q: f32) -> Setpoint<J> {
        // Horner's rule from the highest power down, all 2 + 2J polynomials side by side.
        let acc = horner(&self.coef, q);
        let inv = 1.0 / lane(&acc, 0);
        let centre = lane(&acc, 1) * inv;
        let mut out = Setpoint {
            position: [0.0; J],
            velocity: [0.0; J],
        };
        for (j, (pos, vel)) in out
            .position
            .iter_mut()
            .zip(out.velocity.iter_mut())
            .enumerate()
        {
            let (pj, uj) = (lane(&acc, 2 + 2 * j), lane(&acc, 3 + 2 * j));
            *pos = pj * inv;
            *vel = uj * inv - centre * *pos;
        }
        out
    }

    /// The limited setpoint of the next tick, advancing the replay; `None` after the last tick
    /// (then command [`Replay::hold`]). See the module docs for the limiter.
    ///
    /// Always inlined: a program with two callers of one shape's tick (the C interface's
    /// `reprise_replay_tick` and [`crate::SubTicks::next`]) otherwise gets it as a function of its
    /// own, which LLVM inlines only into a single caller, and then every tick pays the call and the
    /// setpoint's copy through memory: 24 instructions of the pusher's C tick (296 against 272,
    /// `cargo xtask icount`); a plain `#[inline]` hint is not enough.
    #[inline(always)]
    pub fn tick(&mut self) -> Option<Setpoint<J>> {
        let sp = self.tick_unclamped()?;
        Some(self.limit(&sp))
    }

    /// Run the limiter on one target setpoint.
    fn limit(&mut self, target: &Setpoint<J>) -> Setpoint<J> {
        let mut out = *target;
        for (((axis, st), p), v) in self
            .axes
            .iter()
            .zip(self.state.iter_mut())
            .zip(out.position.iter_mut())
            .zip(out.velocity.iter_mut())
        {
            (*p, *v) = axis.limit(st, *p, *v);
        }
        out
    }

    /// The setpoint to command when there is no tick to evaluate. Before the first tick: the start
    /// position (clamped to the range) with zero velocity. After a tick (at the end of the movement,
    /// or to stop it early): the limiter with the last position as target and zero velocity, so the
    /// joints decelerate within the acceleration limit (overshooting the last position by at most
    /// `v^2 / (2 amax)` plus a step) and then hold still ([`Replay::at_rest`]). Call it once per tick.
    pub fn hold(&mut self) -> Setpoint<J> {
        if self.next == 0 {
            return Setpoint {
                position: self.start,
                velocity: [0.0; J],
            };
        }
        let mut target = Setpoint {
            position: [0.0; J],
            velocity: [0.0; J],
        };
        for (x, st) in target.position.iter_mut().zip(&self.state) {
            *x = st.p;
        }
        self.limit(&target)
    }

    /// Run every remaining tick into `sink`; returns the number of ticks run.
    pub fn run<S: SetpointSink<J>>(&mut self, sink: &mut S) -> u32 {
        let mut n = 0;
        while let Some(sp) = self.tick() {
            sink.setpoint(&sp);
            n += 1;
        }
        n
    }
}

/// The digest of a whole replay of `blob` under `profile` (what `reprise replay --digest` and the
/// firmware print): the movement's ticks only, not the hold.
pub fn digest<const J: usize, const B: usize>(
    blob: &SkillBlob<J, B>,
    profile: &RobotProfile<f32, J>,
) -> u64 {
    let mut sink = Fnv1a64::new();
    Replay::new_unchecked(blob, profile).run(&mut sink);
    sink.digest()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::PLANAR_PUSHER_F32;
    use crate::{Basis, promp};
    use nalgebra::SVector;
    use proptest::prelude::*;

    /// A profile so wide that nothing is ever limited (for the accuracy tests of the evaluation).
    const WIDE: RobotProfile<f32, 3> = RobotProfile {
        position_limits: [[-1e3, 1e3]; 3],
        max_speed: [1e3; 3],
        max_acceleration: [1e6; 3],
        range_tolerance: 0.0,
        tick_us: 4000,
        max_ticks: u16::MAX,
    };

    /// A typical skill (peak speed 0.58 rad/s, inside the pusher's range).
    const TYPICAL: [[f32; 6]; 3] = [
        [0.0, 0.4, 0.9, 1.2, 1.0, 0.8],
        [0.0, -0.3, -0.8, -1.1, -1.3, -1.2],
        [0.0, 0.2, -0.2, 0.5, 0.9, 1.4],
    ];

    fn pusher_blob(width: f32, velocity_limit: f32, weights: [[f32; 6]; 3]) -> SkillBlob<3, 6> {
        SkillBlob::new(
            width,
            4000,
            1250,
            PLANAR_PUSHER_F32.position_limits,
            [velocity_limit; 3],
            weights,
        )
        .unwrap()
    }

    /// Largest |error| of positions and velocities against the f64 direct evaluation, and the peak
    /// speed of the exact movement.
    fn max_error(w64: &[[f64; 6]; 3], width: f64) -> (f64, f64, f64) {
        let mut w32 = [[0.0f32; 6]; 3];
        let mut flat = SVector::<f64, 18>::zeros();
        for j in 0..3 {
            for b in 0..6 {
                w32[j][b] = w64[j][b] as f32;
                flat[j * 6 + b] = w64[j][b];
            }
        }
        let blob =
            SkillBlob::<3, 6>::new(width as f32, 4000, 1250, [[-1e3, 1e3]; 3], [1e3; 3], w32)
                .unwrap();
        let basis = Basis::<f64, 6>::new(f64::from(width as f32), 5.0).unwrap();
        let mut r = Replay::new_unchecked(&blob, &WIDE);
        let (mut ep, mut ev, mut peak) = (0.0f64, 0.0f64, 0.0f64);
        for n in 0..1250 {
            let sp = r.tick_unclamped().unwrap();
            let exact = promp::evaluate::<f64, 3, 6, 18>(&basis, &flat, (n + 1) as f64 / 1250.0);
            for j in 0..3 {
                ep = ep.max((f64::from(sp.position[j]) - exact.position[j]).abs());
                ev = ev.max((f64::from(sp.velocity[j]) - exact.velocity[j]).abs());
                peak = peak.max(exact.velocity[j].abs());
            }
        }
        assert!(r.tick_unclamped().is_none());
        (ep, ev, peak)
    }

    #[test]
    fn within_1e5_rad_of_f64_for_a_typical_skill() {
        let w = [
            [0.0, 0.4, 0.9, 1.2, 1.0, 0.8],
            [0.0, -0.3, -0.8, -1.1, -1.3, -1.2],
            [0.0, 0.2, -0.2, 0.5, 0.9, 1.4],
        ];
        let (ep, ev, _) = max_error(&w, 0.2);
        std::eprintln!("max |error| vs f64: position {ep:e} rad, velocity {ev:e} rad/s");
        assert!(ep < 1e-5, "position error {ep:e}");
        assert!(ev < 1e-5, "velocity error {ev:e}");
    }

    /// The limited replay's emitted commands, checked tick by tick against the limiter's bounds, for
    /// the movement and then the hold until the joints are at rest. Differences are taken in `f64`
    /// from the emitted `f32` positions; `slack` allows their rounding (4 ulps of the largest
    /// position). Returns the number of ticks whose command differs from the unclamped mean.
    fn check_bounds(
        blob: &SkillBlob<3, 6>,
        profile: &RobotProfile<f32, 3>,
    ) -> Result<usize, std::string::String> {
        check_bounds_for(blob, profile, None)
    }

    /// [`check_bounds`], or with `Some(hold)` the movement and `hold` ticks of the hold, at rest or
    /// not (a profile with a tiny acceleration takes hours to stop).
    fn check_bounds_for(
        blob: &SkillBlob<3, 6>,
        profile: &RobotProfile<f32, 3>,
        hold: Option<u32>,
    ) -> Result<usize, std::string::String> {
        let mut r = Replay::new_unchecked(blob, profile);
        let mut mean = Replay::new_unchecked(blob, profile);
        let dt = f64::from(profile.tick_s());
        let mut prev: [f64; 3] = core::array::from_fn(|j| f64::from(r.state[j].p));
        let mut step: [f64; 3] = core::array::from_fn(|j| f64::from(r.state[j].d));
        let largest = profile
            .position_limits
            .iter()
            .flatten()
            .fold(0.0f64, |m, x| m.max(f64::from(x.abs())));
        let slack = 4.0 * f64::from(f32::EPSILON) * largest;
        let mut altered = 0;
        let mut n = 0u32;
        loop {
            let (sp, holding) = match r.tick() {
                Some(sp) => {
                    if Some(sp) != mean.tick_unclamped() {
                        altered += 1;
                    }
                    (sp, false)
                }
                None => (r.hold(), true),
            };
            for j in 0..3 {
                let a = &r.axes[j];
                let (p, v) = (f64::from(sp.position[j]), f64::from(sp.velocity[j]));
                let (lo, hi) = (f64::from(a.lo), f64::from(a.hi));
                let d = p - prev[j];
                if !(lo..=hi).contains(&p) {
                    return Err(std::format!(
                        "tick {n} joint {j}: position {p} outside [{lo}, {hi}]"
                    ));
                }
                if d.abs() > f64::from(a.step) + slack {
                    return Err(std::format!(
                        "tick {n} joint {j}: step {d:e} > {:e}",
                        a.step
                    ));
                }
                if (d - step[j]).abs() > f64::from(a.accel) + slack {
                    return Err(std::format!(
                        "tick {n} joint {j}: step change {:e} > {:e}",
                        d - step[j],
                        a.accel
                    ));
                }
                if (p >= hi && v > 0.0) || (p <= lo && v < 0.0) {
                    return Err(std::format!(
                        "tick {n} joint {j}: velocity {v} points out at {p}"
                    ));
                }
                if v.abs() > f64::from(a.vmax) {
                    return Err(std::format!(
                        "tick {n} joint {j}: velocity {v} > {}",
                        a.vmax
                    ));
                }
                if holding && v != 0.0 && (v * dt - d).abs() > slack {
                    return Err(std::format!(
                        "tick {n} joint {j}: hold velocity {v} != step / dt"
                    ));
                }
                prev[j] = p;
                step[j] = d;
            }
            n += 1;
            if holding && r.at_rest() {
                return Ok(altered);
            }
            if hold.is_some_and(|h| n > u32::from(blob.ticks()) + h) {
                return Ok(altered);
            }
            if n > u32::from(blob.ticks()) + 5000 {
                return Err(std::format!("not at rest {n} ticks after the start"));
            }
        }
    }

    /// Whether the unclamped movement keeps every bound of `profile` with a margin of 5 %, and can
    /// brake 1 mrad short of the limits from every tick (in `f64`, from the `f32` stream).
    fn feasible(blob: &SkillBlob<3, 6>, profile: &RobotProfile<f32, 3>) -> bool {
        let mut r = Replay::new_unchecked(blob, profile);
        let s0 = r.evaluate(1.0);
        let mut prev: [f64; 3] = core::array::from_fn(|j| f64::from(s0.position[j]));
        let mut step: [f64; 3] =
            core::array::from_fn(|j| f64::from(s0.velocity[j] * profile.tick_s()));
        while let Some(sp) = r.tick_unclamped() {
            for j in 0..3 {
                let a = &r.axes[j];
                let (p, v) = (f64::from(sp.position[j]), f64::from(sp.velocity[j]));
                let d = p - prev[j];
                let (big_a, big_v) = (f64::from(a.accel), f64::from(a.step));
                let stop = |mut s: f64| {
                    let mut c = 0.0;
                    while s > 0.0 {
                        s -= big_a;
                        c += s.max(0.0);
                    }
                    c
                };
                let ok = p + stop(d) <= f64::from(a.hi) - 1e-3
                    && p - stop(-d) >= f64::from(a.lo) + 1e-3
                    && d.abs() <= 0.95 * big_v
                    && (d - step[j]).abs() <= 0.95 * big_a
                    && v.abs() <= 0.95 * f64::from(a.vmax);
                if !ok {
                    return false;
                }
                prev[j] = p;
                step[j] = d;
            }
        }
        true
    }

    /// With a velocity limit of 0.2 rad/s the positions of this skill (peak speed 0.58 rad/s) move
    /// at no more than 0.2 rad/s: the limit holds for the positions, not only for the velocity
    /// feed-forward.
    #[test]
    fn position_setpoints_obey_the_velocity_limit() {
        let blob = pusher_blob(0.2, 0.2, TYPICAL);
        let mut r = Replay::new_unchecked(&blob, &PLANAR_PUSHER_F32);
        let mut prev = r.hold().position;
        let mut fastest = 0.0f32;
        while let Some(sp) = r.tick() {
            for j in 0..3 {
                fastest = fastest.max((sp.position[j] - prev[j]).abs() / 0.004);
                assert!(sp.velocity[j].abs() <= 0.2);
            }
            prev = sp.position;
        }
        assert!(fastest <= 0.2 + 1e-4, "positions moved at {fastest} rad/s");
        assert!(check_bounds(&blob, &PLANAR_PUSHER_F32).unwrap() > 0);
    }

    /// Large weights (positions far outside the range, 680 rad/s) stay in the range,
    /// within the rate and acceleration bounds, and are refused by `Replay::new`.
    #[test]
    fn wild_weights_stay_within_every_bound() {
        let w = [[300.0, -300.0, 300.0, -300.0, 300.0, -300.0]; 3];
        let blob = pusher_blob(0.15, 3.0, w);
        assert!(check_bounds(&blob, &PLANAR_PUSHER_F32).unwrap() > 1000);
        assert!(matches!(
            Replay::new(&blob, &PLANAR_PUSHER_F32),
            Err(ProfileError::OutOfRange { .. })
        ));
    }

    #[test]
    fn the_hold_starts_at_the_start_and_ends_at_rest() {
        let blob = pusher_blob(0.2, 3.0, TYPICAL);
        let mut r = Replay::new_unchecked(&blob, &PLANAR_PUSHER_F32);
        let start = r.hold();
        assert_eq!(start.velocity, [0.0; 3]);
        assert_eq!(
            r.hold(),
            start,
            "hold before the first tick changes nothing"
        );
        let s0 = r.evaluate(1.0);
        for j in 0..3 {
            assert_eq!(start.position[j], r.axes[j].clamp(s0.position[j]));
        }
        let mut last = start;
        while let Some(sp) = r.tick() {
            last = sp;
        }
        // The typical skill ends moving (0.29 rad/s on joint 2): the hold brakes, then holds still.
        let mut held = 0;
        let mut sp = r.hold();
        while !r.at_rest() {
            sp = r.hold();
            held += 1;
            assert!(held < 200);
        }
        assert!(held > 1);
        assert_eq!(sp.velocity, [0.0; 3]);
        assert_eq!(r.hold(), sp);
        for j in 0..3 {
            assert!((sp.position[j] - last.position[j]).abs() < 0.02);
        }
        assert!(r.tick().is_none());
    }

    /// A CRC-valid blob whose limits, tick, tick count or weights exceed the robot profile is
    /// refused, not replayed as given (limits of +-3.4e38 would command tens of thousands of rad).
    #[test]
    fn checked_refuses_blobs_beyond_the_profile() {
        let p = &PLANAR_PUSHER_F32;
        let ok = pusher_blob(0.2, 3.0, TYPICAL);
        assert!(Replay::new(&ok, p).is_ok());
        let with = |tick_us, ticks, limits, velocity, weights| {
            SkillBlob::<3, 6>::new(0.2, tick_us, ticks, limits, velocity, weights).unwrap()
        };
        let lim = p.position_limits;
        let refused = |b: SkillBlob<3, 6>| Replay::new(&b, p).err().map(|e| e.code());
        assert_eq!(refused(with(1, 1250, lim, [3.0; 3], TYPICAL)), Some(11));
        assert_eq!(refused(with(4000, 2501, lim, [3.0; 3], TYPICAL)), Some(12));
        let huge = [[-3.4e38, 3.4e38]; 3];
        assert_eq!(refused(with(4000, 1250, huge, [3.0; 3], TYPICAL)), Some(13));
        assert_eq!(
            refused(with(4000, 1250, lim, [3.4e38; 3], TYPICAL)),
            Some(14)
        );
        assert_eq!(
            refused(with(4000, 1250, lim, [3.0; 3], [[100.0; 6]; 3])),
            Some(15)
        );
        // 2.1 rad is just outside joint 0's range plus the tolerance; 2.04 just inside.
        assert_eq!(
            refused(with(4000, 1250, lim, [3.0; 3], [[2.1; 6]; 3])),
            Some(15)
        );
        assert_eq!(
            refused(with(4000, 1250, lim, [3.0; 3], [[2.04; 6]; 3])),
            None
        );
        // and the same below the range: the tolerance widens it on both sides
        assert_eq!(
            refused(with(4000, 1250, lim, [3.0; 3], [[-2.1; 6]; 3])),
            Some(15)
        );
        assert_eq!(
            refused(with(4000, 1250, lim, [3.0; 3], [[-2.04; 6]; 3])),
            None
        );
        // The typical skill in 0.5 s instead of 5 s: 5.8 rad/s.
        assert_eq!(refused(with(4000, 125, lim, [3.0; 3], TYPICAL)), Some(16));
        // A movement of one tick whose two samples are slow (the speed at z = 0 and z = 1 is
        // 0.046 rad/s) but which moves 0.5 rad between them, 125 rad/s: refused by its step.
        let one = SkillBlob::<3, 6>::new(
            0.125,
            4000,
            1,
            lim,
            [3.0; 3],
            [[0.0, 0.0, 0.0, 0.5, 0.5, 0.5], [0.0; 6], [0.0; 6]],
        )
        .unwrap();
        let err = Replay::new(&one, p).unwrap_err();
        assert!(
            matches!(err, ProfileError::TooFast { joint: 0, speed, .. } if speed > 100.0),
            "{err:?}"
        );
        // Joint 0 starts at its limit of 2 rad and rises to 2.2 rad in the middle of the movement.
        let bump = [[2.0, 2.0, 2.3, 2.3, 2.0, 2.0], [0.0; 6], [0.0; 6]];
        let err = Replay::new(&with(4000, 1250, lim, [3.0; 3], bump), p).unwrap_err();
        assert!(
            matches!(err, ProfileError::OutOfRange { joint: 0, time_s, position, .. }
                if time_s > 0.2 && time_s < 2.5 && position > 2.05 && position < 2.06),
            "{err:?}"
        );
        assert!(
            std::format!("{err}").starts_with("joint 0 at t = "),
            "{err}"
        );
        // Whatever the blob's limits, the replay commands the profile's range.
        let mut r = Replay::new_unchecked(&with(4000, 1250, huge, [3.4e38; 3], [[100.0; 6]; 3]), p);
        while let Some(sp) = r.tick() {
            for j in 0..3 {
                assert!(sp.position[j] >= lim[j][0] && sp.position[j] <= lim[j][1]);
                assert!(sp.velocity[j].abs() <= 3.0);
            }
        }
    }

    /// The braking bound `g^-1` against the step-by-step stopping distance it inverts.
    #[test]
    fn brake_inverts_the_stopping_distance() {
        let a = Axis::new(-2.0, 2.0, 3.0, 3.0, 0.004);
        for i in 0..2000 {
            let r = 1e-7 * 1.01f32.powi(i);
            let s = a.brake(r);
            // Stopping from step s: s, s - A, s - 2A, ... (while positive).
            let mut covered = 0.0f64;
            let mut d = f64::from(s);
            while d > 0.0 {
                covered += d;
                d -= f64::from(a.brake_accel);
            }
            assert!(
                covered <= f64::from(r) * (1.0 + 1e-5) + 1e-12,
                "r {r:e}: {covered:e}"
            );
            let d2 = f64::from(s) * 1.001 + 1e-9;
            let mut covered2 = 0.0f64;
            let mut d = d2;
            while d > 0.0 {
                covered2 += d;
                d -= f64::from(a.brake_accel);
            }
            assert!(
                covered2 > f64::from(r),
                "r {r:e}: brake {s:e} is not the largest step"
            );
        }
        assert_eq!(a.brake(0.0), 0.0);
        assert_eq!(a.brake(-1.0), 0.0);
    }

    /// The digest sink folds each setpoint's positions then velocities, as little-endian `f32`
    /// bits, and counts the setpoints: the same as writing those bytes by hand.
    #[test]
    fn the_digest_sink_folds_and_counts_every_setpoint() {
        let sps = [
            Setpoint {
                position: [0.5f32, -1.25, 2.0],
                velocity: [0.1f32, 0.0, -0.3],
            },
            Setpoint {
                position: [0.0f32, 1.0, -2.5],
                velocity: [3.0f32, -3.0, 1e-3],
            },
        ];
        let mut sink = Fnv1a64::new();
        let mut by_hand = Fnv1a64::new();
        for (n, sp) in sps.iter().enumerate() {
            SetpointSink::<3>::setpoint(&mut sink, sp);
            for x in sp.position.iter().chain(&sp.velocity) {
                by_hand.write(&x.to_bits().to_le_bytes());
            }
            assert_eq!(sink.count(), n as u32 + 1);
            assert_eq!(sink.digest(), by_hand.digest());
        }
        assert_ne!(sink.digest(), Fnv1a64::new().digest());
        assert_eq!(Fnv1a64::new().count(), 0);
    }

    /// `ceil((2 + 2J) / 4)` lane groups: enough for `2 + 2J` lanes and not one more.
    #[test]
    fn lane_groups_are_the_ceiling_of_two_plus_two_j_over_four() {
        for (j, want) in [(1, 1), (2, 2), (3, 2), (4, 3), (5, 3), (7, 4), (255, 128)] {
            assert_eq!(groups(j), want, "J = {j}");
            assert!(4 * groups(j) >= 2 + 2 * j && 4 * (groups(j) - 1) < 2 + 2 * j);
        }
    }

    /// On a tie `min` and `max` keep their first argument and `clamp` keeps `x`, down to the sign
    /// of zero. The sign matters: the digests fold every setpoint's bits, and the helpers' argument
    /// order was chosen so that each call returns what the if/else it replaced returned (the
    /// pinned digests were made with that code).
    #[test]
    fn the_helpers_keep_their_first_argument_on_a_tie() {
        let bits = |x: f32| x.to_bits();
        assert_eq!(bits(min(0.0, -0.0)), bits(0.0));
        assert_eq!(bits(min(-0.0, 0.0)), bits(-0.0));
        assert_eq!(bits(max(0.0, -0.0)), bits(0.0));
        assert_eq!(bits(max(-0.0, 0.0)), bits(-0.0));
        assert_eq!(bits(clamp(0.0, -0.0, 1.0)), bits(0.0));
        assert_eq!(bits(clamp(-0.0, 0.0, 1.0)), bits(-0.0));
        assert_eq!(bits(clamp(-0.0, -1.0, 0.0)), bits(-0.0));
        // and the plain cases
        assert_eq!((min(1.0, 2.0), min(2.0, 1.0)), (1.0, 1.0));
        assert_eq!((max(1.0, 2.0), max(2.0, 1.0)), (2.0, 2.0));
        assert_eq!(
            [
                clamp(-3.0, -1.0, 1.0),
                clamp(3.0, -1.0, 1.0),
                clamp(0.5, -1.0, 1.0)
            ],
            [-1.0, 1.0, 0.5]
        );
        // crossed bounds: `lo` wins
        assert_eq!(clamp(0.0, 1.0, -1.0), 1.0);
    }

    /// A movement whose peak speed is exactly the profile's limit (as `f32`) is accepted; with the
    /// limit one `f32` step lower it is refused as too fast.
    #[test]
    fn a_peak_speed_exactly_at_the_limit_is_accepted() {
        let blob = pusher_blob(0.2, 3.0, TYPICAL);
        let mut pass = Replay::new_unchecked(&blob, &PLANAR_PUSHER_F32);
        let mut peak = [0.0f32; 3];
        let first = pass.evaluate(1.0);
        let mut note = |sp: &Setpoint<3>| {
            for j in 0..3 {
                peak[j] = peak[j].max(sp.velocity[j].abs());
            }
        };
        note(&first);
        while let Some(sp) = pass.tick_unclamped() {
            note(&sp);
        }
        let mut profile = PLANAR_PUSHER_F32;
        profile.max_speed = peak;
        // The blob's own limits (which only narrow the replay's clamping) one step below the
        // peaks, so that the header check passes for both profiles.
        let below: [f32; 3] = core::array::from_fn(|j| f32::from_bits(peak[j].to_bits() - 1));
        let limits = PLANAR_PUSHER_F32.position_limits;
        let at = SkillBlob::new(0.2, 4000, 1250, limits, below, TYPICAL).unwrap();
        assert!(Replay::new(&at, &profile).is_ok(), "peak {peak:?}");
        for j in 0..3 {
            let mut lower = profile;
            lower.max_speed[j] = below[j];
            let code = Replay::new(&at, &lower).err().map(|e| e.code());
            assert_eq!(
                code,
                Some(16),
                "joint {j}, limit one step below {}",
                peak[j]
            );
        }
    }

    /// Where the cheap sufficient test fails, `can_stop` decides by the exact bound: one step `s`
    /// below `A` with exactly `s` of room left stops in that one step (`g(s) = s`), though
    /// `s (s + 2A) <= 2A r` does not hold; a step 1 % longer cannot. Both directions.
    #[test]
    fn can_stop_falls_back_to_the_exact_bound() {
        let a = Axis::new(-2.0, 2.0, 3.0, 3.0, 0.004);
        let (up, down) = (
            a.hi_room - 0.5 * a.brake_accel,
            a.lo_room + 0.5 * a.brake_accel,
        );
        // the room as `f32` leaves it (about half of A, not exactly)
        let (r_up, r_down) = (a.hi_room - up, down - a.lo_room);
        for r in [r_up, r_down] {
            assert!(r > 0.0 && r < a.brake_accel);
            assert!(
                r * (r + a.two_brake) > a.two_brake * r,
                "the cheap test must fail here"
            );
        }
        assert!(a.can_stop(up, r_up));
        assert!(a.can_stop(down, -r_down));
        assert!(!a.can_stop(up, 1.01 * r_up));
        assert!(!a.can_stop(down, -1.01 * r_down));
    }

    /// Speeds beyond the limit are clamped to it with their sign.
    #[test]
    fn speeds_are_clamped_with_their_sign() {
        let a = Axis::new(-2.0, 2.0, 3.0, 3.0, 0.004);
        assert_eq!(a.clamp_speed(10.0), 3.0);
        assert_eq!(a.clamp_speed(-10.0), -3.0);
        assert_eq!(a.clamp_speed(-1.5), -1.5);
    }

    /// A target beyond a limit, from rest half a braking step inside the room: the joint moves
    /// towards it by exactly the room it can still stop in (`g^-1(r) = r` for `r < A`), ending at
    /// the edge of the room, never away from it and never past it. Both directions.
    #[test]
    fn a_target_beyond_a_limit_is_approached_as_far_as_braking_allows() {
        let a = Axis::new(-2.0, 2.0, 3.0, 3.0, 0.004);
        let mut up = AxisState {
            p: a.hi_room - 0.5 * a.brake_accel,
            d: 0.0,
        };
        let start = up.p;
        let (p, v) = a.limit(&mut up, 3.0, 5.0);
        assert!(p > start && p <= a.hi_room, "{start} -> {p}");
        assert!(
            (p - a.hi_room).abs() <= 2.0 * f32::EPSILON * 2.0,
            "{p} vs {}",
            a.hi_room
        );
        assert!(v > 0.0 && v <= 3.0);
        let mut down = AxisState {
            p: a.lo_room + 0.5 * a.brake_accel,
            d: 0.0,
        };
        let start = down.p;
        let (p, v) = a.limit(&mut down, -3.0, -5.0);
        assert!(p < start && p >= a.lo_room, "{start} -> {p}");
        assert!(
            (p - a.lo_room).abs() <= 2.0 * f32::EPSILON * 2.0,
            "{p} vs {}",
            a.lo_room
        );
        assert!((-3.0..0.0).contains(&v));
    }

    /// `ticks`, `next_tick` and `finished` follow a replay tick by tick: `N` ticks, the next one
    /// counting up from 0, finished exactly after the last.
    #[test]
    fn the_replay_counts_its_ticks() {
        let blob = SkillBlob::<3, 6>::new(
            0.2,
            4000,
            3,
            PLANAR_PUSHER_F32.position_limits,
            [3.0; 3],
            [[0.1; 6]; 3],
        )
        .unwrap();
        let mut r = Replay::new_unchecked(&blob, &PLANAR_PUSHER_F32);
        assert_eq!(r.ticks(), 3);
        for n in 0..3u16 {
            assert_eq!(r.next_tick(), n);
            assert!(!r.finished(), "finished before tick {n}");
            assert!(r.tick().is_some());
        }
        assert_eq!(r.next_tick(), 3);
        assert!(r.finished());
        assert!(r.tick().is_none());
    }

    /// `run` feeds every remaining tick to the sink and returns how many; `digest` is the FNV-1a of
    /// exactly those setpoints, folded here tick by tick.
    #[test]
    fn run_and_digest_cover_every_tick_of_the_movement() {
        let blob = pusher_blob(0.2, 3.0, TYPICAL);
        let p = &PLANAR_PUSHER_F32;
        let mut by_hand = Fnv1a64::new();
        let mut r = Replay::new_unchecked(&blob, p);
        let mut n = 0u32;
        while let Some(sp) = r.tick() {
            SetpointSink::<3>::setpoint(&mut by_hand, &sp);
            n += 1;
        }
        assert_eq!(n, u32::from(blob.ticks()));
        let mut sink = Fnv1a64::new();
        let mut r = Replay::new_unchecked(&blob, p);
        r.tick();
        assert_eq!(r.run(&mut sink), n - 1, "run counts the remaining ticks");
        assert_eq!(sink.count(), n - 1);
        assert_eq!(digest(&blob, p), by_hand.digest());
    }

    #[test]
    fn fnv1a_golden() {
        // FNV-1a 64 of "a" (reference value of the algorithm's authors).
        let mut h = Fnv1a64::new();
        h.write(b"a");
        assert_eq!(h.digest(), 0xaf63_dc4c_8601_ec8c);
    }

    proptest! {
        #![proptest_config(crate::testing::seeded(512, 10))]
        /// Whatever the weights (here +-5 rad, far outside the range, and speeds
        /// far above the limit) and the blob's velocity limit, every command stays in the range,
        /// within the rate and acceleration bounds, with no outward velocity at a limit, through the
        /// movement and the hold until rest.
        #[test]
        fn the_limiter_keeps_every_bound(
            w in proptest::array::uniform3(proptest::array::uniform6(-5.0f32..5.0)),
            width in 0.15f32..0.4,
            velocity_limit in 0.2f32..3.0,
        ) {
            let blob = pusher_blob(width, velocity_limit, w);
            if let Err(e) = check_bounds(&blob, &PLANAR_PUSHER_F32) {
                prop_assert!(false, "{}", e);
            }
        }

        /// A movement that keeps every bound with a margin of 5 % (and 1 mrad of
        /// braking room from the limits) is commanded exactly as the unclamped mean, bit for bit.
        #[test]
        fn a_feasible_movement_is_not_altered(
            centre in proptest::array::uniform3(-1.0f32..1.0),
            offsets in proptest::array::uniform3(proptest::array::uniform6(-0.4f32..0.4)),
            width in 0.2f32..0.4,
        ) {
            let w: [[f32; 6]; 3] = core::array::from_fn(|j| core::array::from_fn(|b| centre[j] + offsets[j][b]));
            let blob = pusher_blob(width, 3.0, w);
            prop_assert!(feasible(&blob, &PLANAR_PUSHER_F32), "the generator made an infeasible movement");
            prop_assert_eq!(check_bounds(&blob, &PLANAR_PUSHER_F32), Ok(0));
        }
    }

    proptest! {
        // Four of five random profiles are below the floor and skipped.
        #![proptest_config(ProptestConfig {
            max_global_rejects: 1 << 14,
            ..crate::testing::seeded(256, 11)
        })]
        /// The limiter keeps its bounds for every valid profile, not only the pusher's: ranges
        /// inside +-4 rad, speed limits 0.05-5 rad/s, accelerations 0.001-100 rad/s² (log-uniform;
        /// profiles below the floor of `RobotProfile::is_valid`, four position rounding steps per
        /// tick, are skipped, so that lowering the floor fails this test). Below the floor the
        /// bounds do fail: at a tick's acceleration of 0.02-0.3 rounding steps (near 0.005 rad/s²
        /// for a limit at 3.8 rad), 4 to 58 of 400 random blobs per level reached a limit at
        /// speed, breaking the acceleration bound up to 1000-fold; that is why the floor exists.
        #[test]
        fn the_limiter_keeps_every_bound_of_any_profile(
            w in proptest::array::uniform3(proptest::array::uniform6(-5.0f32..5.0)),
            width in 0.15f32..0.4,
            lo in proptest::array::uniform3(-4.0f32..3.9),
            span in proptest::array::uniform3(0.05f32..1.0),
            speed in proptest::array::uniform3(0.05f32..5.0),
            log_accel in proptest::array::uniform3(-3.0f32..2.0),
        ) {
            let mut profile = PLANAR_PUSHER_F32;
            for j in 0..3 {
                let hi = (lo[j] + span[j] * (4.0 - lo[j])).min(4.0);
                profile.position_limits[j] = [lo[j], hi];
                profile.max_speed[j] = speed[j];
                profile.max_acceleration[j] = libm::powf(10.0, log_accel[j]);
            }
            prop_assume!(profile.is_valid());
            let blob = SkillBlob::new(width, 4000, 1250, profile.position_limits, speed, w).unwrap();
            if let Err(e) = check_bounds_for(&blob, &profile, Some(500)) {
                prop_assert!(false, "{} (profile {:?})", e, profile);
            }
        }
    }

    proptest! {
        #![proptest_config(crate::testing::seeded(256, 12))]
        /// Below the acceleration floor (a profile `is_valid` refuses, given to the unchecked
        /// `Replay::new`) the acceleration bound cannot hold, and a joint may reach its limit at
        /// speed. What must still hold is the range and the limit's direction: every commanded
        /// position inside the range, no velocity pointing out of it at a limit, every speed
        /// within the limit. Here the range clamp and the velocity zeroing of `constrain` act
        /// (with any valid profile they never do). A tick's acceleration is 0.02-0.3 position
        /// rounding steps; ranges 0.01-0.2 rad wide near +-3.8 rad.
        #[test]
        fn below_the_acceleration_floor_the_range_still_holds(
            w in proptest::array::uniform3(proptest::array::uniform6(-5.0f32..5.0)),
            width in 0.15f32..0.4,
            centre in proptest::array::uniform3(prop_oneof![-3.8f32..-3.5, 3.5f32..3.8]),
            span in proptest::array::uniform3(0.01f32..0.2),
            speed in proptest::array::uniform3(0.05f32..5.0),
            steps in proptest::array::uniform3(0.02f32..0.3),
        ) {
            let mut profile = PLANAR_PUSHER_F32;
            let dt = profile.tick_s();
            for j in 0..3 {
                let range = [centre[j] - 0.5 * span[j], centre[j] + 0.5 * span[j]];
                let round = f32::EPSILON * range[0].abs().max(range[1].abs());
                profile.position_limits[j] = range;
                profile.max_speed[j] = speed[j];
                profile.max_acceleration[j] = steps[j] * round / (dt * dt);
            }
            prop_assert!(!profile.is_valid());
            let blob = SkillBlob::new(width, 4000, 1250, profile.position_limits, speed, w).unwrap();
            let mut r = Replay::new_unchecked(&blob, &profile);
            for n in 0..1750u32 {
                let sp = match r.tick() {
                    Some(sp) => sp,
                    None => r.hold(),
                };
                for j in 0..3 {
                    let [lo, hi] = profile.position_limits[j];
                    let (p, v) = (sp.position[j], sp.velocity[j]);
                    prop_assert!((lo..=hi).contains(&p), "tick {} joint {}: {} outside [{}, {}]", n, j, p, lo, hi);
                    prop_assert!(!((p >= hi && v > 0.0) || (p <= lo && v < 0.0)), "tick {} joint {}: velocity {} points out at {}", n, j, v, p);
                    prop_assert!(v.abs() <= speed[j], "tick {} joint {}: speed {}", n, j, v);
                }
            }
        }
    }

    proptest! {
        #![proptest_config(crate::testing::seeded(64, 5))]
        /// Positions within 1e-5 rad whatever the weights; velocities within 1e-5 relative to the
        /// movement's peak speed (at least 1 rad/s): for wild random weights (neighbouring weights
        /// 4 rad apart, peak speeds of several rad/s) the `U / S - C p` difference loses a few bits.
        #[test]
        fn within_1e5_rad_of_f64_for_random_skills(
            w in proptest::array::uniform3(proptest::array::uniform6(-2.5f64..2.5)),
            width in 0.15f64..0.4,
        ) {
            let (ep, ev, peak) = max_error(&w, width);
            prop_assert!(ep < 1e-5, "position error {:e}", ep);
            prop_assert!(ev < 1e-5 * peak.max(1.0), "velocity error {:e}, peak speed {:e}", ev, peak);
        }

    }
}
