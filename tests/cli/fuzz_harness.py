"""Fuzz harness: mutated documents and options through ``skyhaul_opt.cli.main``, in-process.

The harness is test code, so it lives in the tests tree; it is shared one way only:
``tests/cli/test_fuzz.py`` (a few hundred hypothesis-drawn cases) and ``benchmarks/fuzz.py``
(10,000 cases and a report) both load this file by path, and it imports neither of them. It
needs only the standard library and ``skyhaul_opt`` (hypothesis only in :func:`case_strategy`),
so the package carries no test code and the tests, which the sdist ships without the
benchmarks, stay self-contained.

A :class:`Case` is plain data: a document kind, a seed document, a command, and a list of
mutations, each an operator name with an integer salt that fixes every choice the operator
makes (which key, which value). A case is therefore reproducible from its :meth:`Case.token`
alone, whoever drew it (hypothesis in the tests, :func:`random_case` in the benchmark).

:func:`run_case` writes the case's files into a fresh temporary folder, runs the CLI there with
stdout and stderr captured (Python objects and file descriptors), warnings recorded, a
wall-clock budget (``SIGALRM`` raising a private ``BaseException``) and an address-space budget
(``RLIMIT_AS``), and checks the contract of issue 10, item 9:

- the exit code is 0, 1, 2 or 3 (4 too for ``migrate`` and ``export-mission``: a plan that
  fails its safety check), and 2 where the input is certainly bad (invalid JSON, a
  non-finite number in an instance, profile or plan, a non-finite option value);
- exit 2 prints exactly one non-empty line on stderr;
- no exception other than ``SystemExit`` escapes ``main`` ("traceback");
- the run ends within the time budget ("hang") and the memory budget ("memory");
- a run that fails changes nothing in its folder, and no run leaves a temporary file behind
  ("partial output"); the one exception is ``solve`` with exit 3 and "best verified" on stderr
  (issue 11: the target was not met, and the best verified configuration is written), which may
  write its ``-o`` file only, and that file must be a complete solution;
- no ``RuntimeWarning`` (or other warning Python shows by default) is emitted
  ("warning leaked").

The in-process time budget cannot interrupt a C extension that never returns to Python;
``benchmarks/fuzz.py`` therefore runs cases in worker processes and kills a worker that
overruns the budget by a grace period.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import difflib
import functools
import hashlib
import io
import json
import math
import os
import random
import re
import resource
import shlex
import signal
import sys
import tempfile
import time
import traceback
import warnings
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "skyhaul_opt"

#: Failure classes, most severe first (a case reports the first it violates).
FAILURE_CLASSES = (
    "traceback",
    "hang",
    "memory",
    "partial output",
    "wrong exit code",
    "multi-line stderr",
    "warning leaked",
)
#: Document kinds; "option" mutates a command-line option of a valid command instead.
KINDS = ("instance", "solution", "plan", "profile", "csv", "option")

_MIB = 1 << 20
_HIDDEN_WARNINGS = (DeprecationWarning, PendingDeprecationWarning, ImportWarning, ResourceWarning)

# ----------------------------------------------------------------------------------------------
# Seeds: real documents of the repository, and documents the CLI writes from them.

INSTANCE_SEEDS = {
    "exp1-near": "instances/paper/exp1-near.json",
    "exp1-far": "instances/paper/exp1-far.json",
    "exp2": "instances/paper/exp2.json",
    "exp3-before": "instances/paper/exp3-before.json",
    "exp3-after": "instances/paper/exp3-after.json",
    "small-a1-r2-00": "instances/small/small-a1-r2-00.json",
    "small-a3-r3-00": "instances/small/small-a3-r3-00.json",
}
#: solution seed -> (instance seed, method)
SOLUTION_SEEDS = {
    "exp1-near-two-step": ("exp1-near", "two-step"),
    "exp1-near-steiner-mst": ("exp1-near", "steiner-mst"),
    "exp3-before-two-step": ("exp3-before", "two-step"),
}
#: plan seed -> (instance seed, the migrate arguments after the instance)
PLAN_SEEDS = {
    "exp3-swap": ("exp3-after", ("exp3-before.sol.json", "exp3-after.sol.json")),
    "exp3-after-from-ground": ("exp3-after", ("exp3-after.sol.json", "--from-ground")),
}
PROFILE_SEEDS = ("wap60g-paper", "fitted")
CSV_SEEDS = ("sample", "sample-thin")

_MILP = ("--method", "milp", "--time-limit", "2", "--ring-step", "100", "--angle-step", "45")
_TINY_MILP = (*_MILP, "--yaws", "2")

#: kind -> command name -> argv (``doc.json``/``doc.csv`` is the mutated document)
COMMANDS: dict[str, dict[str, tuple[str, ...]]] = {
    "instance": {
        "solve two-step": ("solve", "doc.json", "--method", "two-step", "-o", "out.json"),
        "solve air-part": ("solve", "doc.json", "--method", "air-part", "-o", "out.json"),
        "solve maxcap": ("solve", "doc.json", "--method", "maxcap", "-o", "out.json"),
        "solve steiner-mst": ("solve", "doc.json", "--method", "steiner-mst", "-o", "out.json"),
        "solve min-drone": ("solve", "doc.json", "--method", "min-drone", "-o", "out.json"),
        "solve milp": ("solve", "doc.json", *_TINY_MILP, "-o", "out.json"),
        "verify": ("verify", "doc.json", "solution.json"),
        "plot": ("plot", "doc.json", "solution.json", "-o", "map.png"),
        "migrate": ("migrate", "doc.json", "solution.json", "--from-ground", "-o", "plan.json"),
    },
    "solution": {
        "verify": ("verify", "instance.json", "doc.json"),
        "plot": ("plot", "instance.json", "doc.json", "-o", "map.png"),
        "migrate from-ground": (
            "migrate",
            "instance.json",
            "doc.json",
            "--from-ground",
            "-o",
            "plan.json",
        ),
        "migrate old-new": (
            "migrate",
            "instance.json",
            "solution.json",
            "doc.json",
            "-o",
            "plan.json",
        ),
        "solve milp --seed": (
            "solve",
            "instance.json",
            *_TINY_MILP,
            "--seed",
            "doc.json",
            "-o",
            "out.json",
        ),
    },
    "plan": {
        "export-mission": ("export-mission", "instance.json", "doc.json", "--out", "missions"),
        "export-mission wpl": (
            "export-mission",
            "instance.json",
            "doc.json",
            "--format",
            "wpl",
            "--out",
            "missions",
        ),
        "export-mission px4": (
            "export-mission",
            "instance.json",
            "doc.json",
            "--firmware",
            "px4",
            "--out",
            "missions",
        ),
    },
    "profile": {
        "solve two-step": ("solve", "instance.json", "--method", "two-step", "-o", "out.json"),
        "solve min-drone": ("solve", "instance.json", "--method", "min-drone", "-o", "out.json"),
        "verify": ("verify", "instance.json", "solution.json"),
        "capacity sample": (
            "capacity",
            "sample",
            "--profile",
            "doc.json",
            "--samples-per-cell",
            "1",
            "-o",
            "out.csv",
        ),
    },
    "csv": {
        "capacity fit": ("capacity", "fit", "doc.csv", "-o", "profile.json"),
        "capacity fit --plot": (
            "capacity",
            "fit",
            "doc.csv",
            "-o",
            "profile.json",
            "--plot",
            "fit.png",
        ),
    },
}

#: option spec -> (argv before the option, the option, value pool). Files: see _option_files.
_SOLVE = ("solve", "exp1-near.json", "-o", "out.json")
_MILP_SOLVE = ("solve", "exp1-near.json", *_TINY_MILP, "-o", "out.json")
OPTIONS: dict[str, tuple[tuple[str, ...], str, str]] = {
    "solve --target-lambda": (_SOLVE, "--target-lambda", "number"),
    "solve --budget": (_SOLVE, "--budget", "number"),
    "solve --yaw-step": (_SOLVE, "--yaw-step", "number"),
    "solve maxcap --yaw-step": ((*_SOLVE, "--method", "maxcap"), "--yaw-step", "number"),
    "solve steiner-mst --max-hop": ((*_SOLVE, "--method", "steiner-mst"), "--max-hop", "number"),
    "solve milp --relay-limit": (_MILP_SOLVE, "--relay-limit", "number"),
    "solve milp --time-limit": (_MILP_SOLVE, "--time-limit", "number"),
    "solve milp --mip-gap": (_MILP_SOLVE, "--mip-gap", "number"),
    "solve milp --ring-step": (_MILP_SOLVE, "--ring-step", "number"),
    "solve milp --angle-step": (_MILP_SOLVE, "--angle-step", "number"),
    "solve milp --square-step": ((*_MILP_SOLVE, "--grid", "square"), "--square-step", "number"),
    "solve milp --segment-step": (_MILP_SOLVE, "--segment-step", "number"),
    "solve milp --corridor": (_MILP_SOLVE, "--corridor", "number"),
    "solve milp --yaws": (_MILP_SOLVE, "--yaws", "number"),
    "solve milp --budget": (_MILP_SOLVE, "--budget", "number"),
    "solve milp --threads": (_MILP_SOLVE, "--threads", "threads"),
    "solve -o": (("solve", "exp1-near.json"), "-o", "json-output"),
    "verify --target-lambda": (
        ("verify", "exp1-near.json", "solution.json"),
        "--target-lambda",
        "number",
    ),
    "plot -o": (("plot", "exp1-near.json", "solution.json"), "-o", "image-output"),
    "migrate --depot": (
        ("migrate", "exp1-near.json", "solution.json", "--from-ground", "-o", "plan.json"),
        "--depot",
        "pair",
    ),
    "migrate -o": (
        ("migrate", "exp1-near.json", "solution.json", "--from-ground"),
        "-o",
        "json-output",
    ),
    "export-mission --margin": (
        ("export-mission", "exp3-after.json", "plan.json", "--out", "missions"),
        "--margin",
        "number",
    ),
    "export-mission --fence-margin": (
        ("export-mission", "exp3-after.json", "plan.json", "--out", "missions"),
        "--fence-margin",
        "number",
    ),
    "export-mission --start-utc": (
        ("export-mission", "exp3-after.json", "plan.json", "--out", "missions"),
        "--start-utc",
        "utc",
    ),
    "export-mission --home": (
        ("export-mission", "exp3-after.json", "plan.json", "--out", "missions"),
        "--home",
        "home",
    ),
    "export-mission --out": (("export-mission", "exp3-after.json", "plan.json"), "--out", "folder"),
    "capacity sample --seed": (("capacity", "sample", "-o", "out.csv"), "--seed", "number"),
    "capacity sample --noise": (("capacity", "sample", "-o", "out.csv"), "--noise", "number"),
    "capacity sample --samples-per-cell": (
        ("capacity", "sample", "-o", "out.csv"),
        "--samples-per-cell",
        "number",
    ),
    "capacity sample --profile": (("capacity", "sample", "-o", "out.csv"), "--profile", "profile"),
    "capacity fit --threshold": (
        ("capacity", "fit", "sample.csv", "-o", "fitted.json"),
        "--threshold",
        "number",
    ),
    "capacity fit --cap": (
        ("capacity", "fit", "sample.csv", "-o", "fitted.json"),
        "--cap",
        "number",
    ),
    "capacity fit --name": (
        ("capacity", "fit", "sample.csv", "-o", "fitted.json"),
        "--name",
        "name",
    ),
    "capacity fit --plot": (
        ("capacity", "fit", "sample.csv", "-o", "fitted.json"),
        "--plot",
        "image-output",
    ),
    "capacity fit -o": (("capacity", "fit", "sample.csv"), "-o", "json-output"),
}

#: option spec -> (integer?, lowest allowed, whether the lowest is allowed, highest allowed):
#: the documented or evident range; a value outside it (or not a number) must exit 2.
OPTION_DOMAINS: dict[str, tuple[bool, float, bool, float]] = {
    "solve --target-lambda": (False, -math.inf, True, math.inf),
    "solve --budget": (True, 0, True, math.inf),
    "solve --yaw-step": (False, 0, False, math.inf),
    "solve maxcap --yaw-step": (False, 0, False, math.inf),
    "solve steiner-mst --max-hop": (False, 0, False, math.inf),
    "solve milp --relay-limit": (True, 0, True, math.inf),
    "solve milp --time-limit": (False, 0, False, math.inf),
    "solve milp --mip-gap": (False, 0, True, math.inf),
    "solve milp --ring-step": (False, 0, False, math.inf),
    "solve milp --angle-step": (False, 0, False, math.inf),
    "solve milp --square-step": (False, 0, False, math.inf),
    "solve milp --segment-step": (False, 0, True, math.inf),
    "solve milp --corridor": (False, -math.inf, True, math.inf),
    "solve milp --yaws": (True, 1, True, math.inf),
    "solve milp --budget": (True, 0, True, math.inf),
    "solve milp --threads": (True, 0, True, math.inf),
    "verify --target-lambda": (False, -math.inf, True, math.inf),
    "migrate --depot": (False, -math.inf, True, math.inf),
    "export-mission --margin": (False, 2, True, math.inf),
    "export-mission --fence-margin": (False, 5, True, math.inf),
    "capacity sample --seed": (True, 0, True, math.inf),
    "capacity sample --noise": (False, 0, True, math.inf),
    "capacity sample --samples-per-cell": (True, 1, True, math.inf),
    # the other bound's default: threshold 100 Mbps, cap 1000 Mbps
    "capacity fit --threshold": (False, 0, False, 1000),
    "capacity fit --cap": (False, 100, False, math.inf),
}


def option_expectation(spec: str, value: str) -> str:
    """Why ``value`` must make the option ``spec`` exit 2, or "" (see OPTION_DOMAINS)."""
    if spec not in OPTION_DOMAINS:
        return ""
    integer, low, low_allowed, high = OPTION_DOMAINS[spec]
    option = OPTIONS[spec][1]
    parts = value.split(",") if OPTIONS[spec][2] == "pair" else [value]
    if len(parts) != (2 if OPTIONS[spec][2] == "pair" else 1):
        return f"{option} {value!r} is not an X,Y pair"
    for part in parts:
        try:
            number = float(part)
        except ValueError:
            return f"{option} {value!r} is not a number"
        if not math.isfinite(number):
            return f"{option} {value!r} is not finite"
        if integer and not number.is_integer():
            continue  # 1e5 or 0.5 for an integer: refusing and accepting are both defensible
        if number < low or (number == low and not low_allowed) or number > high:
            return f"{option} {value!r} is out of range"
    return ""


NON_FINITE_OPTION_VALUES = ("nan", "NaN", "inf", "-inf", "1e999", "-1e999", "Infinity")
OPTION_VALUES: dict[str, tuple[str, ...]] = {
    "number": (
        *NON_FINITE_OPTION_VALUES,
        "-1",
        "-1e-9",
        "0",
        "-0",
        "1e-9",
        "1e-300",
        "0.5",
        "1",
        "2",
        "7",
        "1e5",
        "1e308",
        "-1e308",
        "1" + "0" * 400,
        "abc",
        "",
        " ",
        "1,5",
        "0x10",
        "1_000",
        "+5",
        "3e",
    ),
    # a huge thread count would start that many threads on a shared machine: not fuzzed here
    "threads": ("nan", "-1", "0", "1", "2", "abc", "", "1.5"),
    "pair": (
        "nan,0",
        "0,inf",
        "1e308,0",
        "-1e308,1e308",
        "1e999,0",
        "5",
        "5,",
        ",",
        "1,2,3",
        "a,b",
        "",
    ),
    "utc": (
        "2026-13-01T00:00:00Z",
        "nan",
        "",
        "9999-12-31T23:59:59Z",
        "0001-01-01T00:00:00Z",
        "2026-12-14T10:00:00+99:00",
        "2026-12-14",
        "tomorrow",
    ),
    "home": (
        "R1=nan,0,0",
        "R1=91,0,0",
        "R1=0,0,1e308",
        "XX=0,0,0",
        "R1=",
        "=,,,",
        "R1=0,0",
        "R1=40.3573,-74.6672,inf",
        "GS=40.3573,-74.6672,30",
    ),
    "json-output": (
        "outdir",
        "missing/out.json",
        "out.txt",
        "out",
        "",
        "link.json",
        "existing.json",
        "a" * 300 + ".json",
        ".json",
        "out.png",
    ),
    "image-output": (
        "map.xyz",
        "map",
        "map.PNG",
        "outdir",
        "missing/map.png",
        "map.svg",
        "map.pdf",
        "map.json",
        "",
        "a" * 300 + ".png",
        "link.png",
    ),
    "folder": ("existing.json", "missing/deeper", "", "link.json", "outdir"),
    "profile": ("nope", "", "../x", "sample.csv", "outdir", "profile.json", "missing.json"),
    "name": ("", " ", "a/b", "x" * 300, "..", "nan", "-", "ok-name"),
}

# ----------------------------------------------------------------------------------------------
# Mutations of JSON documents. Each operator takes the document and a random.Random seeded by
# the mutation's salt, and returns the mutated document. Raw(...) inserts literal JSON text
# that Python's json module cannot write (5000-digit integers, deep nesting).


@dataclasses.dataclass(frozen=True)
class Raw:
    """Literal JSON text to put in a document in place of a value."""

    text: str


_HUGE_INT = Raw("1" + "0" * 5000)
REPLACEMENT_VALUES: tuple[Any, ...] = (
    None,
    "",
    "x",
    "   ",
    True,
    False,
    [],
    {},
    0,
    -1,
    1,
    0.5,
    -0.0,
    1e-300,
    1e5,
    3e5,
    1e308,
    -1e308,
    2**63,
    math.nan,
    math.inf,
    -math.inf,
    _HUGE_INT,
    Raw("1e999"),
    "R1",
    "GS",
    "APP1",
    "x" * 10_000,
    [1, 2, 3],
    {"a": 1},
)
SCALE_FACTORS = (10.0, 1e3, 1e5, 1e6, -1.0, 0.0, 1e-9, 1e300, 0.999999, 1.000001)
COLLIDING_IDS = ("GS", "R1", "R2", "R0", "R10", "APP1", "APP2", "gs", "r1")
NEST_DEPTHS = (64, 2_000, 100_000)


def _slots(node: Any, path: tuple[Any, ...] = ()) -> Iterator[tuple[tuple[Any, ...], Any]]:
    """Every (path, value) below ``node``, in document order, the root excluded."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield (*path, key), value
            yield from _slots(value, (*path, key))
    elif isinstance(node, list):
        for index, value in enumerate(node):
            yield (*path, index), value
            yield from _slots(value, (*path, index))


