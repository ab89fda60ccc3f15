"""``inwheel gui``: the design studio in the browser (docs/gui.md).

The web stack (Starlette, uvicorn) is imported only when the command runs, so that
``inwheel --help`` stays fast.
"""

from __future__ import annotations

import argparse
import errno
import socket
import sys
import threading
from pathlib import Path
from typing import Any

from inwheel.errors import InputError, MissingDependencyError

LOOPBACK = ("127.0.0.1", "localhost", "::1")


def register(sub: Any) -> None:
    p = sub.add_parser(
        "gui", help="the design studio in the browser: drag a parameter, see the wheel deform",
        description="Start a local web server on this folder and open the page: the design "
                    "view (every field, the wheel deformed and coloured by stress, re-analysed "
                    "as you drag), the optimize view (runs are this folder's run stores, the "
                    "same as 'inwheel optimize'), the Castigliano spring view and the compare "
                    "view. The server reads and writes only inside the current folder. "
                    "Ctrl-C stops it. See docs/gui.md.")
    p.add_argument("design", nargs="?", help="a design file in the current folder to open")
    p.add_argument("--port", type=int, default=8765,
                   help="port to listen on (default 8765; 0: any free port)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to bind (default 127.0.0.1: this machine only)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser")
    p.set_defaults(func=cmd_gui)


def bind(host: str, port: int) -> socket.socket:
    """A listening socket on ``host:port``; a port in use is one line naming it."""
    if not 0 <= port <= 65535:
        raise InputError(f"must be between 0 and 65535, got {port}", "--port")
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as exc:
        sock.close()
        if exc.errno == errno.EADDRINUSE:
            raise InputError(f"port {port} on {host} is in use; choose another with --port "
                             "(or --port 0 for any free one)", "--port") from None
        raise InputError(f"cannot listen on {host}:{port}: {exc.strerror or exc}",
                         "--host") from None
    sock.listen(64)
    sock.set_inheritable(False)
    return sock


def cmd_gui(args: argparse.Namespace) -> int:
    root = Path.cwd().resolve()
    initial = None
    if args.design:
        from inwheel.gui.server import safe_path

        path = Path(args.design)
        if path.is_absolute() or path.parent != Path("."):
            resolved = path.resolve()
            if resolved.parent != root:
                raise InputError(f"{args.design}: the GUI serves the current folder; start it "
                                 "in the design's folder", "DESIGN")
            path = Path(resolved.name)
        safe_path(root, path.name, (".toml",), "DESIGN")
        if not (root / path.name).is_file():
            raise InputError(f"no such design file: {args.design}", "DESIGN")
        initial = path.name
    try:
        import uvicorn

        from inwheel.gui.server import make_app, warm_up
    except ImportError as exc:
        raise MissingDependencyError(f"the GUI needs {exc.name}: pip install 'inwheel[gui]'"
                                     ) from None
    sock = bind(args.host, args.port)
    host, port = sock.getsockname()[:2]
    shown = f"[{host}]" if ":" in host else host
    url = f"http://{shown}:{port}/"
    if args.host not in LOOPBACK:
        print(f"inwheel gui: warning: listening on {args.host}, reachable from other "
              "machines; the page can write into this folder", file=sys.stderr)
    app = make_app(root, initial)
    config = uvicorn.Config(app, log_level="warning", lifespan="on", access_log=False)
    server = uvicorn.Server(config)
    threading.Thread(target=warm_up, daemon=True).start()
    print(f"inwheel gui: serving {root.name}/ at {url} (Ctrl-C stops)", flush=True)
    if not args.no_browser:
        import webbrowser

        threading.Timer(0.5, webbrowser.open, args=(url,)).start()
    try:
        server.run(sockets=[sock])
    except KeyboardInterrupt:
        pass
    finally:
        sock.close()
    print("inwheel gui: stopped", flush=True)
    return 0
