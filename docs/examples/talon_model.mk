# talon_model.mk: build a Talon-generated model as part of a (firmware) project.
#
#   TALON_ROBOT := paper_arm                          # robot name, as in the robot file
#   TALON_MODEL_DIR := path/to/generated/paper_arm    # folder `derive` wrote
#   TALON_MODEL_USE_FLOAT := 1                        # single precision (e.g. Cortex-M4F)
#   include path/to/talon_model.mk
#
#   firmware.elf: main.o $(TALON_MODEL_OBJ)
#   CFLAGS += $(TALON_MODEL_CFLAGS)
#   LDLIBS += $(TALON_MODEL_LDLIBS)
#
# Every input has a default, so set only what differs.  The define goes into
# TALON_MODEL_CFLAGS: add that to the flags of every file that includes the header, since the
# header's <name>_real must be the same type on both sides of each call.

TALON_ROBOT ?= paper_arm
# Default: the checked-in generated/<robot>/ of the Talon tree this file sits in.
TALON_MODEL_DIR ?= $(patsubst %/,%,$(dir $(lastword $(MAKEFILE_LIST))))/../../generated/$(TALON_ROBOT)
TALON_MODEL_USE_FLOAT ?= 0

# Outputs.
TALON_MODEL_SRC := $(TALON_MODEL_DIR)/$(TALON_ROBOT)_model.c
TALON_MODEL_HDR := $(TALON_MODEL_DIR)/$(TALON_ROBOT)_model.h
TALON_MODEL_OBJ := $(TALON_MODEL_SRC:.c=.o)
TALON_MODEL_INC := $(TALON_MODEL_DIR)
# The macro prefix is the robot name in capitals: -DPAPER_ARM_USE_FLOAT.
TALON_MODEL_FLOAT_DEFINE := $(shell echo '$(TALON_ROBOT)' | tr '[:lower:]' '[:upper:]')_USE_FLOAT
TALON_MODEL_DEFINES := $(if $(filter 1 yes true,$(TALON_MODEL_USE_FLOAT)),-D$(TALON_MODEL_FLOAT_DEFINE))
TALON_MODEL_CFLAGS := -I$(TALON_MODEL_INC) $(TALON_MODEL_DEFINES)
# The model calls libm only (sin/cos/sqrt/... or their f forms); newlib provides it too.
TALON_MODEL_LDLIBS := -lm
