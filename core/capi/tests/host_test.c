/*
 * The host test of the C interface (core/capi/include/reprise.h), built with the system C
 * compiler against the host static library by tests/tests/c_interface.rs, once per shipped robot
 * (robot_data.c: its profile and blob, written by the Rust test).
 *
 *   host_test DIGEST        replay the blob, compare the FNV-1a digest with DIGEST (hex, the
 *                           host's `reprise_core::tick::digest`), check every setpoint against
 *                           the profile and every error code; print "c interface: N passed, 0 failed"
 *   host_test --loop N      only tick N full replays (for `cargo xtask icount` under callgrind)
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reprise.h"
#include "robot_data.h"

static int passed, failed;

#define CHECK(cond, ...)                                        \
    do {                                                        \
        if (cond) {                                             \
            passed++;                                           \
        } else {                                                \
            failed++;                                           \
            fprintf(stderr, "FAILED %s:%d: ", __FILE__, __LINE__); \
            fprintf(stderr, __VA_ARGS__);                       \
            fprintf(stderr, "\n");                              \
        }                                                       \
    } while (0)

static uint64_t fnv_setpoint(uint64_t h, const reprise_setpoint_t *sp) {
    for (int part = 0; part < 2; part++) {
        const float *x = part == 0 ? sp->position : sp->velocity;
        for (uint32_t j = 0; j < sp->joints; j++) {
            uint32_t u;
            memcpy(&u, &x[j], 4);
            for (int b = 0; b < 4; b++) {
                h ^= (u >> (8 * b)) & 0xffu;
                h *= 0x100000001b3ull;
            }
        }
    }
    return h;
}

static reprise_replay_t replay;

static int32_t init_with(const uint8_t *blob, size_t len, const reprise_profile_t *profile) {
    return reprise_replay_init(&replay, sizeof replay, blob, len, profile);
}

/* A copy of the blob with byte `at` xor-ed with `mask`. */
static uint8_t *flipped(size_t at, uint8_t mask) {
    uint8_t *b = malloc(robot_blob_len + 1);
    memcpy(b, robot_blob, robot_blob_len);
    b[at] ^= mask;
    return b;
}

static void replay_and_bounds(uint64_t expected) {
    int32_t rc = init_with(robot_blob, robot_blob_len, &robot_profile);
    CHECK(rc == REPRISE_OK, "init of the robot's blob: %d", rc);
    reprise_info_t info;
    CHECK(reprise_replay_info(&replay, &info) == REPRISE_OK, "info");
    CHECK(info.joints == robot_profile.joints, "joints %u", info.joints);
    CHECK(info.tick_us == robot_profile.tick_us, "tick %u", info.tick_us);
    CHECK(reprise_shape_supported(info.joints, info.basis) == 1, "shape supported");
    CHECK(reprise_blob_len(info.joints, info.basis) == robot_blob_len, "blob length");
    CHECK(info.next_tick == 0, "next tick %u", info.next_tick);

    const float dt = (float)robot_profile.tick_us * 1e-6f;
    reprise_setpoint_t sp, prev;
    CHECK(reprise_replay_hold(&replay, &prev) == REPRISE_OK && prev.moving == 0,
          "hold before the start");
    uint64_t h = 0xcbf29ce484222325ull;
    uint32_t n = 0, out_of_bounds = 0;
    for (;;) {
        CHECK(reprise_replay_tick(&replay, &sp) == REPRISE_OK, "tick %u", n);
        if (!sp.moving) break;
        h = fnv_setpoint(h, &sp);
        n++;
        for (uint32_t j = 0; j < sp.joints; j++) {
            const reprise_joint_limits_t *l = &robot_profile.limits[j];
            float step = fabsf(sp.position[j] - prev.position[j]);
            if (!(sp.position[j] >= l->min && sp.position[j] <= l->max) ||
                fabsf(sp.velocity[j]) > l->max_speed || step > l->max_speed * dt * 1.001f)
                out_of_bounds++;
        }
        prev = sp;
    }
    CHECK(n == info.ticks, "%u movement ticks, the blob has %u", n, info.ticks);
    CHECK(out_of_bounds == 0, "%u setpoints out of the profile", out_of_bounds);
    CHECK(h == expected, "digest %016llx, the host's %016llx", (unsigned long long)h,
          (unsigned long long)expected);
    /* After the movement: the hold brakes to rest and stays there. */
    uint32_t k = 0;
    do {
        reprise_replay_tick(&replay, &sp);
        reprise_replay_info(&replay, &info);
    } while (!info.at_rest && ++k < 100000);
    CHECK(info.at_rest && sp.moving == 0, "at rest after the movement (%u hold ticks)", k);
    CHECK(info.next_tick == info.ticks, "next tick %u", info.next_tick);
}

