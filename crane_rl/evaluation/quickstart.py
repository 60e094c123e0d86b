"""The main job (``crane-rl`` with no arguments): a quick leaderboard on this machine.

Evaluates the reference policies (zero, DPF with the thesis's gains, tuned DPF) and every
committed agent under ``results/models/<entry>/<crane>/seed<N>/`` (weights-only folders) on each
crane's benchmark-v1 quick suite (``ship_v1_quick``, ``tower_v1_quick``), then aggregates and prints the leaderboard. Writes to
``results/quick/`` by default, so the published leaderboards under ``results/v0`` and ``results/v1`` are never touched.
"""

from __future__ import annotations

from pathlib import Path

from crane_rl.baselines import POLICY_NAMES
from crane_rl.envs.cranes import CRANES
from crane_rl.evaluation.evaluate import evaluate
from crane_rl.evaluation.leaderboard import build_leaderboard

#: crane -> its benchmark-v1 quick suite (from the crane specs)
QUICK_SUITES = {name: spec.suites_for(1).quick for name, spec in CRANES.items()}
REFERENCES = POLICY_NAMES  # every built-in reference policy


def committed_models(models_root: Path, crane: str) -> list[Path]:
    """Weights-only model folders of one crane: ``<root>/<entry>/<crane>/seed<N>/``."""
    if not models_root.is_dir():
        return []
    return sorted(p for p in models_root.glob(f"*/{crane}/seed*") if (p / "model.json").is_file())


def run_quickstart(
    out: Path = Path("results/quick"),
    models_root: Path = Path("results/models"),
    workers: int = 2,
    progress: bool = True,
) -> str:
    """Evaluate everything on the quick suites; return the leaderboard markdown."""
    eval_dir = Path(out) / "eval"
    for crane, suite in QUICK_SUITES.items():
        for policy in list(REFERENCES) + [str(p) for p in committed_models(Path(models_root), crane)]:
            evaluate(policy, suite, workers=workers, out_dir=eval_dir, progress=progress, force=True)
    result = build_leaderboard(eval_dir, out, plots=False)
    return (Path(out) / "leaderboard.md").read_text() if result["paths"] else ""
