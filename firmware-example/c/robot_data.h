/* What a build of the C firmware replays: written per robot into robot_data.c by
 * `cargo xtask qemu-c` (from host-sim/robots/<robot>.toml and the robot's blob). */
#ifndef ROBOT_DATA_H
#define ROBOT_DATA_H
#include <stddef.h>
#include <stdint.h>
#include "reprise.h"

extern const char robot_name[];
extern const reprise_profile_t robot_profile;
extern const uint8_t robot_blob[];
extern const size_t robot_blob_len;
/* Setpoints per control tick of the inner loop (reprise_robot::examples::SUBTICK_RATE). */
extern const uint32_t robot_subtick_rate;
#endif
