#!/usr/bin/env bash
# meniscus against the peer code salva2d (docs/performance.md, "Against a peer: salva2d").
#
# The free 2D drop of benches/step.rs (`drop_case_with`: R = 4.8e-3 m, rho = 1000, mu = 0.1 Pa s,
# sigma = 0.05 N/m, no gravity, the mode-2 field with U0 = 0.6 m/s and r0 = 1.6e-3 m), at each
# particle count, run one after the other to the same simulated time: meniscus with the rbf,
# morris and no surface tension, each at the case's own time step (no fixed_dt) and without
# output, then salva2d (peers/salva2d: DFSPH, Akinci 2013 surface tension, XSPH viscosity) at its
# own step. Prints a table of particle-steps per second and wall seconds per simulated second.
#
#   scripts/compare_salva2d.sh            # 10k and 40k particles
#   scripts/compare_salva2d.sh 40000      # other counts
#
# The simulated time is 40 / N seconds (4e-3 s at 10k, 1e-3 s at 40k): meniscus's step shrinks
# like 1 / N (its viscous limit), so every run takes about 440 of its steps, a minute or two
# for the slowest on 2 cores; END=SECONDS sets one for every count.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(10000 40000)

cargo build --release --quiet
cargo build --release --quiet --manifest-path peers/salva2d/Cargo.toml
meniscus=$root/target/release/meniscus
salva=$root/peers/salva2d/target/release/salva2d_drop

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The case of `drop_case_with` at N particles with MODEL, to END seconds, with no frames and no
# checkpoints (the diagnostics file, a line a step, is all it writes).
write_case() {
    local n=$1 model=$2 end=$3 sigma=0.05
    [ "$model" = none ] && sigma=0.0
    awk -v n="$n" -v model="$model" -v end="$end" -v sigma="$sigma" 'BEGIN {
        r = 4.8e-3; dx = r * sqrt(atan2(0, -1) / n)
        printf "dimension = 2\nname = \"drop_%s_%d\"\n", model, n
        printf "[fluid]\ndensity = 1000.0\nviscosity = 0.1\nsurface_tension = %s\n", sigma
        printf "[particles]\nspacing = %.17e\n", dx
        printf "shape = { kind = \"circle\", center = [0.0, 0.0], radius = %e }\n", r
        printf "[surface_tension]\nmodel = \"%s\"\n", model
        printf "[initial_velocity]\nkind = \"oscillation\"\nu0 = 0.6\nr0 = 1.6e-3\n"
        printf "[time]\nend = %s\n", end
        printf "[output]\nevery = %s\nvtk = false\ncheckpoint_every = 0\n", end
    }'
}

rows=()
row() { # code model particles steps dt wall time
    local line
    line=$(awk -v c="$1" -v m="$2" -v n="$3" -v s="$4" -v dt="$5" -v w="$6" -v t="$7" 'BEGIN {
        printf "| %s | %s | %d | %d | %.3g | %.1f | %.3g | %.3g |", c, m, n, s, dt, w, n * s / w, w / t
    }')
    rows+=("$line")
    echo "$line" >&2
}

for n in "${sizes[@]}"; do
    end=${END:-$(awk -v n="$n" 'BEGIN { printf "%.3g", 40 / n }')}
    for model in rbf morris none; do
        case=$tmp/drop_${model}_$n.toml
        write_case "$n" "$model" "$end" >"$case"
        log=$tmp/drop_${model}_$n.log
        # Not --quiet: the summary line is what is read ("done: S steps to t = T s in W s
        # (X s of wall time per simulated second)"); the progress bar is hidden off a terminal.
        "$meniscus" run "$case" --out "$tmp/out_${model}_$n" >"$log" 2>&1 || {
            cat "$log" >&2
            exit 1
        }
        particles=$(sed -n 's/^drop_.*: \([0-9]*\) particles.*/\1/p' "$log")
        read -r steps t per_sim < <(sed -n \
            's/^done: \([0-9]*\) steps to t = \([^ ]*\) s in [^ ]* s (\([^ ]*\) s of wall.*/\1 \2 \3/p' "$log")
        wall=$(awk -v x="$per_sim" -v t="$t" 'BEGIN { print x * t }')
        dt=$(awk -v t="$t" -v s="$steps" 'BEGIN { print t / s }')
        row meniscus "$model" "$particles" "$steps" "$dt" "$wall" "$t"
    done
    line=$("$salva" "$n" --end "$end")
    get() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" <<<"$line"; }
    if [ "$(get finite)" != true ]; then
        echo "salva2d: the drop blew up: $line" >&2
    fi
    row salva2d akinci "$(get particles)" "$(get substeps)" "$(get dt)" "$(get wall_s)" "$(get t)"
done

echo
echo "| code | model | particles | steps | mean dt, s | wall s | particle-steps/s | wall s per simulated s |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
printf '%s\n' "${rows[@]}"
