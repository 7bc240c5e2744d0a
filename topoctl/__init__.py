"""Command-line front end of topoctl (the decision core lives in :mod:`solvers`)."""

__all__: list[str] = []
