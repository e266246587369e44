#!/usr/bin/env bash
# Rebuild the fuzz seeds (docs/hardening.md, section 2) into fuzz/corpus/<target>/ from the
# repository's own test data and examples; the corpora themselves are not committed.
# Usage: fuzz/seed.sh   (from anywhere; needs the release binary for the demo's config)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
corpus="$root/fuzz/corpus"
mkdir -p "$corpus/points" "$corpus/config" "$corpus/plan" "$corpus/scan" "$corpus/report"
seed() { # seed TARGET < bytes: named by content, as libFuzzer names its units
    local tmp
    tmp=$(mktemp "$corpus/$1/.seed.XXXXXX")
    cat > "$tmp"
    mv "$tmp" "$corpus/$1/$(sha1sum < "$tmp" | cut -c1-40)"
}
# points: every point file of the tests and examples, first 3000 bytes
for f in "$root"/tests/data/*.csv "$root"/tests/data/*.txt "$root"/tests/data/points/* \
    "$root"/examples/*/*.csv; do
    [ -f "$f" ] && head -c 3000 "$f" | seed points
done
# config: every config of the tests and examples, and the demo's
for f in "$root"/tests/data/*.toml "$root"/examples/*/*.toml; do
    seed config < "$f"
done
demo=$(mktemp -d)
trap 'rm -rf "$demo"' EXIT
(cd "$root" && cargo run --release --quiet -- demo --write-config "$demo/demo" >/dev/null)
for f in "$demo"/demo/*.toml; do
    seed config < "$f"
done
# plan: each config, a NUL byte, and every 45th line of its point file
for f in "$root"/tests/data/*.toml "$root"/examples/*/*.toml "$demo"/demo/*.toml; do
    points=$(sed -n 's/^points *= *"\(.*\)".*/\1/p' "$f" | head -1)
    if [ -n "$points" ] && [ -f "$(dirname "$f")/$points" ]; then
        { cat "$f"; printf '\0'; awk 'NR == 1 || NR % 45 == 0' "$(dirname "$f")/$points"; } | seed plan
    else
        seed plan < "$f"
    fi
done
# report: the plan seeds (the same input: config, NUL, points)
cp "$corpus"/plan/* "$corpus/report/"
# scan: the example's config with the first 3 and 5 sections (every 8th point), with and
# without its robot, track and rotary
scan_cfg="$root/examples/blade-scan/blade-scan.toml"
scan_pts="$root/examples/blade-scan/blade.csv"
for sections in 3 5; do
    pts=$(awk -F, -v n="$sections" '/^section/ {print; next} /^#/ {next} $1 < n && NR % 8 == 0' "$scan_pts")
    { cat "$scan_cfg"; printf '\0%s\n' "$pts"; } | seed scan
    { sed '/^\[track\]/,$d' "$scan_cfg"; printf '\0%s\n' "$pts"; } | seed scan
done
printf '%s\n' '[motion]' 'period_s = 0.001' 'max_velocity_mm_s = 100.0' \
    'max_acceleration_mm_s2 = 1000.0' '[path]' \
    'line = { from_mm = [0.0, 0.0, 0.0], to_mm = [5.0, 0.0, 0.0] }' '[orientation]' \
    'method = "geodesic"' 'start = { euler_xyz_deg = [0.0, 0.0, 0.0] }' \
    'end = { euler_xyz_deg = [0.0, 0.0, 10.0] }' | seed plan
for t in points config plan scan report; do
    echo "$t: $(find "$corpus/$t" -type f | wc -l) inputs in $corpus/$t"
done
