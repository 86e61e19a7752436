#!/usr/bin/env bash
# Measures today's figures and writes them into docs/performance.md, between its
# `<!-- bench: … -->` and `<!-- end: bench -->` markers: criterion's estimates of the
# benches in benches/, the whole-process times of a few commands, and the frame byte counts the
# frame bench prints. Timing is never in tests; this script is the one place a timing in the
# docs comes from, so run it (on a quiet machine) rather than edit those lines by hand: the
# opening marker carries the block's POSIX cksum, and tests/docs.rs fails when they disagree.
#
#   scripts/bench-docs.sh            # long: cargo bench runs every bench but the sweep one
#   QUICK=1 scripts/bench-docs.sh    # shorter criterion runs, noisier figures
set -euo pipefail
cd "$(dirname "$0")/.."
page=docs/performance.md
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

if [ -n "${QUICK:-}" ]; then
    crit=(--warm-up-time 1 --measurement-time 2)
else
    crit=(--warm-up-time 2 --measurement-time 5)
fi

cargo build --release --quiet
bin=target/release/armlab
for b in core frame figures fis; do
    cargo bench --quiet --bench "$b" -- --noplot "${crit[@]}" >"$work/$b.txt" 2>&1 || {
        cat "$work/$b.txt" >&2
        exit 1
    }
done

# criterion prints `name  time:   [low unit mid unit high unit]`, the name alone on the line
# before when it is long: one table row per bench, its middle estimate and the interval.
criterion_rows() {
    awk '
        /time:/ {
            line = $0
            name = line; sub(/time:.*/, "", name); gsub(/^[ \t]+|[ \t]+$/, "", name)
            if (name == "") name = last
            sub(/.*time:[ \t]*\[/, "", line); sub(/\].*/, "", line)
            split(line, f, /[ \t]+/)
            printf "| `%s` | **%s %s** [%s %s, %s %s] |\n", name, f[3], f[4], f[1], f[2], f[5], f[6]
            next
        }
        NF { last = $0; gsub(/^[ \t]+|[ \t]+$/, "", last) }
    ' "$1"
}

# Whole-process wall time of a command, N runs after two warm-ups: best and mean in ms.
process_ms() {
    local n=$1
    shift
    "$@" >/dev/null 2>&1 || true
    "$@" >/dev/null 2>&1 || true
    local best="" sum=0 t0 t1 d
    for _ in $(seq "$n"); do
        t0=$(date +%s%N)
        "$@" >/dev/null 2>&1 || true
        t1=$(date +%s%N)
        d=$(((t1 - t0) / 1000))
        sum=$((sum + d))
        if [ -z "$best" ] || [ "$d" -lt "$best" ]; then best=$d; fi
    done
    awk -v b="$best" -v s="$sum" -v n="$n" 'BEGIN { printf "%.1f ms best, %.1f ms mean of %d", b / 1000, s / n / 1000, n }'
}

figs=$work/figs
mkdir -p "$figs"
sweep=(sweep case1-m2-3 --vary plant.m2=1:9:1000 --out "$work/x.csv" --quiet --force)

{
    echo "Written by \`scripts/bench-docs.sh\` on $(date -u +%Y-%m-%d) at commit \`$(git rev-parse --short HEAD)\`$(git diff --quiet HEAD -- src benches || echo ' (with uncommitted changes)'):"
    echo "$(nproc) cores ($(awk -F': ' '/model name/ { print $2; exit }' /proc/cpuinfo 2>/dev/null || echo unknown)), load average $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo unknown) when it started, release build."
    echo
    echo "| bench (\`cargo bench\`) | time [interval] |"
    echo "|---|---|"
    for b in core frame figures fis; do criterion_rows "$work/$b.txt"; done
    echo
    echo "| command (whole process, \`$bin\`) | wall time |"
    echo "|---|---|"
    echo "| \`armlab run case1-m2-3 --json\` | $(process_ms 40 "$bin" run case1-m2-3 --json) |"
    echo "| \`armlab run case1-m2-3 --json --jobs 1\` | $(process_ms 40 "$bin" run case1-m2-3 --json --jobs 1) |"
    echo "| \`armlab run case1-m2-3 --set sim.duration_s=0.01\` (the process without the simulation) | $(process_ms 40 "$bin" run case1-m2-3 --set sim.duration_s=0.01) |"
    echo "| \`armlab paper\` | $(process_ms 10 "$bin" paper) |"
    echo "| \`armlab figures case1-m2-3 --format both --out DIR --force\` | $(process_ms 5 "$bin" figures case1-m2-3 --format both --out "$figs" --force) |"
    echo "| \`armlab ${sweep[*]:0:4} …\` (1 000 runs), \`--jobs 2\` | $(process_ms 2 "$bin" "${sweep[@]}" --jobs 2) |"
    echo "| the same, \`--jobs 1\` | $(process_ms 2 "$bin" "${sweep[@]}" --jobs 1) |"
    if [ -x /usr/bin/time ]; then
        for n in 100 10000; do
            kb=$(/usr/bin/time -f %M "$bin" sweep case1-m2-3 --set sim.duration_s=2 --vary "plant.m2=1:9:$n" \
                --out "$work/m.csv" --quiet --force --jobs 2 2>&1 >/dev/null | tail -n 1)
            echo "| peak memory of \`armlab sweep case1-m2-3 --set sim.duration_s=2 --vary plant.m2=1:9:$n … --jobs 2\` | $((kb / 1024)).$(((kb % 1024) * 10 / 1024)) MB |"
        done
    fi
    echo
    echo "Bytes a steady animated frame writes (deterministic; \`tests/tui/frame_bytes.rs\` holds the bound):"
    echo
    grep '^bytes per steady frame' "$work/frame.txt" | sed 's/^bytes per steady frame /- /'
} >"$work/block.md"

sum=$(cksum <"$work/block.md" | cut -d' ' -f1)
awk -v block="$work/block.md" -v sum="$sum" '
    /<!-- bench: / {
        print "<!-- bench: written by scripts/bench-docs.sh, cksum " sum " -->"
        while ((getline l < block) > 0) print l
        skip = 1
        next
    }
    /<!-- end: bench -->/ { skip = 0 }
    !skip { print }
' "$page" >"$work/page.md"
cp "$work/page.md" "$page"
echo "wrote $page"
