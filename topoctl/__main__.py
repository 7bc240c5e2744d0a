"""``python -m topoctl`` and the ``topoctl`` command (both call :func:`run`)."""

import sys


def run() -> int:
    """Import the command line and run it; a Ctrl-C during the import is one line too.

    The imports (numpy, CVXPY, numba's cached kernels) take a second or so, and a Ctrl-C
    then printed a traceback of the import machinery instead of ``topoctl: interrupted``.
    """
    try:
        from topoctl.cli import main
    except KeyboardInterrupt:
        return _interrupted()
    except ImportError as exc:  # an extension module interrupted in its initialisation
        if isinstance(exc.__cause__, KeyboardInterrupt):
            return _interrupted()
        raise
    return main()


def _interrupted() -> int:
    print("topoctl: interrupted", file=sys.stderr)
    return 130


if __name__ == "__main__":
    raise SystemExit(run())
