/*
 * The host test of the C interface (core/capi/include/reprise.h), built with the system C
 * compiler against the host static library by tests/tests/c_interface.rs, once per shipped robot
 * (robot_data.c: its profile and blob, written by the Rust test).
 *
 *   host_test DIGEST SUBDIGEST
 *                           replay the blob, compare the FNV-1a digest with DIGEST (hex, the
 *                           host's `reprise_core::tick::digest`), check every setpoint against
 *                           the profile and every error code; the same for the sub-tick calls at
 *                           SUBTICK_RATE (digest SUBDIGEST, Rust's `SubTicks`), bounds at the
 *                           inner rate, and at rate 1 bit for bit the tick's; print
 *                           "c interface: N passed, 0 failed"
 *   host_test --loop N      only tick N full replays (for `cargo xtask icount` under callgrind)
 *   host_test --subloop N   only N full sub-tick replays at SUBTICK_RATE (the same)
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reprise.h"
#include "robot_data.h"

/* The inner rate of the sub-tick checks: reprise_robot::examples::SUBTICK_RATE, from
 * robot_data.c. */
#define SUBTICK_RATE robot_subtick_rate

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
static reprise_subticks_t subticks;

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
    /* The state is checked before the setpoint pointer (each shape's code checks that one). */
    CHECK(reprise_replay_tick(&fresh, NULL) == REPRISE_ERR_NOT_INITIALISED, "fresh state, null setpoint");
    CHECK(reprise_replay_hold(&fresh, NULL) == REPRISE_ERR_NOT_INITIALISED, "hold, fresh state, null setpoint");
    /* The state's first four bytes are its tag, 0x52505253 + i for the i-th shape built (lib.rs):
     * a tag below the first and one past the 104 shapes of the every-shape build name no shape. */
    {
        static reprise_replay_t bad;
        const uint32_t tags[] = {0x52505253u - 1u, 0x52505253u + 104u, 0u, 0xffffffffu};
        for (size_t i = 0; i < sizeof tags / sizeof tags[0]; i++) {
            CHECK(init_with(robot_blob, robot_blob_len, p) == REPRISE_OK, "init");
            memcpy(&bad, &replay, sizeof bad);
            memcpy(&bad, &tags[i], sizeof tags[i]);
            CHECK(reprise_replay_tick(&bad, &sp) == REPRISE_ERR_NOT_INITIALISED, "tag %08x", (unsigned)tags[i]);
            CHECK(reprise_replay_info(&bad, &info) == REPRISE_ERR_NOT_INITIALISED, "info, tag %08x", (unsigned)tags[i]);
        }
    }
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

static int32_t sub_init(const uint8_t *blob, size_t len, const reprise_profile_t *profile,
                        uint32_t rate) {
    return reprise_subticks_init(&subticks, sizeof subticks, blob, len, profile, rate);
}

static int same_bits(const reprise_setpoint_t *a, const reprise_setpoint_t *b) {
    return a->joints == b->joints && a->moving == b->moving &&
           memcmp(a->position, b->position, a->joints * sizeof(float)) == 0 &&
           memcmp(a->velocity, b->velocity, a->joints * sizeof(float)) == 0;
}

/* At rate 1 every sub-tick setpoint is the tick's, bit for bit: the movement, the hold after it
 * and a hold asked for halfway. */
static void subticks_at_rate_one(void) {
    CHECK(init_with(robot_blob, robot_blob_len, &robot_profile) == REPRISE_OK, "init");
    CHECK(sub_init(robot_blob, robot_blob_len, &robot_profile, 1) == REPRISE_OK, "sub init x1");
    reprise_info_t info;
    reprise_replay_info(&replay, &info);
    reprise_setpoint_t a, b;
    uint32_t differ = 0, n = 0;
    for (uint32_t k = 0; k < info.ticks + 200; k++) {
        if (k == info.ticks / 3) {
            /* A stop of 20 ticks in the first third, then the movement resumes. */
            for (int h = 0; h < 20; h++) {
                reprise_replay_hold(&replay, &a);
                reprise_subticks_hold(&subticks, &b);
                differ += !same_bits(&a, &b);
                n++;
            }
        }
        reprise_replay_tick(&replay, &a);
        reprise_subticks_next(&subticks, &b);
        differ += !same_bits(&a, &b);
        n++;
    }
    CHECK(differ == 0, "%u of %u setpoints at rate 1 differ from the tick's", differ, n);
    reprise_info_t si;
    CHECK(reprise_subticks_info(&subticks, &si) == REPRISE_OK && si.rate == 1 &&
              si.ticks == info.ticks && si.next_tick == info.ticks,
          "sub-tick info at rate 1");
}

/* At SUBTICK_RATE: the digest of the movement's sub-ticks is Rust's, every sub-tick keeps the
 * profile at the inner period (range, speed, change of step), and the hold comes to rest. */
