#!/usr/bin/env bash
# Every crate of the workspace builds from its published form: `cargo package` each one (the
# files a registry would get), unpack them side by side, and type-check them as one workspace
# whose absrp-* dependencies resolve to the unpacked packages, not to the repository. A file a
# crate reads from outside its own directory (an include_str! of ../../data/...) or forgets to
# package fails here. `cargo check` rather than `cargo package`'s own verification build:
# the same missing-file and dependency errors, in a few minutes instead of a debug build of
# every crate's dependencies (~45 min on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
dirty=()
[ -n "$(git status --porcelain 2>/dev/null)" ] && dirty=(--allow-dirty)
cargo package --workspace --no-verify --quiet "${dirty[@]}"
ws=target/package-check
rm -rf "$ws" && mkdir -p "$ws"
members=() patches=()
for crate in target/package/absrp*-0.1.0.crate; do
    # -m: extraction time as mtime, so cargo never takes a build of older sources for fresh
    tar xzmf "$crate" -C "$ws"
    dir=$(basename "$crate" .crate)
    name=${dir%-0.1.0}
    members+=("\"$dir\"")
    patches+=("$name = { path = \"$dir\" }")
done
{
    echo "[workspace]"
    echo "members = [$(IFS=,; echo "${members[*]}")]"
    echo "resolver = \"2\""
    echo "[patch.crates-io]"
    printf '%s\n' "${patches[@]}"
} > "$ws/Cargo.toml"
cp Cargo.lock "$ws/Cargo.lock"
CARGO_TARGET_DIR="$PWD/target/package-check-target" cargo check --manifest-path "$ws/Cargo.toml" --workspace --quiet
# the map reader alone: the format without the equilibrium solver
CARGO_TARGET_DIR="$PWD/target/package-check-target" cargo check --manifest-path "$ws/Cargo.toml" -p absrp-propmap --no-default-features --quiet
echo "packages check: $(ls target/package/absrp*-0.1.0.crate | wc -l) crates build from their packaged sources"
