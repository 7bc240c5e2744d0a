from enum import StrEnum


class Limit(StrEnum):
    ITERATION = "ITERATION"
    NONE = "NONE"
    OTHER = "OTHER"
    TIME = "TIME"

    def __str__(self) -> str:
        return str(self.value)
