#!/usr/bin/env bash
# Benchmark of the MPI specimen scheduler (issue 10): strong scaling of a 28-specimen Brazilian run
# (7 angles x 4 seeds of a small disc) on 1 and 2 ranks, and the overhead of the MPI layer on one
# rank against the plain (non-MPI) run. One OpenMP thread per rank, so the ranks share the work.
# Prints human-readable lines, then one JSON object on the last line.
#
#   tools/bench_mpi_sweep.sh [STRATUM_BINARY] [DIAMETER]      (defaults: build/release/..., 12 mm)
#
# Scaling is only meaningful on an otherwise idle machine: the load average is printed with the
# figures. Needs mpirun (openmpi-bin) and a stratum built with STRATUM_WITH_MPI=ON.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$here/build/release/tools/stratum/stratum}
diameter=${2:-12 mm}
work=$(mktemp -d /tmp/stratum_bench_mpi.XXXXXX)
trap 'rm -rf "$work"' EXIT

cat > "$work/case.toml" <<EOF
kind = "brazilian"
[rock]
name = "basic"
[specimen]
diameter = "$diameter"
porosity_tolerance = 0.04
[test]
angles = ["0 deg", "15 deg", "30 deg", "45 deg", "60 deg", "75 deg", "90 deg"]
seeds = [1, 2, 3, 4]
[output]
vtk = false
EOF

# Container-friendly Open MPI settings (shared memory without CMA); root needs the allow flag.
# --bind-to none: Open MPI binds each rank to one core by default, so a rank's scheduler thread and
# its specimen thread share that core (measured on 1 rank: +3.4 % run time bound, +1.2 % unbound).
mpi=(mpirun --mca btl self,vader --mca btl_vader_single_copy_mechanism none --bind-to none)
if [[ $(id -u) -eq 0 ]]; then mpi+=(--allow-run-as-root); fi

# On a loaded machine the wall time measures the share of the CPU a run gets, not its work: the CPU
# time (user + system of the whole process tree, ranks included) is recorded as well.
TIMEFORMAT='%U %S'
run() { # name, command...: runs it, prints and records its wall and CPU time
  local name=$1
  shift
  local t0 t1 cpu
  t0=$(date +%s.%N)
  cpu=$({ time "$@" run "$work/case.toml" --out "$work/$name" --threads 1 --quiet \
    > "$work/$name.log" 2>&1; } 2>&1)
  t1=$(date +%s.%N)
  echo "$t0 $t1 $cpu" > "$work/$name.time"
  printf '%-8s %8.2f s wall, %s s user/sys  (%s)\n' "$name" "$(echo "$t1 - $t0" | bc -l)" \
    "$cpu" "$*"
}

echo "load before: $(uptime)"
run serial "$bin"
run mpi1 "${mpi[@]}" -np 1 "$bin"
run mpi2 "${mpi[@]}" -np 2 "$bin"
echo "load after: $(uptime)"

python3 - "$work" "$(nproc)" "$(cut -d' ' -f1-3 /proc/loadavg)" <<'EOF'
import json, sys
work, ncpu, load = sys.argv[1], int(sys.argv[2]), sys.argv[3]
def wall(name):
    t0, t1, _, _ = map(float, open(f"{work}/{name}.time").read().split())
    return t1 - t0
def cpu(name):
    _, _, u, s = map(float, open(f"{work}/{name}.time").read().split())
    return u + s
def summary(name):
    return json.load(open(f"{work}/{name}/summary.json"))
s = {n: summary(n) for n in ("serial", "mpi1", "mpi2")}
strip = lambda d: [(x["sigma_t_Pa"], x["steps"]) for x in d["specimens"]]
identical = strip(s["serial"]) == strip(s["mpi1"]) == strip(s["mpi2"])
w = {n: wall(n) for n in s}
c = {n: cpu(n) for n in s}
inner = {n: s[n]["wall_s"] for n in s}  # the run itself, without process start-up
discs = s["serial"]["specimens"]
disc_walls = [d["wall_s"] for d in discs]
genesis = sorted({(d["seed"], d["genesis_wall_s"]) for d in discs})
genesis_s = sum(g for _, g in genesis)
n_particles = max(d["n_particles"] for d in discs)
packing_bytes = 8 * (3 * n_particles + 17)  # 3 doubles per particle + the report
result_bytes = 1200  # one disc_result.json (measured: ~1.1 kB)
out = {
    "benchmark": "mpi_sweep",
    "specimens": len(discs),
    "particles_per_disc": n_particles,
    "cpus": ncpu,
    "load_average": load,
    "wall_serial_s": round(w["serial"], 3),
    "wall_mpi_1_rank_s": round(w["mpi1"], 3),
    "wall_mpi_2_ranks_s": round(w["mpi2"], 3),
    "run_wall_serial_s": round(inner["serial"], 3),
    "run_wall_mpi_1_rank_s": round(inner["mpi1"], 3),
    "run_wall_mpi_2_ranks_s": round(inner["mpi2"], 3),
    "speedup_2_ranks": round(w["mpi1"] / w["mpi2"], 3),
    "speedup_2_ranks_vs_serial": round(w["serial"] / w["mpi2"], 3),
    "mpi_overhead_1_rank": round(w["mpi1"] / w["serial"] - 1.0, 4),
    "cpu_serial_s": round(c["serial"], 3),
    "cpu_mpi_1_rank_s": round(c["mpi1"], 3),
    "cpu_mpi_2_ranks_s": round(c["mpi2"], 3),
    "mpi_cpu_overhead_1_rank": round(c["mpi1"] / c["serial"] - 1.0, 4),
    "cpu_ratio_2_ranks_vs_1": round(c["mpi2"] / c["mpi1"], 4),
    "mpi_overhead_1_rank_run_only": round(inner["mpi1"] / inner["serial"] - 1.0, 4),
    "disc_wall_min_s": round(min(disc_walls), 3),
    "disc_wall_max_s": round(max(disc_walls), 3),
    "genesis_wall_per_seed_s": [round(g, 3) for _, g in genesis],
    "genesis_fraction_of_cpu": round(genesis_s / (genesis_s + sum(disc_walls)), 4),
    "packing_broadcast_bytes": packing_bytes,
    "gather_bytes": result_bytes * len(discs),
    "identical_results": identical,
}
print(f"speedup on 2 ranks: {out['speedup_2_ranks']:.2f} (target >= 1.8); vs serial "
      f"{out['speedup_2_ranks_vs_serial']:.2f}")
print(f"MPI layer on 1 rank: {100 * out['mpi_overhead_1_rank']:+.2f} % of the process wall time "
      f"({100 * out['mpi_overhead_1_rank_run_only']:+.2f} % of the run itself; target < 2 %)")
print(f"CPU time: MPI layer on 1 rank {100 * out['mpi_cpu_overhead_1_rank']:+.2f} %; 2 ranks use "
      f"{out['cpu_ratio_2_ranks_vs_1']:.3f}x the CPU of 1 rank (1 = no work duplicated or spun)")
print(f"discs {out['disc_wall_min_s']}..{out['disc_wall_max_s']} s; genesis "
      f"{out['genesis_fraction_of_cpu'] * 100:.1f} % of the CPU time; identical results: {identical}")
print(json.dumps(out))
EOF
