/*
 * Reprise C firmware example: replays a skill blob at its robot's control tick on a Cortex-M4F,
 * then again through an inner loop at an integer multiple of the tick, through the C interface of
 * the core (core/capi/include/reprise.h).
 *
 * Runs on QEMU's mps2-an386 (Cortex-M4 with FPU); `cargo xtask qemu-c` builds it once per example
 * robot (planar pusher, 7-joint arm, single axis) and compares the digests it prints with the
 * host's replay of the same blob. The robot's profile, the blob and the inner rate come from
 * robot_data.c, which `cargo xtask qemu-c` writes from the robot file (host-sim/robots/) and the
 * blob.
 *
 * 1. Check the blob against the compiled-in profile (reprise_replay_init). On refusal: hold the
 *    safe posture, print "blob refused: error code <c>" and exit with 10 + c.
 * 2. SysTick at the profile's tick; every tick: reprise_replay_tick, then command the setpoint (here:
 *    fold it into an FNV-1a digest, the same the host computes). After the movement: the hold until
 *    the joints are at rest, then "digest: <hex>".
 * 3. The inner loop: reprise_subticks_init at robot_subtick_rate setpoints per tick, SysTick at
 *    tick_us / rate, every inner period reprise_subticks_next (the same movement from its start,
 *    within the profile at the inner rate), then the hold until rest; "sub-tick digest: <hex>",
 *    the stack's high-water mark, exit 0.
 *
 * The tick replay and the sub-tick replay share one static buffer (a union): a sub-tick state
 * holds a replay of its own, so a controller runs one of them at a time and keeps the larger,
 * REPRISE_SUBTICKS_BYTES.
 */
#include <stdint.h>
#include <stddef.h>

#include "reprise.h"
#include "robot_data.h"
#include "semihosting.h"

/* QEMU's mps2-an386 models the board's 25 MHz SYSCLK, which drives SysTick. */
#define CORE_CLOCK_HZ 25000000u
/* Ticks to hold after the movement before exiting under QEMU. */
#define HOLD_TICKS 25u
/* Exit status on a refused blob: this plus the error code. */
#define EXIT_BLOB_REFUSED 10

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SCB_ICSR (*(volatile uint32_t *)0xE000ED04u)
#define ICSR_PENDSTCLR (1u << 25)

/* The bytes of stack used so far (startup.c paints the stack before main). */
uint32_t stack_peak_bytes(void);

static volatile uint32_t ticks_raised;

void SysTick_Handler(void) { ticks_raised++; }

/* FNV-1a (64 bit) over the little-endian bits of the J positions, then the J velocities, of every
 * movement tick: the digest `reprise replay --digest` prints. */
static uint64_t fnv_setpoint(uint64_t h, const reprise_setpoint_t *sp) {
    for (int part = 0; part < 2; part++) {
        const float *x = part == 0 ? sp->position : sp->velocity;
        for (uint32_t j = 0; j < sp->joints; j++) {
            union { float f; uint32_t u; } bits = { .f = x[j] };
            for (int b = 0; b < 4; b++) {
                h ^= (bits.u >> (8 * b)) & 0xffu;
                h *= 0x100000001b3ull;
            }
        }
    }
    return h;
}

/* Caller-owned state, no malloc: the tick replay, later the sub-tick replay, in the same bytes. */
static union {
    reprise_replay_t replay;
    reprise_subticks_t inner;
} state;

static void refuse(int32_t rc) {
    /* A real controller keeps every joint where it is, zero velocity, brakes engaged. */
    sh_puts("safe posture: holding every joint at its current position, zero velocity\n");
    sh_puts("blob refused: error code ");
    sh_putu(rc);
    sh_puts("\n");
    sh_exit(EXIT_BLOB_REFUSED + rc);
}

/* SysTick every `period_us` / `divisor` microseconds (core clock, interrupt, enable). */
static void start_timer(uint32_t period_us, uint32_t divisor) {
    SYST_CSR = 0;
    SCB_ICSR = ICSR_PENDSTCLR; /* no period of the previous loop left pending */
    SYST_RVR = CORE_CLOCK_HZ / 1000000u * period_us / divisor - 1u;
    SYST_CVR = 0;
    ticks_raised = 0;
    SYST_CSR = 0x7u;
}

/* Sleep until the timer has raised more than `seen` periods. */
static void wait_for(uint32_t seen) {
    while (ticks_raised <= seen) {
        __asm volatile("wfi");
    }
}

int main(void) {
    sh_puts("reprise C firmware: robot ");
    sh_puts(robot_name);
    sh_puts("\n");
    int32_t rc = reprise_replay_init(&state.replay, sizeof state.replay, robot_blob,
                                     robot_blob_len, &robot_profile);
    if (rc != REPRISE_OK) refuse(rc);
    reprise_info_t info;
    reprise_replay_info(&state.replay, &info);
    sh_puts("joints ");
    sh_putu(info.joints);
    sh_puts(", basis ");
    sh_putu(info.basis);
    sh_puts(", ticks ");
    sh_putu(info.ticks);
    sh_puts(" of ");
    sh_putu(info.tick_us);
    sh_puts(" us\n");

    /* The tick loop. */
    start_timer(robot_profile.tick_us, 1);
    uint64_t digest = 0xcbf29ce484222325ull;
    uint32_t seen = 0, held = 0, moving = 1;
    reprise_setpoint_t sp;
    while (moving || held < HOLD_TICKS || !info.at_rest) {
        wait_for(seen++);
        reprise_replay_tick(&state.replay, &sp);
        moving = sp.moving;
        if (moving) {
            digest = fnv_setpoint(digest, &sp);
        } else {
            held++;
        }
        reprise_replay_info(&state.replay, &info);
    }
    SYST_CSR = 0;
    sh_puts("ticks: ");
    sh_putu(info.ticks);
    sh_puts(", held ");
    sh_putu(held);
    sh_puts("\ndigest: ");
    sh_puthex64(digest);
    sh_puts("\n");

    /* The inner loop: `rate` setpoints per skill tick, the same movement once more. */
    uint32_t rate = robot_subtick_rate, max = 0;
    reprise_subticks_max_rate(&robot_profile, &max);
    rc = reprise_subticks_init(&state.inner, sizeof state.inner, robot_blob, robot_blob_len,
                               &robot_profile, rate);
    if (rc != REPRISE_OK) refuse(rc);
    start_timer(robot_profile.tick_us, rate);
    uint64_t sub_digest = 0xcbf29ce484222325ull;
    uint32_t sub_ticks = 0;
    seen = 0, held = 0, moving = 1;
    while (moving || held < HOLD_TICKS * rate || !info.at_rest) {
        wait_for(seen++);
        reprise_subticks_next(&state.inner, &sp);
        moving = sp.moving;
        if (moving) {
            sub_digest = fnv_setpoint(sub_digest, &sp);
            sub_ticks++;
        } else {
            held++;
        }
        reprise_subticks_info(&state.inner, &info);
    }
    SYST_CSR = 0;
    sh_puts("sub-ticks: ");
    sh_putu(sub_ticks);
    sh_puts(" at ");
    sh_putu(rate);
    sh_puts(" per tick (largest ");
    sh_putu(max);
    sh_puts("), held ");
    sh_putu(held);
    sh_puts("\nsub-tick digest: ");
    sh_puthex64(sub_digest);
    sh_puts("\nstack: ");
    sh_putu(stack_peak_bytes());
    sh_puts(" bytes\n");
    sh_exit(0);
}
