from enum import StrEnum


class CandidateOrder(StrEnum):
    COST = "cost"
    PAPER = "paper"

    def __str__(self) -> str:
        return str(self.value)
