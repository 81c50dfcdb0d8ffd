"""The exceptions lamarckctl raises; the CLI turns each into a one-line message and an exit code."""

from __future__ import annotations

__all__ = [
    "LamarckError",
    "ConfigError",
    "GenotypeError",
    "StoreError",
    "SchemaVersionError",
    "RunStateError",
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


class SchemaVersionError(StoreError):
    """The store's schema revision differs from the one this lamarckctl expects."""


class RunStateError(LamarckError):
    """A run is not in a state that allows the requested operation."""

    exit_code = 1


class SimulationError(LamarckError):
    """A body could not be built or simulated (compile error, NaN state)."""


class WorkersError(LamarckError):
    """The workers broke or went away (a cluster's scheduler lost, workers that keep dying)."""

    exit_code = 1
