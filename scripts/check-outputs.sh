#!/usr/bin/env bash
# Capture the output of every deterministic command documented in README.md and docs/*.md (plus a few
# neighbours: other formats, --help of each command), so a refactoring can prove it changed no byte.
#
#   scripts/check-outputs.sh capture DIR        # run every case with build/cli/wncs, store the results in DIR
#   scripts/check-outputs.sh compare DIR1 DIR2  # diff two captures; exit 0 when identical
#
# Each case runs in a fresh scratch folder (examples/ linked in, the docs' small input files written
# there); DIR/NAME.out is its stdout, NAME.err its stderr, NAME.rc its exit code, and NAME.files/ every
# file it wrote (a plot, a system file, a firmware folder). WNCS=path overrides the binary.
# Not captured: `codegen --target uno --report` prints section sizes of the toolchain in use
# (captured too, but it needs avr-gcc; it is skipped when avr-gcc is absent) and the benchmarks.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)

usage() { echo "usage: $0 capture DIR | compare DIR1 DIR2" >&2; exit 2; }

# name|command (run by bash in the scratch folder, `wncs` on PATH)
cases() {
  cat <<'EOF'
version|wncs --version
help|wncs --help
readme_sysid_write|wncs sysid fit examples/motor-step.csv --write-config motor.toml && wncs analyze tcrit --config motor.toml
readme_tcrit|wncs analyze tcrit
readme_roots_sweep_plot|wncs analyze roots --sweep 0.001:1:0.001 --plot fig9.svg
readme_tcrit_require|wncs analyze tcrit --require-tcrit 0.3
readme_approx_compare|wncs approx compare --series product,dfr,pade,ise2 --tau 1
readme_discretize_plant_all|wncs discretize plant --method all
readme_predictor_emit_c|wncs discretize predictor --series dfr --emit c
readme_predictor_json|wncs discretize predictor --series dfr --tau 0.24 --format json
readme_sim_fig12_plot|wncs simulate --scenario fig12 --plot fig12.svg
readme_sim_fig11|wncs simulate --scenario fig11
readme_sim_mc_json|wncs simulate --scenario fig12 --loss 0.2 --runs 1000 --format json
readme_estimate|wncs estimate examples/table1-trace.csv
readme_codegen_out_check|wncs codegen --target uno --out fw/ && wncs codegen --target uno --check fw/
analysis_roots_tau|wncs analyze roots --tau 0.3
analysis_roots_json|wncs analyze roots --tau 0.3 --format json | head -12
analysis_tcrit_require_04|wncs analyze tcrit --require-tcrit 0.4 > /dev/null; echo "exit $?"
analysis_roots_sweep|wncs analyze roots --sweep 0.1:0.5:0.1
analysis_tcrit_eq16|wncs analyze tcrit --config examples/dde-eq16.toml
analysis_tcrit_3state|wncs analyze tcrit --config examples/dde-3state.toml
analysis_err_tau|wncs analyze roots --tau=-0.1
analysis_err_badtoml|wncs analyze roots --config bad_dde.toml
analysis_err_bogus|wncs analyze roots --bogus
approx_compare|wncs approx compare
approx_compare_json|wncs approx compare --series dfr,marshall --tau 0.24 --format json
approx_compare_csv|wncs approx compare --format csv
approx_fit|wncs approx fit
approx_fit_general|wncs approx fit --general 2,2
approx_err_tau|wncs approx compare --tau -0.1
approx_err_series|wncs approx compare --series nosuch
approx_err_horizon|wncs approx compare --horizon 0
approx_err_order|wncs approx fit --order 7
approx_mine|wncs approx compare --config mine.toml --series mine,dfr --tau 0.24
ci_tcrit_json|wncs analyze tcrit --format json
ci_tcrit_require|wncs analyze tcrit --require-tcrit 0.4; echo "exit $?"
codegen_out|wncs codegen --target uno --out firmware
codegen_out_twice|wncs codegen --target uno --out firmware > /dev/null && wncs codegen --target uno --out firmware
codegen_edit_check|wncs codegen --target uno --out firmware > /dev/null && echo '// edit' >> firmware/wncs_controller/wncs_node.c && wncs codegen --target uno --check firmware
codegen_due|wncs codegen --target due --out fw
codegen_csp_config|wncs codegen --target uno --config examples/fig11.toml --out fw --format json
codegen_relay|wncs codegen --target uno --node relay --config examples/fig12.toml --out fw
codegen_report|command -v avr-gcc > /dev/null || exit 0; wncs codegen --target uno --report
disc_plant_all|wncs discretize plant --method all
disc_plant_json|wncs discretize plant --format json
disc_predictor|wncs discretize predictor
disc_predictor_given|wncs discretize predictor --config given.toml | sed -n '/G_sp/,$p'
disc_predictor_json|wncs discretize predictor --series dfr --tau 0.24 --format json
disc_predictor_c|wncs discretize predictor --emit c
disc_predictor_latex|wncs discretize predictor --emit latex
disc_err_tau|wncs discretize predictor --tau -0.1
disc_err_T|wncs discretize predictor --T 0
disc_err_series|wncs discretize predictor --series nope
disc_err_method|wncs discretize predictor --series-method zoh
disc_err_prefix|wncs discretize predictor --emit c --prefix 1x
disc_err_foh|wncs discretize plant --method foh
sim_fig12|wncs simulate --scenario fig12
sim_fig12_json|wncs simulate --scenario fig12 --format json
sim_fig11_csv|wncs simulate --scenario fig11 --format csv
sim_fig10|wncs simulate --scenario fig10
sim_fig10_config|wncs simulate --config examples/fig10.toml --predictor csp --tm 0.06
sim_tm_initial_csv|wncs simulate --scenario fig12 --tm-initial 0.5 --format csv
sim_mc|wncs simulate --scenario fig12 --duration 30 --runs 1000
sim_mc_csv|wncs simulate --scenario fig12 --duration 10 --runs 50 --format csv
sim_none_019|wncs simulate --predictor none --delay constant:0.19 --duration 30 --format csv | head -3
sim_none_021|wncs simulate --predictor none --delay constant:0.21 --duration 30 --format csv | head -3
sim_trace|wncs simulate --delay trace:examples/delay-trace.csv --duration 5 --format csv
sim_bursty|wncs simulate --delay bursty:0.05:0.3:0.6 --loss 0.1 --duration 5 --seed 7 --format json
sim_dup_table|wncs simulate --duplicate 0.1 --duration 5
sim_err_loss|wncs simulate --loss 1.5
sim_err_runs|wncs simulate --runs -1
sysid_err_restarts|wncs sysid fit examples/motor-step.csv --restarts 99
sim_err_delay|wncs simulate --delay uniform:0.5:0.1
sim_err_tm|wncs simulate --predictor csp --tm -1
estimate|wncs estimate examples/table1-trace.csv
estimate_json|wncs estimate examples/table1-trace.csv --format json
estimate_csv|wncs estimate examples/table1-trace.csv --format csv
sysid_step|wncs sysid fit examples/motor-step.csv
sysid_delay_split|wncs sysid fit examples/motor-step.csv --model first-order-delay --estimate 0:6 --validate 6:10
sysid_motor_delay|wncs sysid fit examples/motor-delay.csv --model first-order-delay --estimate 0:5 --validate 5:8
sysid_json|wncs sysid fit examples/motor-step.csv --model first-order-delay --estimate 0:6 --validate 6:10 --format json
sysid_csv|wncs sysid fit examples/motor-step.csv --format csv
sysid_write|wncs sysid fit examples/motor-step.csv --write-config motor.toml > /dev/null && sed -n 4,12p motor.toml && wncs analyze tcrit --config motor.toml
sysid_err_bad|wncs sysid fit bad.csv
sysid_err_flat|wncs sysid fit flat.csv
sysid_err_col|wncs sysid fit examples/motor-step.csv --output-col speed
sysfile_err_bad|wncs analyze tcrit --config bad.toml
sysfile_err_typo|wncs analyze tcrit --config typo.toml
help_simulate|wncs simulate --help
help_codegen|wncs codegen --help
help_estimate|wncs estimate --help
help_approx_compare|wncs approx compare --help
help_approx_fit|wncs approx fit --help
help_sysid_fit|wncs sysid fit --help
help_disc_predictor|wncs discretize predictor --help
help_disc_plant|wncs discretize plant --help
help_roots|wncs analyze roots --help
help_tcrit|wncs analyze tcrit --help
EOF
}

