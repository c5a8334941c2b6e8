"""The exporter of a STEP file, from its header's FILE_NAME entity (ISO 10303-21).

``FILE_NAME(name, time_stamp, (author), (organization), preprocessor_version,
originating_system, authorization)``: the originating system names the CAD
program that made the model, the preprocessor the STEP translator.  Only the
first 64 KiB of the file are read.

Examples
--------
>>> text = ("ISO-10303-21;HEADER;FILE_NAME('a.stp','2016-03-22',(''),(''),"
...         "'ST-DEVELOPER v1.5','SolidWorks 2015',''); ENDSEC;")
>>> parse_header(text)
{'name': 'a.stp', 'time_stamp': '2016-03-22', 'preprocessor': 'ST-DEVELOPER v1.5', \
'originating_system': 'SolidWorks 2015'}
>>> exporter_family("SolidWorks 2015"), exporter_family("Open CASCADE 7.5")
('SolidWorks', 'Open CASCADE')
"""

from __future__ import annotations

import os
import re

HEAD_BYTES = 65536

_FAMILIES = [  # (substring, family); the first match wins
    ("solidworks", "SolidWorks"), ("catia", "CATIA"), ("dassault", "CATIA"),
    ("unigraphics", "NX"), ("siemens nx", "NX"), ("nx ", "NX"), ("parasolid", "Parasolid"),
    ("creo", "Creo/Pro-E"), ("pro/engineer", "Creo/Pro-E"), ("proe", "Creo/Pro-E"),
    ("ptc", "Creo/Pro-E"), ("inventor", "Inventor"), ("fusion", "Fusion 360"),
    ("autocad", "AutoCAD"), ("autodesk", "Autodesk"), ("freecad", "FreeCAD"),
    ("build123d", "build123d"), ("cadquery", "CadQuery"), ("splinecad", "splinecad"),
    ("cascade", "Open CASCADE"), ("occt", "Open CASCADE"), ("euclid", "Euclid"),
    ("solid edge", "Solid Edge"), ("onshape", "Onshape"), ("rhino", "Rhino"),
    ("acis", "ACIS"), ("kicad", "KiCad"), ("st-developer", "ST-Developer"),
]


def _strings(args: str) -> list[str]:
    """The top-level string arguments of a STEP parameter list, lists flattened to their first."""
    out: list[str] = []
    i, depth, n = 0, 0, len(args)
    current: list[str] | None = None
    while i < n:
        ch = args[i]
        if ch == "'":
            j, buf = i + 1, []
            while j < n:
                if args[j] == "'":
                    if j + 1 < n and args[j + 1] == "'":
                        buf.append("'")
                        j += 2
                        continue
                    break
                buf.append(args[j])
                j += 1
            s = _decode("".join(buf))
            if depth == 0:
                out.append(s)
            elif depth == 1 and current is not None and not current:
                current.append(s)
            i = j + 1
            continue
        if ch == "/" and args.startswith("/*", i):
            end = args.find("*/", i + 2)
            i = n if end < 0 else end + 2
            continue
        if ch == "(":
            depth += 1
            if depth == 1:
                current = []
        elif ch == ")":
            if depth == 1 and current is not None:
                out.append(current[0] if current else "")
                current = None
            depth -= 1
            if depth < 0:
                break
        elif ch == "$" and depth == 0:
            out.append("")
        i += 1
    return out


def _decode(s: str) -> str:
    # \X2\hhhh...\X0\ (UTF-16 code units) and \X\hh (ISO 8859-1) escapes
    def x2(m: re.Match[str]) -> str:
        h = m.group(1)
        return "".join(chr(int(h[k:k + 4], 16)) for k in range(0, len(h) - len(h) % 4, 4))

    s = re.sub(r"\\X2\\([0-9A-Fa-f]*)\\X0\\", x2, s)
    s = re.sub(r"\\X\\([0-9A-Fa-f]{2})", lambda m: chr(int(m.group(1), 16)), s)
    return s.strip()


def parse_header(text: str) -> dict[str, str]:
    """Name, time stamp, preprocessor and originating system of a FILE_NAME entity ({} if none)."""
    m = re.search(r"FILE_NAME\s*\(", text, flags=re.IGNORECASE)
    if m is None:
        return {}
    args = _strings(text[m.end():m.end() + 4096])  # stops at the closing ')'
    keys = ["name", "time_stamp", "author", "organization", "preprocessor",
            "originating_system"]
    found = dict(zip(keys, args))
    return {k: found[k] for k in ("name", "time_stamp", "preprocessor", "originating_system")
            if k in found}


def exporter_family(system: str) -> str:
    """A short family name for an exporter string ("other" when unknown, "" when empty)."""
    low = system.lower()
    if not low:
        return ""
    for key, family in _FAMILIES:
        if key in low:
            return family
    return "other"


def file_exporter(path: str | os.PathLike[str]) -> tuple[str, str]:
    """(exporter, family) of a STEP file: the originating system, else the preprocessor.

    Unreadable files and files without a header give ("", "").
    """
    try:
        with open(path, "rb") as fh:
            head = fh.read(HEAD_BYTES).decode("latin-1")
    except OSError:
        return "", ""
    info = parse_header(head)
    system = info.get("originating_system") or info.get("preprocessor") or ""
    system = " ".join(system.split())[:200]
    family = exporter_family(system)
    if family in ("", "other") and info.get("preprocessor"):
        family = exporter_family(info["preprocessor"]) or family
    return system, family
