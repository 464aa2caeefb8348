#!/usr/bin/env python3
"""Graph 2 for the Gigabit Ethernet platform beside the VM platform and the paper.

usage: tools/plot_gigabit_vs_vm.py VM_DIR GIGABIT_DIR PAPER_DIR OUT_DIR
All gisim figures are on the simulated clock; the paper's on the wall clock of its VMs.
Writes OUT_DIR/graph2_ms_gigabit_vs_vm.png. Needs matplotlib (Debian: python3-matplotlib).
"""
import os

from gisim_tools import cli

cli.require("matplotlib")
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from gisim_tools.tables import read as load  # noqa: E402


def main():
    ap = cli.parser(__doc__)
    ap.add_argument("vm_dir", metavar="VM_DIR", help="a `gisim run` of the Tables 5/6 sweep on the VM platform")
    ap.add_argument("gb_dir", metavar="GIGABIT_DIR", help="the same sweep on the Gigabit Beowulf platform")
    ap.add_argument("paper_dir", metavar="PAPER_DIR", help="the paper's tables (scenarios/paper)")
    ap.add_argument("out_dir", metavar="OUT_DIR", help="where the PNG goes (made if missing)")
    args = ap.parse_args()
    vm_dir, gb_dir, paper_dir, out_dir = args.vm_dir, args.gb_dir, args.paper_dir, args.out_dir
    photons, machines, gb = load(f"{gb_dir}/table6_ms.csv")
    _, _, vm = load(f"{vm_dir}/table6_ms.csv")
    _, _, paper = load(f"{paper_dir}/table6_ms.csv")
    if len(machines) < 8 or len(vm[0]) < 8 or len(paper[0]) < 8 or not len(photons) == len(vm) == len(paper):
        cli.fail(f"{gb_dir}, {vm_dir} and {paper_dir}: table6_ms.csv must have the same photon rows and 8 machine columns")
    os.makedirs(out_dir, exist_ok=True)
    fig, axes = plt.subplots(1, 2, figsize=(12, 5), sharey=False)
    for ax, cols in zip(axes, ((0, 1), (3, 7))):
        for j in cols:
            m = machines[j]
            ax.plot(photons, [r[j] for r in paper], ":", marker=".", label=f"paper VMs, {m} slaves (wall)")
            ax.plot(photons, [r[j] for r in vm], "--", label=f"gisim VM model, {m} slaves (simulated)")
            ax.plot(photons, [r[j] for r in gb], "-", label=f"gisim Gigabit Beowulf, {m} slaves (simulated)")
        ax.set_xlabel("photons emitted per frame")
        ax.set_ylabel("mean time per frame, ms")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("Worst-case frame cycle, bounce depth 3: Gigabit Ethernet cluster vs the virtual environment")
    fig.tight_layout()
    fig.savefig(f"{out_dir}/graph2_ms_gigabit_vs_vm.png", dpi=110)


if __name__ == "__main__":
    main()
