"""Springs in parallel between two rigid bodies: ground and a moving body (e.g. rim and hub).

Each member is one spring whose supports are its joints: ``clamped`` (bonded) or ``pinned``
(a pivot) at each end; one end sits on the ground, the other on the body. Its end stiffness
follows from the energy method: the 3 × 3 flexibility C_BB of its end B with the start A
clamped (Castigliano, :mod:`inwheel.castigliano.energy`) gives K_BB = C_BB⁻¹ and, by
equilibrium, the 6 × 6 stiffness of the two ends, K6 = Gᵀ K_BB G with G = [−T_AB, I]
(T_AB carries a rigid motion of A to B). Joint rotations of pins are condensed out; the body
end's translation (and rotation if clamped) follows the body's motion (U_x, U_y, Θ) about the
reference point. Parallel members add: K = Σ Φᵢᵀ K6ᵢ Φᵢ.

A flexibility C_BB or a body stiffness K that is not positive definite (after scaling to a
unit diagonal) cannot be a spring's: it is round-off of a near-singular spring, and would give
a negative compliance. It is refused with a :class:`~inwheel.errors.ConvergenceError` (exit 1)
instead of reported; a K singular within round-off is a mechanism (no compliance, a warning).

Order of the body's coordinates everywhere: (x, y, rotation); stiffness units N/mm (force per
translation), N/rad and N·mm/rad.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import NDArray

from inwheel.castigliano.energy import converged_flexibility
from inwheel.castigliano.model import EnergyTerms, SpringDef, Support, build_geometry
from inwheel.castigliano.solve import StressProfile, rigid_modes, stress_profile
from inwheel.errors import ConvergenceError, InputError

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]


class BodyEnd(StrEnum):
    """Which end of a member attaches to the moving body (the other is on the ground)."""

    START = "start"
    END = "end"


@dataclass(frozen=True)
class Member:
    """One spring of an assembly and which of its ends is on the moving body."""

    spring: SpringDef
    body_end: BodyEnd = BodyEnd.END
    copies: int = 1  # identical springs stacked out of plane (all act in parallel)

    def __post_init__(self) -> None:
        for sup, label in ((self.spring.start, "start"), (self.spring.end, "end")):
            if sup is Support.FREE:
                raise InputError(f"an assembly member is joined at both ends; its {label} is "
                                 "'free' (use clamped or pinned)", f"{self.spring.name}.{label}")
        if self.copies < 1:
            raise InputError(f"must be ≥ 1, got {self.copies}", f"{self.spring.name}.copies")


@dataclass(frozen=True)
class Assembly:
    """Members in parallel; the body's reference point (mm) and an optional load there
    (Fx N, Fy N, M N·mm) for the stresses."""

    members: tuple[Member, ...]
    reference: tuple[float, float] = (0.0, 0.0)
    load: tuple[float, float, float] | None = None
    name: str = "assembly"

    def __post_init__(self) -> None:
        if not self.members:
            raise InputError("an assembly needs at least one spring", "assembly.springs")


@dataclass(frozen=True)
class MemberResult:
    """One member: its stiffness at the body's reference point (3 × 3, all copies; units as
    :attr:`AssemblyResult.stiffness`), the force each copy's body end exerts on the body under
    the load (3,: Fx N, Fy N, M N·mm), and its stress."""

    name: str
    copies: int
    stiffness: FloatArray
    body_force: FloatArray | None
    stress: StressProfile | None

    @property
    def max_stress_MPa(self) -> float | None:
        return None if self.stress is None else self.stress.peak_MPa


@dataclass(frozen=True)
class AssemblyResult:
    """The body's stiffness matrix K (3 × 3) at the reference point ``reference_mm`` and what
    follows.

    Mixed units, so plain names (see :mod:`inwheel.castigliano.solve`): ``stiffness`` K maps
    (x mm, y mm, rotation rad) to (Fx N, Fy N, M N·mm), entries
    [[N/mm, N/mm, N/rad], [N/mm, N/mm, N/rad], [N, N, N·mm/rad]]; ``compliance`` C = K⁻¹ the
    reciprocal, transposed. ``k_locked`` (3,): diagonal of K (N/mm, N/mm, N·mm/rad), each
    motion alone with the other two held. ``k_free`` (3,): 1/C_ii (same units), each load
    alone with the other motions free (None where K is singular: a mechanism in some
    direction). ``displacement`` (3,: mm, mm, rad) under the assembly's load (None without a
    load or when K is singular).
    """

    name: str
    terms: EnergyTerms
    reference_mm: tuple[float, float]
    stiffness: FloatArray
    k_locked: FloatArray
    k_free: FloatArray | None
    compliance: FloatArray | None
    displacement: FloatArray | None
    members: tuple[MemberResult, ...]

    @property
    def max_stress_MPa(self) -> float | None:
        vals = [m.max_stress_MPa for m in self.members if m.max_stress_MPa is not None]
        return max(vals) if vals else None


@dataclass(frozen=True)
class _MemberModel:
    K6: FloatArray  # (6, 6) stiffness of the two ends (A then B), N, mm, rad
    phi: FloatArray  # (6, 3 + n_int) ends' DOFs from (body motion, joint rotations)
    n_int: int


def end_stiffness(spring: SpringDef, terms: EnergyTerms) -> FloatArray:
    """K6 (6, 6): stiffness of a spring's two ends, (ux, uy, θ) at the start then the end."""
    geom = build_geometry(spring)
    L = geom.length
    ps = np.array([0.0, L])
    pxy = geom.spline.point_at(ps)
    F, _, _ = converged_flexibility(geom, ps, pxy, terms)
    C = F[3:6, 3:6]
    d = np.sqrt(np.abs(np.diag(C)))
    if np.any(d == 0) or np.linalg.cond(C / np.outer(d, d)) > 1e10:
        raise InputError(
            f"spring {spring.name!r} is rigid in some direction with energy terms "
            f"{terms.label} (a straight spring is inextensible without the axial term); set "
            "analysis.axial = true", f"{spring.name}.points")
    lo = float(np.linalg.eigvalsh(0.5 * (C + C.T) / np.outer(d, d)).min())
    if lo <= 0.0:
        raise ConvergenceError(
            f"spring {spring.name!r}: its end flexibility is not positive definite (smallest "
            f"eigenvalue {lo:.3g} of the 3x3 matrix scaled to a unit diagonal): the energy "
            "integrals lost their precision for this near-singular spring (nearly rigid in some "
            "direction, or sections and lengths of very different size), so its compliance "
            "would come out negative; not a result")
    KBB = np.linalg.inv(C)
    T = rigid_modes(pxy[1:2], pxy[0])  # (3, 3) rigid motion of A carried to B
    G = np.hstack([-T, np.eye(3)])
    K6 = G.T @ KBB @ G
    return np.asarray(0.5 * (K6 + K6.T))


