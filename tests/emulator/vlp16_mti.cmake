# The emulator's VLP-16 packet emitter and MTi-100 device (sim/emulator/), each
# against hand-built bytes from docs/hil_wire.md (plus one round trip of the
# simulator's own VLP-16 model: waco_test_support for support/fixtures.hpp).
waco_test(test_emulator_vlp16_mti
  SOURCES emulator/vlp16_emitter_test.cpp emulator/mti_device_test.cpp
  DEPS waco_emulator waco_test_support)