static void stop_early(void) {
    /* Stop halfway: the hold decelerates within the acceleration limit, then holds still. */
    init_with(robot_blob, robot_blob_len, &robot_profile);
    reprise_info_t info;
    reprise_replay_info(&replay, &info);
    reprise_setpoint_t sp, prev, before;
    for (uint32_t i = 0; i < info.ticks / 2; i++) {
        before = prev;
        reprise_replay_tick(&replay, &prev);
    }
    const float dt = (float)robot_profile.tick_us * 1e-6f;
    uint32_t k = 0, too_hard = 0;
    float worst = 0.0f;
    do {
        reprise_replay_hold(&replay, &sp);
        /* The commanded positions' second difference: the change of step, at most amax dt^2
         * (with the f32 rounding of three positions). */
        for (uint32_t j = 0; j < sp.joints; j++) {
            const reprise_joint_limits_t *l = &robot_profile.limits[j];
            float d2 = fabsf((sp.position[j] - prev.position[j]) - (prev.position[j] - before.position[j]));
            float bound = l->max_acceleration * dt * dt;
            float round = 4.0f * 1.2e-7f * fmaxf(fabsf(l->min), fabsf(l->max));
            if (d2 / bound > worst) worst = d2 / bound;
            if (d2 > bound * 1.001f + round) too_hard++;
        }
        before = prev;
        prev = sp;
        reprise_replay_info(&replay, &info);
    } while (!info.at_rest && ++k < 100000);
    CHECK(info.at_rest, "the hold came to rest");
    CHECK(too_hard == 0, "%u hold ticks braked harder than the profile (worst %.4f of amax)",
          too_hard, worst);
    CHECK(info.next_tick == info.ticks / 2, "the hold does not advance the movement");
}

