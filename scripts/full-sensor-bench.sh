#!/bin/bash
# The vehicle's camera path at the full 1280 x 1024 sensor, on the bench: what `sleipnir drive`
# does with config/vehicle.yaml's perception at scale 1, fed a folder of rendered mirror-box frames,
# against the emulated receiver and ECU of `sleipnir sim bench`.
#
# The steps are the vehicle's: chessboard frames through the mirror box (rendered with a lens's
# barrel and a few tenths of a degree of mirror error) -> `stereo calibrate --mirror-box` -> the rig
# file; a frame of flat, clear ground -> `stereo ground` -> the camera's mount; then a camera folder
# of frames driving through the default scene, played at 10 Hz while `drive` runs the route.
# It prints drive's summary; the figures to read are frames_used, frames_dropped,
# frame_age_ms_mean / _max and the supervisor_log (no "degraded" for the camera).
#
# The perception is config/vehicle.yaml's (its rig scale, dense disparities and window, its dense_detail
# section); the rig file and the mount are the ones calibrated here, as on a vehicle.
#
#   scripts/full-sensor-bench.sh OUT [SECONDS]   (default 20 s of driving; needs build/bin/sleipnir)
set -euo pipefail
out=${1:?usage: scripts/full-sensor-bench.sh OUT [SECONDS]}
seconds=${2:-20}
cd "$(dirname "$0")/.."
bin=build/bin/sleipnir
[ -x "$bin" ] || { echo "full-sensor-bench: $bin not built (scripts/build.sh)" >&2; exit 2; }
scale=$(awk '$1 == "scale:" { print $2; exit }' config/vehicle.yaml)
disparities=$(awk '$1 == "num_disparities:" { print $2; exit }' config/vehicle.yaml)
window=$(awk '$1 == "window_px:" { print $2; exit }' config/vehicle.yaml)
[ -n "$scale" ] && [ -n "$disparities" ] && [ -n "$window" ] ||
  { echo "full-sensor-bench: no rig scale, num_disparities or window_px in config/vehicle.yaml" >&2; exit 2; }
# The dense detail's section as the vehicle ships it (half scale but for the fovea), if it has one.
detail=$(awk '/^  dense_detail:/ { on = 1; print; next } on && /^  [^ ]/ { on = 0 } on && /^   / { print }' config/vehicle.yaml)
rm -rf "$out"
mkdir -p "$out/frames"

optics=(--k1 -0.12 --k2 0.03 --upper-rx-deg 0.3 --lower-ry-deg 0.2 --lower-rz-deg -0.1)
cat > "$out/camera.yaml" <<EOF
sim:
  camera:
    optics: {k1: -0.12, k2: 0.03, upper_rx_deg: 0.3, lower_ry_deg: 0.2, lower_rz_deg: -0.1}
EOF

# 1. The rig from chessboards.
"$bin" render chessboards --out "$out/boards" --count 15 --scale 1 "${optics[@]}" > /dev/null
"$bin" stereo calibrate --mirror-box --frames "$out/boards" --out "$out/rig.yaml" > "$out/calibrate.txt"

# 2. The mount from flat, clear ground seen through that rig.
printf 'world: {}\nobstacles: []\n' > "$out/pad.yaml"
"$bin" render --scene "$out/pad.yaml" --config "$out/camera.yaml" --out "$out/pad" > /dev/null
cat > "$out/rig-config.yaml" <<EOF
perception:
  rig:
    file: "$out/rig.yaml"
    scale: $scale
EOF
"$bin" stereo ground --frame "$out/pad/frame.png" --config "$out/rig-config.yaml" --json > "$out/ground.json"
read -r pitch roll height < <(/usr/bin/python3 -c "
import json, sys
m = json.load(open(sys.argv[1]))
print(m['pitch_rad'], m['roll_rad'], m['height_m'])" "$out/ground.json")

# 3. The camera folder: 10 Hz frames driving east through the default scene at 3.5 m/s.
frames=$((seconds * 10 + 20))
for ((i = 0; i < frames; i++)); do
  east=$(awk -v i="$i" 'BEGIN { printf "%.3f", -12 + 0.35 * i }')
  "$bin" render --config "$out/camera.yaml" --east "$east" --frame "$i" --out "$out/render" > /dev/null
  mv "$out/render/frame.png" "$out/frames/$(printf '%06d' "$i").png"
done

# 4. The bench, and drive on it with the camera folder at the full sensor.
rm -f "$out/drive.yaml"
"$bin" sim bench --route routes/site_visit.rddf --write-config "$out/bench.yaml" --duration $((seconds + 30)) \
  > "$out/bench.txt" 2> "$out/bench.err" &
bench=$!
trap 'kill $bench 2> /dev/null || true' EXIT
for _ in $(seq 100); do [ -f "$out/bench.yaml" ] && break; sleep 0.1; done
[ -f "$out/bench.yaml" ] || { echo "full-sensor-bench: the bench wrote no configuration" >&2; exit 1; }
sed '/^camera:/,$d' "$out/bench.yaml" > "$out/drive.yaml"
cat >> "$out/drive.yaml" <<EOF
camera:
  source: "folder:$out/frames"
  rate_hz: 10
perception:
  rig:
    file: "$out/rig.yaml"
    scale: $scale
    mount: {x_m: 1.0, y_m: 0.0, height_m: $height, pitch_rad: $pitch, yaw_rad: 0.0, roll_rad: $roll}
  dense_stereo:
    num_disparities: $disparities
    window_px: $window
$detail
control:
  autopilot:
    perception: "dense"
EOF
status=0
"$bin" drive --config "$out/drive.yaml" --route routes/site_visit.rddf --duration "$seconds" --json \
  > "$out/drive.json" 2> "$out/drive.err" || status=$?
kill $bench 2> /dev/null || true
wait $bench 2> /dev/null || true
/usr/bin/python3 -c "
import json, sys
d = [json.loads(l) for l in open(sys.argv[1]) if l.startswith('{')][-1]
keys = ['time_s', 'frames_used', 'frames_dropped', 'frame_age_ms_mean', 'frame_age_ms_max', 'cycle_overruns',
        'supervisor_state', 'end_reason']
for k in keys: print(f'{k}: {d[k]}')
camera = [e for e in d['supervisor_log'] if 'camera' in (e.get('cause', '') + e.get('reason', ''))]
print('supervisor changes for the camera:', len(camera))
for e in camera: print('  ', e)
" "$out/drive.json"
exit $status
