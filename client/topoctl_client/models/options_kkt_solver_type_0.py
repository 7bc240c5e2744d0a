from enum import StrEnum


class OptionsKktSolverType0(StrEnum):
    FAER = "faer"
    QDLDL = "qdldl"

    def __str__(self) -> str:
        return str(self.value)