def _containers(doc: Any) -> list[tuple[tuple[Any, ...], Any]]:
    """The root and every dict or list in the document, with their paths."""
    return [((), doc)] + [(p, v) for p, v in _slots(doc) if isinstance(v, dict | list)]


def _get(doc: Any, path: Sequence[Any]) -> Any:
    for step in path:
        doc = doc[step]
    return doc


def _set(doc: Any, path: Sequence[Any], value: Any) -> Any:
    if not path:
        return value
    _get(doc, path[:-1])[path[-1]] = value
    return doc


def delete_key(doc: Any, rng: random.Random) -> Any:
    """Delete one key of one object."""
    keys = [(p, k) for p, c in _containers(doc) if isinstance(c, dict) for k in c]
    if keys:
        path, key = rng.choice(keys)
        del _get(doc, path)[key]
    return doc


def replace_value(doc: Any, rng: random.Random) -> Any:
    """Replace one value by another type or an extreme number."""
    slots = [p for p, _ in _slots(doc)]
    if slots:
        doc = _set(doc, rng.choice(slots), copy.deepcopy(rng.choice(REPLACEMENT_VALUES)))
    return doc


NUMBER_VALUES = (0, 1, 2, -1, 0.5, 1e-300, 1e5, 3e5, 1e308, -1e308, math.nan, math.inf, 2**63)


