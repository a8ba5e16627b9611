#!/usr/bin/env bash
# Benchmarks of `lightwell batch`.
#
#   tests/bench/bench_batch.sh [large|small|mpi|all] [LIGHTWELL_BINARY]
#
# small: the ten bundled variants (data/buildings/variants/manifest.json) solved as
#        --jobs 2 --threads-per-job 1 and as --jobs 1 --threads-per-job 2; prints each
#        wall time, the throughput (scenes per minute) and the ratio of the two.
# mpi:   the ten variants under `mpirun -np 1`, 2 and 3 (one thread per job; rank 0 only
#        schedules once there are workers), beside the single-process batch with --jobs 1
#        and 2; prints a throughput table, each a median of REPEAT runs (default 3), and
#        checks that every summary has the figures of --jobs 1.
# large: the generated ~52,000-patch floor (make_building.py --offices 8 --max-edge 0.42)
#        as a batch of one; prints its patches, time per stage and peak memory (from
#        report.json). Slow: many minutes, more while the progressive solver is slow.
#
# Everything is written under a temporary folder (BENCH_DIR to keep it), never the tree.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
what="${1:-all}"
bin="${2:-${LIGHTWELL_BINARY:-$root/build/bin/lightwell}}"
[ -x "$bin" ] || { echo "bench_batch: no lightwell binary at $bin" >&2; exit 2; }
work="${BENCH_DIR:-$(mktemp -d "${TMPDIR:-/tmp}/lightwell_bench_batch.XXXXXX")}"
mkdir -p "$work"
echo "bench_batch: binary $bin, cores $(nproc), work folder $work"

now() { date +%s%N; }  # ns
secs() { python3 -c "print(($2 - $1) / 1e9)"; }

small() {
  local manifest="$root/data/buildings/variants/manifest.json" t0 t1 a b
  echo "== 10 small variants ($manifest)"
  t0=$(now)
  "$bin" -q batch "$manifest" -o "$work/small_j2t1" --jobs 2 --threads-per-job 1 --force > "$work/small_j2t1.log"
  t1=$(now)
  a=$(secs "$t0" "$t1")
  t0=$(now)
  "$bin" -q batch "$manifest" -o "$work/small_j1t2" --jobs 1 --threads-per-job 2 --force > "$work/small_j1t2.log"
  t1=$(now)
  b=$(secs "$t0" "$t1")
  python3 - "$work" "$a" "$b" <<'EOF'
import json, sys
work, a, b = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
for tag, wall in (("small_j2t1", a), ("small_j1t2", b)):
    s = json.load(open("%s/%s/summary.json" % (work, tag)))
    n = len(s["scenes"])
    patches = sum(e.get("patches", 0) for e in s["scenes"])
    solve = sum(e.get("time_s", 0) for e in s["scenes"])
    print("%-34s %2d scenes, %6d patches, wall %6.1f s, %5.2f scenes/min, sum of solve times %6.1f s"
          % ("--jobs %s --threads-per-job %s" % (s["jobs"], s["threads_per_job"]), n, patches, wall, 60 * n / wall, solve))
print("throughput ratio (jobs 2 x 1 thread) / (jobs 1 x 2 threads): %.2f" % (b / a))
EOF
}

large() {
  local scene="$work/floor52k"
  echo "== the ~52,000-patch floor (make_building.py --offices 8 --max-edge 0.42)"
  python3 "$root/data/buildings/make_building.py" "$scene" --offices 8 --max-edge 0.42 --name floor52k
  local t0 t1
  t0=$(now)
  "$bin" -q batch "$scene" -o "$work/large" --jobs 1 --force > "$work/large.log" || true
  t1=$(now)
  cat "$work/large.log"
  python3 - "$work/large" "$(secs "$t0" "$t1")" <<'EOF'
import json, os, sys
out, wall = sys.argv[1], float(sys.argv[2])
s = json.load(open(os.path.join(out, "summary.json")))["scenes"][0]
print("status %s%s; batch wall time %.1f s" % (s["status"], (": " + s["error"]) if "error" in s else "", wall))
if s["status"] in ("ok", "skipped"):
    r = json.load(open(os.path.join(out, s["name"], "report.json")))
    print("patches %d, method %s, %d %s, residual %.3g" % (r["mesh"]["patches"], r["solver"]["method"],
          r["solver"]["iterations"], r["solver"]["iterations_unit"], r["solver"]["residual"]))
    t = json.load(open(os.path.join(out, s["name"], "timings.json")))
    for st in t["stages"]:
        print("  %-24s %9.2f s" % (st["stage"], st["seconds"]))
    print("total %.1f s, peak memory %.0f MiB" % (t["total_seconds"], t["peak_memory_mib"]))
EOF
}

mpi() {
  local manifest="$root/data/buildings/variants/manifest.json" repeat="${REPEAT:-3}" t0 t1 k
  local mpirun=(mpirun --oversubscribe --allow-run-as-root --mca btl_vader_single_copy_mechanism none)
  command -v mpirun > /dev/null || { echo "bench_batch: no mpirun" >&2; exit 2; }
  echo "== 10 small variants over MPI ($manifest), median of $repeat"
  : > "$work/mpi.times"
  for k in $(seq "$repeat"); do
    for run in "plain 1" "plain 2" "mpi 1" "mpi 2" "mpi 3"; do
      set -- $run
      t0=$(now)
      if [ "$1" = plain ]; then
        "$bin" -q batch "$manifest" -o "$work/$1$2" --jobs "$2" --threads-per-job 1 --force > "$work/$1$2.log"
      else
        "${mpirun[@]}" -np "$2" "$bin" -q batch "$manifest" -o "$work/$1$2" --threads-per-job 1 --force > "$work/$1$2.log"
      fi
      t1=$(now)
      echo "$1 $2 $(secs "$t0" "$t1")" >> "$work/mpi.times"
    done
  done
  python3 - "$work" <<'EOF'
import csv, statistics, sys
work = sys.argv[1]
times = {}
for line in open(work + "/mpi.times"):
    kind, n, wall = line.split()
    times.setdefault((kind, int(n)), []).append(float(wall))
def figures(tag):
    rows = list(csv.reader(open("%s/%s/summary.csv" % (work, tag))))
    return [r[:4] + r[6:] for r in rows]  # without time_s and peak_memory_mib
base = statistics.median(times[("plain", 1)])
print("%-24s %8s %9s %12s %9s" % ("run (1 thread per job)", "solvers", "wall s", "scenes/min", "speed-up"))
for (kind, n), walls in sorted(times.items(), key=lambda kv: (kv[0][0] != "plain", kv[0][1])):
    wall = statistics.median(walls)
    label = "batch --jobs %d" % n if kind == "plain" else "mpirun -np %d batch" % n
    solvers = n if kind == "plain" else max(1, n - 1)
    same = figures("%s%d" % (kind, n)) == figures("plain1")
    print("%-24s %8d %9.1f %12.2f %9.2f%s" % (label, solvers, wall, 600 / wall, base / wall,
          "" if same else "  (summary differs from --jobs 1!)"))
EOF
}

case "$what" in
  small) small ;;
  large) large ;;
  mpi) mpi ;;
  all) small; mpi; large ;;
  *) echo "usage: bench_batch.sh [large|small|mpi|all] [LIGHTWELL_BINARY]" >&2; exit 2 ;;
esac
