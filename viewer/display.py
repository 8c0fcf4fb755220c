"""Finding a display for the Open3D window, or rendering without one.

The legacy Open3D window draws with OpenGL through GLFW on an X display.
Without a display, this Open3D build falls back by itself to EGL offscreen
rendering (Mesa's software renderer), good for screenshots only: a window
that nobody can see would never close. A failed window cannot be retried in
the same process (GLFW stays broken, a later capture crashes), so the way to
draw is chosen before the first window: the user's display if it answers,
else a private Xvfb when installed, else EGL offscreen.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import logging
import os
import shutil
import subprocess
import tempfile
from typing import Iterator

from pcseg.errors import PcsegError

__all__ = ["DisplayError", "has_display", "display_answers", "virtual_display", "display_for"]

log = logging.getLogger(__name__)


class DisplayError(PcsegError):
    """No screen to open a window on (and none could be made)."""


def has_display(environ: dict | None = None) -> bool:
    """Whether a display is named in the environment (``DISPLAY`` or ``WAYLAND_DISPLAY``)."""
    environ = os.environ if environ is None else environ
    return bool(environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY"))


def display_answers(name: str | None = None) -> bool:
    """Whether the X display ``name`` (default ``$DISPLAY``) accepts a connection.

    True when it cannot be checked (no libX11 to ask, or a Wayland session).
    """
    if name is None and not os.environ.get("DISPLAY"):
        return bool(os.environ.get("WAYLAND_DISPLAY"))
    library = ctypes.util.find_library("X11")
    if library is None:
        return True
    try:
        xlib = ctypes.CDLL(library)
    except OSError:
        return True
    xlib.XOpenDisplay.restype = ctypes.c_void_p
    xlib.XOpenDisplay.argtypes = [ctypes.c_char_p]
    xlib.XCloseDisplay.argtypes = [ctypes.c_void_p]
    handle = xlib.XOpenDisplay(name.encode() if name else None)
    if not handle:
        return False
    xlib.XCloseDisplay(handle)
    return True


@contextlib.contextmanager
def virtual_display(width: int = 1920, height: int = 1200, timeout: float = 10.0) -> Iterator[str]:
    """Run a private Xvfb for the duration of the block and point ``DISPLAY`` at it.

    Yields
    ------
    display : str
        The display name, e.g. ``":5"``.

    Raises
    ------
    DisplayError
        Xvfb is not installed or did not start.
    """
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        raise DisplayError(
            "no display (DISPLAY is not set) and Xvfb is not installed to make one; "
            "install xvfb (apt-get install xvfb) or run on a desktop"
        )
    read_fd, write_fd = os.pipe()
    cmd = [
        xvfb,
        "-displayfd",
        str(write_fd),
        "-screen",
        "0",
        f"{width}x{height}x24",
        "-nolisten",
        "tcp",
        "-noreset",
    ]
    proc = subprocess.Popen(
        cmd, pass_fds=(write_fd,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    os.close(write_fd)
    try:
        number = _read_display_number(read_fd, proc, timeout)
    finally:
        os.close(read_fd)
    display = f":{number}"
    log.info("no DISPLAY: started a virtual display (Xvfb %s) for the window", display)
    previous = os.environ.get("DISPLAY")
    os.environ["DISPLAY"] = display
    try:
        yield display
    finally:
        if previous is None:
            os.environ.pop("DISPLAY", None)
        else:
            os.environ["DISPLAY"] = previous
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def _read_display_number(fd: int, proc: subprocess.Popen, timeout: float) -> int:
    import select

    data = b""
    while not data.endswith(b"\n"):
        ready, _, _ = select.select([fd], [], [], timeout)
        chunk = os.read(fd, 64) if ready else b""
        if not chunk:
            proc.kill()
            proc.wait()
            raise DisplayError("no display (DISPLAY is not set) and Xvfb did not start")
        data += chunk
    return int(data.strip())


@contextlib.contextmanager
def display_for(offscreen: bool, what: str = "pcseg view", hint: str = "") -> Iterator[str]:
    """A way to draw: the user's display, a private Xvfb, or EGL offscreen.

    Parameters
    ----------
    offscreen : bool
        Nobody looks at the window (a screenshot): without a display, start
        a private Xvfb, or let Open3D render offscreen through EGL when Xvfb
        is not installed.
    what : str
        The command, for the error message.
    hint : str
        Advice appended to the no-display message.

    Yields
    ------
    display : str
        The X display name, or ``"egl"``.

    Raises
    ------
    DisplayError
        No usable display for an interactive window.
    """
    with _runtime_dir():
        with _choose_display(offscreen, what, hint) as display:
            yield display


@contextlib.contextmanager
def _runtime_dir() -> Iterator[None]:
    """A private ``XDG_RUNTIME_DIR`` while drawing, when the session has none.

    GLFW asks libwayland for a Wayland display first, and libwayland prints
    an error line on stderr when ``XDG_RUNTIME_DIR`` is unset (as on CI and
    over ssh); an empty private directory keeps that probe quiet.
    """
    if os.environ.get("XDG_RUNTIME_DIR"):
        yield
        return
    with tempfile.TemporaryDirectory(prefix="pcseg-xdg-") as folder:
        os.chmod(folder, 0o700)
        os.environ["XDG_RUNTIME_DIR"] = folder
        try:
            yield
        finally:
            os.environ.pop("XDG_RUNTIME_DIR", None)


@contextlib.contextmanager
def _choose_display(offscreen: bool, what: str, hint: str) -> Iterator[str]:
    name = os.environ.get("DISPLAY", "")
    if has_display() and display_answers():
        yield name or os.environ.get("WAYLAND_DISPLAY", "")
        return
    if not offscreen:
        if name:
            raise DisplayError(
                f"cannot open display {name!r} for the {what} window "
                "(is the X server running, and may this user connect to it?)"
            )
        raise DisplayError(
            f"no display: {what} opens a window but DISPLAY is not set "
            f"(run it on a desktop or over ssh -X{hint})"
        )
    if name:
        log.warning("display %r does not answer; rendering without it", name)
    if shutil.which("Xvfb") is not None:
        with virtual_display() as display:
            yield display
        return
    log.info("no display and no Xvfb: rendering offscreen through EGL")
    previous = os.environ.pop("DISPLAY", None)
    try:
        yield "egl"
    finally:
        if previous is not None:
            os.environ["DISPLAY"] = previous
