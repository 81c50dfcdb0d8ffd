"""Which experiment a command uses: one rule for every command, and what to say about it.

The rule (:data:`DEFAULT_RULE`, quoted by every ``--experiment`` help text): the experiment named
by ``--experiment`` (a name or an id), else **the newest one** — for ``run`` with ``--preset`` or
``--config``, the newest one with that config. The newest is also where ``init`` just added one,
so ``init`` then ``run`` goes where expected. A store with one experiment has nothing to choose;
with several, the choice is never silent: :attr:`ExperimentChoice.note` says which experiment was
used and how to pick another, and says loudly when it has no runs while another one has.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from lamarckctl.errors import StoreError
from lamarckctl.store.runrecords import ExperimentRecord

if TYPE_CHECKING:
    from lamarckctl.store.api import Store
    from lamarckctl.store.glance import Glance

__all__ = ["DEFAULT_RULE", "ExperimentChoice", "choose_experiment", "quoted"]

#: The default, as the help texts state it.
DEFAULT_RULE = "the newest experiment"


@dataclass(frozen=True)
class ExperimentChoice:
    """The experiment a command uses, and how it came to be chosen.

    Attributes:
        experiment: the experiment.
        named: it was named with ``--experiment``.
        how: why this one, in words (``the newest``, ``the newest with that config``).
        runs: its number of runs.
        others: every other experiment of the store with its number of runs, newest first.
    """

    experiment: ExperimentRecord
    named: bool
    how: str
    runs: int
    others: tuple[tuple[ExperimentRecord, int], ...]

    @property
    def note(self) -> str | None:
        """One line for stderr when the store had a choice and none was named; else None."""
        if self.named or not self.others:
            return None
        exp = self.experiment
        what = f"experiment {exp.name!r} (id {exp.id}), {self.how} of {len(self.others) + 1}"
        with_runs = [(e, n) for e, n in self.others if n > 0]
        if self.runs == 0 and with_runs:
            other, n = with_runs[0]
            return (
                f"note: {what}, has no runs; {other.name!r} (id {other.id}) has {n}: choose it "
                f"with --experiment {quoted(other.name)} "
                "(`lamarckctl inspect experiments` lists them all)"
            )
        return (
            f"using {what} ({self.runs} run{'s' if self.runs != 1 else ''}); choose another "
            "with --experiment NAME (`lamarckctl inspect experiments` lists them)"
        )


def quoted(name: str) -> str:
    """A name as it can be typed after ``--experiment`` in a shell (quoted when it must be)."""
    return name if name.replace("-", "").replace("_", "").isalnum() else repr(name)


def choose_experiment(
    store: Store | Glance,
    key: str | None = None,
    among: Sequence[ExperimentRecord] | None = None,
    how: str = "the newest",
) -> ExperimentChoice:
    """Apply the rule: the experiment named ``key`` (name or id), else the newest one.

    Args:
        store: the open store.
        key: ``--experiment``: a name, or an id written as digits (see
            :meth:`Store.find_experiment`); None for the default.
        among: the candidates for the default (e.g. those with the config asked for), oldest
            first; None = every experiment.
        how: how the note calls the default choice (``the newest``).

    Raises:
        StoreError: no experiment of that name or id, or the store has none (``among`` empty).
    """
    counts = store.run_counts()
    experiments = store.list_experiments()
    if key is not None:
        chosen = store.find_experiment(key)
        named = True
    else:
        pool = list(experiments if among is None else among)
        if not pool:
            raise StoreError(f"{store.label} has no experiment; add one with `lamarckctl init`")
        chosen, named = pool[-1], False
    others = tuple(
        (e, sum(counts.get(e.id, {}).values())) for e in reversed(experiments) if e.id != chosen.id
    )
    return ExperimentChoice(chosen, named, how, sum(counts.get(chosen.id, {}).values()), others)
