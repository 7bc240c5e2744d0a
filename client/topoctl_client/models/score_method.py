from enum import StrEnum


class ScoreMethod(StrEnum):
    EXACT = "exact"
    MONTECARLO = "montecarlo"

    def __str__(self) -> str:
        return str(self.value)
