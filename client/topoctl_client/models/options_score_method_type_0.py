from enum import StrEnum


class OptionsScoreMethodType0(StrEnum):
    EXACT = "exact"
    MONTECARLO = "montecarlo"

    def __str__(self) -> str:
        return str(self.value)
