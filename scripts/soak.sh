#!/usr/bin/env bash
# A soak: `sleipnir drive` against `sleipnir sim bench` for MINUTES minutes, the two processes on
# their ptys as on a bench, with a random fault every minute (GPS dropout or jump, CAN loss or
# delay, an ECU fault, e-stop PAUSE then RUN) and a camera folder played at 10 Hz through dense
# perception. Each minute it samples both processes' resident memory. At the end it reports the
# late control cycles, each fault's response against its deadline (sim/fault_response.hpp's
# rules: detection within the input's deadline plus a cycle, standing within the stop's limit
# from the true speed at the fault; on the ptys plus what the lock-step simulator does not have:
# the bench's step gap, and for a watchdog on an input's age one more cycle, since drive reads its
# buses once a cycle and stamps a frame when it reads it),
# and the memory growth after the first minute; it fails (exit 1) when a cycle was late, a fault
# went unanswered in time or memory grew 5 % or more.
#   scripts/soak.sh 30                  # the soak in BENCHMARKS.md
#   SOAK_SEED=7 scripts/soak.sh 5       # another fault sequence
#   SOAK_PERCEPTION=none scripts/soak.sh 5   # no camera (dense is the default; sparse works too)
# Output: soak-out/ (SOAK_OUT): report.json, drive.json, bench.json, rss.csv, the logs.
set -euo pipefail
cd "$(dirname "$0")/.."
minutes="${1:-}"
if ! [[ "$minutes" =~ ^[0-9]+$ ]] || [ "$minutes" -eq 0 ]; then
  echo "soak: MINUTES must be a whole number of minutes above zero, not '${minutes}'" >&2
  echo "usage: scripts/soak.sh MINUTES" >&2
  exit 2
fi
bin=build/bin/sleipnir
[ -x "$bin" ] || { echo "soak: $bin not built; run scripts/build.sh first" >&2; exit 2; }
out="${SOAK_OUT:-soak-out}"
seed="${SOAK_SEED:-1}"
rm -rf "$out"
mkdir -p "$out/frames"
out=$(cd "$out" && pwd)  # absolute: the configuration below names files in it
py=/usr/bin/python3

# The route, the camera folder, the fault schedule.
"$py" - "$out" "$minutes" "$seed" <<'EOF'
import math, random, sys, os
import numpy as np, cv2
out, minutes, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
rng = random.Random(seed)
# A gentle zig-zag east from the shipped course's start: 100 m legs, 6 m across, 12 m wide, 10 mph;
# long enough that the vehicle, stopped by a fault every minute, is still under way at the end.
lat0, lon0 = 34.8712345, -116.9523456
m_per_deg_lat = 111_000.0
m_per_deg_lon = 111_320.0 * math.cos(math.radians(lat0))
legs = int(4.47 * 60 * minutes / 100) + 10
with open(os.path.join(out, "route.rddf"), "w") as f:
    for i in range(legs + 1):
        north = 3.0 if i % 2 else -3.0
        f.write(f"{i + 1},{lat0 + north / m_per_deg_lat:.7f},{lon0 + 100.0 * i / m_per_deg_lon:.7f},12,10\n")
# The camera: a 320 x 256 mirror-box frame whose lower half is the upper half upside down, so the
# two views agree at zero disparity (everything far away: no obstacle), with a new texture in each
# of 20 frames (a repeated frame would be a frozen camera), played in a loop by frames.csv.
img = np.random.default_rng(seed)
for k in range(20):
    top = img.integers(40, 200, size=(128, 320), dtype=np.uint8)
    top = cv2.GaussianBlur(top, (3, 3), 0)
    cv2.imwrite(os.path.join(out, "frames", f"{k:02d}.png"), np.vstack([top, np.flipud(top)]))
with open(os.path.join(out, "frames.csv"), "w") as f:
    f.write("t_s,left,right\n")
    for i in range(int(minutes * 60 * 10) + 600):
        f.write(f"{i * 0.1:.1f},{i % 20:02d}.png,\n")
# One fault a minute, 15 to 45 s into it (from the bench's start; drive starts a little later).
kinds = ["gps_dropout+1.5", "gps_jump+2:10", "can_loss+0.5", "can_delay+2:0.5", "ecu_fault+1", "estop_pause"]
faults = []
for m in range(minutes):
    at = 60 * m + rng.uniform(15, 45)
    k = rng.choice(kinds)
    if k == "estop_pause":
        faults += [f"estop_pause@{at:.1f}", f"estop_run@{at + 3:.1f}"]
    else:
        name, rest = k.split("+", 1)
        faults.append(f"{name}@{at:.1f}+{rest}")
