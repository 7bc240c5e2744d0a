"""Small hand-built problems shared by several test files."""

from __future__ import annotations

from typing import Any

from solvers import Parameters, Problem, Region

__all__ = ["point_problem"]


def point_problem(
    pos: list[tuple[float, float]], links: list[tuple[int, int]], **par: Any
) -> Problem:
    """Point regions in the plane z = 0: a link costs 0 up to rho_m R, and c_max R (1 - rho_m)
    beyond it (its distance is certain)."""
    return Problem(
        nodes=list(range(len(pos))),
        links=links,
        candidate_links=[],
        central_node=0,
        regions=[Region.ball([x, y, 0.0], 0.0) for x, y in pos],
        parameters=Parameters(**par),
    )
