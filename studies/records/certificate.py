"""The evidence a design carries: positive-real certificates and the loop's diagnostics."""

from __future__ import annotations

from collections import Counter
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from synth.serialization import finite_or_none

from .base import Finite, FloatOrInf, Record

__all__ = ["ChannelCertificate", "CertificateSummary", "Diagnostics"]

Matrix = tuple[tuple[Finite, ...], ...]


def _matrix(value) -> Matrix:
    return tuple(map(tuple, np.atleast_2d(np.asarray(value, dtype=float)).tolist()))


class ChannelCertificate(Record):
    """The positive-real certificate of one channel's Y(s) (synth.Certificate).

    The same fields as synth's Certificate, its arrays as nested arrays; where synth holds a
    non-finite margin (not defined), this holds null and ``solver_status`` says why.
    """

    passed: bool = Field(description="the KYP/LMI certificate (re-checked by numpy) and the "
                                     "scattering test both find Y positive real")
    reason: str = Field(description="empty if passed, else why not")
    P: Matrix | None = Field(description="KYP matrix of the normalised realisation; null: "
                                         "the LMI was not solved (see solver_status)")
    kyp_margin: Finite | None = Field(
        description="lambda_min of the KYP matrix inequality at P, by numpy [-]; null: no P")
    p_margin: Finite | None = Field(
        description="lambda_min(P) [-]; null: no P, or a static Y (no states; synth's "
                    "Certificate holds inf there, nan without P)")
    scattering_norm: FloatOrInf = Field(
        description="max over the gain normalisations of ||(1 - c Y)/(1 + c Y)||_inf [-], "
                    "<= 1 iff Y is positive real; null: inf (unstable scattering function)")
    min_real_part: Finite | None = Field(
        description="min of Re Y(j omega) on a dense grid [N s/m per metre]; null: not "
                    "computed")
    method: Literal["kyp+scattering", "scattering"] = Field(
        description="the tests that decided passed: \"kyp+scattering\", the PR-lemma LMI (P "
                    "re-checked by numpy) and the scattering test, which must agree; "
                    "\"scattering\", the scattering test alone (the LMI skipped or solved only "
                    "to optimal_inaccurate)")
    solver_status: str = Field(description="cvxpy status of the LMI, or why it was not solved")
    realization: tuple[Matrix, ...] = Field(
        description="(A, B, C, D) of the normalised Y_n(s) = gain_scale Y(frequency_scale "
                    "s), minimal and balanced; empty for a certificate without one")
    gain_scale: Finite = Field(description="c of the normalisation [1 / units of Y]")
    frequency_scale: Finite = Field(description="omega_0 of the normalisation [rad/s]")
    lmi_margin: Finite | None = Field(
        description="optimal t of the margin-maximising LMI (> 0: strictly feasible); null: "
                    "not solved")

    @model_validator(mode="after")
    def _four_matrices(self) -> ChannelCertificate:
        if len(self.realization) not in (0, 4):
            raise ValueError(f"realization: expected (A, B, C, D) or nothing, found "
                             f"{len(self.realization)} matrices")
        return self

    @classmethod
    def of(cls, certificate) -> ChannelCertificate:
        """The record of a synth.certify.positive_real.Certificate."""
        c = certificate
        return cls(passed=bool(c.passed), reason=str(c.reason),
                   P=None if c.P is None else _matrix(c.P),
                   kyp_margin=finite_or_none(c.kyp_margin),
                   p_margin=finite_or_none(c.p_margin),
                   scattering_norm=float(c.scattering_norm),
                   min_real_part=finite_or_none(c.min_real_part),
                   method=str(c.method), solver_status=str(c.solver_status),
                   realization=tuple(_matrix(X) for X in c.realization),
                   gain_scale=float(c.gain_scale), frequency_scale=float(c.frequency_scale),
                   lmi_margin=finite_or_none(c.lmi_margin))


class CertificateSummary(Record):
    """The certificates of a design's channels; the worst margins are read off them."""

    channels: tuple[ChannelCertificate, ...] = Field(
        min_length=1, description="one certificate per channel, in port order")

    @classmethod
    def of(cls, certificates) -> CertificateSummary:
        """From synth.certify.positive_real.Certificate objects."""
        return cls(channels=tuple(ChannelCertificate.of(c) for c in certificates))

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.channels)

    @property
    def kyp_margin(self) -> float | None:
        """The smallest KYP margin (None if a channel has none)."""
        margins = [c.kyp_margin for c in self.channels]
        return None if None in margins else min(margins)

    @property
    def scattering_norm(self) -> float:
        return max(c.scattering_norm for c in self.channels)


class Diagnostics(Record):
    """Internal events of a design's synthesis, counted (logged at DEBUG, not warned)."""

    solver_statuses: dict[str, int] = Field(
        description="how many convex steps ended with each Clarabel status (\"optimal\", "
                    "\"optimal_inaccurate\": a candidate verified independently either way)")
    norm_fallbacks: int = Field(
        ge=0, description="plants whose verified norm is the Hamiltonian method's because "
                          "ab13dd alone missed the peak")

    @classmethod
    def of(cls, design) -> Diagnostics:
        """From a synth.PassiveDesign."""
        return cls(solver_statuses=dict(Counter(design.solver_statuses)),
                   norm_fallbacks=int(design.norm_fallbacks))
