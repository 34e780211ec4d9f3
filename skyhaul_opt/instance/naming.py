"""Ids of generated relays, chosen so that they never collide with an instance's own ids.

Scheme: a relay id is a prefix followed by a number, numbered densely from 1 (``R1``, ``R2``,
...). The prefix is ``R``, lengthened to ``RR``, ``RRR``, ... until **no application id has the
form prefix + digits**, compared case-insensitively (so ``r1`` or ``R007`` also lengthen it:
ids must stay distinct as file names on case-insensitive file systems). The ground station's
id ``GS`` never has that form. An instance without such application ids (all the shipped
ones) thus gets ``R1``, ``R2``, ...; one with an application ``R1`` gets ``RR1``, ``RR2``, ...
The prefix depends only on the application ids, so every method names an instance's relays
alike.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Callable, Iterable

from skyhaul_opt.instance.model import GS_ID, Instance

BASE_PREFIX = "R"


@functools.lru_cache(maxsize=256)
def _prefix_for(ids: frozenset[str]) -> str:
    prefix = BASE_PREFIX
    while True:
        form = re.compile(re.escape(prefix) + r"[0-9]+", re.IGNORECASE)
        if not any(form.fullmatch(i) for i in ids):
            return prefix
        prefix += BASE_PREFIX


def relay_prefix(ids: Iterable[str]) -> str:
    """The shortest prefix ``R``, ``RR``, ... that no id has followed by digits only.

    Parameters
    ----------
    ids
        The ids generated relays must not collide with (the applications' and the GS's).

    Returns
    -------
    str
        The prefix.
    """
    return _prefix_for(frozenset(ids) | {GS_ID})


def relay_namer(instance: Instance) -> Callable[[int], str]:
    """``name(k)``: the id of the ``k``-th generated relay of this instance (``k >= 1``).

    Parameters
    ----------
    instance
        The instance whose application ids the relay ids must avoid.

    Returns
    -------
    callable
        ``k -> prefix + str(k)``.
    """
    prefix = relay_prefix([*(a.id for a in instance.applications), *instance.site_index])

    def name(number: int) -> str:
        return f"{prefix}{number}"

    return name


def relay_id(instance: Instance, number: int) -> str:
    """The id of the ``number``-th generated relay (``number >= 1``) of an instance."""
    return relay_namer(instance)(number)
