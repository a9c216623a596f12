#!/usr/bin/env bash
# The paper's experiments, each a parameter file in examples/, run by `rubblequake run` at one
# preset, with one table of their outcomes (docs/paper-reproduction.md, "The experiments"):
#
#   scripts/run_examples.sh [--preset laptop] [--jobs 2] [--out runs/examples] [FILE.prm ...]
#
# At `laptop` (the default) each file runs its schedule to its end (the preset has no budget; docs/
# dem.md § 6): the README's main job takes 13 min on 2 ranks, an SEE or LI file about as long, an
# ensemble of 5 or 10 members that many times: hours in all.  `--preset ci` stops each at 10 s.
# Runs every examples/run-*.prm (the Itokawa and Ryugu bodies of tab:noofimpacts included:
# run-noofimpacts-*.prm, their history files with the bin's Amplitude cap) as they are, into OUT/PRESET/NAME/, at most JOBS at once (each one rank), with one cache of beds
# and transfer tables (OUT/cache), so that every file with the same bed shares its preparation.
# The two ensembles start first (they take longest and prepare the beds seeded 1..5 that
# run-bed-*.prm and run-history-*.prm reuse).  A file that failed is listed with its exit status
# and the last line of its log; the others still run.  Then OUT/PRESET/outcomes.md (a Markdown
# table: schedule, Gamma_eq, time shaken, M and L in the upper layer, z-COM(M)/depth start and end,
# energy fraction delivered, wall time, and for an ensemble the spread of its members) and
# outcomes.csv.  Needs build/bin/rubblequake (scripts/bootstrap.sh) and python3 for the table.
set -uo pipefail
cd "$(dirname "$0")/.."
preset=laptop
jobs=2
out=runs/examples
files=()
while [ $# -gt 0 ]; do
  case "$1" in
    --preset) preset=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    -h|--help) sed -n '2,18p' "$0"; exit 0 ;;
    -*) echo "run_examples.sh: unknown option '$1' (allowed: --preset ci|laptop|paper, --jobs N >= 1, --out DIR)" >&2; exit 2 ;;
    *) files+=("$1"); shift ;;
  esac
done
case "$preset" in ci|laptop|paper) ;; *) echo "run_examples.sh: --preset '$preset' (allowed: ci | laptop | paper)" >&2; exit 2 ;; esac
case "$jobs" in ''|*[!0-9]*|0) echo "run_examples.sh: --jobs '$jobs' (allowed: an integer >= 1)" >&2; exit 2 ;; esac
exe=${RQ_EXE:-build/bin/rubblequake}   # RQ_EXE: another build of it
[ -x "$exe" ] || { echo "run_examples.sh: no $exe (run scripts/bootstrap.sh first)" >&2; exit 2; }
if [ ${#files[@]} -eq 0 ]; then
  files=(examples/run-beds-ensemble.prm examples/run-histories-ensemble.prm)
  for f in examples/run-*.prm; do
    case "$f" in *ensemble*) ;; *) files+=("$f") ;; esac
  done
fi
for f in "${files[@]}"; do
  [ -f "$f" ] || { echo "run_examples.sh: no parameter file '$f'" >&2; exit 2; }
done
dir="$out/$preset"
mkdir -p "$dir" "$out/cache"
export OMP_NUM_THREADS=1

one() {  # one FILE: run it; its JSON into DIR/NAME.json, its stderr into DIR/NAME.log
  local f=$1 name
  name=$(basename "$f" .prm)
  rm -rf "${dir:?}/$name" "$dir/$name.partial"
  local t0=$SECONDS
  "$exe" run --preset "$preset" --parameters "$f" --cache "$out/cache" --out "$dir/$name" --json \
    >"$dir/$name.json" 2>"$dir/$name.log"
  local rc=$?
  echo "$name rc=$rc wall=$((SECONDS - t0)) s" | tee -a "$dir/status.txt"
}
export -f one
export exe preset dir out
: >"$dir/status.txt"
printf '%s\n' "${files[@]}" | xargs -P "$jobs" -I{} bash -c 'one "$1"' _ {}

command -v python3 >/dev/null || { echo "run_examples.sh: python3 not found: no outcomes table (results in $dir)" >&2; exit 0; }
python3 - "$dir" "${files[@]}" <<'EOF'
import json, os, sys
d, files = sys.argv[1], sys.argv[2:]
def fmt(x, p=4):
    if x is None: return "—"
    if isinstance(x, float): return f"{x:.{p}g}"
    return str(x)
rows, csv = [], ["file,schedule,events,gamma_eq,shaken_s,stop,m_upper,m_total,l_upper,l_total,zcom_start,zcom_end,energy_fraction,wall_s,members,zcom_end_std"]
for f in files:
    name = os.path.basename(f)[:-4]
    try:
        j = json.load(open(os.path.join(d, name + ".json")))
    except Exception:
        log = open(os.path.join(d, name + ".log")).read().strip().splitlines() if os.path.exists(os.path.join(d, name + ".log")) else ["no log"]
        rows.append(f"| `{name}` | failed: {log[-1] if log else ''} |" + " |" * 8)
        continue
    up, tot = j["boulders_in_upper_layer"], j["boulders_total"]
    members = j.get("members", [])
    spread = ""
    zstd = ""
    if members:
        zs = [m["zcom_medium_final"] for m in members]
        mu = [m["boulders_in_upper_layer"]["M"] for m in members]
        mean = sum(zs) / len(zs)
        std = (sum((z - mean) ** 2 for z in zs) / (len(zs) - 1)) ** 0.5 if len(zs) > 1 else 0.0
        zstd = f"{std:.4g}"
        spread = f"{len(members)} members: final z-COM {mean:.4f} ± {std:.4f}, M upper {min(mu)}–{max(mu)} (the other columns: member 0)"
    g = j["gamma_eq"]
    rows.append("| `{}` | {} ({} events) | {} | {} s ({}) | M {}/{}, L {}/{} | {} → {} | {} | {} | {} |".format(
        name, j["schedule_kind"], j["schedule_events"], fmt(g["value"]), fmt(j["shaken_time_s"]), j["stop_reason"],
        up["M"], tot["M"], up["L"], tot["L"], fmt(j["zcom_medium_initial"]), fmt(j["zcom_medium_final"]),
        fmt(j["energy_fraction_delivered"], 3), fmt(j["wall_seconds"], 4), spread))
    csv.append(",".join(str(v) for v in [name, j["schedule_kind"], j["schedule_events"], g["value"], j["shaken_time_s"],
        j["stop_reason"], up["M"], tot["M"], up["L"], tot["L"], j["zcom_medium_initial"], j["zcom_medium_final"],
        j["energy_fraction_delivered"], j["wall_seconds"], len(members), zstd]))
head = ("| file | schedule | Γ_eq | shaken | M, L in the upper layer (end) | z-COM(M)/depth start → end | energy fraction delivered | wall (s) | ensemble |\n"
        "|---|---|---|---|---|---|---|---|---|")
open(os.path.join(d, "outcomes.md"), "w").write(head + "\n" + "\n".join(rows) + "\n")
open(os.path.join(d, "outcomes.csv"), "w").write("\n".join(csv) + "\n")
print(head); print("\n".join(rows))
EOF