static void refusals(void) {
    const reprise_profile_t *p = &robot_profile;
    reprise_setpoint_t sp;
    reprise_info_t info;
    /* Null pointers and a short state. */
    CHECK(reprise_replay_init(NULL, sizeof replay, robot_blob, robot_blob_len, p) == REPRISE_ERR_NULL, "null state");
    CHECK(reprise_replay_init(&replay, sizeof replay, NULL, robot_blob_len, p) == REPRISE_ERR_NULL, "null blob");
    CHECK(reprise_replay_init(&replay, sizeof replay, robot_blob, robot_blob_len, NULL) == REPRISE_ERR_NULL, "null profile");
    CHECK(reprise_replay_init(&replay, sizeof replay - 1, robot_blob, robot_blob_len, p) == REPRISE_ERR_STATE_TOO_SMALL, "short state");
    CHECK(reprise_replay_tick(NULL, &sp) == REPRISE_ERR_NULL, "tick null state");
    CHECK(reprise_replay_tick(&replay, NULL) == REPRISE_ERR_NULL, "tick null setpoint");
    CHECK(reprise_replay_hold(&replay, NULL) == REPRISE_ERR_NULL, "hold null setpoint");
    CHECK(reprise_replay_info(&replay, NULL) == REPRISE_ERR_NULL, "info null");

    /* A state never initialised, and one whose last init failed. */
    static reprise_replay_t fresh;
    CHECK(reprise_replay_tick(&fresh, &sp) == REPRISE_ERR_NOT_INITIALISED, "fresh state");
    CHECK(init_with(robot_blob, robot_blob_len, p) == REPRISE_OK, "init");
    CHECK(init_with(robot_blob, robot_blob_len - 1, p) == REPRISE_ERR_TRUNCATED, "truncated");
    CHECK(reprise_replay_tick(&replay, &sp) == REPRISE_ERR_NOT_INITIALISED, "after a failed init");
    CHECK(reprise_replay_info(&replay, &info) == REPRISE_ERR_NOT_INITIALISED, "info after a failed init");

    /* The blob's own defects: the Rust core's codes. */
    uint8_t *b = flipped(0, 0x01);
    CHECK(init_with(b, robot_blob_len, p) == REPRISE_ERR_BAD_MAGIC, "magic");
    free(b);
    b = flipped(4, 0x02);
    CHECK(init_with(b, robot_blob_len, p) == REPRISE_ERR_UNKNOWN_VERSION, "version");
    free(b);
    b = flipped(robot_blob_len - 9, 0x10);
    CHECK(init_with(b, robot_blob_len, p) == REPRISE_ERR_BAD_CRC, "crc");
    free(b);
    b = flipped(0, 0);
    CHECK(init_with(b, robot_blob_len + 1, p) == REPRISE_ERR_OVERSIZED, "oversized");
    CHECK(init_with(b, 3, p) == REPRISE_ERR_TRUNCATED, "a 3-byte blob");
    CHECK(init_with(b, 0, p) == REPRISE_ERR_TRUNCATED, "an empty blob");
    b[6] = 3; /* 3 basis functions: a shape no build holds by default */
    CHECK(init_with(b, robot_blob_len, p) == REPRISE_ERR_UNSUPPORTED_SHAPE, "unsupported shape");
    free(b);

    /* Another number of joints than the profile's. */
    reprise_profile_t q = *p;
    q.joints = p->joints == 1 ? 2 : p->joints - 1;
    CHECK(init_with(robot_blob, robot_blob_len, &q) == REPRISE_ERR_SHAPE_MISMATCH, "joints");

    /* Invalid profiles. */
    q = *p; q.joints = 0;
    CHECK(init_with(robot_blob, robot_blob_len, &q) == REPRISE_ERR_INVALID_PROFILE, "0 joints");
    q = *p; q.joints = REPRISE_MAX_JOINTS + 1;
    CHECK(init_with(robot_blob, robot_blob_len, &q) == REPRISE_ERR_INVALID_PROFILE, "9 joints");
    q = *p; q.tick_us = 0;
    CHECK(init_with(robot_blob, robot_blob_len, &q) == REPRISE_ERR_INVALID_PROFILE, "tick 0");
    q = *p; q.tick_us = 70000;
    CHECK(init_with(robot_blob, robot_blob_len, &q) == REPRISE_ERR_INVALID_PROFILE, "tick 70 ms");
    q = *p; q.max_ticks = 65536;
    CHECK(init_with(robot_blob, robot_blob_len, &q) == REPRISE_ERR_INVALID_PROFILE, "65536 ticks");
    q = *p; q.limits[0].min = q.limits[0].max;
    CHECK(init_with(robot_blob, robot_blob_len, &q) == REPRISE_ERR_INVALID_PROFILE, "empty range");
    q = *p; q.limits[0].max_speed = NAN;
    CHECK(init_with(robot_blob, robot_blob_len, &q) == REPRISE_ERR_INVALID_PROFILE, "NaN speed");
    q = *p; q.limits[0].max_acceleration = 1e-9f;
    CHECK(init_with(robot_blob, robot_blob_len, &q) == REPRISE_ERR_INVALID_PROFILE, "tiny acceleration");
    q = *p; q.range_tolerance = -1.0f;
    CHECK(init_with(robot_blob, robot_blob_len, &q) == REPRISE_ERR_INVALID_PROFILE, "negative tolerance");

    /* The profile's refusals. */
    q = *p; q.tick_us = p->tick_us + 1;
    CHECK(init_with(robot_blob, robot_blob_len, &q) == REPRISE_ERR_TICK_PERIOD, "tick period");
    q = *p; q.max_ticks = 1;
    CHECK(init_with(robot_blob, robot_blob_len, &q) == REPRISE_ERR_TICK_COUNT, "tick count");
    q = *p; q.limits[0].min = p->limits[0].min + 0.01f;
    CHECK(init_with(robot_blob, robot_blob_len, &q) == REPRISE_ERR_POSITION_LIMITS, "position limits");
    q = *p; q.limits[0].max_speed = p->limits[0].max_speed * 0.5f;
    CHECK(init_with(robot_blob, robot_blob_len, &q) == REPRISE_ERR_VELOCITY_LIMIT, "velocity limit");
    CHECK(init_with(robot_blob, robot_blob_len, p) == REPRISE_OK, "the good blob again");
}

int main(int argc, char **argv) {
    if (argc == 3 && strcmp(argv[1], "--loop") == 0) {
        long n = atol(argv[2]);
        reprise_setpoint_t sp;
        uint64_t h = 0;
        for (long i = 0; i < n; i++) {
            if (init_with(robot_blob, robot_blob_len, &robot_profile) != REPRISE_OK) return 2;
            for (;;) {
                reprise_replay_tick(&replay, &sp);
                if (!sp.moving) break;
                h = fnv_setpoint(h, &sp);
            }
        }
        reprise_info_t info;
        reprise_replay_info(&replay, &info);
        printf("ticks: %ld\n", n * (long)info.ticks);
        printf("checksum: %016llx\n", (unsigned long long)h);
        return 0;
    }
    if (argc != 2) {
        fprintf(stderr, "usage: host_test DIGEST | host_test --loop N\n");
        return 2;
    }
    uint64_t expected = strtoull(argv[1], NULL, 16);
    replay_and_bounds(expected);
    stop_early();
    refusals();
    printf("c interface (%s): %d passed, %d failed\n", robot_name, passed, failed);
    return failed == 0 ? 0 : 1;
}
