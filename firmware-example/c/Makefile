# The C firmware example (docs/firmware.md, "Link it from C"):
#   make CAPI_LIB=path/to/libreprise_capi.a ROBOT_DATA=path/to/robot_data.c OUT=build
# CAPI_LIB is the C interface built for thumbv7em-none-eabihf, e.g. in core/capi:
#   REPRISE_SHAPES=3x6 cargo build --profile firmware --target thumbv7em-none-eabihf
# (`cargo xtask qemu-c` builds it with the shipped robots' shapes and runs this Makefile).
CC = arm-none-eabi-gcc
OUT ?= build
CAPI_LIB ?= ../../core/capi/target/thumbv7em-none-eabihf/firmware/libreprise_capi.a
ROBOT_DATA ?= $(OUT)/robot_data.c
CFLAGS = -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -std=c11 -O2 -g \
         -Wall -Wextra -Werror -ffunction-sections -fdata-sections -I../../core/capi/include -I.
LDFLAGS = -nostartfiles -specs=nano.specs -specs=nosys.specs -Tlink.ld -Wl,--gc-sections -Wl,--no-warn-execstack

$(OUT)/firmware.elf: main.c startup.c semihosting.c $(ROBOT_DATA) $(CAPI_LIB) link.ld | $(OUT)
	$(CC) $(CFLAGS) main.c startup.c semihosting.c $(ROBOT_DATA) $(CAPI_LIB) $(LDFLAGS) -o $@

$(OUT):
	mkdir -p $(OUT)

.PHONY: clean
clean:
	rm -rf $(OUT)
