from enum import StrEnum


class Formulation(StrEnum):
    AUTO = "auto"
    CENTER = "center"
    CENTER_SPLIT = "center_split"
    COVERING = "covering"
    LAYERED = "layered"
    LAYERED_PLAIN = "layered_plain"

    def __str__(self) -> str:
        return str(self.value)
