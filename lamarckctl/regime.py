"""The authors' code as a regime: its rules as config values, one key each (SPEC §12.1).

The paper's numbers came from its authors' code, which differs from the paper's text in the
rules listed here. Each rule is one config key whose default is the paper text's rule, so every
difference can be switched on alone (to ask which of them carries an effect) or all together:
the ``code`` preset (the paper's counts) and ``replication-code`` (the replication study's
counts) set every key of :data:`CODE_RULES`. ``lamarckctl config show --preset code`` lists
them; docs/config.md and docs/reproducing.md show the same table.

Rules of the code that SPEC §12.1 does not list (the distance measured from t = 6 s, touching
faces pruned as collisions) are not part of the regime; the non-viable rule is already the
default (SPEC §1.2).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["Rule", "CODE_RULES", "SCALE_KEYS", "code_overrides", "rules_markdown"]


@dataclass(frozen=True)
class Rule:
    """One rule of the authors' code and the config key that selects it.

    Attributes:
        key: ``section.key`` in the experiment config.
        paper: what the paper's text says (the key's default).
        code: what the authors' code does.
        value: the key's value for the code's rule.
    """

    key: str
    paper: str
    code: str
    value: Any

    @property
    def section(self) -> str:
        return self.key.split(".", 1)[0]

    @property
    def name(self) -> str:
        return self.key.split(".", 1)[1]


#: Every rule of SPEC §12.1 that can change a result, in the order of the specification.
CODE_RULES: tuple[Rule, ...] = (
    Rule(
        "learning.popsize_rule",
        "CMA-ES population 20",
        "pycma's 4 + ⌊3 ln P⌋ (26 or 27)",
        "log",
    ),
    Rule("learning.sigma0", "σ₀ 0.5 (`cmaes` semantics)", "σ₀ 0.4699", 0.4699),
    Rule(
        "learning.first_candidate",
        "the start mean is the first controller evaluated",
        "a vector of its own, apart from the CMA mean: U(−1, 1) in generation 0, then the "
        "donor's first candidate (Darwinian) or best parameters (Lamarckian) mapped",
        "lineage",
    ),
    Rule(
        "learning.first_in_budget",
        "evaluated once before learning, outside the budget",
        "part of the budget: told to CMA-ES with the first generation",
        True,
    ),
    Rule(
        "inheritance.covariance",
        "C mapped and inherited",
        "C written where pycma never reads it: C = I",
        "identity",
    ),
    Rule(
        "inheritance.sigma_blend",
        "σ blended towards σ₀",
        "σ blended towards 1.0; a non-viable donor hands on σ 1.0",
        "one",
    ),
    Rule(
        "inheritance.correspondence",
        "by shared morphological components (here: hinge path signature)",
        "index prefix per layer, inputs in the order q, q̇, body",
        "positional",
    ),
    Rule(
        "inheritance.precision",
        "the learned mean",
        "the mean and σ stored as float16",
        "float16",
    ),
    Rule(
        "episode.joint_velocity_inputs",
        "9 + h inputs",
        "2h + 9 inputs (joint velocities added)",
        True,
    ),
    Rule(
        "episode.settle_target_sd",
        "settle with no commands",
        "settle under random targets N(0, 0.1²), one generator seeded 42",
        0.1,
    ),
    Rule("episode.settle_steps", "settle 5.0 s (2500 steps)", "settle 5.2 s (2600 steps)", 2600),
    Rule(
        "episode.height_penalty",
        "based on the initial height (here: the excess over a flat body)",
        "the core's spawn height whenever it exceeds 0.21 m",
        "spawn",
    ),
    Rule(
        "episode.clearance_m",
        "spawn 0.01 m above the floor (SPEC §2)",
        "spawn 0.16 m above the floor: every body pays ≥ 0.26 m",
        0.16,
    ),
    Rule(
        "novelty.scope",
        "recomputed each generation for all individuals",
        "offspring only; parents keep the combined fitness of their birth",
        "offspring",
    ),
    Rule(
        "novelty.archive",
        "nearest other archive entry (a clone scores 0)",
        "cumulative de-duplicated archive: nearest distinct descriptor, 1.0 if none (k = 1)",
        "distinct",
    ),
)

#: Keys whose value is a count of the run's scale: a preset at a smaller scale keeps its own.
SCALE_KEYS: frozenset[str] = frozenset({"episode.settle_steps"})


def code_overrides(keep_counts: bool = False) -> dict[str, dict[str, Any]]:
    """The config overrides that select every rule of the authors' code.

    Args:
        keep_counts: leave out the keys that are counts (:data:`SCALE_KEYS`), for a preset at
            another scale than the paper's.

    Returns:
        ``{section: {key: value}}``, to lay over a preset's mapping.
    """
    out: dict[str, dict[str, Any]] = {}
    for rule in CODE_RULES:
        if keep_counts and rule.key in SCALE_KEYS:
            continue
        out.setdefault(rule.section, {})[rule.name] = rule.value
    return out


def _md(value: Any) -> str:
    if isinstance(value, bool):
        return "`true`" if value else "`false`"
    if isinstance(value, str):
        return f'`"{value}"`'
    return f"`{value}`"


def rules_markdown() -> str:
    """The table of docs/config.md and docs/reproducing.md: key, paper, code, values."""
    from lamarckctl.config import ExperimentConfig

    defaults = {
        f"{section}.{key}": v
        for section, keys in ExperimentConfig().to_dict().items()
        for key, v in keys.items()
    }
    lines = [
        "| key | paper text | authors' code | our default | `code` |",
        "| --- | --- | --- | --- | --- |",
    ]
    for r in CODE_RULES:
        lines.append(
            f"| `{r.key}` | {r.paper} | {r.code} | {_md(defaults[r.key])} | {_md(r.value)} |"
        )
    return "\n".join(lines)
