"""How ``run`` and ``resume`` show progress on stderr: rich bars on a terminal, lines otherwise.

One bar per run (individuals committed of the run's total, with the generation and an ETA: the
one of :func:`lamarckctl.driver.pace.eta_s`, which ``inspect runs`` shows too) and
one line for the workers (lifetimes in flight, the latest CMA generation). When stderr is not a
terminal (a batch job's log file, ``make demo`` in CI) the same events become plain lines: one
per finished lifetime, per finished generation and per run, and a line on what is running at
least every :data:`QUIET_S` seconds while nothing finishes (a paper-scale lifetime takes
minutes), so a log that stops growing means a driver that stopped.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

from rich.console import Console, Group
from rich.live import Live
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    ProgressColumn,
    Task,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
)
from rich.text import Text

from lamarckctl.driver.pace import PACE_OF, eta_s, viable_share
from lamarckctl.driver.progress import Progress as DriverProgress
from lamarckctl.workers.tasks import ProgressEvent

__all__ = ["RunInfo", "RunView", "QUIET_S"]

#: Without a terminal, the longest stretch without a line while lifetimes run.
QUIET_S = 60.0


@dataclass(frozen=True)
class RunInfo:
    """What the view needs to know about a run before it starts."""

    label: str
    mu: int
    lambda_: int
    generations: int

    @property
    def total(self) -> int:
        return self.mu + self.generations * self.lambda_


class _Status:
    """The workers line under the bars: re-rendered from ``text`` on every refresh."""

    def __init__(self) -> None:
        self.text = "workers idle"

    def __rich__(self) -> Text:
        return Text(self.text, style="dim")


def eta_text(seconds: float | None) -> str:
    """An ETA as the bars show it: ``-:--:--`` until two lifetimes set the pace, else H:MM:SS."""
    if seconds is None:
        return "-:--:--"
    s = int(round(seconds))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


class _EtaColumn(ProgressColumn):
    """The run's ETA (:func:`~lamarckctl.driver.pace.eta_s`), kept in the task's fields."""

    def render(self, task: Task) -> Text:
        return Text(eta_text(task.fields.get("eta")), style="progress.remaining")


def _fmt(value: float | None) -> str:
    return "n/a" if value is None else f"{value:.4g}"


class RunView(DriverProgress):
    """Draws the driver's progress events.

    Args:
        console: the stderr console.
        runs: the runs to show, by id.
        live: draw bars (a terminal) or print lines (anything else); default: whether
            ``console`` is a terminal.
        clock: monotonic seconds (when the last line was printed).
    """

    def __init__(
        self,
        console: Console,
        runs: dict[int, RunInfo],
        live: bool | None = None,
        clock: Callable[[], float] = time.monotonic,
    ):
        self.console = console
        self.runs = runs
        self.live = console.is_terminal if live is None else live
        self._clock = clock
        self._last_line = clock()
        self._tasks: dict[int, TaskID] = {}
        self._generation: dict[int, int] = {}
        self._done: dict[int, tuple[int, int]] = {}  # run -> (committed, size) of its generation
        self._submitted: set[tuple[int, int, int]] = set()
        self._cma = ""
        # Per run: commit times of the latest lifetimes, and individuals committed / learned
        # while this view watched (the pace and the viable share of the ETA).
        self._commits: dict[int, deque[float]] = {}
        self._seen: dict[int, tuple[int, int]] = {}
        self._committed: dict[int, int] = {}
        self._bars: Progress | None = None
        self._live: Live | None = None
        self._status = _Status()

    # -- lifetime of the display ---------------------------------------------------------------
    def __enter__(self) -> RunView:
        if self.live:
            self._bars = Progress(
                TextColumn("{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                TextColumn("eta"),
                _EtaColumn(),
                console=self.console,
            )
            for run_id, info in self.runs.items():
                self._tasks[run_id] = self._bars.add_task(info.label, total=info.total, eta=None)
            self._live = Live(
                Group(self._bars, self._status), console=self.console, refresh_per_second=4
            )
            self._live.start()
        return self

    def __exit__(self, *_: object) -> None:
        if self._live is not None:
            self._live.stop()
            self._live = None
        self._bars = None

    def _line(self, text: str) -> None:
        self._last_line = self._clock()
        if self._live is not None:
            self._live.console.print(text, markup=False, highlight=False)
        else:
            self.console.print(text, markup=False, highlight=False)

    def _describe(self, run_id: int) -> None:
        if self._bars is None or run_id not in self._tasks:
            return
        info = self.runs[run_id]
        g = self._generation.get(run_id, 0)
        self._bars.update(
            self._tasks[run_id], description=f"{info.label} · gen {g}/{info.generations}"
        )

    def _workers_line(self) -> None:
        n = len(self._submitted)
        text = f"{n} lifetime{'s' if n != 1 else ''} in flight" if n else "workers idle"
        if n and self._cma:
            text += f" · {self._cma}"
        self._status.text = text

    # -- driver events -------------------------------------------------------------------------
    def run_started(self, run_id: int, label: str, generation: int, generations: int) -> None:
        self._generation[run_id] = generation
        self._describe(run_id)
        if not self.live:
            self._line(f"{self.runs[run_id].label}: starting at generation {generation}")

    def generation_started(self, run_id: int, generation: int, todo: int, total: int) -> None:
        info = self.runs[run_id]
        self._generation[run_id] = generation
        self._done[run_id] = (total - todo, total)
        base = 0 if generation == 0 else info.mu + (generation - 1) * info.lambda_
        self._committed[run_id] = base + total - todo
        if self._bars is not None and run_id in self._tasks:
            self._bars.update(self._tasks[run_id], completed=base + total - todo)
        self._describe(run_id)

    def individual_submitted(self, run_id: int, generation: int, slot: int) -> None:
        self._submitted.add((run_id, generation, slot))
        self._workers_line()

    def individual_done(
        self, run_id: int, generation: int, slot: int, status: str, fitness: float | None
    ) -> None:
        self._submitted.discard((run_id, generation, slot))
        done, size = self._done.get(run_id, (0, 0))
        self._done[run_id] = (done + 1, size)
        self._committed[run_id] = self._committed.get(run_id, 0) + 1
        seen, learned = self._seen.get(run_id, (0, 0))
        lifetime = status != "nonviable"  # a non-viable body has no lifetime
        self._seen[run_id] = (seen + 1, learned + lifetime)
        if lifetime:
            self._commits.setdefault(run_id, deque(maxlen=PACE_OF)).append(self._clock())
        if self._bars is not None and run_id in self._tasks:
            self._bars.advance(self._tasks[run_id])
            self._bars.update(self._tasks[run_id], eta=self.eta_s(run_id))
        self._workers_line()
        if not self.live and status != "nonviable":  # a non-viable body has no lifetime
            self._line(f"{self._where(run_id)} · slot {slot} {status}, fitness {_fmt(fitness)}")

    def eta_s(self, run_id: int) -> float | None:
        """The run's ETA from what this view saw (None until two lifetimes set the pace)."""
        if run_id not in self.runs:
            return None
        left = self.runs[run_id].total - self._committed.get(run_id, 0)
        seen, learned = self._seen.get(run_id, (0, 0))
        return eta_s(self._commits.get(run_id, ()), left, viable_share(seen, learned))

    def _where(self, run_id: int) -> str:
        """``LABEL · gen G/N · D/S done`` for a line about a run."""
        info = self.runs[run_id]
        done, size = self._done.get(run_id, (0, 0))
        g = self._generation.get(run_id, 0)
        return f"{info.label} · gen {g}/{info.generations} · {done}/{size} done"

    def tick(self) -> None:
        if self.live or self._clock() - self._last_line < QUIET_S:
            return
        running = sorted({run for run, _, _ in self._submitted})
        where = "; ".join(self._where(r) for r in running if r in self.runs) or "workers idle"
        self._line(f"{where} · {self._status.text}")

    def lifetime_progress(self, event: ProgressEvent) -> None:
        self._cma = (
            f"CMA gen {event.generation}/{event.total} of run {event.run_id} "
            f"g{event.key.generation} slot {event.key.slot}"
        )
        self._workers_line()
        self.tick()  # inline workers report only this while a lifetime runs

    def generation_done(
        self, run_id: int, generation: int, best: float | None, mean: float | None
    ) -> None:
        if not self.live:
            info = self.runs[run_id]
            self._line(
                f"{info.label}: generation {generation}/{info.generations} done, "
                f"max {_fmt(best)}, mean {_fmt(mean)}"
            )

    def run_finished(self, run_id: int, status: str, message: str | None) -> None:
        label = self.runs[run_id].label if run_id in self.runs else f"run {run_id}"
        if status != "done" or not self.live:
            self._line(f"{label}: {status}" + (f" ({message})" if message else ""))

    def message(self, text: str) -> None:
        self._line(text)