static void subticks_in_bounds(uint64_t expected) {
    uint32_t m = SUBTICK_RATE;
    CHECK(sub_init(robot_blob, robot_blob_len, &robot_profile, m) == REPRISE_OK, "sub init");
    reprise_info_t info;
    CHECK(reprise_subticks_info(&subticks, &info) == REPRISE_OK, "sub info");
    CHECK(info.rate == m && info.joints == robot_profile.joints &&
              info.tick_us == robot_profile.tick_us && info.next_tick == 0,
          "sub info: rate %u, joints %u, tick %u", info.rate, info.joints, info.tick_us);
    const float dt = (float)robot_profile.tick_us * 1e-6f / (float)m;
    reprise_setpoint_t sp, prev, before;
    reprise_subticks_hold(&subticks, &prev); /* the start posture */
    before = prev;
    uint64_t h = 0xcbf29ce484222325ull;
    uint32_t n = 0, holds = 0, bad = 0;
    float worst = 0.0f;
    for (;;) {
        CHECK(reprise_subticks_next(&subticks, &sp) == REPRISE_OK, "sub-tick %u", n);
        if (sp.moving) {
            h = fnv_setpoint(h, &sp);
            n++;
        } else {
            holds++;
        }
        for (uint32_t j = 0; j < sp.joints; j++) {
            const reprise_joint_limits_t *l = &robot_profile.limits[j];
            float round = 4.0f * 1.2e-7f * fmaxf(fabsf(l->min), fabsf(l->max));
            float step = sp.position[j] - prev.position[j];
            float d2 = fabsf(step - (prev.position[j] - before.position[j]));
            float bound = l->max_acceleration * dt * dt;
            if (n + holds > 2 && d2 / bound > worst) worst = d2 / bound;
            if (!(sp.position[j] >= l->min && sp.position[j] <= l->max) ||
                fabsf(sp.velocity[j]) > l->max_speed ||
                fabsf(step) > l->max_speed * dt * 1.001f + round ||
                (n + holds > 2 && d2 > bound * 1.001f + round))
                bad++;
        }
        before = prev;
        prev = sp;
        reprise_subticks_info(&subticks, &info);
        if (!sp.moving && info.at_rest) break;
        if (holds > 1000000) break;
    }
    CHECK(n == m * info.ticks, "%u movement sub-ticks, expected %u x %u", n, m, info.ticks);
    CHECK(bad == 0, "%u sub-tick setpoints out of the profile at the inner rate (worst change of "
          "step %.3f of the bound)", bad, worst);
    CHECK(info.at_rest, "the sub-tick hold came to rest (%u sub-ticks)", holds);
    CHECK(h == expected, "sub-tick digest %016llx, Rust's %016llx", (unsigned long long)h,
          (unsigned long long)expected);
}

