from enum import StrEnum


class Objective(StrEnum):
    COST = "cost"
    KEEP_MOST = "keep_most"

    def __str__(self) -> str:
        return str(self.value)
