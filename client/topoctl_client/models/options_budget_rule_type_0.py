from enum import StrEnum


class OptionsBudgetRuleType0(StrEnum):
    FINAL = "final"
    PAPER = "paper"

    def __str__(self) -> str:
        return str(self.value)
