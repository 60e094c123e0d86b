"""Command-line interface: ``crane-rl <command>``; with no command it runs the main job (``quickstart``:
evaluate the reference policies and the committed agents on the quick suites and print the
leaderboard)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from crane_rl.baselines.bc import add_bc_parser
from crane_rl.baselines.safe_model import add_export_parser
from crane_rl.baselines.train_cli import add_train_parser
from crane_rl.control.stability import write_stability_results
from crane_rl.evaluation.dataset import add_dataset_parser
from crane_rl.evaluation.evaluate import add_evaluate_parser
from crane_rl.evaluation.leaderboard import add_leaderboard_parser
from crane_rl.evaluation.quickstart import run_quickstart
from crane_rl.evaluation.sweep import add_sweep_parser
from crane_rl.evaluation.tune import add_tune_agent_parser
from crane_rl.evaluation.tune_dpf import add_tune_parser
from crane_rl.evaluation.tune_model_based import add_tune_model_based_parser
from crane_rl.reports.controller_cost import add_controller_cost_parser
from crane_rl.reports.learning_curves import add_curves_parser
from crane_rl.reports.render import add_render_parser
from crane_rl.reports.reproduction import run_reproduction
from crane_rl.reports.throughput import write_perf
from crane_rl.reports.verification import write_verification
from crane_rl.reports.wave_predictor import add_fit_parser
from crane_rl.util.locks import LockHeldError


def _verify(args: argparse.Namespace) -> int:
    summary = write_verification(Path(args.out), worst_case_s=args.worst_case_s, section_2_2_s=args.section_2_2_s)
    w = summary["worst_case"]
    print(
        f"worst case, uncontrolled: peak in-plane {w['peak_in_deg']:.1f} deg (thesis ~70), "
        f"out-of-plane {w['peak_out_deg']:.1f} deg (thesis ~65)"
    )
    print(f"wrote {args.out}/REPORT.md")
    return 0


def _throughput(args: argparse.Namespace) -> int:
    data = write_perf(Path(args.out), duration_s=args.duration_s, repeats=args.repeats, training=args.training)
    print(json.dumps({key: data[key] for key in ("scenes", "envs", "training")}, indent=2))
    return 0


def _stability(args: argparse.Namespace) -> int:
    write_stability_results(Path(args.out))
    print(f"wrote {args.out}/README.md")
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    run_reproduction(Path(args.out), quick=args.quick)
    print(f"wrote {args.out}/REPORT.md")
    return 0


def _quickstart(args: argparse.Namespace) -> int:
    print(run_quickstart(Path(args.out), Path(args.models), workers=args.workers, progress=not args.no_progress))
    print(f"wrote {args.out}/leaderboard.md")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="crane-rl", description=__doc__)
    sub = parser.add_subparsers(dest="command")

    p = sub.add_parser(
        "quickstart", help="the main job: quick-suite leaderboard of the references and committed agents"
    )
    p.add_argument("--out", default="results/quick")
    p.add_argument("--models", default="results/models", help="folder of committed weights-only agents")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=_quickstart)

    p = sub.add_parser("verify", help="physics verification: thesis section 2.2 and chapter 4 worst case")
    p.add_argument("--out", default="results/verification")
    p.add_argument("--worst-case-s", type=float, default=300.0)
    p.add_argument("--section-2-2-s", type=float, default=600.0)
    p.set_defaults(func=_verify)

    # "benchmark" stays as an alias: in a benchmark project the command is named for what it measures
    p = sub.add_parser(
        "throughput", aliases=["benchmark"], help="simulated seconds per wall second and step/raw-stepping ratio"
    )
    p.add_argument("--out", default="results")
    p.add_argument("--duration-s", type=float, default=60.0)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument(
        "--training",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="also measure PPO and SAC training throughput (needs the rl extra)",
    )
    p.set_defaults(func=_throughput)

    p = sub.add_parser("reproduce", help="the thesis's DPF simulations and experiments, controlled vs uncontrolled")
    p.add_argument("--out", default="results/reproduction")
    p.add_argument("--quick", action="store_true", help="shortened runs")
    p.set_defaults(func=_reproduce)

    p = sub.add_parser("stability", help="DPF stability chart and damping contours (Figs. 3.1-3.2, eq. 3.10)")
    p.add_argument("--out", default="results/stability")
    p.set_defaults(func=_stability)

    add_train_parser(sub)
    add_tune_parser(sub)
    add_tune_agent_parser(sub)
    add_tune_model_based_parser(sub)
    add_evaluate_parser(sub)
    add_leaderboard_parser(sub)
    add_export_parser(sub)
    add_curves_parser(sub)
    add_sweep_parser(sub)
    add_render_parser(sub)
    add_fit_parser(sub)
    add_controller_cost_parser(sub)
    add_dataset_parser(sub)
    add_bc_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        args = parser.parse_args(["quickstart"])
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError, LockHeldError) as exc:
        # bad input or a folder another writer holds: one line naming the problem (and what the
        # command left untouched), no traceback
        print(f"crane-rl {args.command}: error: {exc}", file=sys.stderr)
        if getattr(args, "error_note", None):
            print(args.error_note, file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