def set_number(doc: Any, rng: random.Random) -> Any:
    """Set one number to 0, 1, 2, -1, 1e308, NaN, Infinity, 2**63... (same type or not)."""
    numbers = [p for p, v in _slots(doc) if isinstance(v, int | float) and not isinstance(v, bool)]
    if numbers:
        doc = _set(doc, rng.choice(numbers), rng.choice(NUMBER_VALUES))
    return doc


def scale_number(doc: Any, rng: random.Random) -> Any:
    """Multiply one number by a large, tiny, zero or negative factor (or nudge it)."""
    numbers = [(p, v) for p, v in _slots(doc) if isinstance(v, int | float)]
    numbers = [(p, v) for p, v in numbers if not isinstance(v, bool)]
    if numbers:
        path, value = rng.choice(numbers)
        doc = _set(doc, path, value * rng.choice(SCALE_FACTORS))
    return doc


def duplicate_element(doc: Any, rng: random.Random) -> Any:
    """Insert a copy of one array element (a duplicated application, relay, vehicle...)."""
    lists = [(p, c) for p, c in _containers(doc) if isinstance(c, list) and c]
    if lists:
        _, items = rng.choice(lists)
        items.insert(rng.randrange(len(items) + 1), copy.deepcopy(rng.choice(items)))
    return doc


