"""Evolution of bodies: who is born, who survives, and what offspring inherit (SPEC §6–7).

Pure code in ask/tell form: the driver asks for the plans of a generation (:func:`initial_plans`,
:func:`make_offspring`), has them evaluated elsewhere, and tells the outcome back through
:func:`close_generation` (novelty, combined fitness and survivor selection in one pure step).
Nothing here reads the store, the clock or global random state; every draw comes from a
generator named by the run seed, the generation, the individual and the purpose
(:mod:`lamarckctl.seeding`).
"""

from lamarckctl.evolve.generation import (
    NONVIABLE_RULES,
    Candidate,
    GenerationOutcome,
    NonviableRule,
    Scored,
    SurvivorSettings,
    close_generation,
    contestant,
)
from lamarckctl.evolve.inheritance import (
    DISTANCE_MODES,
    INHERITANCE_MODES,
    choose_donor,
    correspondence,
    inherit,
    inherit_best,
    inherit_gated,
    inherit_lamarck,
    inherit_mean,
    inherit_scaled,
    inherited_cov,
    mapped_vector,
    scaled_start,
    sigma_blend,
    transfer_weight,
)
from lamarckctl.evolve.novelty import combined_fitness, novelty_scores
from lamarckctl.evolve.plans import Origin, ParentLink, Plan, Role, initial_plans, make_offspring
from lamarckctl.evolve.selection import (
    Contestant,
    Key,
    Standing,
    rank_key,
    select_survivors,
    tournament,
    tournaments,
)

__all__ = [
    "DISTANCE_MODES",
    "INHERITANCE_MODES",
    "NONVIABLE_RULES",
    "Candidate",
    "Contestant",
    "GenerationOutcome",
    "Key",
    "NonviableRule",
    "Origin",
    "ParentLink",
    "Plan",
    "Role",
    "Scored",
    "Standing",
    "SurvivorSettings",
    "choose_donor",
    "close_generation",
    "combined_fitness",
    "contestant",
    "correspondence",
    "inherit",
    "inherit_best",
    "inherit_gated",
    "inherit_lamarck",
    "inherit_mean",
    "inherit_scaled",
    "inherited_cov",
    "initial_plans",
    "make_offspring",
    "mapped_vector",
    "novelty_scores",
    "rank_key",
    "scaled_start",
    "select_survivors",
    "sigma_blend",
    "tournament",
    "tournaments",
    "transfer_weight",
]
