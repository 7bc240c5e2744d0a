"""topoctl's HTTP service (FastAPI), versioned under ``/v1``.

``service.main:app`` is the application (``create_app(settings)`` builds one for other
settings); :mod:`service.config` reads the ``TOPOCTL_*`` settings; :mod:`service.schemas`
holds every request and response model; :mod:`service.pool` runs the solves in a bounded
pool of worker processes with hard deadlines; :mod:`service.tasks` are the functions the
workers run. The decision core (:mod:`solvers`) never imports this package.
"""

__all__: list[str] = []
