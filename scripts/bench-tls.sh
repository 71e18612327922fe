#!/usr/bin/env bash
# Lockstep tick rate with mutual TLS (run --secure) against plain TCP, back to back.
# Usage: scripts/bench-tls.sh   (after `cargo build --release`)
set -euo pipefail
cd "$(dirname "$0")/.."
world=./target/release/uavca-world
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$world" gen circle -n 30 --radius 15 --out "$tmp/c30.toml" >/dev/null
printf 'case\tlink\tticks/s\n'
for scenario in scenarios/paper-5.2.toml "$tmp/c30.toml"; do
  for mode in plain secure; do
    for rep in 1 2; do
      flags=(); [ "$mode" = secure ] && flags=(--secure)
      "$world" run "$scenario" "${flags[@]}" --out "$tmp/run" >/dev/null 2>&1
      rate=$(python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(round(s['ticks']/s['wall_seconds']))" "$tmp/run/summary.json")
      printf '%s\t%s\t%s\n' "$(basename "$scenario" .toml)" "$mode" "$rate"
      rm -rf "$tmp/run"
    done
  done
done
