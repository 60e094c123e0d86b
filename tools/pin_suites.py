"""Write crane_rl/tasks/suite_pins.py from the suite files: run only after adding a NEW suite.

    python tools/pin_suites.py

Refuses to change the pin of a suite that is already pinned (frozen suites never change).
"""

from __future__ import annotations

import hashlib
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PINS = ROOT / "crane_rl" / "tasks" / "suite_pins.py"


def main() -> int:
    namespace: dict = {}
    exec(PINS.read_text(), namespace)  # noqa: S102 - our own file
    pinned = namespace["SUITE_SHA256"]
    found = {
        p.stem: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted((ROOT / "configs/suites").glob("*.yaml"))
    }
    changed = sorted(name for name in pinned.keys() & found.keys() if pinned[name] != found[name])
    if changed:
        print(f"refusing: pinned suites were edited: {changed}; save a changed suite under a new name", file=sys.stderr)
        return 1
    head, _, _ = PINS.read_text().partition("SUITE_SHA256 = {")
    rows = "".join(f'    "{name}": "{digest}",\n' for name, digest in found.items())
    PINS.write_text(f"{head}SUITE_SHA256 = {{\n{rows}}}\n")
    print(f"pinned {len(found)} suites ({len(found.keys() - pinned.keys())} new)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
