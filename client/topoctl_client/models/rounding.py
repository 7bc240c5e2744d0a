from enum import StrEnum


class Rounding(StrEnum):
    BASIC = "basic"
    MANY = "many"

    def __str__(self) -> str:
        return str(self.value)
