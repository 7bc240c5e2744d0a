from enum import StrEnum


class OptionsFormulationType0(StrEnum):
    AUTO = "auto"
    CENTER = "center"
    COVERING = "covering"
    LAYERED = "layered"
    LAYERED_PLAIN = "layered_plain"

    def __str__(self) -> str:
        return str(self.value)
