from enum import StrEnum


class Reading(StrEnum):
    INTERVAL = "interval"
    UNIFORM = "uniform"

    def __str__(self) -> str:
        return str(self.value)
