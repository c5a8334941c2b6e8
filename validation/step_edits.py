"""Generated corruptions of STEP files, each read in a forked child with a time limit.

Edits (:func:`generate`): truncations, deleted and duplicated lines, changed delimiters,
and reference retyping (one reference of an entity pointed at an entity of another type:
an ``EDGE_CURVE`` on a ``CARTESIAN_POINT``, a ``LINE`` on a point for its vector).  Each
edited file goes through ``read_step(errors="collect")`` (which raises with
``errors="raise"`` exactly when it lists problems) in a child
forked from a warm parent (OCCT and splinecad already imported), killed after ``timeout``
seconds.  Outcomes (:func:`run_edits`):

``error``
    a ``StepFileError`` naming the file (and, for a retyping, the edited entity ``#id``);
``equal``
    a clean read whose curves are those of the unedited file, bit for bit;
``changed``
    a clean read with other curves: acceptable only where the edit is legal STEP (a
    retyping to a type the schema allows there);
``crash``, ``hang``, ``escaped``
    the child died, did not answer in time, or raised something else: always failures;
``lost``
    with ``errors="collect"`` a record of the unedited file is missing or different (its
    curve's knots, poles, weights, degree, form, its orientation, its ``EDGE_CURVE`` or its
    range, compared bit for bit), or a record appears that the unedited file does not give,
    and no problem names its curve entity, its ``EDGE_CURVE`` or the entity OCCT made it
    from (:func:`compare`).  Records whose entities are all gone from the edited file (cut
    off by a truncation, a deleted line) are counted apart as ``absent``.

Run a large set: ``python -m splinecad.validation.step_edits --edits 400 [FILES]``
(default: the shared corpus).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import random
import re
import signal
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = ["generate", "fingerprints", "compare", "compare_read", "run_edits", "main"]

KINDS = ("trunc", "del", "dup", "delim", "retype")
_REF = re.compile(r"#(\d+)")


def generate(text: str, n: int, seed: int, kinds: tuple[str, ...] = KINDS
             ) -> list[tuple[str, str, int | None]]:
    """``n`` edits of ``text``: (description, edited text, the edited entity id or None)."""
    from splinecad.step_syntax import scan

    rng = random.Random(seed)
    lines = text.splitlines(keepends=True)
    delims = [j for j, ch in enumerate(text) if ch in "(),;='"]
    model = scan(text)
    by_type: dict[str, list[int]] = {}
    for e in model.entities.values():
        by_type.setdefault(" ".join(sorted(e.types)), []).append(e.id)
    holders = [e for e in model.entities.values() if e.refs]
    out: list[tuple[str, str, int | None]] = []
    for k in range(n):
        kind = kinds[k % len(kinds)]
        if kind == "trunc":
            j = rng.randrange(len(text))
            out.append((f"truncated at {j}", text[:j], None))
        elif kind == "del":
            i = rng.randrange(len(lines))
            out.append((f"line {i + 1} deleted", "".join(lines[:i] + lines[i + 1:]), None))
        elif kind == "dup":
            i = rng.randrange(len(lines))
            out.append((f"line {i + 1} duplicated", "".join(lines[: i + 1] + lines[i:]), None))
        elif kind == "delim":
            j = rng.choice(delims)
            new = rng.choice(["", "(", ")", ",", ";", "=", "'"])
            out.append((f"{text[j]!r} at {j} -> {new!r}", text[:j] + new + text[j + 1:], None))
        elif holders:
            e = rng.choice(holders)
            stmt = text[e.start:e.end]
            hits = list(_REF.finditer(stmt))[1:]  # (the first is the entity's own label)
            m = rng.choice(hits)
            old = model.entities.get(int(m.group(1)))
            mine = " ".join(sorted(old.types)) if old is not None else ""
            other = rng.choice([t for t in by_type if t != mine])
            target = rng.choice(by_type[other])
            edited = stmt[:m.start()] + f"#{target}" + stmt[m.end():]
            out.append((f"#{e.id} {e.types[0]}: #{m.group(1)} -> #{target} {other}",
                        text[:e.start] + edited + text[e.end:], e.id))
    return out


def _key(rec: Any) -> str:
    """entity / EDGE_CURVE / made-from entity / range: what names a record in the file."""
    made = getattr(rec, "made_from", None)
    return f"{rec.entity}/{rec.edge_entity}/{made}/{rec.first!r}/{rec.last!r}"


def _print(rec: Any) -> str:
    import numpy as np

    c = rec.curve
    h = hashlib.sha1()
    for a in (c.knots, c.control_points, c.weights if c.weights is not None else []):
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
    h.update(f"{c.degree}/{c.is_periodic}/{rec.reversed}/{rec.same_sense}".encode())
    return h.hexdigest()


def fingerprints(recs: list[Any]) -> dict[str, list[str]]:
    """Each record's key (entity, edge, made-from entity, range) -> the sorted digests of the
    exact data (knots, poles, weights, degree, form, orientation) of the records with it."""
    out: dict[str, list[str]] = {}
    for r in recs:
        out.setdefault(_key(r), []).append(_print(r))
    return {k: sorted(v) for k, v in out.items()}


def _ids(key: str) -> set[int]:
    return {int(x) for x in key.split("/")[:3] if x != "None"}


def compare(clean: dict[str, list[str]], got: dict[str, list[str]], named: set[int],
            defined: set[int]) -> dict[str, list[str]]:
    """Each record of the clean read missing or different in ``got``, and each record of
    ``got`` the clean read does not have, sorted by what accounts for it: ``named`` (a problem
    names its curve entity, its EDGE_CURVE or the entity it was made from), ``absent`` (none
    of those entities is in the edited file any more: cut off or deleted) or ``lost`` (no
    problem names it: a silent loss)."""
    out: dict[str, list[str]] = {"named": [], "absent": [], "lost": []}
    for key in sorted(clean.keys() | got.keys()):
        if clean.get(key) == got.get(key):
            continue
        ids = _ids(key)
        if ids & named:
            out["named"].append(key)
        elif key in clean and ids and not ids & defined:
            out["absent"].append(key)
        else:
            out["lost"].append(key)
    return out


def compare_read(clean: dict[str, list[str]], path: Path
                 ) -> tuple[Any, dict[str, list[str]], dict[str, list[str]]]:
    """``read_step(path, errors="collect")``, its :func:`fingerprints` and their
    :func:`compare` with ``clean`` (the fingerprints of the file before the edit)."""
    from splinecad import step
    from splinecad.step_syntax import scan

    col = step.read_step(path, errors="collect")
    got = fingerprints(col.curves)
    named = {p.entity for p in col.problems if p.entity is not None}
    model = scan(path.read_bytes())
    return col, got, compare(clean, got, named, set(model.entities) | set(model.broken))


def _judge(path: Path, clean: dict[str, list[str]], entity: int | None) -> dict[str, Any]:
    """One ``errors="collect"`` read: ``read_step(path)`` raises exactly when it lists
    problems, with the message :func:`splinecad.step_read._fail` makes of them."""
    from splinecad.step_read import _fail

    out: dict[str, Any] = {}
    col, got, diff = compare_read(clean, path)
    named = {p.entity for p in col.problems if p.entity is not None}
    out["raised"] = str(_fail(path, col.problems)) if col.problems else ""
    out["read"] = got == clean
    out["lost"] = diff["lost"]
    out["named"] = len(diff["named"])
    out["absent"] = len(diff["absent"])
    out["problems"] = len(col.problems)
    out["entities"] = sorted(named)
    out["first"] = col.problems[0].entity if col.problems else None
    return out


def _in_child(path: Path, clean: dict[str, list[str]], entity: int | None,
              timeout: float) -> dict[str, Any]:
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: judge, answer, exit without cleanup
        os.close(r)
        try:
            res = _judge(path, clean, entity)
        except BaseException as exc:  # noqa: BLE001 - reported as "escaped"
            res = {"escaped": f"{type(exc).__name__}: {exc}"[:300]}
        os.write(w, json.dumps(res).encode())
        os._exit(0)
    os.close(w)
    chunks = []
    start = time.monotonic()
    import select

    while True:
        left = timeout - (time.monotonic() - start)
        if left <= 0:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            os.close(r)
            return {"hang": True}
        ready, _, _ = select.select([r], [], [], left)
        if not ready:
            continue
        data = os.read(r, 1 << 16)
        if not data:
            break
        chunks.append(data)
    os.close(r)
    _, status = os.waitpid(pid, 0)
    if not chunks:
        return {"crash": f"status {status}"}
    return dict(json.loads(b"".join(chunks)))


def classify(res: dict[str, Any], path: Path, entity: int | None) -> str:
    if "hang" in res:
        return "hang"
    if "crash" in res:
        return "crash"
    if "escaped" in res:
        return "escaped"
    if res["raised"]:
        msg = res["raised"]
        if str(path) not in msg or (entity is not None and entity not in res["entities"]):
            return "unnamed-error"
        return "error"
    return "equal" if res.get("read") else "changed"


def run_edits(files: list[Path], n: int, seed: int = 1, timeout: float = 120.0,
              folder: Path | None = None, kinds: tuple[str, ...] = KINDS,
              progress: bool = False,
              on_row: Callable[[list[dict[str, Any]]], None] | None = None,
              rounds: tuple[int, int] | None = None) -> list[dict[str, Any]]:
    """``n`` edits spread over ``files``, each judged in a forked child; one row per edit.
    The files take turns (edit k of every file, then edit k + 1), so that a run stopped
    early has covered every file; ``on_row(rows)`` is called after each edit.
    ``rounds=(a, b)``: only the edits k with a <= k < b of each file (the same edits as in
    the whole run: a large run split into chunks that run apart)."""
    from splinecad import step

    own = folder is None
    folder = Path(folder or tempfile.mkdtemp(prefix="splinecad-edits-"))
    folder.mkdir(parents=True, exist_ok=True)
    rows: list[dict[str, Any]] = []
    per = [n // len(files) + (1 if i < n % len(files) else 0) for i in range(len(files))]
    plans = []
    for f, count in zip(files, per):
        if count:
            text = f.read_text(encoding="latin-1")
            plans.append((f, fingerprints(step.read_step(f)), generate(text, count, seed, kinds)))
    lo, hi = rounds if rounds is not None else (0, max(per, default=0))
    for k in range(lo, min(hi, max(per, default=0))):
        for f, clean, edits in plans:
            if k >= len(edits):
                continue
            name, body, entity = edits[k]
            path = folder / f"{f.stem}-{k}{f.suffix}"
            path.write_text(body, encoding="latin-1")
            res = _in_child(path, clean, entity, timeout)
            outcome = classify(res, path, entity)
            rows.append({"file": f.name, "edit": name, "kind": "retype" if entity is not None
                         else _kind_of(name), "entity": entity, "outcome": outcome,
                         "lost": res.get("lost", []), "named": res.get("named", 0),
                         "absent": res.get("absent", 0), "first_problem": res.get("first")})
            if progress and sys.stderr.isatty():
                print(f"\r{len(rows)}/{n} {f.name}", end="", file=sys.stderr)
            path.unlink()
            if on_row is not None:
                on_row(rows)
    if own:
        folder.rmdir()
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m splinecad.validation.step_edits",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="*", type=Path)
    ap.add_argument("--edits", type=int, default=int(os.environ.get("SPLINECAD_STEP_EDITS",
                                                                    "100")))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--json", type=Path, help="write every row here")
    ap.add_argument("--rounds", type=str, default=None, metavar="A:B",
                    help="only the edit rounds A <= k < B of each file (a chunk of the run)")
    args = ap.parse_args(argv)
    rounds = None
    if args.rounds:
        a, _, b = args.rounds.partition(":")
        rounds = (int(a or 0), int(b) if b else 1 << 30)
    files = args.files or sorted(
        p for p in (Path(__file__).resolve().parents[2] / "shared" / "corpus" / "step").glob("*")
        if p.suffix.lower() in (".step", ".stp"))
    t0 = time.perf_counter()

    def save(rows: list[dict[str, Any]]) -> None:  # (a run stopped early keeps its rows)
        if args.json and (len(rows) % 5 == 0 or len(rows) == args.edits):
            tmp = args.json.with_suffix(".part")
            tmp.write_text(json.dumps(rows, indent=1))
            tmp.replace(args.json)

    rows = run_edits(files, args.edits, args.seed, args.timeout, progress=True, on_row=save,
                     rounds=rounds)
    wall = time.perf_counter() - t0
    counts = Counter(r["outcome"] for r in rows)
    by_kind = Counter((r["kind"], r["outcome"]) for r in rows)
    lost = sum(1 for r in rows if r["lost"])
    print(f"\n{len(rows)} edits over {len(files)} files in {wall:.0f} s: "
          + ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
          + f"; collect lost an unnamed curve in {lost}")
    print(f"  collect-mode records missing or changed: named by a problem"
          f" {sum(r['named'] for r in rows)}, absent from the edited file"
          f" {sum(r['absent'] for r in rows)}, unnamed {sum(len(r['lost']) for r in rows)}")
    for (kind, outcome), v in sorted(by_kind.items()):
        print(f"  {kind:8s} {outcome:14s} {v}")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    bad = counts["crash"] + counts["hang"] + counts["escaped"] + counts["unnamed-error"]
    return 1 if bad else 0


def _kind_of(edit: str) -> str:
    if edit.startswith("truncated"):
        return "trunc"
    if edit.endswith("deleted"):
        return "del"
    if edit.endswith("duplicated"):
        return "dup"
    return "delim"


if __name__ == "__main__":
    sys.exit(main())
