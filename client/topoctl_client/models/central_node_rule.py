from enum import StrEnum


class CentralNodeRule(StrEnum):
    FIXED = "fixed"
    REELECT = "reelect"

    def __str__(self) -> str:
        return str(self.value)
