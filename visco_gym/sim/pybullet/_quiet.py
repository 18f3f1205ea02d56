"""Keep PyBullet's C-level prints off the standard streams, and log them instead.

PyBullet writes to the process's file descriptors with C's stdio (its build time to the standard
error on import, ``argv[0]=`` to the standard output on every connection), which Python's
``sys.stdout`` redirections cannot catch. While PyBullet imports or connects, both descriptors
point at a temporary file, C's buffers are flushed, and what it wrote goes to the
``visco_gym.sim.pybullet`` logger: known banners at DEBUG, anything else at WARNING, so no
message of PyBullet's is hidden.
"""

from __future__ import annotations

import contextlib
import ctypes
import logging
import os
import sys
import tempfile

LOGGER = logging.getLogger("visco_gym.sim.pybullet")
BANNERS = ("pybullet build time", "argv[0]=")

try:
    _LIBC = ctypes.CDLL(None)
except OSError:  # pragma: no cover - a platform without a C library to flush
    _LIBC = None


def _flush_c() -> None:
    if _LIBC is not None:
        _LIBC.fflush(None)


def _descriptor(stream, default: int) -> int:
    try:
        return stream.fileno() if stream is not None else default
    except (AttributeError, ValueError, OSError):  # no real stream (an embedded interpreter)
        return default


@contextlib.contextmanager
def quiet():
    """Run a block with the process's standard output and error captured and logged.

    See the module's docstring: PyBullet's banners go to the logger at DEBUG, anything else it
    wrote at WARNING. Python exceptions pass through untouched.
    """
    descriptors = (_descriptor(sys.__stdout__, 1), _descriptor(sys.__stderr__, 2))
    with tempfile.TemporaryFile(mode="w+b") as sink:
        for stream in (sys.stdout, sys.stderr):
            if stream is not None:
                stream.flush()
        _flush_c()
        saved = [os.dup(fd) for fd in descriptors]
        try:
            for fd in descriptors:
                os.dup2(sink.fileno(), fd)
            yield
        finally:
            _flush_c()
            for fd, copy in zip(descriptors, saved, strict=True):
                os.dup2(copy, fd)
                os.close(copy)
        sink.seek(0)
        text = sink.read().decode(errors="replace")
    for line in text.splitlines():
        if line.strip():
            level = logging.DEBUG if line.startswith(BANNERS) else logging.WARNING
            LOGGER.log(level, "pybullet: %s", line)
