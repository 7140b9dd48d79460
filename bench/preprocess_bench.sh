#!/usr/bin/env bash
# Throughput and peak memory of `partasm preprocess` (docs/benchmarks.md, "## Preprocess").
#
#   bash bench/preprocess_bench.sh build/partasm [WORKDIR]
#
# Input: the 10-part chairs among `partasm synth --category chair --count 600 --seed 0`
# (given to preprocess as a list file), 1000 points per part, shards of 8 shapes. Runs, each
# into a fresh dataset folder, timed with /usr/bin/time -v:
#   1 process x 1 thread, 1 process x 2 threads, mpirun -np 2 x 1 thread (if mpirun exists),
#   2 concurrent --shard i/2 jobs x 1 thread;
# and checks that every run's shards are byte-identical to the first one's.
# Prints a markdown table: wall s, shapes/s, CPU s per shape, CPU used (user+sys / wall, in
# cores: what the run got on a shared machine), peak RSS (largest process).
set -euo pipefail
exe="$(realpath "${1:?usage: preprocess_bench.sh PATH/TO/partasm [WORKDIR]}")"
work="${2:-$(mktemp -d)}"
mkdir -p "$work"
py=/usr/bin/python3

"$exe" synth --category chair --count 600 --seed 0 --out-dir "$work/synth" -q
"$py" - "$work/synth/manifest.json" "$work/chairs10.txt" <<'EOF'
import json, sys
m = json.load(open(sys.argv[1]))
with open(sys.argv[2], "w") as out:
    for s in m["shapes"]:
        if len(s["parts"]) == 10:
            out.write("synth/%s\tchair\n" % s["file"])
EOF
shapes=$(wc -l < "$work/chairs10.txt")
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
common=(-n 1000 --shard-size 8 --progress none -q)

# time_run NAME COMMAND...: runs under /usr/bin/time -v; records wall, user+sys and max RSS.
declare -A wall cpu rss
time_run() {
  local name=$1; shift
  /usr/bin/time -v -o "$work/$name.time" "$@" > /dev/null
  wall[$name]=$(awk -F': ' '/Elapsed \(wall clock\)/{n=split($2,a,":"); s=0; for(i=1;i<=n;i++) s=s*60+a[i]; print s}' "$work/$name.time")
  cpu[$name]=$(awk -F': ' '/User time/{u=$2} /System time/{s=$2} END{print u+s}' "$work/$name.time")
  rss[$name]=$(awk -F': ' '/Maximum resident set size/{print $2}' "$work/$name.time")
}

time_run p1t1 "$exe" preprocess "$work/chairs10.txt" --out-dir "$work/p1t1" "${common[@]}" --threads 1
time_run p1t2 "$exe" preprocess "$work/chairs10.txt" --out-dir "$work/p1t2" "${common[@]}" --threads 2
runs=(p1t1 p1t2)
if command -v mpirun > /dev/null; then
  # /usr/bin/time -v reports the largest RSS over the process tree's children: one rank.
  time_run mpi2 mpirun --allow-run-as-root --oversubscribe -np 2 "$exe" preprocess "$work/chairs10.txt" \
    --out-dir "$work/mpi2" "${common[@]}" --threads 1
  runs+=(mpi2)
fi
# Two job-array style processes side by side, then a --resume pass that writes the manifest.
time_run jobs2 bash -c "'$exe' preprocess '$work/chairs10.txt' --out-dir '$work/jobs2' ${common[*]} --threads 1 --shard 0/2 &
  '$exe' preprocess '$work/chairs10.txt' --out-dir '$work/jobs2' ${common[*]} --threads 1 --shard 1/2; wait"
"$exe" preprocess "$work/chairs10.txt" --out-dir "$work/jobs2" "${common[@]}" --resume > /dev/null
runs+=(jobs2)

for r in "${runs[@]}"; do
  for f in "$work/p1t1"/shard-*.h5; do
    cmp -s "$f" "$work/$r/$(basename "$f")" || { echo "$r: $(basename "$f") differs from p1t1" >&2; exit 1; }
  done
done

declare -A label=([p1t1]="1 process, 1 thread" [p1t2]="1 process, 2 threads"
                  [mpi2]="mpirun -np 2, 1 thread each" [jobs2]="2 × --shard i/2, 1 thread each")
echo "$shapes shapes (10-part synth chairs), 1000 points/part, $(nproc) cores, load average before: $load_before, after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| run | wall s | shapes/s | CPU s/shape | CPU used (cores) | peak RSS MiB |"
echo "|---|---|---|---|---|---|"
for r in "${runs[@]}"; do
  awk -v n="$shapes" -v w="${wall[$r]}" -v c="${cpu[$r]}" -v m="${rss[$r]}" -v l="${label[$r]}" \
    'BEGIN{printf "| %s | %.1f | %.2f | %.3f | %.2f | %.0f |\n", l, w, n/w, c/n, c/w, m/1024}'
done
echo
echo "all shards byte-identical across runs"
