"""The experiment store: everything a run produces, in SQLite, behind frozen values.

A store holds experiments, their runs, and every individual a run evaluated: genotype,
descriptors, fitness, parent links, the CMA states where learning started and ended, the learning
curve and the best controller parameters; plus each generation's population and the novelty
archive. Runs resume from it, and researchers ask it questions in plain SQL (``lamarckctl
query``; the tables and views are described in ``docs/store.md``).

:class:`Store` is the only way in: it takes and returns the dataclasses of
:mod:`lamarckctl.store.records`; SQLAlchemy rows never leave this package. Schema revisions are
alembic migrations (:mod:`lamarckctl.store.migrate`, ``lamarckctl db``).

The names below are imported when first used, so that a module of the package that needs
neither SQLAlchemy nor numpy (:mod:`.quick`, which ``lamarckctl query`` reads a store with) can be
imported without them.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from lamarckctl.store.api import Store, installed_versions
    from lamarckctl.store.arithmetic import RunArithmetic, WorkerRecord
    from lamarckctl.store.codecs import COV_CODECS, DEFAULT_COV_CODEC, cov_tolerance
    from lamarckctl.store.migrate import (
        RevisionInfo,
        UpgradeResult,
        check_store,
        current_revision,
        upgrade_store,
    )
    from lamarckctl.store.records import (
        DESCRIPTOR_COLUMNS,
        VERSION_KEYS,
        ArchiveEntry,
        CmaState,
        CmaStorage,
        CovariancePolicy,
        ExperimentRecord,
        GenerationStats,
        IndividualRecord,
        IndividualStatus,
        Inheritance,
        LearningCurve,
        LineageEntry,
        Membership,
        NewIndividual,
        NewParentLink,
        Origin,
        ParentLinkRecord,
        Phase,
        PopulationEntry,
        QueryResult,
        Role,
        RunActivity,
        RunRecord,
        RunStatus,
    )
    from lamarckctl.store.schema import head_revision, revisions

__all__ = [
    "RunArithmetic",
    "WorkerRecord",
    "Store",
    "installed_versions",
    "COV_CODECS",
    "DEFAULT_COV_CODEC",
    "cov_tolerance",
    "RevisionInfo",
    "UpgradeResult",
    "check_store",
    "current_revision",
    "upgrade_store",
    "head_revision",
    "revisions",
    "DESCRIPTOR_COLUMNS",
    "VERSION_KEYS",
    "ArchiveEntry",
    "CmaState",
    "CmaStorage",
    "CovariancePolicy",
    "ExperimentRecord",
    "GenerationStats",
    "IndividualRecord",
    "IndividualStatus",
    "Inheritance",
    "LearningCurve",
    "LineageEntry",
    "Membership",
    "NewIndividual",
    "NewParentLink",
    "Origin",
    "ParentLinkRecord",
    "Role",
    "Phase",
    "PopulationEntry",
    "QueryResult",
    "RunActivity",
    "RunRecord",
    "RunStatus",
]

_HOME = {
    "Store": "api",
    "installed_versions": "api",
    "RunArithmetic": "arithmetic",
    "WorkerRecord": "arithmetic",
    "COV_CODECS": "codecs",
    "DEFAULT_COV_CODEC": "codecs",
    "cov_tolerance": "codecs",
    "RevisionInfo": "migrate",
    "UpgradeResult": "migrate",
    "check_store": "migrate",
    "current_revision": "migrate",
    "upgrade_store": "migrate",
    "head_revision": "revision_chain",
    "revisions": "revision_chain",
}


def __getattr__(name: str) -> Any:
    if name not in __all__:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    module = importlib.import_module(f"{__name__}.{_HOME.get(name, 'records')}")
    return getattr(module, name)