open(os.path.join(out, "faults.txt"), "w").write(",".join(faults))
EOF
cat > "$out/rig.yaml" <<'EOF'
%YAML:1.0
---
rig: mirror_box
frame_width: 320
frame_height: 256
fx: 300.
fy: 300.
cx: 160.
cy: 64.
baseline_m: 0.30
EOF

duration=$((minutes * 60))
"$bin" sim bench --route "$out/route.rddf" --write-config "$out/drive.yaml" --duration "$((duration + 40))" \
  --faults "$(cat "$out/faults.txt")" --json >"$out/bench.json" 2>"$out/bench.err" &
bench_pid=$!
trap 'kill "$bench_pid" 2>/dev/null || true; [ -n "${drive_pid:-}" ] && kill "$drive_pid" 2>/dev/null || true' EXIT
for _ in $(seq 600); do [ -f "$out/drive.yaml" ] && break; sleep 0.1; done
[ -f "$out/drive.yaml" ] || { echo "soak: the bench wrote no drive.yaml: $(cat "$out/bench.err")" >&2; exit 1; }
# The camera and perception (SOAK_PERCEPTION: dense, sparse, or none for no camera) on the bench's configuration.
perception="${SOAK_PERCEPTION:-dense}"
if [ "$perception" = none ]; then
  cp "$out/drive.yaml" "$out/soak.yaml"
else
  cfg=$(sed '/^camera:/,$d' "$out/drive.yaml")
  printf '%s\ncamera:\n  source: "folder:%s"\n  rate_hz: 10\nperception:\n  rig:\n    file: "%s"\ncontrol:\n  autopilot:\n    perception: "%s"\n' \
    "$cfg" "$out" "$out/rig.yaml" "$perception" >"$out/soak.yaml"
fi
"$bin" drive --config "$out/soak.yaml" --route "$out/route.rddf" --duration "$((duration + 10))" --json \
  >"$out/drive.json" 2>"$out/drive.err" &
drive_pid=$!

rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$1/status" 2>/dev/null || echo 0; }
echo "minute,drive_rss_kb,bench_rss_kb" >"$out/rss.csv"
echo "soak: $minutes min, seed $seed, faults $(cat "$out/faults.txt")"
started=$(date +%s)
for ((m = 1; m <= minutes; m++)); do  # on the minute from drive's start, however long each wait took
  while kill -0 "$drive_pid" 2>/dev/null && [ "$(date +%s)" -lt $((started + 60 * m)) ]; do sleep 1; done
  kill -0 "$drive_pid" 2>/dev/null || break
  echo "$m,$(rss_kb "$drive_pid"),$(rss_kb "$bench_pid")" | tee -a "$out/rss.csv"
done
drive_rc=0
wait "$drive_pid" || drive_rc=$?
kill -INT "$bench_pid" 2>/dev/null || true
wait "$bench_pid" || true
trap - EXIT

"$py" - "$out" "$minutes" "$drive_rc" <<'EOF'
import csv, json, sys, os
out, minutes, drive_rc = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
def last_json(path):
    j = None
    for line in open(path):
        if line.startswith("{"):
            j = json.loads(line)
    return j
d, b = last_json(os.path.join(out, "drive.json")), last_json(os.path.join(out, "bench.json"))
if d is None or b is None:
    sys.exit(f"soak: no summary from {'drive' if d is None else 'bench'} (drive exit {drive_rc}); see {out}/*.err")
# The supervisor's defaults (config/sleipnir.yaml) and the bench's input periods.
gps_deadline, can_deadline, cycle, gps_period, estop_period, feedback_period = 0.5, 0.2, 0.05, 0.1, 0.1, 0.02
decel, margin = 2.0, 1.0
detect = {"gps_dropout": gps_deadline + gps_period, "gps_jump": gps_deadline + gps_period, "can_loss": can_deadline,
          "can_delay": can_deadline, "ecu_fault": feedback_period, "estop_pause": estop_period}
