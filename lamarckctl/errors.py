"""The exceptions lamarckctl raises; the CLI turns each into a one-line message and an exit code.

Exit codes follow one rule: **2** when what the user typed is wrong (an option, an argument, a
config or body file, a name or id that matches nothing, SQL that does not parse), **1** when a
valid command failed while working (a damaged store, a failed run, workers that went away).
"""

from __future__ import annotations

__all__ = [
    "LamarckError",
    "ConfigError",
    "GenotypeError",
    "StoreError",
    "NotFoundError",
    "QueryError",
    "SchemaVersionError",
    "RunStateError",
    "ArithmeticMismatchError",
    "SimulationError",
    "WorkersError",
]


class LamarckError(Exception):
    """Base class of every error lamarckctl raises on purpose.

    The message is one line: what is wrong, with the offending value, and what to do next.
    ``exit_code`` is what the CLI exits with (2 = bad input, 1 = failure).
    """

    exit_code: int = 1


class ConfigError(LamarckError):
    """An invalid experiment config, option or argument."""

    exit_code = 2


class GenotypeError(LamarckError):
    """A body genotype that is malformed or breaks the tree rules."""

    exit_code = 2


class StoreError(LamarckError):
    """The experiment store is missing, unreadable, corrupt or refuses an operation."""

    exit_code = 1


class NotFoundError(StoreError):
    """A name, id or path the user gave matches nothing (no such store, experiment, run, ...).

    A store error by kind, but the user's input is what is wrong: exit code 2.
    """

    exit_code = 2


class QueryError(StoreError):
    """SQL the user wrote that cannot run as written: empty, several statements, a write,
    a syntax error, an unknown table or column, parameters that do not match. Exit code 2.
    """

    exit_code = 2


class SchemaVersionError(StoreError):
    """The store's schema revision differs from the one this lamarckctl expects."""


class RunStateError(LamarckError):
    """A run is not in a state that allows the requested operation."""

    exit_code = 1


class ArithmeticMismatchError(RunStateError):
    """A run's lifetimes were computed with another floating-point arithmetic than this
    machine's (or a worker's): continuing would mix results that do not reproduce. Exit code 2:
    run on a matching machine, or allow the mix explicitly."""

    exit_code = 2


class SimulationError(LamarckError):
    """A body could not be built or simulated (compile error, NaN state)."""


class WorkersError(LamarckError):
    """The workers broke or went away (a cluster's scheduler lost, workers that keep dying)."""

    exit_code = 1
