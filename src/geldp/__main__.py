"""The ``geldp`` command (``python -m geldp`` too): signals are taken in hand on the first line.

Until :func:`geldp.cli.main` has installed its own handlers, SIGINT, SIGTERM and SIGHUP are only
recorded here, so a Ctrl-C while the interpreter imports the engine ends in one line and the
exit status 128 + N (``geldp.cli``), never in a traceback from the middle of an import. A
signal that the parent ignores (``nohup``) stays ignored.
"""

import gc
import signal

RECEIVED: list[int] = []  # the signals that arrived before the command took them over


def _record(signum, frame):
    RECEIVED.append(signum)


for _name in ("SIGINT", "SIGTERM", "SIGHUP"):
    _sig = getattr(signal, _name, None)
    if _sig is not None and signal.getsignal(_sig) is not signal.SIG_IGN:
        signal.signal(_sig, _record)


def main() -> int:
    from .cli import main as cli_main

    try:
        return cli_main(received=RECEIVED)
    finally:
        # the process exits next: the interpreter's last collections skip what is alive now (the
        # engine's modules: numba, scipy, h5py), ~0.1-0.2 s of a `geldp simulate`
        gc.freeze()


if __name__ == "__main__":
    raise SystemExit(main())
