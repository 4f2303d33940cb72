# Sourced by the study scripts (run-noise-study.sh, run-selection-study.sh,
# run-slam-options-study.sh), from the repository root: fleetmap eval jobs
# two at a time on the 2 cores.
#   eval_workspace           builds (scripts/build.sh build) and sets tmp to
#                            a new directory, removed when the script exits
#   write_page OUT CMD...    runs CMD, its stdout written to OUT atomically
#                            (OUT.tmp, then renamed), and says so on stderr
#   eval_jobs_total=N        for the progress lines
#   start_eval LABEL DIR ARG...  runs build/tools/fleetmap eval ARG... -o DIR in
#                            the background, its output in DIR.log, and waits
#                            while two run; under set -e a job that failed
#                            ends the script
#   wait_evals               waits for the jobs left; fails if one failed
#   set_matching NAME        sets the array matching to the flags that pick
#                            config/matching-NAME.txtpb, none for "defaults"
#                            (the thesis' options)
#   flags_name FLAG...       prints the name of a page directory for runs
#                            with extra flags: the flags without their
#                            leading dashes, joined by "-"
#                            (--transmitter-particles 200:
#                            transmitter-particles-200)
eval_workspace() {
  scripts/build.sh build >/dev/null
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
}

write_page() {
  local out=$1
  shift
  "$@" >"$out.tmp"
  mv "$out.tmp" "$out"
  echo "wrote $out" >&2
}

eval_jobs_started=0
eval_jobs_total=${eval_jobs_total:-?}
eval_jobs_pids=()

start_eval() {
  local label=$1 dir=$2
  shift 2
  build/tools/fleetmap eval "$@" -o "$dir" >"$dir.log" 2>&1 &
  eval_jobs_pids+=($!)
  if (($(jobs -rp | wc -l) >= 2)); then wait -n; fi
  eval_jobs_started=$((eval_jobs_started + 1))
  echo "[$eval_jobs_started/$eval_jobs_total] started: $label" >&2
}

wait_evals() {
  # By PID: bash keeps the status of a job already reaped by wait -n, and
  # waiting on it again returns that status.
  local pid
  for pid in "${eval_jobs_pids[@]}"; do wait "$pid"; done
}

set_matching() {
  matching=()
  if [[ $1 != defaults ]]; then matching=(--config "config/matching-$1.txtpb"); fi
}

flags_name() {
  printf '%s\n' "$@" | sed 's/^-*//' | paste -sd- -
}
