#!/usr/bin/env bash
# A site-visit campaign on a Slurm cluster: an array job of M tasks, task K running shard K/M of
# the campaign (`sleipnir sim ... --shard K/M --out DIR`), and a merge job that starts once every
# task succeeded (--dependency=afterok; cancelled if one fails) and writes OUT/report.html.
#
#   scripts/campaign-slurm.sh --shards M --dir DIR [--out OUT] [--cpus C] [--time T]
#                             [--partition P] [--max-running R] [--sbatch-option OPT]...
#                             [--bin PROGRAM] [--wait] -- SIM_OPTIONS...
#
# SIM_OPTIONS are `sleipnir sim`'s (--trials N --seed S --config FILE --cans N ...), without
# --shard, --out or --jobs, which this script sets. DIR (the campaign's folder, shared by the
# shards) and PROGRAM (default: build/bin/sleipnir of this checkout) must be on a file system
# every node sees. Each task runs C trials at once on C CPUs (default 1). Slurm's logs go to
# DIR/slurm/. A task that is killed, preempted or past its time limit resumes when it runs again (a
# finished trial is never run twice): rerun this script with the same options.
# Prints the array's and the merge's job ids; --wait waits for the merge and exits with its
# status (0: every seed merged once; 3: seeds missing; 1: the merge did not run).
set -euo pipefail

usage() { sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
help() { sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0; }
fail() { echo "campaign-slurm: $*" >&2; exit 2; }

shards="" dir="" out="" cpus=1 time_limit="" partition="" max_running="" wait=0
bin="$(cd "$(dirname "$0")/.." && pwd)/build/bin/sleipnir"
sbatch_options=()
while [ $# -gt 0 ]; do
  case "$1" in
    --shards) shards="${2:-}"; shift 2 ;;
    --dir) dir="${2:-}"; shift 2 ;;
    --out) out="${2:-}"; shift 2 ;;
    --cpus) cpus="${2:-}"; shift 2 ;;
    --time) time_limit="${2:-}"; shift 2 ;;
    --partition) partition="${2:-}"; shift 2 ;;
    --max-running) max_running="${2:-}"; shift 2 ;;
    --sbatch-option) sbatch_options+=("${2:-}"); shift 2 ;;
    --bin) bin="${2:-}"; shift 2 ;;
    --wait) wait=1; shift ;;
    --) shift; break ;;
    -h|--help) help ;;
    *) fail "$1: unknown option (options before --, sleipnir sim's after it)" ;;
  esac
done
sim_options=("$@")

[[ "$shards" =~ ^[1-9][0-9]*$ ]] || fail "--shards: '$shards' is not a positive number of shards"
[[ "$cpus" =~ ^[1-9][0-9]*$ ]] || fail "--cpus: '$cpus' is not a positive number of CPUs"
[ -n "$max_running" ] && { [[ "$max_running" =~ ^[1-9][0-9]*$ ]] || fail "--max-running: '$max_running' is not a positive number"; }
[ -n "$dir" ] || fail "--dir: the campaign's folder is required (on a file system every node sees)"
[ -x "$bin" ] || fail "--bin: $bin is not an executable (build first: scripts/build.sh)"
for o in "${sim_options[@]}"; do
  case "$o" in
    --shard|--shard=*|--out|--out=*|--jobs|--jobs=*) fail "$o: set by this script; give --dir and --cpus instead" ;;
  esac
done
command -v sbatch >/dev/null || fail "sbatch: not found (Slurm's client commands; Debian: slurm-client)"

mkdir -p "$dir/slurm"
dir="$(cd "$dir" && pwd)"
out="${out:-$dir/report}"
case "$out" in /*) ;; *) out="$(pwd)/$out" ;; esac
bin="$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")"

common=(--parsable --chdir "$dir")
[ -n "$partition" ] && common+=(--partition "$partition")
[ -n "$time_limit" ] && common+=(--time "$time_limit")
common+=("${sbatch_options[@]}")

# Each task: its shard of the campaign, C trials at once.
shard_command="exec $(printf '%q ' "$bin" sim "${sim_options[@]}") --shard \"\$SLURM_ARRAY_TASK_ID/$shards\" --out $(printf '%q' "$dir") --jobs $cpus --quiet"
array="0-$((shards - 1))${max_running:+%$max_running}"
array_id=$(sbatch "${common[@]}" --job-name sleipnir-campaign --array "$array" --cpus-per-task "$cpus" \
                  --output "$dir/slurm/shard-%a.out" --wrap "$shard_command")
array_id="${array_id%%;*}"

merge_command="exec $(printf '%q ' "$bin" sim merge "$dir" --out "$out")"
merge_id=$(sbatch "${common[@]}" --job-name sleipnir-merge --dependency "afterok:$array_id" --kill-on-invalid-dep=yes \
                  --cpus-per-task 1 --output "$dir/slurm/merge.out" --wrap "$merge_command")
merge_id="${merge_id%%;*}"

echo "campaign-slurm: array job $array_id ($shards shards, $cpus CPU(s) each) into $dir"
echo "campaign-slurm: merge job $merge_id after it: $out/report.html"
echo "campaign-slurm: watch: squeue -j $array_id,$merge_id; cat $dir/progress-shard-*.json"
[ "$wait" -eq 1 ] || exit 0

# Wait for the merge: poll its state until it has ended (it is cancelled if a shard fails).
unknown=0
while :; do
  info=$(scontrol show job -o "$merge_id" 2>/dev/null || true)
  state=$(sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' <<<"$info")
  case "$state" in
    PENDING|RUNNING|CONFIGURING|COMPLETING|SUSPENDED|REQUEUED|RESIZING) unknown=0; sleep 2 ;;
    "") # slurmctld did not answer, or has forgotten the job
      unknown=$((unknown + 1))
      [ "$unknown" -lt 30 ] || { echo "campaign-slurm: Slurm does not know job $merge_id any more" >&2; exit 1; }
      sleep 2 ;;
    *) break ;;
  esac
done
code=$(sed -n 's/.* ExitCode=\([0-9]*\):.*/\1/p' <<<"$info")
echo "campaign-slurm: merge job $merge_id $state (exit status ${code:-?}); log: $dir/slurm/merge.out"
if [ "$state" = COMPLETED ]; then exit 0; fi
if [ "$state" = FAILED ] && [ "${code:-}" = 3 ]; then exit 3; fi
exit 1
