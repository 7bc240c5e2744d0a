from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar

from attrs import define as _attrs_define

T = TypeVar("T", bound="EstimatorConstants")


@_attrs_define
class EstimatorConstants:
    """Constants of the estimator (Assumption 1, the medium and the radius).

    Attributes:
        communication_radius (float): Communication radius R, > 0.
        disturbance_bound (float): Disturbance bound d_M, >= 0.
        gain (float): Feedback gain lambda of Assumption 1, > 1/2.
        signal_speed (float): Speed v of the communication medium, > 0.
    """

    communication_radius: float
    disturbance_bound: float
    gain: float
    signal_speed: float

    def to_dict(self) -> dict[str, Any]:
        communication_radius = self.communication_radius

        disturbance_bound = self.disturbance_bound

        gain = self.gain

        signal_speed = self.signal_speed

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "communication_radius": communication_radius,
                "disturbance_bound": disturbance_bound,
                "gain": gain,
                "signal_speed": signal_speed,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        communication_radius = d.pop("communication_radius")

        disturbance_bound = d.pop("disturbance_bound")

        gain = d.pop("gain")

        signal_speed = d.pop("signal_speed")

        estimator_constants = cls(
            communication_radius=communication_radius,
            disturbance_bound=disturbance_bound,
            gain=gain,
            signal_speed=signal_speed,
        )

        return estimator_constants
