"""``tampbt view``: replay a recorded run in the browser page, or take a picture of it."""

from __future__ import annotations

import argparse
import socket
import time
from pathlib import Path

from tampbt.cli.common import non_negative_float
from tampbt.errors import UsageError

VIEW_HELP = """\
Replays a run recorded by `tampbt run --record RUN_DIR` in the page of `tampbt run
--view`: the 3D scene as it was, the running step's planned path, the behavior tree with
its node statuses, the event log, and a timeline slider (with play and speed). The page
is served on PORT (default 8080) until Ctrl-C.

With --screenshot the page is rendered once in headless Chromium (Debian's chromium and
chromium-driver) at simulated time --at and written as a PNG; nothing stays served.

examples:
  tampbt view out/run                       # then open http://localhost:8080
  tampbt view out/run --screenshot replay.png --at 12.5 --size 1600x900
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``view``."""
    parser = subparsers.add_parser("view", help="replay a recorded run in the browser",
                                   description=VIEW_HELP,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", metavar="RUN_DIR")
    parser.add_argument("--port", type=_port, default=8080, help="port to serve on "
                        "(default 8080)")
    parser.add_argument("--screenshot", metavar="OUT.png", default=None,
                        help="write a PNG of the page instead of serving it")
    parser.add_argument("--at", type=non_negative_float, default=None, metavar="T",
                        help="simulated time to show, s (default: the end for a "
                        "screenshot, the start otherwise)")
    parser.add_argument("--size", type=_size, default=(1280, 800), metavar="WxH",
                        help="screenshot size in pixels (default 1280x800)")
    parser.set_defaults(handler=view)


def _port(text: str) -> int:
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a port number") from None
    if not 1 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"port {port} is outside 1..65535")
    return port


def _size(text: str) -> tuple[int, int]:
    width, sep, height = text.lower().partition("x")
    try:
        size = (int(width), int(height)) if sep else None
    except ValueError:
        size = None
    if size is None or not (64 <= size[0] <= 8192 and 64 <= size[1] <= 8192):
        raise argparse.ArgumentTypeError(f"{text!r} is not a size like 1280x800 "
                                         "(64..8192 each)")
    return size


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def view(args: argparse.Namespace) -> int:
    """Handler of ``tampbt view``."""
    from tampbt.view.page import start_server, stop_server
    from tampbt.view.replay import ReplayView, load_recording

    recording = load_recording(args.run_dir)
    at = args.at
    if at is not None and at > recording.end + 1e-9:
        raise UsageError(f"--at {at:g} is after the end of the run ({recording.end:.2f} s)",
                         hint=f"pick a time from 0 to {recording.end:.2f}")
    if args.screenshot is not None:
        from tampbt.view.screenshot import page_screenshot

        out = Path(args.screenshot)
        if out.suffix.lower() != ".png":
            raise UsageError(f"the screenshot {out} is not a .png file",
                             hint="name it OUT.png")
        port = _free_port()
        server = start_server(port)
        replay = ReplayView(server, recording, at=recording.end if at is None else at)
        try:
            page_screenshot(f"http://localhost:{port}", out, width=args.size[0],
                            height=args.size[1], wait_s=45.0)
        finally:
            replay.close()
            stop_server(server)
        print(f"wrote {out} (t = {recording.end if at is None else at:.2f} s)")
        return 0
    server = start_server(args.port)
    replay = ReplayView(server, recording, at=at or 0.0)
    print(f"view: http://localhost:{args.port} (replay of {recording.run_dir}, "
          f"{recording.end:.1f} s; Ctrl-C to end)", flush=True)
    try:
        while True:  # until Ctrl-C: `interrupted`, exit 130, as for every command
            time.sleep(1.0)
    finally:
        replay.close()
        stop_server(server)