def remove_element(doc: Any, rng: random.Random) -> Any:
    """Remove one array element (possibly leaving the array empty)."""
    lists = [(p, c) for p, c in _containers(doc) if isinstance(c, list) and c]
    if lists:
        _, items = rng.choice(lists)
        del items[rng.randrange(len(items))]
    return doc


def collide_id(doc: Any, rng: random.Random) -> Any:
    """Rename one ``id`` (or ``*_id``) to a name the toolkit generates or already uses."""
    ids = [
        (p, k)
        for p, c in _containers(doc)
        if isinstance(c, dict)
        for k in c
        if (k == "id" or k.endswith("_id")) and isinstance(c[k], str)
    ]
    if ids:
        path, key = rng.choice(ids)
        _get(doc, path)[key] = rng.choice(COLLIDING_IDS)
    return doc


def nest_deep(doc: Any, rng: random.Random) -> Any:
    """Replace one value by arrays nested 64, 2,000 or 100,000 deep."""
    slots = [p for p, _ in _slots(doc)]
    if slots:
        depth = rng.choice(NEST_DEPTHS)
        doc = _set(doc, rng.choice(slots), Raw("[" * depth + "]" * depth))
    return doc


def add_key(doc: Any, rng: random.Random) -> Any:
    """Add an unknown key to one object."""
    objects = [c for _, c in _containers(doc) if isinstance(c, dict)]
    if objects:
        rng.choice(objects)[rng.choice(("extra", "id", "x", "", "__proto__"))] = rng.choice(
            (1, "x", None, [])
        )
    return doc


def swap_container(doc: Any, rng: random.Random) -> Any:
    """Turn one object into the list of its values, or one list into an object."""
    found = [(p, c) for p, c in _containers(doc) if p]
    if found:
        path, node = rng.choice(found)
        new = (
            list(node.values())
            if isinstance(node, dict)
            else {str(i): v for i, v in enumerate(node)}
        )
        doc = _set(doc, path, new)
    return doc


JSON_OPERATORS: dict[str, Callable[[Any, random.Random], Any]] = {
    "delete_key": delete_key,
    "replace_value": replace_value,
    "scale_number": scale_number,
    "set_number": set_number,
    "duplicate_element": duplicate_element,
    "remove_element": remove_element,
    "collide_id": collide_id,
    "nest_deep": nest_deep,
    "add_key": add_key,
    "swap_container": swap_container,
}

# Mutations of the serialized text (bytes): applied after the structural ones.

_NUMBER = re.compile(rb"(?<=[:\[,\s])-?\d+(?:\.\d+)?(?:[eE][+-]?\d+)?(?=[,\]\}\s])")
NUMBER_LITERALS = (
    b"1e999",
    b"-1e999",
    b"NaN",
    b"Infinity",
    b"-Infinity",
    b"1" + b"0" * 5000,
    b"1e-400",
    b"-0",
)
TEXT_REPLACEMENTS = (b"", b"   \n", b"null", b"[]", b"{}", b'"text"', b"0", b"\x00")


def truncate(data: bytes, rng: random.Random) -> bytes:
    """Cut the text at a random point."""
    return data[: rng.randrange(len(data))] if data else data


def add_bom(data: bytes, rng: random.Random) -> bytes:
    """Prefix a UTF-8 byte-order mark."""
    return b"\xef\xbb\xbf" + data


def flip_byte(data: bytes, rng: random.Random) -> bytes:
    """Flip some bits of one byte (the result may not be UTF-8)."""
    if not data:
        return data
    index = rng.randrange(len(data))
    return (
        data[:index] + bytes([data[index] ^ rng.choice((1, 0x20, 0x80, 0xFF))]) + data[index + 1 :]
    )


def duplicate_raw_key(data: bytes, rng: random.Random) -> bytes:
    """Repeat one ``"key": value,`` line (a duplicate key, which JSON parsers keep silently)."""
    lines = data.split(b"\n")
    candidates = [i for i, line in enumerate(lines) if re.match(rb'\s*"[^"]*": .*,$', line)]
    if candidates:
        i = rng.choice(candidates)
        lines.insert(i + 1, lines[i])
    return b"\n".join(lines)


def number_literal(data: bytes, rng: random.Random) -> bytes:
    """Replace one number literal by ``NaN``, ``Infinity``, ``1e999`` or a 5000-digit integer."""
    matches = list(_NUMBER.finditer(data))
    if matches:
        m = rng.choice(matches)
        data = data[: m.start()] + rng.choice(NUMBER_LITERALS) + data[m.end() :]
    return data


def replace_text(data: bytes, rng: random.Random) -> bytes:
    """Replace the whole text: empty, blank, ``null``, another JSON type, a NUL byte."""
    return rng.choice(TEXT_REPLACEMENTS)


def crlf(data: bytes, rng: random.Random) -> bytes:
    """Windows line endings."""
    return data.replace(b"\n", b"\r\n")


TEXT_OPERATORS: dict[str, Callable[[bytes, random.Random], bytes]] = {
    "truncate": truncate,
    "add_bom": add_bom,
    "flip_byte": flip_byte,
    "duplicate_raw_key": duplicate_raw_key,
    "number_literal": number_literal,
    "replace_text": replace_text,
    "crlf": crlf,
}

# Mutations of measurement CSVs (rows of cells; the text operators apply too).

CSV_CELLS = ("nan", "inf", "-inf", "NaN", "1e308", "-1e308", "1e999", "-5", "0", "", "abc",
             "1" + "0" * 5000, "1e-300", " 40 ", "40.0.0", "True")  # fmt: skip


def _rows(data: bytes) -> list[list[str]]:
    return [line.split(",") for line in data.decode("utf-8", "surrogateescape").split("\n") if line]


def _unrows(rows: list[list[str]]) -> bytes:
    return ("\n".join(",".join(row) for row in rows) + "\n").encode("utf-8", "surrogateescape")


def csv_replace_cell(rows: list[list[str]], rng: random.Random) -> list[list[str]]:
    """Replace one cell (header included) by a non-finite, extreme, empty or non-number value."""
    row = rng.choice(rows)
    if row:
        row[rng.randrange(len(row))] = rng.choice(CSV_CELLS)
    return rows


def csv_delete_column(rows: list[list[str]], rng: random.Random) -> list[list[str]]:
    """Delete one column."""
    index = rng.randrange(max(len(rows[0]), 1))
    return [[c for j, c in enumerate(row) if j != index] for row in rows]


