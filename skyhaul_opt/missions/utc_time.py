"""UTC start times of ``--sync utc`` exports: parsing, and the lead they must leave."""

from __future__ import annotations

import datetime as dt

from skyhaul_opt.errors import InputError

MIN_LEAD_S = 120.0  # UTC sync: the least time from export to the start


def check_lead(start: dt.datetime, now: dt.datetime) -> None:
    """UTC sync: the start must leave time to upload, arm and start every mission.

    Raises
    ------
    InputError
        When ``start`` is less than ``MIN_LEAD_S`` after ``now``.
    """
    ahead = (start - now).total_seconds()
    if ahead < MIN_LEAD_S:
        raise InputError(
            "<argument>",
            "start_utc",
            f"must be at least {MIN_LEAD_S:g} s from now (upload, arming and starting every"
            f" mission take time; a late start waits a day), got {ahead:.0f} s",
        )


# A migration starts now or soon; these bounds only keep the barrier times (start + up to a
# day of plan) inside what datetime can represent.
FIRST_START_YEAR = 2000
LAST_START_YEAR = 2200


def parse_utc(text: str) -> dt.datetime:
    """An ISO 8601 UTC time (``2026-12-14T10:00:00Z``) as an aware datetime."""
    try:
        value = dt.datetime.fromisoformat(text.replace("Z", "+00:00"))
    except ValueError:
        raise InputError(
            "<argument>", "start_utc", f"must be ISO 8601 like 2026-12-14T10:00:00Z, got {text!r}"
        ) from None
    if value.tzinfo is None or value.utcoffset() != dt.timedelta(0):
        raise InputError("<argument>", "start_utc", f"must be in UTC (end with Z), got {text!r}")
    if not FIRST_START_YEAR <= value.year <= LAST_START_YEAR:
        raise InputError(
            "<argument>",
            "start_utc",
            f"must lie in the years {FIRST_START_YEAR}-{LAST_START_YEAR}, got {text!r}",
        )
    return value