# Two latencies the lock-step simulator's rule does not have, which drive's timing on the ptys does:
# - the bench moves frames onto the ptys once a step, so a frame can wait up to its longest step
#   gap before drive can read it (measured by the bench, max_step_gap_s);
# - drive reads its buses once a cycle and stamps each frame when it reads it (a serial adapter
#   gives no arrival time), so an input's age can start up to a cycle after the frame arrived, and
#   a watchdog on that age fires up to a cycle later than one counting from the arrival.
transport = b["max_step_gap_s"]
by_age = {"gps_dropout", "can_loss", "can_delay"}  # detected when the last input grows too old
# Bench time 0 and drive's clock on one axis (CLOCK_MONOTONIC).
shift = b["start_monotonic_s"] - d["clock_origin_monotonic_s"]
log = d["supervisor_log"]
speed_at = {o["fault"]: o["speed_mps"] for o in b["fault_onsets"]}  # the truth's speed at each onset
faults = []
for spec in b["faults"]:
    kind, rest = spec.split("@", 1)
    if kind == "estop_run":
        continue
    at = float(rest.split("+")[0].split(":")[0]) + shift
    if at > d["time_s"]:
        continue
    before = [e for e in log if e["t_s"] < at]
    state = before[-1]["to"] if before else "stopped"
    if state not in ("running", "degraded"):  # already stopping or standing for another reason: nothing to answer
        faults.append({"fault": spec, "drive_t_s": round(at, 3), "state_at_fault": state, "ok": None})
        continue
    stop = next((e["t_s"] for e in log if e["t_s"] >= at - 1e-6 and e["to"] in ("stopping", "stopped", "disabled")), None)
    # What ended the stop: standing, or driving on because the input came back first (a fault
    # shorter than the stop: the supervisor resumes once every input is fresh again).
    after = next((e for e in log if stop is not None and e["t_s"] > stop and e["to"] != "stopping"), None)
    stood = after["t_s"] if after is not None and after["to"] in ("stopped", "disabled") else None
    resumed = after["t_s"] if after is not None and after["to"] in ("running", "degraded") else None
    speed = speed_at.get(spec)
    det_deadline = detect[kind] + cycle + transport + (cycle if kind in by_age else 0.0)
    stop_deadline = det_deadline + (speed if speed is not None else 0.0) / decel + margin
    ended = stood if stood is not None else resumed
    ok = stop is not None and ended is not None and stop - at <= det_deadline + 1e-6 and ended - at <= stop_deadline + 1e-6
    faults.append({"fault": spec, "drive_t_s": round(at, 3), "stop_command_after_s": None if stop is None else round(stop - at, 3),
                   "detection_deadline_s": round(det_deadline, 3), "stood_after_s": None if stood is None else round(stood - at, 3),
                   "resumed_before_standing_after_s": None if resumed is None else round(resumed - at, 3),
                   "stop_deadline_s": round(stop_deadline, 3), "speed_at_fault_mps": None if speed is None else round(speed, 2),
                   "state_at_fault": state, "ok": ok})
rows = list(csv.DictReader(open(os.path.join(out, "rss.csv"))))
growth = {}
for who in ("drive", "bench"):
    series = [int(r[f"{who}_rss_kb"]) for r in rows]
    growth[who] = None if len(series) < 2 or series[0] == 0 else round(100.0 * (max(series[1:]) - series[0]) / series[0], 2)
report = {"minutes": minutes, "drive_exit": drive_rc, "end_reason": d["end_reason"], "cycles": d["cycles"],
          "late_cycles": d["cycle_overruns"], "gps_fixes": d["gps_fixes"], "frames_used": d.get("frames_used"),
          "frames_dropped": d.get("frames_dropped"), "distance_m": b["distance_m"], "corridor_exits": b["corridor_exits"],
          "bench_max_step_gap_s": round(transport, 4), "faults_while_driving": sum(f["ok"] is not None for f in faults),
          "faults_answered_in_time": sum(f["ok"] is True for f in faults), "faults": faults,
          "rss_growth_after_first_minute_pct": growth, "rss_kb": rows}
json.dump(report, open(os.path.join(out, "report.json"), "w"), indent=2)
print(json.dumps({k: v for k, v in report.items() if k not in ("faults", "rss_kb")}))
for f in faults:
    if f["ok"] is None:
        print(f"soak: {f['fault']:<24} came while the vehicle was {f['state_at_fault']} already: not counted")
        continue
    end = (f"standing after {f['stood_after_s']} s" if f["stood_after_s"] is not None else
           f"input back, driving on after {f['resumed_before_standing_after_s']} s" if f["resumed_before_standing_after_s"] is not None
           else "never stood")
    print(f"soak: {f['fault']:<24} at {f['speed_at_fault_mps']} m/s: stop command after {f['stop_command_after_s']} s "
          f"(deadline {f['detection_deadline_s']}), {end} (deadline {f['stop_deadline_s']}): {'ok' if f['ok'] else 'LATE'}")
bad = report["late_cycles"] > 0 or any(f["ok"] is False for f in faults) or any(g is not None and g >= 5.0 for g in growth.values())
sys.exit(1 if bad else 0)
EOF
