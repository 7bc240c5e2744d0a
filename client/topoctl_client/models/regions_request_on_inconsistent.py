from enum import StrEnum


class RegionsRequestOnInconsistent(StrEnum):
    FALLBACK = "fallback"
    RAISE = "raise"

    def __str__(self) -> str:
        return str(self.value)
