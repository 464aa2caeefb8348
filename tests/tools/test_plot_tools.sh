#!/usr/bin/env bash
# The plotting and report tools on the committed results they are run on (tools/regenerate_results.sh):
# each writes its outputs where told (valid PNGs; paper_consistency.py the committed report, byte
# for byte), leaves its inputs as they were, and refuses bad input with exit 2 naming the file and
# writing nothing.
#   test_plot_tools.sh TOOL    one of plot_paper_tables.py plot_gigabit_vs_vm.py plot_physical.py
#                              plot_fidelity.py paper_consistency.py
set -u
. "$(dirname "$0")/tool_test_lib.sh"
tool=${1:?usage: test_plot_tools.sh TOOL}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
repro=$root/results/paper_reproduction
paper=$root/scenarios/paper
physical=$root/results/physical
fidelity=$root/results/fidelity/prediction_vs_real.csv
inputs() { (cd "$root" && find results/paper_reproduction results/physical results/fidelity scenarios/paper -type f -print0 |
            sort -z | xargs -0 sha256sum); }
before=$(inputs)
is_png() {  # FILE...
  for f in "$@"; do
    [ "$(head -c 8 "$f" 2>/dev/null | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] && echo "ok: $f is a PNG" ||
      fail "$f is missing or not a PNG"
  done
}
ran() {  # COMMAND...: succeeds, else a failure with its output
  "$@" > "$dir/log" 2>&1 || fail "$* -> exit $?: $(cat "$dir/log")"
}
mkdir -p "$dir/bad" "$dir/narrow"
printf 'photons,machines_1\n1000,fast\n' > "$dir/bad/table6_ms.csv"    # a word in a table
printf 'photons,machines_1\n1000,5\n' > "$dir/narrow/table6_ms.csv"    # a table of 1 machine column
cp "$repro/paper_vm_sweep/table5_fps.csv" "$dir/bad/"

case "$tool" in
  plot_paper_tables.py)
    ran "$python" "$tools/$tool" "$repro/paper_vm_sweep" "$paper" "$dir/out" "VM"
    is_png "$dir/out/graph1_fps.png" "$dir/out/graph2_ms.png" "$dir/out/error_heatmap.png"
    expect 2 "$dir/missing/table5_fps.csv: cannot read" -- "$python" "$tools/$tool" "$dir/missing" "$paper" "$dir/never"
    expect 2 "$dir/bad/table6_ms.csv: not a table of numbers" -- "$python" "$tools/$tool" "$dir/bad" "$paper" "$dir/never"
    ;;
  plot_gigabit_vs_vm.py)
    ran "$python" "$tools/$tool" "$repro/paper_vm_sweep" "$repro/paper_gigabit_sweep" "$paper" "$dir/out"
    is_png "$dir/out/graph2_ms_gigabit_vs_vm.png"
    expect 2 "$dir/narrow, .*: table6_ms.csv must have the same photon rows and 8 machine columns" -- \
      "$python" "$tools/$tool" "$repro/paper_vm_sweep" "$dir/narrow" "$paper" "$dir/never"
    ;;
  plot_physical.py)
    ran "$python" "$tools/$tool" "$physical" --out "$dir/out"
    is_png "$dir/out/fps_physical_vs_worst_case.png" "$dir/out/time_breakdown.png"
    expect 2 "RESULTS_DIR $dir/missing: no such folder" -- "$python" "$tools/$tool" "$dir/missing" --out "$dir/never"
    expect 2 "$dir/missing.csv: cannot read" -- "$python" "$tools/$tool" "$physical" --worst-case "$dir/missing.csv" --out "$dir/never"
    ;;
  plot_fidelity.py)
    ran "$python" "$tools/$tool" "$fidelity" --out "$dir/out.png"
    is_png "$dir/out.png"
    printf 'setting,cycle\nlocalhost,physical\n' > "$dir/bad/fidelity.csv"
    expect 2 "$dir/bad/fidelity.csv: no rows, or no column\(s\) slaves, predicted_ms" -- \
      "$python" "$tools/$tool" "$dir/bad/fidelity.csv" --out "$dir/never"
    cp "$fidelity" "$dir/same.csv"
    expect 2 "--out $dir/same.csv is $dir/same.csv, one of the files it reads" -- "$python" "$tools/$tool" "$dir/same.csv" --out "$dir/same.csv"
    cmp -s "$fidelity" "$dir/same.csv" || fail "plot_fidelity.py wrote over its input"
    ;;
  paper_consistency.py)
    ran "$python" "$tools/$tool" "$paper" "$repro/paper_vm_sweep" "$dir/out.md"
    cmp -s "$dir/out.md" "$repro/paper_consistency.md" && echo "ok: $tool gives the committed report" ||
      fail "$tool's report differs from $repro/paper_consistency.md: $(diff "$dir/out.md" "$repro/paper_consistency.md" | head)"
    expect 2 "$dir/bad/table6_ms.csv: not a table of numbers" -- "$python" "$tools/$tool" "$paper" "$dir/bad" "$dir/never"
    expect 2 "$dir/narrow/table6_ms.csv: rows or columns differ" -- "$python" "$tools/$tool" "$paper" "$dir/narrow" "$dir/never"
    cp -r "$repro/paper_vm_sweep" "$dir/run"
    expect 2 "OUT.md $dir/run/table6_ms.csv is $dir/run/table6_ms.csv, one of the files it reads" -- "$python" "$tools/$tool" "$paper" "$dir/run" "$dir/run/table6_ms.csv"
    cmp -s "$dir/run/table6_ms.csv" "$repro/paper_vm_sweep/table6_ms.csv" || fail "$tool wrote over its input"
    ;;
  *) echo "test_plot_tools.sh: unknown tool '$tool'"; exit 1 ;;
esac
[ ! -e "$dir/never" ] || fail "a refused call wrote $dir/never"
[ "$before" = "$(inputs)" ] && echo "ok: the committed inputs are unchanged" || fail "$tool changed committed inputs"
finish