def csv_keep_rows(rows: list[list[str]], rng: random.Random) -> list[list[str]]:
    """Keep the header and only 0, 1, 2, 5 or 30 rows."""
    return rows[: 1 + rng.choice((0, 1, 2, 5, 30))]


def csv_duplicate_rows(rows: list[list[str]], rng: random.Random) -> list[list[str]]:
    """Repeat one data row many times (or the header once, in the middle)."""
    if len(rows) < 2:
        return rows
    i = rng.randrange(len(rows))
    return rows[: i + 1] + [list(rows[i])] * rng.choice((1, 50, 2000)) + rows[i + 1 :]


def csv_rename_header(rows: list[list[str]], rng: random.Random) -> list[list[str]]:
    """Rename, reorder or re-case the header."""
    header = rows[0]
    choice = rng.randrange(4)
    if choice == 0:
        rows[0] = [h.upper() for h in header]
    elif choice == 1:
        rows[0] = list(reversed(header))
    elif choice == 2 and header:
        rows[0] = [*header[:-1], header[0]]
    else:
        rows[0] = [f" {h} " for h in header]
    return rows


def csv_extra_column(rows: list[list[str]], rng: random.Random) -> list[list[str]]:
    """Add a column to every row, or to one row only."""
    if rng.random() < 0.5:
        return [[*row, "1"] for row in rows]
    rng.choice(rows).append("1")
    return rows


def csv_delimiter(rows: list[list[str]], rng: random.Random) -> list[list[str]]:
    """Rewrite with semicolons or tabs instead of commas."""
    separator = rng.choice((";", "\t"))
    return [[separator.join(row)] for row in rows]


CSV_OPERATORS: dict[str, Callable[[list[list[str]], random.Random], list[list[str]]]] = {
    "csv_replace_cell": csv_replace_cell,
    "csv_delete_column": csv_delete_column,
    "csv_keep_rows": csv_keep_rows,
    "csv_duplicate_rows": csv_duplicate_rows,
    "csv_rename_header": csv_rename_header,
    "csv_extra_column": csv_extra_column,
    "csv_delimiter": csv_delimiter,
}


#: how many times an operator is listed in the draw (numbers and ids find the most bugs)
OPERATOR_WEIGHTS = {"set_number": 3, "scale_number": 3, "replace_value": 2, "collide_id": 2}


def operators(kind: str) -> tuple[str, ...]:
    """Names of the mutation operators of ``kind``, repeated by :data:`OPERATOR_WEIGHTS`."""
    if kind == "option":
        return ()
    structural = tuple(CSV_OPERATORS if kind == "csv" else JSON_OPERATORS)
    json_only = ("duplicate_raw_key", "number_literal")
    text = tuple(n for n in TEXT_OPERATORS if kind != "csv" or n not in json_only)
    return tuple(n for n in (*structural, *text) for _ in range(OPERATOR_WEIGHTS.get(n, 1)))


def seeds(kind: str) -> tuple[str, ...]:
    """Names of the seed documents of ``kind`` (for "option": the option specs)."""
    return {
        "instance": tuple(INSTANCE_SEEDS),
        "solution": tuple(SOLUTION_SEEDS),
        "plan": tuple(PLAN_SEEDS),
        "profile": PROFILE_SEEDS,
        "csv": CSV_SEEDS,
        "option": tuple(OPTIONS),
    }[kind]


def commands(kind: str) -> tuple[str, ...]:
    """Names of the commands a document of ``kind`` is run through."""
    return ("",) if kind == "option" else tuple(COMMANDS[kind])


# ----------------------------------------------------------------------------------------------
# Cases


@dataclasses.dataclass(frozen=True)
class Case:
    """One fuzz case: plain data, reproducible from :meth:`token`.

    Parameters
    ----------
    kind
        One of :data:`KINDS`.
    seed
        The seed document (for "option": the option spec, a key of :data:`OPTIONS`).
    command
        A key of ``COMMANDS[kind]`` ("" for "option").
    mutations
        ``(operator name, salt)`` pairs, applied in order (structural ones first, then the
        text ones); the salt seeds every choice the operator makes.
    option_salt
        For "option": picks the option's value.
    """

    kind: str
    seed: str
    command: str
    mutations: tuple[tuple[str, int], ...] = ()
    option_salt: int | None = None

    def token(self) -> str:
        """A one-line, shell-safe description that :meth:`from_token` reads back."""
        return json.dumps(dataclasses.asdict(self), separators=(",", ":"))

    @classmethod
    def from_token(cls, token: str) -> Case:
        """The case :meth:`token` wrote."""
        raw = json.loads(token)
        raw["mutations"] = tuple((str(n), int(s)) for n, s in raw["mutations"])
        return cls(**raw)


@dataclasses.dataclass
class Prepared:
    """A case made concrete: the files of its folder, the argv and what is expected."""

    files: dict[str, bytes]
    links: dict[str, str]
    folders: tuple[str, ...]
    argv: list[str]
    document: str
    original: bytes
    mutated: bytes
    expect_exit_2: str  # why exit 2 is the only right answer, or ""


def random_case(rng: random.Random) -> Case:
    """A case drawn with ``rng`` from the same space as :func:`case_strategy`."""
    kind = rng.choice(KINDS)
    seed = rng.choice(seeds(kind))
    command = rng.choice(commands(kind))
    if kind == "option":
        return Case(kind, seed, command, (), rng.randrange(2**32))
    count = rng.choice((1, 1, 1, 2, 2, 3))
    mutations = tuple((rng.choice(operators(kind)), rng.randrange(2**32)) for _ in range(count))
    return Case(kind, seed, command, mutations)


def case_strategy(kind: str):
    """A hypothesis strategy of cases of ``kind`` (hypothesis is imported here only)."""
    from hypothesis import strategies as st

    salt = st.integers(0, 2**32 - 1)
    if kind == "option":
        return st.builds(
            Case, st.just(kind), st.sampled_from(seeds(kind)), st.just(""), st.just(()), salt
        )
    mutation = st.tuples(st.sampled_from(operators(kind)), salt)
    return st.builds(
        Case,
        st.just(kind),
        st.sampled_from(seeds(kind)),
        st.sampled_from(commands(kind)),
        st.lists(mutation, min_size=1, max_size=3).map(tuple),
    )


# ----------------------------------------------------------------------------------------------
# The seed bank: seed documents and their companions, built once per process.


def _dumps(doc: Any) -> bytes:
    """Indented JSON; Raw values go in as their literal text."""
    raws: dict[str, str] = {}

    def encode(node: Any) -> Any:
        if isinstance(node, Raw):
            key = f"\x00raw{len(raws)}\x00"
            raws[key] = node.text
            return key
        if isinstance(node, dict):
            return {k: encode(v) for k, v in node.items()}
        if isinstance(node, list):
            return [encode(v) for v in node]
        return node

    text = json.dumps(encode(doc), indent=2) + "\n"
    for key, literal in raws.items():
        text = text.replace(json.dumps(key), literal)
    return text.encode("utf-8")


