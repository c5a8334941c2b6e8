"""Run every benchmark under benchmarks/ (each bench_*.py module's ``main()``).

``python benchmarks/run.py [name ...]`` runs all, or only those whose file name
contains one of the given words (e.g. ``step`` for bench_step.py: STEP reading and the
STEP audit against file size and curve count).  Timings are medians in one process,
side by side with the peers, printed as ratios; nothing here asserts a time.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path


def main(argv: list[str]) -> int:
    here = Path(__file__).resolve().parent
    for path in sorted(here.glob("bench_*.py")):
        if argv and not any(word in path.stem for word in argv):
            continue
        print(f"\n== {path.stem} ==", flush=True)
        spec = importlib.util.spec_from_file_location(path.stem, path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        module.main()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
