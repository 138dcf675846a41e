#!/usr/bin/env bash
# Side-by-side speed run: the LIGGGHTS anchor workload (../shared/anchors/liggghts) and `lugdem bench`,
# back to back on this machine, so that the ratio is measured under the same conditions.
# Prints LIGGGHTS' phase-B particle-steps/s on one core, then lugdem's JSON lines, then the ratios.
#   bash benches/liggghts_side_by_side.sh            (needs: apt-get install -y liggghts)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
anchor=${ANCHOR:-$here/../shared/anchors/liggghts}
command -v liggghts >/dev/null || { echo "liggghts is not installed: apt-get install -y liggghts" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$anchor"/*.in "$anchor"/gen_fill.py "$work"/
cd "$work"
python3 gen_fill.py >/dev/null
liggghts -in lig_A.in -var out A.restart >A.log 2>&1
liggghts -in lig_R.in -var in A.restart -var n 30000 -var w 1 -var out settled.restart >S.log 2>&1
rates=()
for rep in 1 2 3; do
  liggghts -in lig_R.in -var in settled.restart -var n 10000 >B$rep.log 2>&1
  line=$(grep -m1 "Loop time of" B$rep.log)
  t=$(echo "$line" | awk '{print $4}')
  n=$(echo "$line" | awk '{print $9}')
  a=$(echo "$line" | awk '{print $12}')
  rates+=("$(python3 -c "print($a*$n/$t)")")
done
lig=$(python3 -c "import statistics,sys; print(statistics.median([float(x) for x in sys.argv[1:]]))" "${rates[@]}")
echo "{\"code\":\"liggghts\",\"threads\":1,\"particle_steps_per_s\":$lig,\"repeats\":3}"
cd "$here"
out=$(cargo run --release -q -- bench --repeats 5)
echo "$out"
python3 - "$lig" "$out" <<'PY'
import json, sys
lig = float(sys.argv[1])
lines = [json.loads(l) for l in sys.argv[2].splitlines() if l.strip()]
one = next(l for l in lines if l["threads"] == 1)
two = next(l for l in lines if l["threads"] == 2)
print(json.dumps({
    "lugdem_1t_over_liggghts_1core": round(one["particle_steps_per_s"] / lig, 2),
    "lugdem_2t_over_1t": round(two["particle_steps_per_s"] / one["particle_steps_per_s"], 2),
}))
PY
