from enum import StrEnum


class Status(StrEnum):
    FEASIBLE = "FEASIBLE"
    INFEASIBLE = "INFEASIBLE"
    NO_SOLUTION_FOUND = "NO_SOLUTION_FOUND"
    NUMERICAL_ERROR = "NUMERICAL_ERROR"
    OPTIMAL = "OPTIMAL"

    def __str__(self) -> str:
        return str(self.value)