# The docs' small input files (the docs show their content or describe it).
fixtures() {
  cat > bad.toml <<'EOF'
[sampling]
# a negative period
T = -0.1
EOF
  cat > typo.toml <<'EOF'
[controller]
kpp = 1.0
EOF
  cat > bad_dde.toml <<'EOF'
[dde]
A0 = [[0.0, 1.0], [0.0, -3.89]]
A = [ [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]] ]
delays = [0.3]
EOF
  cat > mine.toml <<'EOF'
[approx.series.mine]
num = [1.0, -0.5]
den = [1.0, 0.5]
EOF
  cat > given.toml <<'EOF'
[predictor]
plant_method = "given"
ghat_num = [0.0831]
ghat_den = [1, -0.92]
EOF
  printf 't,u,y\n0,0,0\n0.1,1,0.2\n0.1,1,0.3\n' > bad.csv
  printf 't,u,y\n0,0,0\n0.1,0,0\n0.2,0,0\n0.3,0,0\n0.4,0,0\n0.5,0,0\n' > flat.csv
}

capture() {
  local out=$1 wncs=${WNCS:-$root/build/cli/wncs}
  [[ -x $wncs ]] || { echo "no executable $wncs (build the wncs target first)" >&2; exit 1; }
  mkdir -p "$out"
  local scratch; scratch=$(mktemp -d)
  trap 'rm -rf "$scratch"' RETURN
  mkdir -p "$scratch/bin"
  ln -s "$wncs" "$scratch/bin/wncs"
  local name cmd n=0
  while IFS='|' read -r name cmd; do
    local dir="$scratch/case/$name"
    mkdir -p "$dir"
    (cd "$dir" && ln -s "$root/examples" examples && fixtures && touch .stamp)
    local rc=0
    (cd "$dir" && PATH="$scratch/bin:$PATH" bash -c "$cmd" > "$out/$name.out" 2> "$out/$name.err") || rc=$?
    echo "$rc" > "$out/$name.rc"
    # every file the case wrote (not the fixtures)
    (cd "$dir" && find . -newer .stamp -type f ! -name .stamp | sort) | while read -r f; do
      mkdir -p "$out/$name.files/$(dirname "$f")"
      cp "$dir/$f" "$out/$name.files/$f"
    done
    n=$((n + 1))
  done < <(cases)
  echo "captured $n cases in $out"
}

compare() {
  if diff -r "$1" "$2" > /dev/null; then
    echo "identical: $(ls "$1" | grep -c '\.rc$') cases"
  else
    diff -r "$1" "$2" | head -100
    echo "DIFFERENT (first 100 lines of diff -r above)" >&2
    exit 1
  fi
}

case ${1:-} in
  capture) [[ $# -eq 2 ]] || usage; capture "$2" ;;
  compare) [[ $# -eq 3 ]] || usage; compare "$2" "$3" ;;
  *) usage ;;
esac
