"""Every tunable parameter of the preplanner, in one place.

Scores are costs (lower is better, 0 is a perfect fit); the ``score`` the
tool reports is ``-cost``. The paper notes that hand-made geometry is not
sensitive to these values; perception data would need them tuned.
"""
from __future__ import annotations

from dataclasses import dataclass, replace


@dataclass(frozen=True)
class ScoringParams:
    # --- hole matching -------------------------------------------------
    position_tolerance: float = 0.006
    """Two holes closer than this (m) after a mating transform are matched by
    ICP; farther ones stay free (the paper's ICP distance threshold)."""
    direction_tolerance_deg: float = 8.0
    """Largest angle (degrees) between one hole's direction and the reverse
    of its partner's for them to count as opposite."""
    angle_tolerance_deg: float = 6.0
    """Tolerance (degrees) on a hole pair's allowed rotations (``angles``)."""
    default_orientations: int = 4
    """Orientations tried about a hole axis when nothing else resolves the
    rotation (one free hole, no allowed ``angles``)."""
    first_valid_orientation: bool = False
    """The paper's rule: keep only the first default orientation that
    validates. Off: keep every valid, geometrically distinct one."""
    icp_iterations: int = 8
    icp_lever: float = 0.05
    """Length (m) along each hole axis used to weigh direction agreement in
    the ICP refinement."""

    # --- validation ------------------------------------------------------
    penetration_allowance: float = 0.002
    """Penetration (m) below which contact is treated as touching: no cost."""
    penetration_reject: float = 0.008
    """Penetration (m) above which a mating is rejected as a collision."""
    penetration_reject_fraction: float = 0.0
    """Adds this fraction of the thinner part's smallest extent to
    ``penetration_reject`` (models whose connection points sit inside the
    parts, like the IKEA benchmark's, overlap at every joint)."""
    hole_probe_offset: float = 0.003
    """How far (m) outside a free hole its coverage probe sits."""
    proximity_radius: float = 0.002
    """A part closer than this (m) to an unused hole costs a penalty; a part
    covering the hole makes it unavailable (the mating is then rejected,
    because the hole could never be filled)."""

    reject_covered_holes: bool = True
    """Reject a mating that covers a free hole (it could never be filled).
    Off for models whose connection points sit inside the parts."""

    # --- cost weights ----------------------------------------------------
    w_position: float = 1.0
    """Cost per ``position_tolerance`` of residual hole misalignment."""
    w_direction: float = 1.0
    """Cost per ``direction_tolerance_deg`` of residual hole axis error."""
    w_penetration: float = 2.0
    """Cost at ``penetration_reject`` depth (linear from the allowance)."""
    w_proximity: float = 0.5
    """Cost of a part touching an unused hole (linear in distance)."""
    w_unused_optional: float = 0.05
    """Cost of leaving an ``optional`` hole unfilled: prefer using them."""
    relax_unfilled_holes: bool = False
    """When no plausible assembly exists, search again treating every hole
    as optional (each left unfilled costs ``w_unfilled_relaxed``): for
    models with spare connection sites, like the IKEA benchmark's."""
    w_unfilled_relaxed: float = 1.0
    w_extent: float = 0.1
    """Cost per metre of growth of the assembly's bounding-box diagonal:
    among plausible assemblies prefer the compact one (a stool rather than
    its posts screwed end to end). Path independent: in total it is the
    final diagonal minus the base part's."""
    w_mating: float = 0.01
    """Cost of every separate mating operation: prefer fewer, multi-hole joins."""
    w_tag_mismatch: float = 0.005
    """Cost of mating two holes that both carry a ``tag`` when the tags
    differ: among otherwise equal assemblies prefer the one that pairs
    holes as their tags say (the IKEA models' ``conn_siteN`` numbers)."""

    # --- search budget ---------------------------------------------------
    max_nodes: int = 200_000
    time_limit_s: float = 60.0
    progress_interval_s: float = 1.0

    def with_(self, **kw) -> "ScoringParams":
        return replace(self, **kw)


def params_for(kit, base: "ScoringParams | None" = None, overrides: dict | None = None) -> "ScoringParams":
    """Defaults, then the spec's ``scoring`` section, then explicit overrides."""
    return replace(base or ScoringParams(), **{**getattr(kit, "scoring", {}), **(overrides or {})})


DEFAULT_PARAMS = ScoringParams()
