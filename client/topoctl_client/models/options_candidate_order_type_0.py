from enum import StrEnum


class OptionsCandidateOrderType0(StrEnum):
    COST = "cost"
    PAPER = "paper"

    def __str__(self) -> str:
        return str(self.value)
