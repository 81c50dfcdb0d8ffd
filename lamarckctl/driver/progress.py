"""What the driver tells whoever watches it: a small protocol of progress events.

The driver never prints (only the CLI does); it calls a :class:`Progress` with plain values and
the CLI draws them (rich progress bars on stderr). :class:`NullProgress` ignores everything.
"""

from __future__ import annotations

from lamarckctl.workers.tasks import ProgressEvent

__all__ = ["Progress", "NullProgress"]


class Progress:
    """Receives the driver's progress; every method does nothing unless overridden."""

    def run_started(self, run_id: int, label: str, generation: int, generations: int) -> None:
        """A run is held by this driver and is producing ``generation`` (0..generations)."""

    def generation_started(self, run_id: int, generation: int, todo: int, total: int) -> None:
        """``todo`` of the generation's ``total`` individuals still have to be evaluated."""

    def individual_submitted(self, run_id: int, generation: int, slot: int) -> None:
        """A lifetime went to the workers."""

    def individual_done(
        self, run_id: int, generation: int, slot: int, status: str, fitness: float | None
    ) -> None:
        """An individual was committed to the store (``ok``, ``nonviable`` or ``failed``)."""

    def lifetime_progress(self, event: ProgressEvent) -> None:
        """A running lifetime finished one CMA generation."""

    def generation_done(
        self, run_id: int, generation: int, best: float | None, mean: float | None
    ) -> None:
        """P_g was committed; ``best``/``mean`` locomotion fitness of its members."""

    def run_finished(self, run_id: int, status: str, message: str | None) -> None:
        """The run left this driver: ``done``, ``interrupted`` or ``failed``."""

    def message(self, text: str) -> None:
        """A one-line note for the user (a skipped run, a failed individual)."""

    def tick(self) -> None:
        """The driver is waiting for its workers (called about once a second meanwhile)."""


class NullProgress(Progress):
    """Progress that goes nowhere (tests, library use)."""
