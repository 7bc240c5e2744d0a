from enum import StrEnum


class OptionsCentralNodeRuleType0(StrEnum):
    FIXED = "fixed"
    REELECT = "reelect"

    def __str__(self) -> str:
        return str(self.value)