class SeedBank:
    """The seed documents, read from the repository or written by the CLI from them.

    Parameters
    ----------
    folder
        Where the generated seeds (solutions, plans, a fitted profile) are written.
    """

    def __init__(self, folder: Path) -> None:
        self.files: dict[str, bytes] = {}
        for name, relative in INSTANCE_SEEDS.items():
            self.files[f"{name}.json"] = (ROOT / relative).read_bytes()
        radios = ROOT / "instances" / "radios"
        self.files["wap60g-paper.profile.json"] = (radios / "wap60g-paper.json").read_bytes()
        sample = (radios / "wap60g-sample-measurements.csv").read_bytes()
        lines = sample.split(b"\n")
        self.files["sample.csv"] = sample
        self.files["sample-thin.csv"] = b"\n".join([lines[0], *lines[1::6]]).rstrip(b"\n") + b"\n"
        for name in self.files:
            (folder / name).write_bytes(self.files[name])
        solves = {(i, m) for i, m in SOLUTION_SEEDS.values()}
        solves |= {(name, "two-step") for name in INSTANCE_SEEDS}
        for instance, method in sorted(solves):
            target = f"{instance}.{method}.sol.json"
            solve = ["solve", f"{instance}.json", "-o", target, "--method"]
            code = _quiet_main([*solve, method], folder)
            if code != 0 and method == "two-step":  # a seed the heuristic cannot serve
                code = _quiet_main([*solve, "min-drone"], folder)
            _check(code, target)
            self.files[target] = (folder / target).read_bytes()
        for instance in INSTANCE_SEEDS:
            self.files[f"{instance}.sol.json"] = self.files[f"{instance}.two-step.sol.json"]
            (folder / f"{instance}.sol.json").write_bytes(self.files[f"{instance}.sol.json"])
        for name, (instance, rest) in PLAN_SEEDS.items():
            _check(
                _quiet_main(
                    ["migrate", f"{instance}.json", *rest, "-o", f"{name}.plan.json"], folder
                ),
                name,
            )
            self.files[f"{name}.plan.json"] = (folder / f"{name}.plan.json").read_bytes()
        _check(
            _quiet_main(["capacity", "fit", "sample.csv", "-o", "fitted.profile.json"], folder),
            "fit",
        )
        self.files["fitted.profile.json"] = (folder / "fitted.profile.json").read_bytes()

    def prepare(self, case: Case) -> Prepared:
        """The files, argv and expectation of ``case``."""
        files: dict[str, bytes] = {}
        links: dict[str, str] = {}
        folders: tuple[str, ...] = ()
        kind = case.kind
        if kind == "option":
            spec, option, pool = OPTIONS[case.seed]
            value = random.Random(case.option_salt).choice(OPTION_VALUES[pool])
            files.update(
                {
                    "exp1-near.json": self.files["exp1-near.json"],
                    "exp3-after.json": self.files["exp3-after.json"],
                    "solution.json": self.files["exp1-near.sol.json"],
                    "plan.json": self.files["exp3-swap.plan.json"],
                    "sample.csv": self.files["sample-thin.csv"],
                    "profile.json": self.files["wap60g-paper.profile.json"],
                    "existing.json": b"{}\n",
                }
            )
            links = {"link.json": "existing.json", "link.png": "existing.json"}
            folders = ("outdir",)
            argv = [*spec, option, value]
            expect = option_expectation(case.seed, value)
            return Prepared(files, links, folders, argv, "", b"", b"", expect)
        if kind == "instance":
            original = self.files[f"{case.seed}.json"]
            files["solution.json"] = self.files[f"{case.seed}.sol.json"]
        elif kind == "solution":
            instance, method = SOLUTION_SEEDS[case.seed]
            original = self.files[f"{instance}.{method}.sol.json"]
            files["instance.json"] = self.files[f"{instance}.json"]
            files["solution.json"] = self.files[f"{instance}.sol.json"]
        elif kind == "plan":
            original = self.files[f"{case.seed}.plan.json"]
            files["instance.json"] = self.files[f"{PLAN_SEEDS[case.seed][0]}.json"]
        elif kind == "profile":
            original = self.files[f"{case.seed}.profile.json"]
            instance = json.loads(self.files["exp1-near.json"])
            instance["radio_profile"] = {"file": "doc.json"}
            files["instance.json"] = _dumps(instance)
            files["solution.json"] = self.files["exp1-near.sol.json"]
        else:
            original = self.files[f"{case.seed}.csv"]
        mutated = mutate(kind, original, case.mutations)
        document = "doc.csv" if kind == "csv" else "doc.json"
        files[document] = mutated
        expect = ""
        if kind != "csv":
            problem = _certainly_bad(mutated, nonfinite=kind in ("instance", "profile", "plan"))
            expect = f"{document} {problem}" if problem else ""
        return Prepared(
            files,
            links,
            folders,
            list(COMMANDS[kind][case.command]),
            document,
            original,
            mutated,
            expect,
        )


def _check(code: int, what: str) -> None:
    if code != 0:
        raise RuntimeError(f"building the fuzz seed {what!r} failed with exit code {code}")


def _quiet_main(argv: list[str], folder: Path) -> int:
    from skyhaul_opt.cli import main

    with (
        _in_folder(folder),
        contextlib.redirect_stdout(io.StringIO()),
        contextlib.redirect_stderr(io.StringIO()),
    ):
        return main(argv)


def mutate(kind: str, original: bytes, mutations: Sequence[tuple[str, int]]) -> bytes:
    """Apply ``mutations`` to a seed document's bytes (structural ones first, then text)."""
    structural = [(n, s) for n, s in mutations if n not in TEXT_OPERATORS]
    textual = [(n, s) for n, s in mutations if n in TEXT_OPERATORS]
    data = original
    if structural and kind == "csv":
        rows = _rows(data)
        for name, salt in structural:
            rows = CSV_OPERATORS[name](rows, random.Random(salt)) or [[]]
        data = _unrows(rows)
    elif structural:
        doc = json.loads(data)
        for name, salt in structural:
            doc = JSON_OPERATORS[name](doc, random.Random(salt))
        data = _dumps(doc)
    for name, salt in textual:
        data = TEXT_OPERATORS[name](data, random.Random(salt))
    return data


def _certainly_bad(data: bytes, nonfinite: bool) -> str:
    """Why a JSON document must be refused (invalid JSON, non-finite numbers), or ""."""
    while data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]  # accepting or refusing a byte-order mark are both reasonable
    found: list[str] = []

    def pairs(items: list[tuple[str, Any]]) -> dict[str, Any]:
        keys = [k for k, _ in items]
        if len(set(keys)) != len(keys):
            raise ValueError("duplicate key")
        return dict(items)

    def constant(name: str) -> float:
        found.append(name)
        return math.nan

    def big_float(text: str) -> float:
        value = float(text)
        if not math.isfinite(value):
            found.append(text)
        return value

    try:
        json.loads(
            data.decode("utf-8"),
            object_pairs_hook=pairs,
            parse_constant=constant,
            parse_float=big_float,
        )
    except (ValueError, RecursionError) as exc:  # includes UnicodeDecodeError, JSONDecodeError
        return f"is not valid JSON ({type(exc).__name__})"
    if nonfinite and found:
        return f"holds a non-finite number ({found[0]})"
    return ""


