"""Covariances in the store: what is derived, what is stored, and how a C is rebuilt.

A start covariance is never stored when the store can rebuild it exactly: it is the identity
(every default start, and ``lamarck-mean``'s) or ``inherited_cov(child, donor, donor's stored
final C)`` (SPEC §6; every other inheritance mode hands over that C), the very function the
driver's ``inherit`` calls on the same stored bytes. :meth:`CovariancesMixin._encode_states`
checks that the rebuilt C equals the one the lifetime started from, bit for bit, and only then
records the start as ``identity`` or ``inherited``; any other start C is encoded.

A final covariance is stored with its experiment's codec (the config's ``store.codec``, read
from the stored config of the individual's run). With ``compact`` it is the lifetime's change
of C in factored form (``lowrank-f32``: ``C = scale * C_start + V^T diag(w) V``, relative to the
individual's own start) when the engine handed that over, when the rebuilt C is within
:func:`~lamarckctl.store.codecs.update_tolerance` of the lifetime's C, and when it is smaller than
the dense ``triu-q10-zlib`` encoding; else ``triu-q10-zlib``. A Lamarckian chain of factored
finals (a child's start is its donor's final, mapped) is rebuilt as one diagonal-or-dense matrix
plus the mapped vectors of every level and summed once (:class:`_Factored`); a chain is cut
(the final stored dense) once it is :data:`MAX_CHAIN_DEPTH` levels deep or its vectors number
more than half the dimension, so rebuilding stays a fraction of a second.

The rules for a final (and the factored form, :class:`~lamarckctl.store.encoding.FactoredCov`)
are pure functions in :mod:`lamarckctl.store.encoding`, so a worker applies them to its own
lifetime and hands over the row; :meth:`CovariancesMixin.final_state_factored` gives the driver a
donor's final state together with the factored form an offspring's final is encoded against.

Rebuilding uses BLAS on one thread, so a stored C decodes to the same bits in every process on
the same machine and library, whatever its thread settings (the lifetimes run that way too).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from sqlalchemy import select
from sqlalchemy.orm import Session

from lamarckctl.errors import LamarckError, StoreError
from lamarckctl.learn.state import CmaState
from lamarckctl.store.base import StoreBase
from lamarckctl.store.codecs import (
    COV_CODECS,
    IDENTITY_CODEC,
    INHERITED_CODEC,
    LOWRANK_CODEC,
    decode_cov,
    decode_update,
    decode_vector,
    encode_cov_measured,
)
from lamarckctl.store.encoding import (
    MAX_CHAIN_DEPTH,
    MAX_CHAIN_ROWS_PER_DIM,
    FactoredCov,
    dense_codec,
    encode_final,
    state_row,
)
from lamarckctl.store.models import CmaStateRow, Experiment, Individual, ParentLink, Run
from lamarckctl.store.records import MAX_INTEGER, NewIndividual, Phase

__all__ = ["CovariancesMixin", "MAX_CHAIN_DEPTH", "MAX_CHAIN_ROWS_PER_DIM"]

# The factored form the store rebuilds a covariance in (kept under its old name here).
_Factored = FactoredCov


@dataclass(frozen=True)
class _Encoded:
    """One ``cma_state`` row's column values, and the start as the final's encoding needs it."""

    row: dict[str, Any]
    factored: _Factored | None = None


class CovariancesMixin(StoreBase):
    """Encoding CMA states for the store and rebuilding their covariances."""

    # -- context --------------------------------------------------------------------------------
    @staticmethod
    def _experiment_config(s: Session, run_id: int) -> dict[str, Any]:
        """The stored config of the run's experiment ({} for an unknown run)."""
        config = s.scalar(
            select(Experiment.config)
            .join(Run, Run.experiment_id == Experiment.id)
            .where(Run.id == run_id)
        )
        return config if isinstance(config, dict) else {}

    @classmethod
    def _learning_context(cls, s: Session, run_id: int) -> tuple[bool, float]:
        """The experiment's (joint_velocity_inputs, sigma0): what SPEC §6's map depends on."""
        from lamarckctl.config import EpisodeSettings, LearningSettings

        config = cls._experiment_config(s, run_id)
        jv = config.get("episode", {}).get(
            "joint_velocity_inputs", EpisodeSettings().joint_velocity_inputs
        )
        sigma0 = config.get("learning", {}).get("sigma0", LearningSettings().sigma0)
        return bool(jv), float(sigma0)

    @classmethod
    def _correspondence_rule(cls, s: Session, run_id: int) -> str:
        """The experiment's ``inheritance.correspondence`` (the default where it is absent)."""
        from lamarckctl.config import InheritanceSettings

        section = cls._experiment_config(s, run_id).get("inheritance", {})
        default = InheritanceSettings().correspondence
        return str(section.get("correspondence", default) if isinstance(section, dict) else default)

    def _rule_of(self, s: Session, individual_id: int) -> str:
        """The correspondence rule of the individual's experiment."""
        child = s.get(Individual, individual_id)
        return "signature" if child is None else self._correspondence_rule(s, child.run_id)

    def _codec_of(self, run_id: int) -> str:
        """How the run's covariances are written: its experiment's ``store.codec``.

        A stored config without the key takes the config's default, as the driver reads it.

        Raises:
            StoreError: the stored codec is not one the store can write.
        """
        codec = self._codecs.get(run_id)
        if codec is None:
            from lamarckctl.config import StoreSettings

            with self._read() as s:
                known = 0 <= run_id <= MAX_INTEGER and s.get(Run, run_id) is not None
                config = self._experiment_config(s, run_id) if known else {}
            section = config.get("store")
            default = StoreSettings().codec
            stored = section.get("codec", default) if isinstance(section, dict) else default
            if stored not in COV_CODECS:
                raise StoreError(
                    f"run {run_id}: its experiment's store.codec is {stored!r}, not one of "
                    f"{', '.join(COV_CODECS)}"
                )
            codec = str(stored)
            if known:  # an unknown run is refused where the individual is written, as before
                self._codecs[run_id] = codec
        return codec

    # -- rebuilding -----------------------------------------------------------------------------
    def _cov_of(self, s: Session, row: CmaStateRow) -> np.ndarray:
        """The covariance of a stored state, rebuilt or decoded.

        Raises:
            StoreError: it (or the donor's final it derives from) was pruned, or is damaged.
        """
        if row.phase == Phase.START.value and row.cov_codec == INHERITED_CODEC:
            return self._inherited_start_cov(s, row.individual_id)
        return self._factored(s, row).dense()

    def _factored(self, s: Session, row: CmaStateRow) -> _Factored:
        n = row.dim
        if row.cov_codec == IDENTITY_CODEC:
            return _Factored.identity(n)
        if row.cov_codec == INHERITED_CODEC:
            from lamarckctl.body.tree import Body
            from lamarckctl.evolve.inheritance import correspondence

            donor, child, jv = self._donor_of(s, row.individual_id)
            parent = self._factored(s, self._donor_final(s, row.individual_id, donor))
            idx_c, idx_d = correspondence(
                Body.from_json(child),
                self._body_of(s, donor),
                joint_velocity_inputs=jv,
                rule=self._rule_of(s, row.individual_id),
            )
            return parent.mapped(idx_c, idx_d, n)
        if row.cov is None:
            raise self._pruned(row)
        if row.cov_codec == LOWRANK_CODEC:
            start = self._factored(s, self._state_row(s, row.individual_id, Phase.START))
            return start.then(decode_update(row.cov, n))
        return _Factored.whole(decode_cov(row.cov, n, row.cov_codec))

    def _inherited_start_cov(self, s: Session, individual_id: int) -> np.ndarray:
        """``inherited_cov(child, donor, donor's stored final C)``: what the driver handed over.

        Every inheritance mode that hands over a C other than the identity hands over this one
        (SPEC §6; docs/inheritance.md), so the rebuild does not depend on the run's mode.
        """
        from lamarckctl.body.tree import Body
        from lamarckctl.evolve.inheritance import inherited_cov

        donor, child, jv = self._donor_of(s, individual_id)
        final = self._donor_final(s, individual_id, donor)
        return inherited_cov(
            Body.from_json(child),
            self._body_of(s, donor),
            self._factored(s, final).dense(),
            joint_velocity_inputs=jv,
            rule=self._rule_of(s, individual_id),
        )

    def _donor_final(self, s: Session, individual_id: int, donor: int) -> CmaStateRow:
        final = self._state_row(s, donor, Phase.FINAL)
        if final.cov is None:
            raise StoreError(
                f"the start covariance of individual {individual_id} is rebuilt from the final "
                f"covariance of its donor {donor}, which was pruned by the covariance retention "
                "setting; keep it with covariance = all"
            )
        return final

    @staticmethod
    def _state(row: CmaStateRow, cov: np.ndarray) -> CmaState:
        n = row.dim
        return CmaState(
            mean=decode_vector(row.mean, n, row.dtype),
            sigma=float(row.sigma),
            cov=cov,
            p_sigma=decode_vector(row.p_sigma, n, row.dtype),
            p_c=decode_vector(row.p_c, n, row.dtype),
            generation=row.generation,
            rng_state=row.rng_state,
        )

    def _state_row(self, s: Session, individual_id: int, phase: Phase) -> CmaStateRow:
        row = s.get(CmaStateRow, (individual_id, phase.value))
        if row is None:
            raise StoreError(
                f"individual {individual_id} has no {phase.value} CMA state, which another "
                "covariance is derived from: the store is damaged"
            )
        return row

    def _donor_of(self, s: Session, individual_id: int) -> tuple[int, str, bool]:
        """(donor id, child genotype, joint_velocity_inputs) of an individual."""
        child = s.get(Individual, individual_id)
        donor = s.scalar(
            select(ParentLink.parent_id).where(
                ParentLink.child_id == individual_id, ParentLink.donor.is_(True)
            )
        )
        if child is None or donor is None:
            raise StoreError(
                f"the start covariance of individual {individual_id} is inherited, but it has "
                "no donor: the store is damaged"
            )
        jv, _ = self._learning_context(s, child.run_id)
        return int(donor), child.genotype, jv

    @staticmethod
    def _body_of(s: Session, individual_id: int) -> Any:
        from lamarckctl.body.tree import Body

        genotype = s.scalar(select(Individual.genotype).where(Individual.id == individual_id))
        return Body.from_json(genotype or "")

    def _pruned(self, row: CmaStateRow) -> StoreError:
        what = f"the {row.phase} covariance of individual {row.individual_id}"
        return StoreError(
            f"{what} was pruned by the covariance retention setting; keep it with covariance = all"
        )

    def final_state_factored(self, individual_id: int) -> tuple[CmaState, FactoredCov] | None:
        """The individual's final state (as :meth:`get_cma_state` reads it) and its C factored.

        The factored form is the one the store rebuilds C from: a Lamarckian offspring's start
        C is it mapped (SPEC §6), and a worker encodes the offspring's final relative to that.
        None when the individual has no final state.

        Raises:
            StoreError: its final covariance was pruned.
        """
        with self._read() as s:
            row = s.get(CmaStateRow, (individual_id, Phase.FINAL.value))
            if row is None:
                self._individual_row(s, individual_id)  # type: ignore[attr-defined]
                return None
            factored = self._factored(s, row)
            return self._state(row, factored.dense()), factored

    # -- encoding -------------------------------------------------------------------------------
    def _encode_states(self, ind: NewIndividual) -> list[dict[str, Any]]:
        """The ``cma_state`` rows of a new individual (read-only work; no lock is held).

        Raises:
            StoreError: a state that cannot be stored (shapes, rng state), or a donor that is
                not in the store.
        """
        rows: list[dict[str, Any]] = []
        if ind.start_row is not None:  # encoded by whoever built the lifetime's start
            rows.append(ind.start_row.values())
        if ind.final_row is not None:  # encoded by the worker
            rows.append(ind.final_row.values())
        if ind.start_state is None and ind.final_state is None:
            return rows
        codec = self._codec_of(ind.run_id)
        start: _Encoded | None = None
        if ind.start_state is not None:
            start = self._encode_start(ind, ind.start_state, codec)
            rows.append(start.row)
        if ind.final_state is not None:
            chain = None if start is None else start.factored
            rows.append(encode_final(ind.final_state, chain, codec).values())
        return rows

    def _encode_start(self, ind: NewIndividual, state: CmaState, codec: str) -> _Encoded:
        n = state.dim
        if np.array_equal(state.cov, np.eye(n)):
            identity = state_row(state, "start", IDENTITY_CODEC, None, 0.0).values()
            return _Encoded(identity, _Factored.identity(n))
        donor = next((p.parent_id for p in ind.parents if p.donor), None)
        if donor is not None:
            rebuilt = self._rebuild_inherited(ind, donor, state)
            if rebuilt is not None:
                row = state_row(state, "start", INHERITED_CODEC, None, 0.0)
                return _Encoded(row.values(), rebuilt)
        dense = dense_codec(codec)
        data, err = encode_cov_measured(state.cov, dense)
        back = decode_cov(data, n, dense)
        return _Encoded(state_row(state, "start", dense, data, err).values(), _Factored.whole(back))

    def _rebuild_inherited(
        self, ind: NewIndividual, donor: int, state: CmaState
    ) -> _Factored | None:
        """The donor's final mapped onto the child, if that rebuilds ``state.cov`` exactly."""
        from lamarckctl.body.tree import Body
        from lamarckctl.evolve.inheritance import correspondence, inherited_cov

        with self._read() as s:
            final = s.get(CmaStateRow, (donor, Phase.FINAL.value))
            if final is None or final.cov is None:
                return None
            jv, _ = self._learning_context(s, ind.run_id)
            rule = self._correspondence_rule(s, ind.run_id)
            try:
                child, parent = Body.from_json(ind.genotype), self._body_of(s, donor)
                factored = self._factored(s, final)
                rebuilt = inherited_cov(
                    child, parent, factored.dense(), joint_velocity_inputs=jv, rule=rule
                )
            except (LamarckError, ValueError):
                return None  # not a body and donor SPEC §6 maps (e.g. a hand-made state)
            if not np.array_equal(rebuilt, state.cov):
                return None
            idx_c, idx_d = correspondence(child, parent, joint_velocity_inputs=jv, rule=rule)
            return factored.mapped(idx_c, idx_d, state.dim)
