from enum import StrEnum


class Formulation(StrEnum):
    AUTO = "auto"
    CENTER = "center"
    COVERING = "covering"
    LAYERED = "layered"
    LAYERED_PLAIN = "layered_plain"

    def __str__(self) -> str:
        return str(self.value)
