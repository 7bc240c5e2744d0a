from enum import StrEnum


class LpSources(StrEnum):
    ALL = "all"
    AUTO = "auto"
    GENERATE = "generate"

    def __str__(self) -> str:
        return str(self.value)
