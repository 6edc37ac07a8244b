"""Run every benchmark: ``make bench`` or ``python -m bench.run [name ...]``.

Each bench/<name>.py has ``main() -> dict`` that prints its table and returns
the figures, written to bench/<name>.json.
"""
from __future__ import annotations

import importlib
import json
import pkgutil
import sys
from pathlib import Path

HERE = Path(__file__).parent


def main(names: list[str]) -> int:
    available = sorted(m.name for m in pkgutil.iter_modules([str(HERE)]) if m.name != "run")
    for name in names or available:
        if name not in available:
            print(f"unknown benchmark {name!r}; available: {', '.join(available)}", file=sys.stderr)
            return 2
        print(f"=== bench/{name}", flush=True)
        figures = importlib.import_module(f"bench.{name}").main()
        (HERE / f"{name}.json").write_text(json.dumps(figures, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
