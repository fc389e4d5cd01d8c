/*
 * Reprise C firmware example: replays a skill blob at its robot's control tick on a Cortex-M4F,
 * through the C interface of the core (core/capi/include/reprise.h).
 *
 * Runs on QEMU's mps2-an386 (Cortex-M4 with FPU); `cargo xtask qemu` builds it once per example
 * robot (planar pusher, 7-joint arm, single axis) and compares the digest it prints with the
 * host's replay of the same blob. The robot's profile and the blob come from robot_data.c, which
 * `cargo xtask qemu` writes from the robot file (host-sim/robots/) and the blob.
 *
 * 1. Check the blob against the compiled-in profile (reprise_replay_init). On refusal: hold the
 *    safe posture, print "blob refused: error code <c>" and exit with 10 + c.
 * 2. SysTick at the profile's tick; every tick: reprise_replay_tick, then command the setpoint (here:
 *    fold it into an FNV-1a digest, the same the host computes).
 * 3. After the movement: the hold until the joints are at rest, then "digest: <hex>" and exit 0.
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

static reprise_replay_t replay; /* caller-owned state: no malloc */

int main(void) {
    sh_puts("reprise C firmware: robot ");
    sh_puts(robot_name);
    sh_puts("\n");
    int32_t rc = reprise_replay_init(&replay, sizeof replay, robot_blob, robot_blob_len,
                                     &robot_profile);
    if (rc != REPRISE_OK) {
        /* A real controller keeps every joint where it is, zero velocity, brakes engaged. */
        sh_puts("safe posture: holding every joint at its current position, zero velocity\n");
        sh_puts("blob refused: error code ");
        sh_putu(rc);
        sh_puts("\n");
        sh_exit(EXIT_BLOB_REFUSED + rc);
    }
    reprise_info_t info;
    reprise_replay_info(&replay, &info);
    sh_puts("joints ");
    sh_putu(info.joints);
    sh_puts(", basis ");
    sh_putu(info.basis);
    sh_puts(", ticks ");
    sh_putu(info.ticks);
    sh_puts(" of ");
    sh_putu(info.tick_us);
    sh_puts(" us\n");

    SYST_RVR = CORE_CLOCK_HZ / 1000000u * robot_profile.tick_us - 1u;
    SYST_CVR = 0;
    SYST_CSR = 0x7u; /* core clock, interrupt, enable */

    uint64_t digest = 0xcbf29ce484222325ull;
    uint32_t seen = 0, held = 0, moving = 1;
    reprise_setpoint_t sp;
    while (moving || held < HOLD_TICKS || !info.at_rest) {
        while (ticks_raised <= seen) {
            __asm volatile("wfi");
        }
        seen++;
        reprise_replay_tick(&replay, &sp);
        moving = sp.moving;
        if (moving) {
            digest = fnv_setpoint(digest, &sp);
        } else {
            held++;
        }
        reprise_replay_info(&replay, &info);
    }
    SYST_CSR = 0;
    sh_puts("ticks: ");
    sh_putu(info.ticks);
    sh_puts(", held ");
    sh_putu(held);
    sh_puts("\ndigest: ");
    sh_puthex64(digest);
    sh_puts("\n");
    sh_exit(0);
}