# ----------------------------------------------------------------------------------------------
# Running a case


@dataclasses.dataclass
class Outcome:
    """What one run did, and which part of the contract it broke (``failure``, or "")."""

    exit_code: int | None
    seconds: float
    stdout: str
    stderr: str
    failure: str = ""
    detail: str = ""
    exception: str = ""  # type of an exception that escaped main
    frame: str = ""  # innermost frame in skyhaul_opt of that exception: file:function
    violations: tuple[str, ...] = ()

    @property
    def label(self) -> str:
        """The failure class, or ``exit N`` for a run that kept the contract."""
        return self.failure or f"exit {self.exit_code}"

    def key(self) -> tuple[str, str, str]:
        """What two runs must share to count as the same failure (used by :func:`reduce`)."""
        return (self.failure, self.exception, self.frame)


class _BudgetExceeded(BaseException):
    """Raised by SIGALRM when a case overruns its time budget (not an Exception subclass)."""


@contextlib.contextmanager
def _in_folder(folder: Path) -> Iterator[None]:
    before = os.getcwd()
    os.chdir(folder)
    try:
        yield
    finally:
        os.chdir(before)


@contextlib.contextmanager
def _time_budget(seconds: float) -> Iterator[None]:
    """Raise _BudgetExceeded after ``seconds`` of wall time (main thread only)."""

    def expire(signum: int, frame: Any) -> None:
        raise _BudgetExceeded

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _virtual_memory() -> int:
    """The process's current address-space size, bytes (0 when unknown)."""
    with contextlib.suppress(OSError, ValueError):
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    return 0


@contextlib.contextmanager
def _memory_budget(extra_bytes: int) -> Iterator[None]:
    """Let the address space grow by at most ``extra_bytes`` (MemoryError beyond)."""
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    current = _virtual_memory()
    limit = current + extra_bytes
    if not current or (hard != resource.RLIM_INFINITY and limit > hard):
        yield
        return
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


@contextlib.contextmanager
def _captured() -> Iterator[dict[str, str]]:
    """Capture stdout and stderr, both the Python objects and file descriptors 1 and 2."""
    result: dict[str, str] = {}
    python_out, python_err = io.StringIO(), io.StringIO()
    with tempfile.TemporaryFile() as fd_out, tempfile.TemporaryFile() as fd_err:
        sys.stdout.flush()
        sys.stderr.flush()
        saved = os.dup(1), os.dup(2)
        streams = sys.stdout, sys.stderr
        os.dup2(fd_out.fileno(), 1)
        os.dup2(fd_err.fileno(), 2)
        sys.stdout, sys.stderr = python_out, python_err
        try:
            yield result
        finally:
            sys.stdout, sys.stderr = streams
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
            for name, python, stream in (
                ("stdout", python_out, fd_out),
                ("stderr", python_err, fd_err),
            ):
                stream.seek(0)
                result[name] = python.getvalue() + stream.read().decode("utf-8", "replace")


def _snapshot(folder: Path) -> dict[str, str]:
    """Every entry below ``folder``: its kind and content hash (or link target)."""
    entries = {}
    for path in sorted(folder.rglob("*")):
        name = str(path.relative_to(folder))
        if path.is_symlink():
            entries[name] = f"link -> {os.readlink(path)}"
        elif path.is_dir():
            entries[name] = "folder"
        elif path.is_file():
            entries[name] = hashlib.sha256(path.read_bytes()).hexdigest()
        else:
            entries[name] = "other"
    return entries


def _frame_in_package(tb: Any) -> str:
    """``path:function`` of the innermost traceback frame inside skyhaul_opt, or ""."""
    found = ""
    for frame in traceback.extract_tb(tb):
        path = Path(frame.filename)
        if path.is_relative_to(PACKAGE):
            found = f"{path.relative_to(ROOT)}:{frame.name}"
    return found


def run_argv(
    argv: Sequence[str],
    folder: Path,
    *,
    seconds: float,
    memory_bytes: int = 4096 * _MIB,
    entry: Callable[[list[str]], int] | None = None,
) -> tuple[Outcome, dict[str, str], dict[str, str]]:
    """Run ``entry(argv)`` (default: ``skyhaul_opt.cli.main``) in ``folder``, under budgets.

    Returns
    -------
    tuple
        The :class:`Outcome` (not yet judged) and the folder's snapshots before and after.
    """
    if entry is None:
        from skyhaul_opt.cli import main as entry
    before = _snapshot(folder)
    code: int | None = None
    exception, frame, detail = "", "", ""
    hang = False
    begin = time.perf_counter()
    with contextlib.ExitStack() as stack:
        captured = stack.enter_context(_captured())
        caught = stack.enter_context(warnings.catch_warnings(record=True))
        warnings.simplefilter("always")
        stack.enter_context(_in_folder(folder))
        try:
            with _memory_budget(memory_bytes), _time_budget(seconds):
                code = entry(list(argv))
        except _BudgetExceeded:
            hang = True
        except SystemExit as exc:  # argparse; what the console script turns into the exit code
            if exc.code is None or isinstance(exc.code, int):
                code = exc.code or 0
            else:
                print(exc.code, file=sys.stderr)
                code = 1
        except BaseException as exc:  # anything else escaping main is the bug
            exception = type(exc).__name__
            frame = _frame_in_package(exc.__traceback__)
            lines = traceback.format_exception_only(exc)[-1].strip()
            detail = lines[:300]
    seconds_taken = time.perf_counter() - begin
    with contextlib.suppress(Exception):
        if "matplotlib.pyplot" in sys.modules:
            sys.modules["matplotlib.pyplot"].close("all")
    after = _snapshot(folder)
    outcome = Outcome(code, seconds_taken, captured.get("stdout", ""), captured.get("stderr", ""))
    outcome.exception, outcome.frame, outcome.detail = exception, frame, detail
    violations: list[tuple[str, str]] = []
    if exception == "MemoryError":
        violations.append(
            ("memory", f"MemoryError at {frame or '?'} (budget {memory_bytes // _MIB} MiB)")
        )
    elif exception:
        violations.append(("traceback", f"{detail} at {frame or 'no skyhaul_opt frame'}"))
    elif "Traceback (most recent call last)" in outcome.stderr:
        violations.append(("traceback", "a traceback printed on stderr"))
    if hang:
        violations.append(("hang", f"still running after {seconds:g} s"))
    changed = sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))
    stray = sorted(k for k in after.keys() - before.keys() if ".tmp" in Path(k).name)
    if (
        code not in (0, None)
        and changed
        and not _best_below_target(folder, argv, code, outcome, changed)
    ):
        violations.append(("partial output", f"exit {code} but changed {', '.join(changed)[:200]}"))
    elif stray:
        violations.append(("partial output", f"temporary file left: {', '.join(stray)[:200]}"))
    allowed = {0, 1, 2, 3} | ({4} if argv and argv[0] in ("migrate", "export-mission") else set())
    if code is not None and code not in allowed:
        violations.append(("wrong exit code", f"exit {code}"))
    if code == 2:
        lines = outcome.stderr.splitlines()
        if len(lines) != 1 or not lines[0].strip() or not outcome.stderr.endswith("\n"):
            violations.append(("multi-line stderr", f"exit 2 with {len(lines)} stderr line(s)"))
    shown = [w for w in caught if not issubclass(w.category, _HIDDEN_WARNINGS)]
    if shown:
        w = shown[0]
        where = Path(w.filename)
        place = str(where.relative_to(ROOT)) if where.is_relative_to(ROOT) else where.name
        violations.append(
            ("warning leaked", f"{w.category.__name__}: {w.message} ({place}:{w.lineno})")
        )
    outcome.violations = tuple(v for v, _ in violations)
    if violations:
        rank = {name: i for i, name in enumerate(FAILURE_CLASSES)}
        outcome.failure, outcome.detail = min(violations, key=lambda v: rank[v[0]])
    return outcome, before, after


