"""The input mix: one :class:`~validation.fuzz.cases.Case` per ``(seed, index)``."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from . import gen_bad, gen_curves, gen_families, gen_misc
from .cases import Case
from .values import Rng

#: (generator, weight); the weights are per mille of the inputs
MIX: list[tuple[Callable[[Rng], Case], float]] = [
    (gen_curves.eval_case, 290),
    (gen_curves.op_case, 200),
    *[(g, 190 * w / sum(w for _, w in gen_families.FAMILIES)) for g, w in gen_families.FAMILIES],
    (gen_bad.bad_case, 250),
    (gen_misc.occ_case, 35),
    (gen_misc.step_roundtrip_case, 10),
    (gen_misc.step_mutation_case, 20),
    (gen_misc.render_case, 1.5),
    (gen_misc.thread_case, 3.5),
]
_CUM = np.cumsum([w for _, w in MIX])
_CUM = _CUM / _CUM[-1]



def selftest_crash_case(rng: Rng) -> Case:
    """Kills its process (checks the runner's crash recovery; never in the mix)."""
    return Case("selftest", "os.kill", {}, ["import os, signal"],
                "os.kill(os.getpid(), signal.SIGSEGV)", "ok")


def selftest_hang_case(rng: Rng) -> Case:
    """Never answers (checks the runner's time limit; never in the mix)."""
    return Case("selftest", "time.sleep", {}, ["import time"], "time.sleep(3600)", "ok")


def selftest_isolated_crash_case(rng: Rng) -> Case:
    """Kills the forked child it runs in (checks isolation; never in the mix)."""
    return Case("selftest", "os.abort", {}, ["import os"], "os.abort()", "ok", isolate=True)


_SELFTEST = [selftest_crash_case, selftest_hang_case, selftest_isolated_crash_case]

#: name of each generator, for ``--generator`` filters
FAMILY_OF = {g.__name__.removesuffix("_case"): g for g, _ in MIX}
FAMILY_OF.update({g.__name__.removesuffix("_case"): g for g in _SELFTEST})


def generate(seed: int, index: int, only: set[str] | None = None) -> Case:
    """The input number ``index`` of the run with ``seed`` (optionally of some generators only)."""
    rng = np.random.default_rng([seed, index])
    if only:
        gens = [g for name, g in FAMILY_OF.items() if name in only]
        gen = gens[int(rng.integers(len(gens)))]
    else:
        gen = MIX[int(np.searchsorted(_CUM, rng.random(), side="right"))][0]
    case = gen(rng)
    case.index = index
    case.seed = seed
    return case
