from enum import StrEnum


class BudgetRule(StrEnum):
    FINAL = "final"
    PAPER = "paper"

    def __str__(self) -> str:
        return str(self.value)
