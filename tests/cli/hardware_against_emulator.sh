#!/usr/bin/env bash
# hardware_against_emulator.sh <waco> <scenario> <out-dir>: `waco run --robot
# hardware` with a `hardware:` section naming fixed device endpoints (serial
# device paths, UDP ports), as on the robot, against a `waco emulate` started by
# hand on those endpoints. The run is cut to 12 s (its mission incomplete:
# exit 3); it must have talked to every device (checked by the reference).
set -u
waco="$1"; scenario="$2"; out="$3"
dir="$(mktemp -d)"
emu=""
cleanup() { [ -n "$emu" ] && kill "$emu" 2>/dev/null; wait 2>/dev/null; rm -rf "$dir"; }
trap cleanup EXIT
"$waco" emulate "$scenario" -q --imu-link "$dir/imu" --base-link "$dir/base" --laser-link "$dir/laser" \
  --vlp16-udp 127.0.0.1:2381 --vlp16-position-udp 127.0.0.1:2382 --arm-state-udp 127.0.0.1:2383 \
  --arm-cmd-udp 127.0.0.1:2384 --truth-tcp 127.0.0.1:2385 > "$dir/emulator.out" &
emu=$!
for _ in $(seq 1 600); do
  grep -q '"ready":true' "$dir/emulator.out" 2>/dev/null && break
  sleep 0.1
done
grep -q '"ready":true' "$dir/emulator.out" || { echo "the emulator did not get ready"; exit 1; }
"$waco" run "$scenario" --robot hardware --no-render -q --out "$out" --set duration_s=12 \
  --set "hardware.imu_device=$dir/imu" --set "hardware.base_device=$dir/base" --set "hardware.laser_device=$dir/laser" \
  --set hardware.lidar_udp=127.0.0.1:2381 --set hardware.lidar_source=127.0.0.1 \
  --set hardware.arm_state_udp=127.0.0.1:2383 --set hardware.arm_cmd_udp=127.0.0.1:2384 \
  --set hardware.truth_tcp=127.0.0.1:2385
code=$?
echo "waco run exited with $code"
[ "$code" -eq 3 ] || exit 1
exit 0
