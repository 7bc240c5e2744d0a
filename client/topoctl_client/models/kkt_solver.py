from enum import StrEnum


class KktSolver(StrEnum):
    FAER = "faer"
    QDLDL = "qdldl"

    def __str__(self) -> str:
        return str(self.value)
