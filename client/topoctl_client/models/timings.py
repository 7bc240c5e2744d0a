from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar

from attrs import define as _attrs_define

T = TypeVar("T", bound="Timings")


@_attrs_define
class Timings:
    """Seconds spent scoring, building, solving and in total (the core's clock), and the
    server's wall clock for the request (queueing and transfer to the worker included).

        Attributes:
            build (float): Building the model (CVXPY compile time for milp, relaxation).
            scoring (float): Scoring every base and candidate link.
            solve (float): The method itself (the solver, for milp and relaxation).
            total (float): The core's decide() call, validation included.
            wall (float): The request on the server: queueing and transfer included.
    """

    build: float
    scoring: float
    solve: float
    total: float
    wall: float

    def to_dict(self) -> dict[str, Any]:
        build = self.build

        scoring = self.scoring

        solve = self.solve

        total = self.total

        wall = self.wall

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "build": build,
                "scoring": scoring,
                "solve": solve,
                "total": total,
                "wall": wall,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        build = d.pop("build")

        scoring = d.pop("scoring")

        solve = d.pop("solve")

        total = d.pop("total")

        wall = d.pop("wall")

        timings = cls(
            build=build,
            scoring=scoring,
            solve=solve,
            total=total,
            wall=wall,
        )

        return timings
