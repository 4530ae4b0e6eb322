"""Warp loaded quietly, and whether the device asked for can run the drape.

Warp's native library prints "Could not find or load the NVIDIA CUDA driver" on every machine
without an NVIDIA driver when it initialises, even for a drape on the CPU, where it means
nothing. :func:`load_warp` initialises Warp with the native stderr captured and passes on every
line but that one; a CUDA drape on such a machine is refused by :func:`device_unavailable`
with a message of d2gc's own.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile

#: native stderr lines that say no more than "this machine has no CUDA": dropped
NO_CUDA_NOISE = ("Could not find or load the NVIDIA CUDA driver",)


_LOADED: list = []  # warp, once it has been initialised here


def load_warp():
    """``warp``, configured to keep quiet and initialised (the capture only on the first call:
    later ones find it initialised and print nothing)."""
    if _LOADED:
        return _LOADED[0]
    import warp as wp

    wp.config.quiet = True
    # warp 1.19 gates its banner and per-module load lines by log level, not quiet
    wp.config.log_level = getattr(wp, "LOG_ERROR", 40)
    with native_stderr_without(NO_CUDA_NOISE):
        wp.init()
    _LOADED.append(wp)
    return wp


def device_unavailable(device: str) -> str | None:
    """Why ``device`` cannot run the drape on this machine, or None when it can (or when Warp
    itself is missing: that is the simulator's diagnostic, not the device's)."""
    if device == "cpu":
        return None
    try:
        wp = load_warp()
    except ImportError:
        return None
    if not wp.is_cuda_available():
        return "Warp finds no CUDA device here (no NVIDIA GPU, or no NVIDIA driver for it)"
    return None


@contextlib.contextmanager
def native_stderr_without(noise: tuple[str, ...]):
    """File descriptor 2 captured while the block runs (native code writes there, not to
    ``sys.stderr``), then written back without the lines containing any of ``noise``."""
    try:
        fd = sys.__stderr__.fileno() if sys.__stderr__ is not None else 2
    except (AttributeError, OSError, ValueError):
        fd = 2
    sys.stderr.flush()
    saved = os.dup(fd)
    with tempfile.TemporaryFile() as captured:
        os.dup2(captured.fileno(), fd)
        try:
            yield
        finally:
            os.dup2(saved, fd)
            os.close(saved)
            captured.seek(0)
            lines = captured.read().decode("utf-8", "replace").splitlines(keepends=True)
            kept = "".join(line for line in lines if not any(n in line for n in noise))
            if kept:
                os.write(fd, kept.encode("utf-8"))