static void subtick_refusals(void) {
    const reprise_profile_t *p = &robot_profile;
    reprise_setpoint_t sp;
    reprise_info_t info;
    uint32_t max = 0;
    CHECK(sizeof(reprise_subticks_t) == REPRISE_SUBTICKS_BYTES, "the state's size");
    CHECK(reprise_subticks_max_rate(p, &max) == REPRISE_OK && max >= SUBTICK_RATE,
          "max rate %u", max);
    CHECK(reprise_subticks_max_rate(NULL, &max) == REPRISE_ERR_NULL, "max rate, null profile");
    CHECK(reprise_subticks_max_rate(p, NULL) == REPRISE_ERR_NULL, "max rate, null out");
    reprise_profile_t q = *p;
    q.joints = 0;
    CHECK(reprise_subticks_max_rate(&q, &max) == REPRISE_ERR_INVALID_PROFILE, "max rate, 0 joints");
    q = *p; q.limits[0].max_acceleration = 1e-9f;
    CHECK(reprise_subticks_max_rate(&q, &max) == REPRISE_ERR_INVALID_PROFILE, "max rate, invalid");
    reprise_subticks_max_rate(p, &max);

    CHECK(reprise_subticks_init(NULL, sizeof subticks, robot_blob, robot_blob_len, p, 2) == REPRISE_ERR_NULL, "null state");
    CHECK(reprise_subticks_init(&subticks, sizeof subticks, NULL, robot_blob_len, p, 2) == REPRISE_ERR_NULL, "null blob");
    CHECK(reprise_subticks_init(&subticks, sizeof subticks, robot_blob, robot_blob_len, NULL, 2) == REPRISE_ERR_NULL, "null profile");
    CHECK(reprise_subticks_init(&subticks, sizeof subticks - 1, robot_blob, robot_blob_len, p, 2) == REPRISE_ERR_STATE_TOO_SMALL, "short state");
    CHECK(reprise_subticks_init(&subticks, REPRISE_REPLAY_BYTES, robot_blob, robot_blob_len, p, 2) == REPRISE_ERR_STATE_TOO_SMALL, "a replay's size");
    CHECK(sub_init(robot_blob, robot_blob_len, p, 0) == REPRISE_ERR_RATE, "rate 0");
    CHECK(sub_init(robot_blob, robot_blob_len, p, max + 1) == REPRISE_ERR_RATE, "rate max + 1");
    CHECK(sub_init(robot_blob, robot_blob_len, p, 70000) == REPRISE_ERR_RATE, "rate 70000");
    CHECK(reprise_subticks_next(&subticks, &sp) == REPRISE_ERR_NOT_INITIALISED, "after a refused rate");
    CHECK(sub_init(robot_blob, robot_blob_len, p, max) == REPRISE_OK, "rate max");
    CHECK(reprise_subticks_next(NULL, &sp) == REPRISE_ERR_NULL, "next null state");
    CHECK(reprise_subticks_next(&subticks, NULL) == REPRISE_ERR_NULL, "next null setpoint");
    CHECK(reprise_subticks_hold(&subticks, NULL) == REPRISE_ERR_NULL, "hold null setpoint");
    CHECK(reprise_subticks_info(&subticks, NULL) == REPRISE_ERR_NULL, "info null");
    static reprise_subticks_t fresh;
    CHECK(reprise_subticks_next(&fresh, &sp) == REPRISE_ERR_NOT_INITIALISED, "fresh state");
    /* A replay's state is not a sub-tick state, and the other way round (distinct tags). */
    CHECK(init_with(robot_blob, robot_blob_len, p) == REPRISE_OK, "replay init");
    static reprise_subticks_t as_sub;
    memcpy(&as_sub, &replay, sizeof replay);
    CHECK(reprise_subticks_next(&as_sub, &sp) == REPRISE_ERR_NOT_INITIALISED, "a replay's state");
    memcpy(&replay, &subticks, sizeof replay);
    CHECK(reprise_replay_tick(&replay, &sp) == REPRISE_ERR_NOT_INITIALISED, "a sub-tick state");
    /* The blob's and the profile's refusals: the codes of reprise_replay_init. */
    uint8_t *b = flipped(robot_blob_len - 9, 0x10);
    CHECK(sub_init(b, robot_blob_len, p, 2) == REPRISE_ERR_BAD_CRC, "crc");
    CHECK(reprise_subticks_info(&subticks, &info) == REPRISE_ERR_NOT_INITIALISED, "after a refused blob");
    CHECK(sub_init(b, 3, p, 2) == REPRISE_ERR_TRUNCATED, "a 3-byte blob");
    free(b);
    q = *p; q.tick_us = p->tick_us + 1;
    CHECK(sub_init(robot_blob, robot_blob_len, &q, 2) == REPRISE_ERR_TICK_PERIOD, "tick period");
    q = *p; q.joints = 0;
    CHECK(sub_init(robot_blob, robot_blob_len, &q, 2) == REPRISE_ERR_INVALID_PROFILE, "0 joints");
    q = *p; q.joints = p->joints == 1 ? 2 : p->joints - 1;
    CHECK(sub_init(robot_blob, robot_blob_len, &q, 2) == REPRISE_ERR_SHAPE_MISMATCH, "joints");
    CHECK(sub_init(robot_blob, robot_blob_len, p, 2) == REPRISE_OK, "the good blob again");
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
    if (argc == 3 && strcmp(argv[1], "--subloop") == 0) {
        long n = atol(argv[2]);
        reprise_setpoint_t sp;
        uint64_t h = 0;
        for (long i = 0; i < n; i++) {
            if (sub_init(robot_blob, robot_blob_len, &robot_profile, SUBTICK_RATE) != REPRISE_OK)
                return 2;
            for (;;) {
                reprise_subticks_next(&subticks, &sp);
                if (!sp.moving) break;
                h = fnv_setpoint(h, &sp);
            }
        }
        reprise_info_t info;
        reprise_subticks_info(&subticks, &info);
        printf("ticks: %ld\n", n * (long)info.ticks * (long)SUBTICK_RATE);
        printf("checksum: %016llx\n", (unsigned long long)h);
        return 0;
    }
    if (argc != 3) {
        fprintf(stderr, "usage: host_test DIGEST SUBDIGEST | host_test --loop N | host_test --subloop N\n");
        return 2;
    }
    uint64_t expected = strtoull(argv[1], NULL, 16);
    replay_and_bounds(expected);
    stop_early();
    refusals();
    subticks_at_rate_one();
    subticks_in_bounds(strtoull(argv[2], NULL, 16));
    subtick_refusals();
    printf("c interface (%s): %d passed, %d failed\n", robot_name, passed, failed);
    return failed == 0 ? 0 : 1;
}
