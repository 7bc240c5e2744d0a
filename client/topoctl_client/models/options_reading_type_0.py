from enum import StrEnum


class OptionsReadingType0(StrEnum):
    INTERVAL = "interval"
    UNIFORM = "uniform"

    def __str__(self) -> str:
        return str(self.value)
