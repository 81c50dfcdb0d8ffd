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
    INHERITANCE_MODES,
    choose_donor,
    correspondence,
    inherit,
    sigma_blend,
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
    "initial_plans",
    "make_offspring",
    "novelty_scores",
    "rank_key",
    "select_survivors",
    "sigma_blend",
    "tournament",
    "tournaments",
]
