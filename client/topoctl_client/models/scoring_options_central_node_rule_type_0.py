from enum import StrEnum


class ScoringOptionsCentralNodeRuleType0(StrEnum):
    FIXED = "fixed"
    REELECT = "reelect"

    def __str__(self) -> str:
        return str(self.value)
