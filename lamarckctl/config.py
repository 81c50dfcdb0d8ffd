"""The experiment config: every default of the specification as a validated key (SPEC §1–7, §10).

A config is a tree of frozen pydantic models, one section per concept (``body``, ``evolution``,
``learning``, ``episode``, ``novelty``, ``inheritance``, ``store``, ``workers``). Unknown keys are
errors, and every error names its key: ``config: evolution.mu: must be > 0, got -3``. Presets
(:mod:`lamarckctl.presets`) change only counts, never the algorithm, except the ``*code`` ones.
A config is read from TOML, written back as commented TOML (``lamarckctl init
--write-config``), and stored with its experiment as JSON.

A *condition* (inheritance × objective) is not part of the config: every experiment runs any of
them, chosen per run (:mod:`lamarckctl.conditions`); the ``inheritance`` section holds the
parameters of the modes beyond the paper and the authors' code's inheritance rules. Keys that
select a rule of the authors' code (SPEC §12.1, :mod:`lamarckctl.regime`) default to the paper
text's rule, so a stored config without them means what it meant. The body limits (25 parts,
12 hinges, 4 hinges to be viable) are constants of :mod:`lamarckctl.body.modules`, not keys.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, TypeVar

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from lamarckctl.bounds import (
    MAX_BUDGET,
    MAX_GENERATIONS,
    MAX_POPULATION,
    MAX_STEPS,
    MAX_TEXT_CHARS,
    MAX_WORKERS,
)
from lamarckctl.errors import ConfigError

__all__ = [
    "BodySettings",
    "EvolutionSettings",
    "LearningSettings",
    "EpisodeSettings",
    "NoveltySettings",
    "InheritanceSettings",
    "StoreSettings",
    "WorkerSettings",
    "ExperimentConfig",
    "config_from_mapping",
    "load_config",
    "config_to_toml",
    "config_from_json",
    "StoredConfig",
    "read_stored_config",
    "config_differences",
    "ABSENT",
    "merge",
    "settings_from_options",
    "with_physics",
]


class _Section(BaseModel):
    """A config section: frozen, strict, unknown keys refused."""

    # frozen: a config is a value; forbid: a misspelt key is an error, never silently ignored.
    # strict: a TOML boolean is not an integer (``mu = true``), a float is not an integer, a
    # number is not a string; allow_inf_nan: TOML's inf and nan are no one's step size.
    model_config = ConfigDict(
        extra="forbid",
        frozen=True,
        populate_by_name=True,
        validate_default=True,
        strict=True,
        allow_inf_nan=False,
    )


class BodySettings(_Section):
    """The initial population of random bodies (SPEC §1.4)."""

    # Not strict as a whole: TOML and JSON give a list; its items are still strict integers.
    init_depths: tuple[int, ...] = Field(
        default=(2, 3, 4),
        min_length=1,
        max_length=MAX_POPULATION,
        strict=False,
        description="depths (levels, core = 1) of the initial bodies",
    )
    init_per_depth: int = Field(
        default=10,
        gt=0,
        le=MAX_POPULATION,
        description="initial bodies per depth; len(init_depths) × this = evolution.mu",
    )

    @model_validator(mode="after")
    def _check(self) -> BodySettings:
        from lamarckctl.bounds import MAX_RANDOM_DEPTH

        bad = [d for d in self.init_depths if not 1 <= d <= MAX_RANDOM_DEPTH]
        if bad:
            raise ValueError(
                f"init_depths: every depth must be 1..{MAX_RANDOM_DEPTH} levels, got {bad[0]}"
            )
        return self


class EvolutionSettings(_Section):
    """The (mu + lambda) loop (SPEC §7)."""

    mu: int = Field(
        default=30, gt=0, le=MAX_POPULATION, description="population size: survivors per generation"
    )
    lambda_: int = Field(
        default=30, gt=0, le=MAX_POPULATION, alias="lambda", description="offspring per generation"
    )
    n_mutation: int = Field(
        default=24, ge=0, le=MAX_POPULATION, description="offspring made by mutation of one parent"
    )
    n_crossover: int = Field(
        default=6,
        ge=0,
        le=MAX_POPULATION,
        description="offspring made by crossover (then mutation)",
    )
    generations: int = Field(
        default=50, ge=0, le=MAX_GENERATIONS, description="generations after the initial population"
    )
    tournament_size: int = Field(
        default=3, gt=0, description="contestants per selection tournament"
    )
    nonviable: Literal["last", "zero"] = Field(
        default="last",
        description="non-viable bodies rank below every viable one (last) or by fitness 0 (zero)",
    )

    @model_validator(mode="after")
    def _check(self) -> EvolutionSettings:
        if self.n_mutation + self.n_crossover != self.lambda_:
            raise ValueError(
                f"n_crossover: n_mutation + n_crossover must equal lambda ({self.lambda_}), "
                f"got {self.n_mutation} + {self.n_crossover}"
            )
        if self.tournament_size > self.mu:
            raise ValueError(
                f"tournament_size: must be <= mu ({self.mu}), got {self.tournament_size}"
            )
        return self


class LearningSettings(_Section):
    """Lifetime learning with CMA-ES (SPEC §5)."""

    budget: int = Field(
        default=1000,
        gt=0,
        le=MAX_BUDGET,
        description="episodes per lifetime (initial fitness excluded)",
    )
    # Fewer than 4 candidates (learn.params.MIN_POPSIZE) break CMA-ES's default constants:
    # refuse them here, not in every lifetime of a run. A literal keeps CMA-ES out of imports.
    popsize: int = Field(
        default=20, ge=4, le=MAX_POPULATION, description="CMA-ES population per generation"
    )
    sigma0: float = Field(default=0.5, gt=0, description="initial step size of a default start")
    engine: Literal["fast", "cmaes"] = Field(
        default="fast",
        description="fast: O(n^2) per sample, same updates; cmaes: the library as is",
    )
    eig: Literal["lazy", "every"] = Field(
        default="lazy", description="eigendecomposition of C: every generation or the lazy rule"
    )
    start_mean: Literal["zero", "random"] = Field(
        default="zero",
        description="mean of a default start: 0, or uniform in [-1, 1] per individual",
    )
    # The authors' code as a regime (SPEC §12.1, docs/config.md "The code regime"): each key
    # one of its rules, the paper text's rule the default.
    popsize_rule: Literal["fixed", "log"] = Field(
        default="fixed",
        description="CMA-ES population: popsize (fixed), or 4 + floor(3 ln P) per body (log)",
    )
    first_candidate: Literal["mean", "lineage"] = Field(
        default="mean",
        description="first controller evaluated: the start mean, or a vector of its own "
        "(lineage: U(-1, 1) in generation 0, then the donor's best (Lamarckian) or first "
        "(Darwinian) parameters mapped)",
    )
    first_in_budget: bool = Field(
        default=False,
        description="the first evaluation is candidate 0 of CMA-ES generation 1 (counted in "
        "the budget, told to CMA-ES) instead of an extra evaluation before learning",
    )

    @model_validator(mode="after")
    def _check(self) -> LearningSettings:
        # The log rule's population depends on the body; the loop completes its generations.
        if self.popsize_rule == "fixed" and self.budget < self.popsize:
            raise ValueError(f"budget: must be >= popsize ({self.popsize}), got {self.budget}")
        return self

    def popsize_for(self, n_params: int) -> int:
        """The CMA-ES population of a controller with ``n_params`` parameters.

        ``fixed``: ``popsize``; ``log``: ``4 + floor(3 ln n_params)`` (pycma's default, the
        authors' code: 26 for 1780-2171 parameters, 27 above; SPEC §12.1).
        """
        if self.popsize_rule == "fixed":
            return self.popsize
        return 4 + int(math.floor(3 * math.log(n_params)))


class EpisodeSettings(_Section):
    """One simulated episode and its fitness (SPEC §2–4).

    The one type of the episode's settings: the config's ``[episode]`` section, and what
    :mod:`lamarckctl.sim` runs an episode with (a worker task carries it as it is).

    Attributes:
        settle_steps: physics steps with ctrl = 0 before the controller starts (5.0 s).
        active_steps: physics steps under the controller (30.0 s).
        control_every: physics steps between controller updates (0.2 s, 5 Hz).
        clearance_m: height of the body's lowest point above the floor at spawn.
        contact_limit: more hinge–floor contact onsets than this give fitness −1.
        contact_cost: fitness subtracted per hinge–floor contact onset.
        joint_velocity_inputs: feed hinge velocities to the controller too (authors' variant).
        settle_target_sd: standard deviation of the settle phase's random targets; 0 = ctrl 0.
        height_penalty: ``excess`` (SPEC §4.5) or ``spawn`` (the authors' code, SPEC §12.1).
        physics: ``mujoco`` (MuJoCo's C engine, float64) or ``warp`` (MuJoCo Warp, float32).
    """

    settle_steps: int = Field(
        default=2500, ge=0, le=MAX_STEPS, description="physics steps with ctrl = 0 before control"
    )
    active_steps: int = Field(
        default=15000, gt=0, le=MAX_STEPS, description="physics steps under the controller"
    )
    control_every: int = Field(
        default=100, gt=0, le=MAX_STEPS, description="physics steps between controller updates"
    )
    clearance_m: float = Field(
        default=0.01, ge=0, description="height of the lowest point at spawn"
    )
    contact_limit: int = Field(
        default=200, ge=0, le=MAX_STEPS, description="more hinge-floor contacts: fitness -1"
    )
    contact_cost: float = Field(
        default=0.005, ge=0, description="fitness cost per hinge-floor contact"
    )
    joint_velocity_inputs: bool = Field(
        default=False, description="add joint velocities to the controller inputs (2h + 9 inputs)"
    )
    settle_target_sd: float = Field(
        default=0.0,
        ge=0,
        description="settle with ctrl = 0 (0) or with targets N(0, sd^2) per hinge from a "
        "generator seeded 42 (the authors' code: 0.1)",
    )
    height_penalty: Literal["excess", "spawn"] = Field(
        default="excess",
        description="height penalty: the spawn height above a flat body's (excess), or the "
        "core's whole spawn height when above 0.21 m (spawn, the authors' code)",
    )
    # Not an algorithm's choice but its arithmetic: the same episode, in float64 on MuJoCo's C
    # engine or in float32 on MuJoCo Warp (docs/gpu.md); a stored config without it ran on C.
    physics: Literal["mujoco", "warp"] = Field(
        default="mujoco",
        description="physics engine: MuJoCo's C engine (mujoco), or MuJoCo Warp on a GPU or "
        "Warp's CPU device (warp, float32; pip install 'lamarckctl[gpu]')",
    )

    @property
    def n_updates(self) -> int:
        """Controller updates per episode: at active step 0, ``control_every``, ... (ceil)."""
        return -(-self.active_steps // self.control_every)

    @property
    def steps_per_episode(self) -> int:
        """Physics steps of one episode, settle included."""
        return self.settle_steps + self.active_steps


class NoveltySettings(_Section):
    """Morphological novelty (SPEC §7.1)."""

    k: int = Field(
        default=1,
        gt=0,
        le=MAX_POPULATION,
        description="novelty = mean distance to the k nearest other entries",
    )
    scope: Literal["all", "offspring"] = Field(
        default="all",
        description="novelty recomputed every generation for all candidates (all), or scored "
        "once for the offspring, parents keeping their birth scores (offspring)",
    )
    archive: Literal["entries", "distinct"] = Field(
        default="entries",
        description="nearest other entry, a clone scoring 0 (entries), or nearest distinct "
        "descriptor, 1.0 if there is none (distinct)",
    )


class InheritanceSettings(_Section):
    """What a child inherits, beyond the paper's rule (docs/inheritance.md, docs/config.md)."""

    threshold: float = Field(
        default=0.3,
        ge=0,
        description="lamarck-gated: inherit when the donor-child descriptor distance is <= this",
    )
    scale: float = Field(
        default=0.43,
        gt=0,
        description="lamarck-scaled: transfer weight exp(-distance / scale)",
    )
    covariance: Literal["mapped", "identity"] = Field(
        default="mapped",
        description="a Lamarckian start's C: the donor's final C mapped, or the identity",
    )
    sigma_blend: Literal["sigma0", "one"] = Field(
        default="sigma0",
        description="the inherited sigma is blended towards learning.sigma0, or towards 1.0 "
        "(one; a donor without a learned state then hands on sigma 1.0)",
    )
    correspondence: Literal["signature", "positional"] = Field(
        default="signature",
        description="which parameters correspond: by hinge path signature, or by index prefix "
        "per layer in the authors' input order (positional)",
    )
    precision: Literal["float64", "float16"] = Field(
        default="float64",
        description="the donor's final mean and sigma as handed on: as learned, or rounded "
        "to float16",
    )


class StoreSettings(_Section):
    """What the store keeps (see docs/store.md)."""

    covariance: Literal["all", "parents", "none"] = Field(
        default="all", description="covariances kept: all, those of donors and members, or none"
    )
    codec: Literal["compact", "triu-delta-f32-zlib", "triu-delta-f32", "dense-f64"] = Field(
        default="compact",
        description="covariance encoding: compact (factored or 10-bit, see docs/store.md) or a "
        "dense codec of earlier versions",
    )


class WorkerSettings(_Section):
    """Where lifetimes run; never changes the results (SPEC §11)."""

    backend: Literal["inline", "process"] = Field(
        default="process", description="inline: in the driver; process: a local process pool"
    )
    n_workers: int | None = Field(
        default=None, gt=0, le=MAX_WORKERS, description="worker processes; unset = one per CPU core"
    )


class ExperimentConfig(_Section):
    """The whole experiment config; every key has the specification's value as its default."""

    body: BodySettings = Field(default_factory=BodySettings)
    evolution: EvolutionSettings = Field(default_factory=EvolutionSettings)
    learning: LearningSettings = Field(default_factory=LearningSettings)
    episode: EpisodeSettings = Field(default_factory=EpisodeSettings)
    novelty: NoveltySettings = Field(default_factory=NoveltySettings)
    inheritance: InheritanceSettings = Field(default_factory=InheritanceSettings)
    store: StoreSettings = Field(default_factory=StoreSettings)
    workers: WorkerSettings = Field(default_factory=WorkerSettings)

    @model_validator(mode="after")
    def _check(self) -> ExperimentConfig:
        n_init = len(self.body.init_depths) * self.body.init_per_depth
        if n_init != self.evolution.mu:
            raise ValueError(
                f"body.init_per_depth: len(init_depths) × init_per_depth must equal "
                f"evolution.mu ({self.evolution.mu}), got {n_init}"
            )
        return self

    @property
    def n_individuals(self) -> int:
        """Individuals of one run: the initial population and every offspring."""
        return self.evolution.mu + self.evolution.generations * self.evolution.lambda_

    def to_dict(self) -> dict[str, Any]:
        """The JSON-able form, with the TOML key names (``lambda``, not ``lambda_``)."""
        return self.model_dump(mode="json", by_alias=True)


_S = TypeVar("_S", bound=_Section)


# -- building, loading, writing -------------------------------------------------------------------
def merge(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    """``base`` with ``override`` laid over it, section by section (neither is changed)."""
    out = dict(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = value
    return out


_KEYED = re.compile(r"^[a-z_]+(\.[a-z_]+)*: ")

#: What a key's type wants, by pydantic's error type (strict mode).
_TYPES = {
    "int_type": "an integer",
    "int_parsing": "an integer",
    "float_type": "a finite number",
    "float_parsing": "a finite number",
    "finite_number": "a finite number",
    "bool_type": "true or false",
    "string_type": "a string",
    "tuple_type": "a list",
    "list_type": "a list",
    "model_type": "a table",
    "model_attributes_type": "a table",
    "dict_type": "a table",
}


def _given(value: Any) -> str:
    """A value as the user wrote it in TOML, cut short if long (messages stay one line)."""
    if isinstance(value, bool):
        return f"{'true' if value else 'false'} (a boolean)"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _describe(error: dict[str, Any]) -> str:
    loc = ".".join(str(p) for p in error["loc"]) or "config"
    kind = error["type"]
    ctx = error.get("ctx") or {}
    given = error.get("input")
    if kind == "extra_forbidden":
        return f"{loc}: unknown key; see `lamarckctl init --write-config` for the valid keys"
    if kind in _TYPES:
        return f"{loc}: must be {_TYPES[kind]}, got {_given(given)}"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<"}.get(kind, "<=")
        bound = next(iter(ctx.values()))
        return f"{loc}: must be {op} {bound}, got {_given(given)}"
    if kind in ("too_short", "too_long"):
        return f"{loc}: {error['msg'][0].lower()}{error['msg'][1:].rstrip('.')}"
    if kind == "literal_error":
        expected = ctx.get("expected", "one of the allowed values")
        return f"{loc}: must be {expected}, got {_given(given)}"
    if kind == "value_error":
        # Our validators start their message with the key they check ("n_crossover: ...").
        text = str(ctx.get("error", error["msg"]))
        if _KEYED.match(text):
            return f"{loc}.{text}" if error["loc"] else text
        return f"{loc}: {text}"
    msg = str(error["msg"]).rstrip(".")
    return f"{loc}: {msg[0].lower() + msg[1:] if msg else kind}, got {_given(given)}"


def config_from_mapping(data: dict[str, Any], preset: str = "paper") -> ExperimentConfig:
    """Validate ``data`` laid over ``preset``; raises :class:`ConfigError` naming the key.

    Args:
        data: sections and keys as in the TOML file (a missing key keeps the preset's value).
        preset: ``paper``, ``demo`` or ``test`` (see :mod:`lamarckctl.presets`).
    """
    from lamarckctl.presets import preset_mapping

    merged = merge(preset_mapping(preset), data)
    try:
        return ExperimentConfig.model_validate(merged)
    except ValidationError as exc:
        errors = exc.errors()
        first = _describe(errors[0])  # type: ignore[arg-type]
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        raise ConfigError(f"config: {first}{more}") from None


def settings_from_options(section: type[_S], values: dict[str, Any], options: dict[str, str]) -> _S:
    """A config section built from command-line options, checked by the config's own rules.

    A command that takes config keys as options (``learn --budget``) refuses exactly what a
    config file would, with the option's name in the message.

    Args:
        section: the section model (e.g. :class:`LearningSettings`).
        values: its keys and the values given.
        options: the option's name for each key (``{"budget": "--budget"}``).

    Raises:
        ConfigError: ``--budget: must be > 0, got 0``.
    """
    try:
        return section.model_validate(values)
    except ValidationError as exc:
        text = _describe(exc.errors()[0])  # type: ignore[arg-type]
        key, sep, rest = text.partition(":")
        raise ConfigError(f"{options.get(key, key)}{sep}{rest}") from None


def with_physics(config: ExperimentConfig, physics: str | None) -> ExperimentConfig:
    """``config`` with ``episode.physics`` set (``--physics``); unchanged for None.

    Raises:
        ConfigError: an unknown engine, or ``warp`` without the ``gpu`` extra installed.
    """
    if physics is None:
        return config
    from lamarckctl.sim.physics import require_physics

    require_physics(physics)
    data = merge(config.to_dict(), {"episode": {"physics": physics}})
    try:
        return ExperimentConfig.model_validate(data)
    except ValidationError as exc:  # a stored config that today's rules refuse
        errors = exc.errors()
        first = _describe(errors[0])  # type: ignore[arg-type]
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        raise ConfigError(f"config: {first}{more}") from None


def load_config(path: Path | None = None, preset: str = "paper") -> ExperimentConfig:
    """Read a TOML config file (or none) over a preset; raises :class:`ConfigError`.

    Args:
        path: the TOML file; None gives the preset itself.
        preset: the preset the file's keys override.
    """
    if path is None:
        return config_from_mapping({}, preset)
    from lamarckctl.inputs import read_text

    try:
        text = read_text(path, "a TOML config file", MAX_TEXT_CHARS)
    except ConfigError as exc:
        raise ConfigError(f"config: {exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"config: {path} is not valid TOML ({exc})") from None
    return config_from_mapping(data, preset)


def config_from_json(data: dict[str, Any]) -> ExperimentConfig:
    """Rebuild a config stored with an experiment (keys absent there take today's defaults).

    A key whose default would change what an older experiment means is written into the
    stored configs by the migration that introduces it (``evolution.nonviable``: 0003).
    """
    try:
        return ExperimentConfig.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(
            f"stored config: {_describe(exc.errors()[0])}"  # type: ignore[arg-type]
        ) from None


@dataclass(frozen=True)
class StoredConfig:
    """A stored config as it reads, and what today's rules say against it.

    Attributes:
        config: the config; when ``problem`` is set, the sections today's rules accept are
            validated and the others hold their stored values unchecked (missing keys take
            today's defaults), so it can be read and shown but not run.
        problem: the first key today's validation refuses, as a config error says it
            (``evolution.tournament_size: must be <= mu (2), got 3``); None for a valid config.
    """

    config: ExperimentConfig
    problem: str | None = None


def read_stored_config(data: dict[str, Any]) -> StoredConfig:
    """Read a config stored with an experiment, even one that today's rules refuse.

    A store is a record: what an experiment ran with is read back as it was written, whatever
    the rules for new configs now say. Reads (``inspect``, ``stats``, ``report``) use this and
    name the problem; only running (``run``, ``resume``) needs :func:`config_from_json`.
    """
    try:
        return StoredConfig(ExperimentConfig.model_validate(data))
    except ValidationError as exc:
        errors = exc.errors()
        problem = _describe(errors[0])  # type: ignore[arg-type]
        if len(errors) > 1:
            problem += f" (and {len(errors) - 1} more)"
    sections: dict[str, Any] = {}
    for name, field in ExperimentConfig.model_fields.items():
        model = field.annotation
        assert isinstance(model, type) and issubclass(model, _Section)
        raw = data.get(name) if isinstance(data, dict) else None
        raw = raw if isinstance(raw, dict) else {}
        try:
            sections[name] = model.model_validate(raw)
        except ValidationError:
            # Unchecked, key by key: the stored value where there is one, else the default.
            names = {f.alias or key: key for key, f in model.model_fields.items()}
            known = {names[k]: v for k, v in raw.items() if k in names}
            sections[name] = model.model_construct(**known)
    return StoredConfig(ExperimentConfig.model_construct(**sections), problem)


def _flat(data: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flat(value, f"{name}."))
        else:
            out[name] = value
    return out


#: The value :func:`config_differences` gives a key that one config lacks altogether.
ABSENT: Any = type("Absent", (), {"__repr__": lambda self: "ABSENT"})()


def config_differences(a: dict[str, Any], b: dict[str, Any]) -> list[tuple[str, Any, Any]]:
    """The keys (``section.key``) in which two stored configs differ, with both values, sorted.

    Both are compared as they read (:func:`read_stored_config`: a key a stored config lacks
    takes today's default, as the driver reads it), so an old experiment and a new one with
    the same values do not differ by their format. A key one side lacks altogether (a section
    of a config today's rules refuse) has the value :data:`ABSENT`.
    """
    fa = _flat(read_stored_config(a).config.to_dict())
    fb = _flat(read_stored_config(b).config.to_dict())
    return [
        (k, fa.get(k, ABSENT), fb.get(k, ABSENT))
        for k in sorted(fa.keys() | fb.keys())
        if fa.get(k, ABSENT) != fb.get(k, ABSENT)
    ]


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"no TOML form for {value!r}")


def config_to_toml(config: ExperimentConfig, header: str | None = None) -> str:
    """The config as TOML, every key with a comment saying what it means.

    ``n_workers`` unset is written commented out (TOML has no null). The output loads back to
    an equal config with :func:`load_config`.
    """
    lines: list[str] = []
    if header:
        lines.extend(f"# {line}".rstrip() for line in header.splitlines())
        lines.append("")
    data = config.to_dict()
    for section_name in ExperimentConfig.model_fields:
        section_model = type(getattr(config, section_name))
        doc = (section_model.__doc__ or "").strip().splitlines()[0]
        lines.append(f"[{section_name}]  # {doc}")
        values = data[section_name]
        for name, info in section_model.model_fields.items():
            key = info.alias or name
            comment = f"  # {info.description}" if info.description else ""
            value = values[key]
            if value is None:
                # TOML has no null: show the key with an example value, commented out.
                lines.append(f"# {key} = 2{comment}")
            else:
                lines.append(f"{key} = {_toml_value(value)}{comment}")
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"
