"""splinecad's fuzz suite: every public function on valid-but-extreme and malformed inputs.

Run it with ``make fuzz`` or ``python -m validation.fuzz --inputs N --jobs 2
--seed S --out DIR``.  Each input is rebuilt from ``(seed, index)``
(:mod:`~validation.fuzz.generators`), run in a reusable worker process
(:mod:`~validation.fuzz.runner`, :mod:`~validation.fuzz.worker`) and judged
by an independent oracle (:mod:`~validation.fuzz.oracles`: exact 256-bit
evaluation of the same data with a conditioning bound, the documented
definitions, invariants).  Findings are classified by kind:

``crash``
    the process died (SIGSEGV, abort) on the input;
``hang``
    no answer within the per-input time limit;
``escaped-exception``
    an exception that is not a :class:`~splinecad.errors.SplineError`;
``accepted-bad-input``
    a malformed input returned a result instead of raising;
``wrong-result``
    a result beyond the rounding bound of the exact value, an invalid
    curve returned, a valid input refused, an input modified;
``nonfinite``
    NaN or inf where the exact value is a finite float.

``unclear-message`` (a SplineError whose message does not name the argument)
is reported but not counted as a failure.  Findings are deduplicated by kind,
function and a signature, with one minimal reproducer each, into
``findings.json`` and ``summary.md``.
"""

from .report import deduplicate
from .runner import RunResult, run

__all__ = ["run", "RunResult", "deduplicate"]
