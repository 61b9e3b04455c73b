"""``lga simulate-r6b``: write a simulated R6B click log (plain or .gz) and its sidecar JSON."""

from __future__ import annotations

import argparse

CLI_ORDER = 20


def run(args: argparse.Namespace) -> int:
    from ..recommend.simulator import SimulatorConfig, sidecar_path, simulate_r6b
    from .checks import check_count, check_output_file, check_seed

    check_count(args.events, "--events")
    check_seed(args.seed, "--seed")
    check_output_file(args.out, "--out")
    check_output_file(sidecar_path(args.out), "--out (its sidecar JSON)")
    config = SimulatorConfig(user_propensity=args.user_propensity)
    truth = simulate_r6b(
        args.out, n_events=args.events, seed=args.seed, gzip=True if args.gzip else None, config=config
    )
    print(f"wrote {args.events} events ({truth.n_articles} articles) to {args.out}; truth in {sidecar_path(args.out)}")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "simulate-r6b",
        help="write a simulated Yahoo! R6B click log (+ sidecar JSON)",
        description="Write a simulated day of the Yahoo! R6B click log in its exact format "
        "(gzip if FILE ends in .gz) and the true parameters to FILE.json.",
    )
    p.add_argument("--events", type=int, default=1_607_525, help="number of events (default: 1,607,525 = R6B day 1)")
    p.add_argument("--out", required=True, metavar="FILE", help="output file (.gz: gzip)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--gzip", action="store_true", help="gzip even if FILE does not end in .gz")
    p.add_argument(
        "--user-propensity",
        type=float,
        default=0.45,
        help="standard deviation (logit units) of the context-only click term over logged-in visitors "
        "(default 0.45; 0: every visitor clicks at the same base rate)",
    )
    p.set_defaults(func=run)
