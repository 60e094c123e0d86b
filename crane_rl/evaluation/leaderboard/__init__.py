"""The leaderboard: checked evaluation runs -> normalised scores with intervals -> tables and plots.

- :mod:`~crane_rl.evaluation.leaderboard.runs`: reading summaries and refusing untrusted ones;
- :mod:`~crane_rl.evaluation.leaderboard.table`: one suite's scores, intervals and metrics;
- :mod:`~crane_rl.evaluation.leaderboard.report`: ``crane-rl leaderboard`` (Markdown, CSV, plots).
"""

from crane_rl.evaluation.leaderboard.report import add_leaderboard_parser, build_leaderboard
from crane_rl.evaluation.leaderboard.runs import LeaderboardError, Run, collect, entry_and_seed

__all__ = ["LeaderboardError", "Run", "add_leaderboard_parser", "build_leaderboard", "collect", "entry_and_seed"]
