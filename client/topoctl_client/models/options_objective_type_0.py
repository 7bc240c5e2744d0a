from enum import StrEnum


class OptionsObjectiveType0(StrEnum):
    COST = "cost"
    KEEP_MOST = "keep_most"

    def __str__(self) -> str:
        return str(self.value)
