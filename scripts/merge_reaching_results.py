"""Merge the results.json of several `lga reach` runs of one configuration (e.g. seeds 0-1 and
seeds 2-4 run as two invocations) into OUT_DIR/results.json, with table.md and the figures
(fig5_curves.png, fig5_arm_*.png of the first trial) of the merged set
(lga_cpp.reaching.results.merge_results: equal configs, distinct seeds, else it refuses).
Usage: python3 scripts/merge_reaching_results.py OUT_DIR RESULTS.json [RESULTS.json ...]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from lga_cpp.reaching.figures import plot_arm_snapshots, plot_curves
from lga_cpp.reaching.results import merge_results, trial_table


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("results", nargs="+", type=Path)
    args = ap.parse_args(argv)
    data = merge_results(args.results)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "results.json").write_text(json.dumps(data, indent=1))
    (args.out / "table.md").write_text(trial_table(data))
    plot_curves(data, args.out / "fig5_curves.png")
    plot_arm_snapshots(data, args.out)
    print(trial_table(data), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