def _member_model(m: Member, reference: FloatArray, terms: EnergyTerms) -> _MemberModel:
    sp = m.spring
    K6 = m.copies * end_stiffness(sp, terms)
    pts = np.asarray(sp.points, dtype=float)
    ends = {BodyEnd.START: (0, sp.start, pts[0]), BodyEnd.END: (1, sp.end, pts[-1])}
    body_i, body_sup, body_xy = ends[m.body_end]
    ground_i, ground_sup, _ = ends[BodyEnd.END if m.body_end is BodyEnd.START
                                   else BodyEnd.START]
    n_int = int(ground_sup is Support.PINNED) + int(body_sup is Support.PINNED)
    phi = np.zeros((6, 3 + n_int))
    col = 3
    if ground_sup is Support.PINNED:
        phi[3 * ground_i + 2, col] = 1.0
        col += 1
    T = rigid_modes(body_xy[None, :], reference)  # body motion → body end's motion
    phi[3 * body_i: 3 * body_i + 2, :3] = T[:2]
    if body_sup is Support.PINNED:
        phi[3 * body_i + 2, col] = 1.0
    else:
        phi[3 * body_i + 2, :3] = T[2]
    return _MemberModel(K6=K6, phi=phi, n_int=n_int)


def _condense(mm: _MemberModel) -> tuple[FloatArray, FloatArray]:
    """(K_body (3, 3), map body motion → internal rotations (n_int, 3))."""
    K = mm.phi.T @ mm.K6 @ mm.phi
    if mm.n_int == 0:
        return K, np.zeros((0, 3))
    Kbb, Kbi, Kii = K[:3, :3], K[:3, 3:], K[3:, 3:]
    back = np.asarray(-np.linalg.solve(Kii, Kbi.T), dtype=float)
    return Kbb + Kbi @ back, back


def analyze_assembly(assembly: Assembly, terms: EnergyTerms | None = None) -> AssemblyResult:
    """Stiffness of the body on its springs and, under the assembly's load, its motion and
    the stress in every member."""
    terms = terms or EnergyTerms()
    ref = np.asarray(assembly.reference, dtype=float)
    models = [_member_model(m, ref, terms) for m in assembly.members]
    parts = [_condense(mm) for mm in models]
    K = sum((p[0] for p in parts), np.zeros((3, 3)))
    K = 0.5 * (K + K.T)
    d = np.sqrt(np.abs(np.diag(K)))
    singular = bool(np.any(d == 0) or np.linalg.cond(K / np.outer(d, d)) > 1e12)
    if not singular:
        lo = float(np.linalg.eigvalsh(K / np.outer(d, d)).min())
        if lo <= 0.0:
            raise ConvergenceError(
                f"{assembly.name}: the body's stiffness on its springs is not positive definite "
                f"(smallest eigenvalue {lo:.3g} of K scaled to a unit diagonal): the body is a "
                "mechanism, or nearly, in some direction and round-off makes its compliance "
                "negative; not a result (add a spring or a clamped joint that holds that "
                "motion)")
    C = None if singular else np.asarray(np.linalg.inv(K), dtype=float)
    if singular:
        log.warning("%s: the body is a mechanism on its springs (K singular)", assembly.name)
    U = None
    if assembly.load is not None and C is not None:
        U = C @ np.asarray(assembly.load, dtype=float)
    members = []
    for m, mm, (Kb, back) in zip(assembly.members, models, parts, strict=True):
        body_force = None
        stress = None
        if U is not None:
            u6 = mm.phi @ np.concatenate([U, back @ U])
            f6 = (mm.K6 @ u6) / m.copies  # forces on one copy at its ends (A, B)
            geom = build_geometry(m.spring)
            L = geom.length
            ps = np.array([0.0, L])
            pxy = geom.spline.point_at(ps)
            fB = np.zeros((2, 3))
            fB[1] = f6[3:6]
            stress = stress_profile(geom, terms, ps, pxy, fB)
            body_i = 0 if m.body_end is BodyEnd.START else 1
            body_force = -f6[3 * body_i: 3 * body_i + 3]
        members.append(MemberResult(name=m.spring.name, copies=m.copies, stiffness=Kb,
                                    body_force=body_force, stress=stress))
    k_free = None if C is None else 1.0 / np.diag(C)
    return AssemblyResult(name=assembly.name, terms=terms,
                          reference_mm=(float(ref[0]), float(ref[1])), stiffness=K,
                          k_locked=np.diag(K).copy(), k_free=k_free, compliance=C,
                          displacement=U, members=tuple(members))
