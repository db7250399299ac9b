#!/usr/bin/env bash
# mpirun -n 2 over `eval --shard` (each rank its shard, from Open MPI's rank variables), then `eval
# merge`: the merged trials equal one whole run's, row for row (times aside). Skips without mpirun.
set -euo pipefail
cli="$1"
if ! command -v mpirun > /dev/null; then echo "SKIP: no mpirun (Debian's openmpi-bin)"; exit 0; fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/d.yaml" <<'YAML'
objects: [soup_can, mug]
hands: [human20]
sigmas: [none, 0.5]
seeds: 3
max_steps: 2000
budget: 60
YAML
"$cli" eval --dataset "$work/d.yaml" --out "$work/whole" --workers 1 --no-report > /dev/null 2>&1
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_plm_rsh_agent=false
mpirun -n 2 --oversubscribe sh -c '"$0" eval --dataset "$1" --out "$2/shard$OMPI_COMM_WORLD_RANK" --shard $OMPI_COMM_WORLD_RANK/$OMPI_COMM_WORLD_SIZE --workers 1 --no-report' \
  "$cli" "$work/d.yaml" "$work" > "$work/mpi.log" 2>&1 || { cat "$work/mpi.log"; exit 1; }
"$cli" eval merge --out "$work/merged" "$work/shard0" "$work/shard1" > "$work/merge.log" 2>&1 || { cat "$work/merge.log"; exit 1; }
# The rows without their clock columns (time_found_s, time_evaluated_s, reach_s), sorted by trial.
strip() { tail -n +2 "$1" | awk -F, 'BEGIN{OFS=","} {$7=""; $8=""; $16=""; print}' | sort; }
n_whole=$(tail -n +2 "$work/whole/trials.csv" | wc -l)
n0=$(tail -n +2 "$work/shard0/trials.csv" | wc -l); n1=$(tail -n +2 "$work/shard1/trials.csv" | wc -l)
echo "whole run: $n_whole trials; shards: $n0 + $n1; merged: $(tail -n +2 "$work/merged/trials.csv" | wc -l)"
[ "$n_whole" -eq 12 ] && [ "$n0" -eq 6 ] && [ "$n1" -eq 6 ] || { echo "FAIL: wrong trial counts"; exit 1; }
if diff <(strip "$work/whole/trials.csv") <(strip "$work/merged/trials.csv") > "$work/diff"; then
  echo "merged trials equal the whole run"
else
  cat "$work/diff"; echo "FAIL: the merged trials differ from the whole run"; exit 1
fi
