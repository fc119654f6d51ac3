#!/usr/bin/python3
"""Prints a fault trial's answers as a Markdown table (BENCHMARKS.md, "Fail safe: injected faults").

Usage: scripts/fault-table.py SUMMARY.json   (the summary.json of `sleipnir sim --faults ... --out DIR`)
"""
import json
import sys


def cell(value, fmt="{:.2f}"):
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, float)):
        return fmt.format(value)
    return str(value)


def main():
    if len(sys.argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    path = sys.argv[1]
    try:
        with open(path, encoding="utf-8") as f:
            summary = json.load(f)
    except OSError as e:
        print(f"{path}: {e.strerror}", file=sys.stderr)
        return 2
    except json.JSONDecodeError as e:
        print(f"{path}:{e.lineno}: not JSON: {e.msg}", file=sys.stderr)
        return 2
    faults = summary.get("faults")
    if not isinstance(faults, list) or not faults:
        print(f"{path}: no 'faults' (was the trial run with --faults?)", file=sys.stderr)
        return 2
    print("| fault | at (s) | speed (m/s) | stop command after (s) | deadline (s) | stood after (s) | "
          "stop deadline (s) | distance (m) | drove again after (s) | ok |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for f in faults:
        again = f.get("recovered_after_s") if f.get("recovered") else ("never (expected)" if not
                                                                        f.get("recovery_expected") else "never")
        print(f"| `{f.get('spec', f.get('type'))}` | {cell(f.get('at_s'), '{:.1f}')} | "
              f"{cell(f.get('speed_at_fault_mps'))} | {cell(f.get('stop_command_after_s'))} | "
              f"{cell(f.get('detection_deadline_s'))} | {cell(f.get('stopped_after_s'))} | "
              f"{cell(f.get('stop_deadline_s'))} | {cell(f.get('distance_after_fault_m'), '{:.1f}')} | "
              f"{cell(again)} | {cell(f.get('ok'))} |")
    s = summary
    print(f"\nTrial: {'succeeded' if s.get('succeeded', s.get('faults_ok')) else 'FAILED'}, "
          f"{cell(s.get('distance_m'), '{:.1f}')} m in {cell(s.get('time_s'), '{:.1f}')} s, "
          f"collisions {cell(s.get('collisions'), '{}')}, min clearance {cell(s.get('min_clearance_m'))} m, "
          f"faults answered {sum(1 for f in faults if f.get('ok'))} of {len(faults)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
