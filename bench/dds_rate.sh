#!/usr/bin/env bash
# Benchmark of the DDS swarm (docs/dds.md "Performance"): for N agent processes on a ring
# (an antipodal swap, spheres), the lock-step rate this machine achieves (steps per wall second)
# and the cost of one step and one exchange message, then whether free-running at the
# scenario's 500 Hz holds (states missing at their deadline, fraction of exchange samples
# delivered, latency percentiles). Loopback only, in DDS domain 70.
#   bash bench/dds_rate.sh [DERG] [N...]     default: build/app/derg, N = 2 4 8 16
set -euo pipefail
derg="${1:-build/app/derg}"
shift || true
counts=("$@")
[[ ${#counts[@]} -gt 0 ]] || counts=(2 4 8 16)
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

ring() {  # ring N DURATION > scenario
  awk -v n="$1" -v d="$2" 'BEGIN {
    pi = atan2(0, -1); r = 1.2
    printf "version: 1\nname: bench_ring%d\nduration: %s\nseed: 1\nagent_radius: 0.1\n", n, d
    printf "governor: {protocol: spheres}\nagents:\n"
    for (i = 0; i < n; i++) printf "  - {name: cf%d, position: [%.3f, %.3f, 1.2]}\n", i + 1, r * cos(2 * pi * i / n), r * sin(2 * pi * i / n)
    printf "formations:\n  - t: 0.05\n    points:\n"
    for (i = 0; i < n; i++) { j = (i + n / 2) % n; printf "      - [%.3f, %.3f, 1.2]\n", r * cos(2 * pi * j / n), r * sin(2 * pi * j / n) }
  }'
}
field() {  # field FILE KEY [AFTER]: first number after "KEY": (after the text AFTER if given)
  local text
  text="$(cat "$1")"
  [[ -n "${3:-}" ]] && text="${text#*\"$3\"}"
  grep -o "\"$2\": [-0-9.e+null]*" <<<"$text" | head -1 | sed 's/.*: //'
}

printf '| agents | lock-step steps/s | step round trip p50 / p99, µs | exchange latency p50 / p99, µs | free-running 500 Hz: missing states | delivered | latency p50 / p99, µs |\n'
printf '|---|---|---|---|---|---|---|\n'
for n in "${counts[@]}"; do
  ring "$n" 2.0 >"$tmp/ring$n.yaml"
  "$derg" swarm "$tmp/ring$n.yaml" --dds --quiet --domain 70 --out "$tmp/ls$n" >/dev/null
  "$derg" swarm "$tmp/ring$n.yaml" --dds --free-running --quiet --domain 70 --out "$tmp/fr$n" >/dev/null
  ls="$tmp/ls$n/summary.json"
  fr="$tmp/fr$n/summary.json"
  steps="$(field "$ls" steps)"
  wall="$(field "$ls" wall_time_s)"
  rate="$(awk -v s="$steps" -v w="$wall" 'BEGIN { printf "%.0f", s / w }')"
  missing="$(grep -o '"missing_states": \[[0-9, ]*\]' "$fr" | grep -o '[0-9]*' | awk '{ s += $1 } END { print s }')"
  printf '| %d | %s | %s / %s | %s / %s | %s of %d | %s | %s / %s |\n' "$n" "$rate" \
    "$(field "$ls" p50_us step_round_trip)" "$(field "$ls" p99_us step_round_trip)" \
    "$(field "$ls" p50_us exchange_latency)" "$(field "$ls" p99_us exchange_latency)" \
    "$missing" "$((n * steps))" "$(field "$fr" exchange_delivered_fraction)" \
    "$(field "$fr" p50_us exchange_latency)" "$(field "$fr" p99_us exchange_latency)"
done
