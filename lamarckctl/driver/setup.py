"""Finding what a command means: the store, the experiment, and the runs to drive.

These helpers turn the CLI's words (a store path, a preset, conditions, seeds, "resume
everything") into store records, and decide nothing the user did not ask for: a run that is
done stays done, a run another driver holds is reported, a missing store is created only when
the caller says so. Nothing here prints.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from lamarckctl.bounds import MAX_INTEGER, MAX_SEEDS
from lamarckctl.conditions import Condition
from lamarckctl.config import ExperimentConfig, read_stored_config
from lamarckctl.driver.liveness import is_abandoned
from lamarckctl.errors import ConfigError, NotFoundError
from lamarckctl.store.api import Store
from lamarckctl.store.choice import ExperimentChoice, choose_experiment
from lamarckctl.store.records import ExperimentRecord, RunRecord, RunStatus

__all__ = [
    "RunChoice",
    "open_store",
    "same_science",
    "pick_experiment",
    "choose_runs",
    "resumable_runs",
    "is_abandoned",
    "parse_seeds",
    "runnable_config",
]

Action = Literal["new", "continue", "done", "busy"]


def parse_seeds(text: str, option: str = "--seeds") -> list[int]:
    """Parse ``1-20``, ``3`` or ``1,4,7-9`` into sorted distinct seeds.

    Seeds are 0..MAX_INTEGER (they are stored with the run), at most MAX_SEEDS of them.

    Raises:
        ConfigError: naming the bad part, e.g. ``--seeds: '1-x' is not a seed or a range A-B``.
    """
    seeds: set[int] = set()
    for part in (p.strip() for p in text.split(",")):
        shown = repr(part) if len(part) <= 30 else repr(part[:27] + "...")
        lo, sep, hi = part.partition("-")
        if not all(x.isascii() and x.isdigit() for x in ((lo, hi) if sep else (lo,))):
            raise ConfigError(f"{option}: {shown} is not a seed or a range A-B (e.g. 1-20)")
        if len(lo) > 19 or len(hi) > 19 or max(int(lo), int(hi or 0)) > MAX_INTEGER:
            raise ConfigError(f"{option}: {shown}: seeds must be 0..{MAX_INTEGER}")
        a = int(lo)
        b = int(hi) if sep else a
        if b < a:
            raise ConfigError(f"{option}: {shown} must have A <= B")
        if b - a + 1 > MAX_SEEDS or len(seeds) + (b - a + 1) > MAX_SEEDS:
            raise ConfigError(f"{option}: more than {MAX_SEEDS} seeds; name at most {MAX_SEEDS}")
        seeds.update(range(a, b + 1))
    if not seeds:
        raise ConfigError(f"{option}: no seeds in {text!r}")
    return sorted(seeds)


def open_store(
    path: Path, create_with: ExperimentConfig | None = None, name: str = "paper"
) -> tuple[Store, ExperimentRecord | None]:
    """Open the store at ``path``; create it (and one experiment) if it is missing.

    Args:
        path: the store file.
        create_with: the config of the experiment to create when there is no store; None means
            a missing store is an error.
        name: the new experiment's name.

    Returns:
        The open store, and the experiment it was created with (None if it existed).

    Raises:
        StoreError: no store at ``path`` and ``create_with`` is None.
    """
    if path.exists() or create_with is None:
        if not path.exists():
            raise NotFoundError(
                f"no store at {path}; create one with `lamarckctl --db {path} init` "
                "(or `lamarckctl run ...`, which creates it)"
            )
        return Store.open(path), None
    store = Store.open(path, create=True)
    try:
        return store, store.create_experiment(name, create_with.to_dict())
    except BaseException:
        store.close()
        path.unlink(missing_ok=True)
        raise


def runnable_config(experiment: ExperimentRecord) -> ExperimentConfig:
    """The config runs of ``experiment`` are driven with: its stored config, if today's rules
    accept it.

    Reading a store never depends on today's rules (:func:`~lamarckctl.config.read_stored_config`);
    running does, since the driver would compute with values it refuses for a new experiment.

    Raises:
        ConfigError: the stored config breaks today's rules, naming the key and what to do.
    """
    stored = read_stored_config(experiment.config)
    if stored.problem is None:
        return stored.config
    made = experiment.versions.get("lamarckctl")
    raise ConfigError(
        f"experiment {experiment.name!r} has a stored config this lamarckctl refuses to run "
        f"({stored.problem}); its runs can be read but not run or resumed: start a new "
        "experiment with a valid config (`lamarckctl init --config FILE --name NAME`)"
        + (f", or run this one with lamarckctl {made}, which made it" if made else "")
    )


def same_science(a: ExperimentConfig, b: ExperimentConfig) -> bool:
    """Equal configs, ignoring the ``workers`` section (it never changes results)."""
    return a.model_dump(exclude={"workers"}) == b.model_dump(exclude={"workers"})


def pick_experiment(
    store: Store, key: str | None = None, want: ExperimentConfig | None = None
) -> ExperimentChoice:
    """The experiment a command acts on (the rule of :mod:`lamarckctl.store.choice`).

    Args:
        store: the open store.
        key: an experiment name or id; None picks the newest one (with ``want``, the newest
            one with that config).
        want: a config the experiment must have (from ``--preset``/``--config``).

    Raises:
        StoreError: no such experiment, or an empty store.
        ConfigError: the named experiment, or every one, has another config than ``want``.
    """
    if key is not None:
        choice = choose_experiment(store, key)
        stored = read_stored_config(choice.experiment.config).config
        if want is not None and not same_science(stored, want):
            raise ConfigError(
                f"experiment {choice.experiment.name!r} has a different config than the one "
                "asked for; drop --preset/--config to use its own"
            )
        return choice
    if want is None:
        return choose_experiment(store)
    experiments = store.list_experiments()
    matching = [e for e in experiments if same_science(read_stored_config(e.config).config, want)]
    if experiments and not matching:
        raise ConfigError(
            "no experiment in the store has the config asked for (--preset/--config); "
            "add one with `lamarckctl init --preset NAME --name NAME`, or drop the option"
        )
    return choose_experiment(store, among=matching, how="the newest with that config")


@dataclass(frozen=True)
class RunChoice:
    """One (condition, seed) a ``run`` command asked for, and what will happen to it.

    Attributes:
        condition: the condition.
        seed: the root seed.
        run: the stored run, or None when it is yet to be created.
        action: ``new`` (create and run), ``continue`` (created/interrupted/failed: go on),
            ``done`` (nothing to do) or ``busy`` (another live driver holds it).
    """

    condition: Condition
    seed: int
    run: RunRecord | None
    action: Action


def choose_runs(
    store: Store,
    experiment: ExperimentRecord,
    conditions: Sequence[Condition],
    seeds: Sequence[int] | None,
) -> list[RunChoice]:
    """The runs of ``conditions`` × ``seeds`` (None: the next unused seed of each condition)."""
    existing = {(r.inheritance.value, r.novelty, r.seed): r for r in store.list_runs(experiment.id)}
    out: list[RunChoice] = []
    for cond in conditions:
        wanted = (
            list(seeds)
            if seeds is not None
            else [store.next_unused_seed(experiment.id, cond.inheritance, cond.novelty, start=1)]
        )
        for seed in wanted:
            run = existing.get((cond.inheritance, cond.novelty, seed))
            action: Action
            if run is None:
                action = "new"
            elif run.status is RunStatus.DONE:
                action = "done"
            elif run.status is RunStatus.RUNNING and not is_abandoned(run):
                action = "busy"
            else:
                action = "continue"
            out.append(RunChoice(cond, seed, run, action))
    return out


def resumable_runs(
    store: Store, run_ids: Sequence[int] = (), every_unfinished: bool = False
) -> list[RunRecord]:
    """The runs ``resume`` continues.

    Args:
        store: the open store.
        run_ids: explicit runs (any status; done ones are the caller's to report).
        every_unfinished: also runs never started (``created``) and ``failed`` ones.

    Returns:
        Without ``run_ids``: every ``interrupted`` run and every ``running`` run whose driver
        is gone (killed), plus ``created``/``failed`` ones with ``every_unfinished``; in id order.
    """
    if run_ids:
        return [store.get_run(i) for i in run_ids]
    keep = {RunStatus.INTERRUPTED}
    if every_unfinished:
        keep |= {RunStatus.CREATED, RunStatus.FAILED}
    return [r for r in store.list_runs() if r.status in keep or is_abandoned(r)]
