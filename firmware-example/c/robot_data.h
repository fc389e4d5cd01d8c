/* What a build of the C firmware replays: written per robot into robot_data.c by
 * `cargo xtask qemu` (from host-sim/robots/<robot>.toml and the robot's blob). */
#ifndef ROBOT_DATA_H
#define ROBOT_DATA_H
#include <stddef.h>
#include <stdint.h>
#include "reprise.h"

extern const char robot_name[];
extern const reprise_profile_t robot_profile;
extern const uint8_t robot_blob[];
extern const size_t robot_blob_len;
#endif