@functools.cache
def seed_bank() -> SeedBank:
    """The process's seed bank (built on first use, in a temporary folder)."""
    folder = Path(tempfile.mkdtemp(prefix="skyhaul-fuzz-seeds-"))
    return SeedBank(folder)


def _best_below_target(folder: Path, argv, code: int | None, outcome, changed: list[str]) -> bool:
    """Whether a failed run's changes are solve's complete best solution below the target."""
    if code != 3 or not argv or argv[0] != "solve" or "best verified:" not in outcome.stderr:
        return False
    options = list(argv)
    targets = {options[k + 1] for k, word in enumerate(options[:-1]) if word in ("-o", "--output")}
    if set(changed) - {Path(t).name for t in targets} - set(targets):
        return False
    from skyhaul_opt.configuration.files import read_solution

    try:
        for name in changed:
            read_solution(folder / name)
    except Exception:  # an unreadable file is partial output
        return False
    return True


def run_case(case: Case, *, seconds: float, memory_bytes: int = 4096 * _MIB) -> Outcome:
    """Run ``case`` in a fresh temporary folder and judge it against the contract."""
    prepared = seed_bank().prepare(case)
    with tempfile.TemporaryDirectory(prefix="skyhaul-fuzz-") as name:
        folder = Path(name)
        write_case_files(prepared, folder)
        outcome, _, _ = run_argv(prepared.argv, folder, seconds=seconds, memory_bytes=memory_bytes)
    if not outcome.failure and prepared.expect_exit_2 and outcome.exit_code != 2:
        outcome.failure = "wrong exit code"
        outcome.detail = f"exit {outcome.exit_code}, expected 2: {prepared.expect_exit_2}"
        outcome.violations = ("wrong exit code",)
    return outcome


def write_case_files(prepared: Prepared, folder: Path) -> None:
    """Write a prepared case's files, folders and symbolic links into ``folder``."""
    for name, data in prepared.files.items():
        (folder / name).write_bytes(data)
    for name in prepared.folders:
        (folder / name).mkdir()
    for name, target in prepared.links.items():
        (folder / name).symlink_to(target)


def reduce(
    case: Case, outcome: Outcome, *, seconds: float, memory_bytes: int = 4096 * _MIB
) -> tuple[Case, Outcome]:
    """The case with the fewest mutations that still fails the same way (greedy, bounded)."""
    best, best_outcome = case, outcome
    changed = True
    while changed and len(best.mutations) > 1:
        changed = False
        for i in range(len(best.mutations)):
            smaller = dataclasses.replace(
                best, mutations=best.mutations[:i] + best.mutations[i + 1 :]
            )
            result = run_case(smaller, seconds=seconds, memory_bytes=memory_bytes)
            if result.key() == outcome.key():
                best, best_outcome, changed = smaller, result, True
                break
    return best, best_outcome


def signature(case: Case, outcome: Outcome) -> str:
    """A key that groups failures with one cause (for de-duplication in reports)."""
    command = case.seed if case.kind == "option" else f"{case.kind}: {case.command}"
    if outcome.failure in ("traceback", "memory"):
        return f"{outcome.failure}: {outcome.exception} at {outcome.frame or '?'}"
    if outcome.failure == "warning leaked":
        message = re.sub(r"\(.*?:\d+\)$", "", outcome.detail)
        return f"warning leaked: {message.strip()} ({_warning_place(outcome.detail)})"
    if outcome.failure == "partial output":
        return f"partial output: {command}"
    if outcome.failure == "wrong exit code":
        why = outcome.detail.split("expected 2: ", 1)[1] if "expected 2: " in outcome.detail else ""
        why = re.sub(r"\([^)]*\)|'[^']*' ", "", why)  # the literal or value: one group for all
        because = f" ({why.strip()})" if why else ""
        return f"wrong exit code: {command} exit {outcome.exit_code}{because}"
    return f"{outcome.failure}: {command}"


def _warning_place(detail: str) -> str:
    match = re.search(r"\(([^()]*:\d+)\)$", detail)
    return re.sub(r":\d+$", "", match.group(1)) if match else "?"


def describe(case: Case, outcome: Outcome, *, diff_lines: int = 30) -> str:
    """A reproducer: the command line, the document diff, what happened."""
    prepared = seed_bank().prepare(case)
    lines = [
        f"class    {outcome.label}: {outcome.detail}",
        f"command  cd <folder with the case files> && skyhaul {shlex.join(prepared.argv)}",
        f"case     {case.token()}",
        f"replay   python benchmarks/fuzz.py --replay '{case.token()}' --keep DIR",
    ]
    if outcome.stderr.strip():
        lines.append("stderr   " + outcome.stderr.strip().replace("\n", "\n         ")[:800])
    if prepared.document:
        lines.append(f"diff     of {prepared.document} against the seed {case.seed}:")
        lines.extend(document_diff(prepared.original, prepared.mutated, diff_lines))
    return "\n".join(lines)


def document_diff(original: bytes, mutated: bytes, limit: int = 30) -> list[str]:
    """A unified diff of two documents, long lines and long diffs cut."""
    a = original.decode("utf-8", "backslashreplace").splitlines()
    b = mutated.decode("utf-8", "backslashreplace").splitlines()
    out = []
    for line in difflib.unified_diff(a, b, "seed", "mutated", n=1, lineterm=""):
        out.append(line if len(line) <= 160 else line[:150] + f"... ({len(line)} chars)")
    if len(out) > limit:
        out = [*out[:limit], f"... ({len(out) - limit} more diff lines)"]
    return out
