from enum import StrEnum


class OptionsFormulationType0(StrEnum):
    COVERING = "covering"
    LAYERED = "layered"
    LAYERED_PLAIN = "layered_plain"

    def __str__(self) -> str:
        return str(self.value)
