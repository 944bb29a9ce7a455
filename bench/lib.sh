# Sourced by the bench scripts (after `cd` to the repository's root).
#
# bench_start NAME BUILD_DIR TAG: L = BUILD_DIR's lctrack (exit 2 when it is
# not built), work = a scratch folder /tmp/lctrack-TAG.XXXXXX removed on
# exit; prints the build's commit and the load average before the run.
bench_start() {
  local name=$1 build=$2 tag=$3
  L="$build/apps/lctrack"
  [[ -x $L ]] || { echo "$name: $L not found (build first, or pass BUILD_DIR)" >&2; exit 2; }
  work=$(mktemp -d "/tmp/lctrack-$tag.XXXXXX")
  trap 'rm -rf "$work"' EXIT
  echo "commit $(bench/build_commit.sh "$build"), load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
}

# The pantograph-free preset's frame-0 base, and the same 2 cm and 10 deg
# off (a minimal init's "base", docs: scenarios/README.md "Init files"):
# the start from far of the loss issue.
pf_base_true='"base": {"position_m": [-0.15, 0, 0.15], "rpy_deg": [90, 0, 0]}'
pf_base_off='"base": {"position_m": [-0.138, -0.006, 0.164], "rpy_deg": [100, 0, 0]}'

# synth_pantograph_depth [SYNTH FLAGS...]: $work/pantograph-free and
# $work/pantograph-plane, the presets at 640x480 with depth images.
synth_pantograph_depth() {
  local preset
  for preset in pantograph-free pantograph-plane; do
    "$L" synth --scenario scenarios/pantograph/scenario.json --preset "$preset" --out "$work/$preset" --size 640x480 \
      --depth "$@" > /dev/null
  done
}
