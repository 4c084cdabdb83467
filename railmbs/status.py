"""The statuses of a critical-speed result, one enumeration for every method, study row and table.

Members compare equal to their strings (``Status.CONVERGED == "converged"``), so stored results,
JSON, CSV and Parquet files keep plain strings."""

from __future__ import annotations

from enum import StrEnum


class Status(StrEnum):
    """What a result shows.

    * ``CONVERGED``: the speed was found to the method's resolution (a located fold with its evidence,
      a run-based bracket, a Hopf point);
    * ``NOT_FOUND``: the method ran but did not find it (no start, hunting down to v_min, no Hopf
      point in the range); the message says which;
    * ``UNRELIABLE``: a speed was found but what sets it is not trusted (not a located fold, a threshold
      crossing, runs that had not settled); the message says why;
    * ``DERAILED``: the motion derailed before any hunting speed could be found (the speed is the
      derailment's);
    * ``FAILED``: a defect or a run that could not be completed: no speed;
    * ``PARTIAL``: a collection of results (a UQ sample, an acceptance check) of which some failed."""

    CONVERGED = "converged"
    NOT_FOUND = "not_found"
    UNRELIABLE = "unreliable"
    DERAILED = "derailed"
    FAILED = "failed"
    PARTIAL = "partial"
