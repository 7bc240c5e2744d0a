"""Building blocks shared by every schema: strict models, node ids, links, points, regions.

Every model forbids unknown fields and non-finite numbers, and is strict (no "1" for 1), so
that a request either means exactly one thing or is rejected with the field named.

Examples
--------
>>> Point.model_validate({"x": 1, "y": 2}).z is None
True
>>> REGION.validate_python({"kind": "ball", "centre": {"x": 0, "y": 0}, "radius": 1}).kind
'ball'
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    StrictInt,
    StrictStr,
    TypeAdapter,
)
from pydantic_core import PydanticCustomError
from typing_extensions import TypeAliasType

__all__ = [
    "LABEL_INT",
    "LABEL_STR",
    "MAX_LENGTH",
    "REGION",
    "Ball",
    "BallIntersectionRegion",
    "BallRegion",
    "Link",
    "NodeId",
    "Point",
    "Region",
    "StrictModel",
]


#: Largest coordinate or radius taken: squared distances of such lengths stay finite and
#: exact enough in double precision (lengths are in the units of the communication radius).
MAX_LENGTH = 1e12


class StrictModel(BaseModel):
    """Base of every request and response model."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


#: Integer labels stay within what every JSON client holds exactly (JavaScript: 2**53 - 1).
LABEL_INT = 2**53 - 1

#: Longest string label taken.
LABEL_STR = 256


_JSON_KINDS = {
    bool: "a boolean",
    float: "a number",
    type(None): "null",
    list: "an array",
    dict: "an object",
}


def _one_label_error(value: Any) -> Any:
    """One error for a bad label, instead of one per member of the union (int, str)."""
    if isinstance(value, bool) or not isinstance(value, int | str):
        kind = _JSON_KINDS.get(type(value), type(value).__name__)
        raise PydanticCustomError(
            "node_label", "a valid node label is an integer or a string, got {kind}", {"kind": kind}
        )
    if isinstance(value, int) and abs(value) > LABEL_INT:
        raise PydanticCustomError(
            "node_label",
            "an integer label should be greater than or equal to -{m} and less than or equal"
            " to {m} (exact in every JSON client)",
            {"m": LABEL_INT},
        )
    if isinstance(value, str) and len(value) > LABEL_STR:
        raise PydanticCustomError(
            "node_label", "a string label should have at most {m} characters", {"m": LABEL_STR}
        )
    return value


# Named aliases, so that the OpenAPI document holds one NodeId and one Link component that
# every field refers to (a client generator then gives them one type each, instead of a copy
# per field).

#: A node label: an integer or a string (robot ids), the same in every part of a request.
NodeId = TypeAliasType(
    "NodeId",
    Annotated[
        Annotated[StrictInt, Field(ge=-LABEL_INT, le=LABEL_INT)]
        | Annotated[StrictStr, Field(max_length=LABEL_STR)],
        BeforeValidator(_one_label_error),
        Field(
            description="A node label: an integer (|label| <= 2**53 - 1) or a string of at most"
            ' 256 characters. 1 and "1" are different labels. An integer is written without a'
            " fraction or exponent (1, not 1.0, which JSON Schema counts as an integer and this"
            " service refuses as a number).",
            examples=[3, "uav-7"],
        ),
    ],
)

#: A link ``[u, v]`` between two nodes (unordered).
Link = TypeAliasType(
    "Link",
    Annotated[
        list[NodeId],
        Field(
            min_length=2,
            max_length=2,
            description="A link between two distinct nodes, [u, v] (unordered).",
            examples=[["a", "b"]],
        ),
    ],
)


class Point(StrictModel):
    """A position; ``z`` omitted for a planar team, given on every point of a 3-D team (a
    request that mixes the two is a 422 naming the first point without ``z``)."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"x": 0.5, "y": 0.0, "z": 1.2}]})

    x: float = Field(ge=-MAX_LENGTH, le=MAX_LENGTH, description="First coordinate.")
    y: float = Field(ge=-MAX_LENGTH, le=MAX_LENGTH, description="Second coordinate.")
    z: float | None = Field(
        default=None,
        ge=-MAX_LENGTH,
        le=MAX_LENGTH,
        description="Omitted (or null) on every point of a planar team; given on every point"
        " of a 3-D team.",
        exclude_if=lambda z: z is None,  # answers omit it too
    )


class Ball(StrictModel):
    """A closed ball: ``centre`` and ``radius >= 0``."""

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"centre": {"x": 0.0, "y": 0.0}, "radius": 0.1}]}
    )

    centre: Point = Field(description="Centre of the ball.")
    radius: float = Field(
        ge=0.0, le=MAX_LENGTH, description="Radius, >= 0 (0 for an exactly known point)."
    )


class BallRegion(StrictModel):
    """A position region that is one closed ball."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [{"kind": "ball", "centre": {"x": 0.5, "y": 0.0}, "radius": 0.05}]
        }
    )

    kind: Literal["ball"] = Field(description="Tag of the region type.")
    centre: Point = Field(description="Centre of the ball.")
    radius: float = Field(
        ge=0.0, le=MAX_LENGTH, description="Radius, >= 0 (0 for an exactly known point)."
    )


class BallIntersectionRegion(StrictModel):
    """A position region that is the intersection of closed balls (it must not be empty)."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "kind": "ball_intersection",
                    "balls": [
                        {"centre": {"x": 0.0, "y": 0.0}, "radius": 1.0},
                        {"centre": {"x": 1.2, "y": 0.0}, "radius": 0.5},
                    ],
                }
            ]
        }
    )

    kind: Literal["ball_intersection"] = Field(description="Tag of the region type.")
    balls: list[Ball] = Field(min_length=1, description="The balls; their intersection.")


#: One node's position region, a tagged union on ``kind``.
Region = Annotated[BallRegion | BallIntersectionRegion, Field(discriminator="kind")]

#: Validates one region on its own (the batch and regions code paths use it).
REGION: TypeAdapter[Any] = TypeAdapter(Region)
