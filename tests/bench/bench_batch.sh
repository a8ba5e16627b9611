#!/usr/bin/env bash
# Benchmarks of `lightwell batch`.
#
#   tests/bench/bench_batch.sh [large|small|all] [LIGHTWELL_BINARY]
#
# small: the ten bundled variants (data/buildings/variants/manifest.json) solved as
#        --jobs 2 --threads-per-job 1 and as --jobs 1 --threads-per-job 2; prints each
#        wall time, the throughput (scenes per minute) and the ratio of the two.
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
    for st in r["stages"]:
        print("  %-24s %9.2f s" % (st["stage"], st["seconds"]))
    print("total %.1f s, peak memory %.0f MiB" % (r["total_seconds"], r["peak_memory_mib"]))
EOF
}

case "$what" in
  small) small ;;
  large) large ;;
  all) small; large ;;
  *) echo "usage: bench_batch.sh [large|small|all] [LIGHTWELL_BINARY]" >&2; exit 2 ;;
esac
