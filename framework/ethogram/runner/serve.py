"""``ethogram view RUN_DIR``: the command, and ``--serve``, the page of a run that is still going.

Without ``--serve`` the command writes the self-contained page (:mod:`ethogram.runner.view`).
With it, a small HTTP server answers on 127.0.0.1 only — never on other interfaces, since the
page shows a run directory's contents to whoever connects — with three routes:

* ``/`` the page, built now, marked live: its script polls ``/stamp`` every two seconds;
* ``/stamp`` a string that changes when the run directory gets a trial or a checkpoint
  (:func:`ethogram.runner.view.stamp`);
* ``/data.json`` the page's data, rebuilt when the stamp changed (kept otherwise).

A run that is being written can show a half-appended last line of ``metrics.jsonl`` for an
instant; a rebuild that meets one answers 503 and the page keeps what it shows until its next
poll. The standard library's ``ThreadingHTTPServer`` is enough: one user, a few requests a
second; a web framework would be a dependency for nothing.
"""

from __future__ import annotations

import argparse
import json
import threading
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ethogram.cli import command
from ethogram.errors import UserError
from ethogram.runner import view

if TYPE_CHECKING:
    from ethogram.plugins import PluginManager

__all__ = ["ViewServer", "HOST", "DEFAULT_PORT"]

#: the only interface the server listens on
HOST = "127.0.0.1"
DEFAULT_PORT = 8765


class ViewServer:
    """Serves the live page of ``run_dir`` on ``127.0.0.1:port`` (0: any free port).

    Call :meth:`serve_forever` (blocking) or :meth:`start` (a daemon thread), then
    :meth:`close`.
    """

    def __init__(self, run_dir: str | Path, pm: PluginManager, port: int = DEFAULT_PORT) -> None:
        self.run_dir = Path(run_dir)
        self.pm = pm
        self._lock = threading.Lock()
        self._data: dict[str, Any] | None = None
        self._json = b""
        self._thread: threading.Thread | None = None
        self._cache = view.ViewCache(pm)
        self.data()  # a run directory the page cannot show is an error before serving
        handler = type("Handler", (_Handler,), {"server_view": self})
        try:
            self.httpd = ThreadingHTTPServer((HOST, port), handler)
        except OSError as exc:
            raise UserError(f"--port {port}: cannot listen on {HOST}:{port} ({exc.strerror}); "
                            f"give another --port (0 picks a free one)") from None
        self.httpd.daemon_threads = True

    @property
    def url(self) -> str:
        return f"http://{HOST}:{self.httpd.server_address[1]}/"

    def data(self) -> dict[str, Any]:
        """The page's data, rebuilt when the run directory changed (raises UserError while a
        line is half written)."""
        with self._lock:
            now = view.stamp(self.run_dir)
            if self._data is None or self._data["stamp"] != now:
                self._data = view.run_data(self.run_dir, self.pm, live=True,
                                           cache=self._cache)
                self._json = json.dumps(self._data, separators=(",", ":"),
                                        allow_nan=False).encode()
            return self._data

    def data_json(self) -> bytes:
        self.data()
        return self._json

    def serve_forever(self) -> None:
        self.httpd.serve_forever(poll_interval=0.2)

    def start(self) -> None:
        self._thread = threading.Thread(target=self.serve_forever, daemon=True)
        self._thread.start()

    def close(self) -> None:
        if self._thread is not None:
            self.httpd.shutdown()
            self._thread.join()
        self.httpd.server_close()


class _Handler(BaseHTTPRequestHandler):
    server_view: ViewServer

    def do_GET(self) -> None:  # noqa: N802 (the standard library's name)
        path = self.path.split("?", 1)[0]
        try:
            if path in ("/", "/index.html", "/view.html"):
                body, kind = view.page_html(self.server_view.data()).encode(), "text/html"
            elif path == "/data.json":
                body, kind = self.server_view.data_json(), "application/json"
            elif path == "/stamp":
                body, kind = view.stamp(self.server_view.run_dir).encode(), "text/plain"
            else:
                self.send_error(HTTPStatus.NOT_FOUND, "the page is at /")
                return
        except UserError as exc:  # a line being written: the page asks again later
            self.send_error(HTTPStatus.SERVICE_UNAVAILABLE, str(exc)[:200])
            return
        self.send_response(HTTPStatus.OK)
        self.send_header("Content-Type", f"{kind}; charset=utf-8")
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, format: str, *args: Any) -> None:
        """Quiet: a poll every two seconds is not worth a line."""


# --- the command ------------------------------------------------------------------------------


def _view_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("run_dir", type=Path, metavar="RUN_DIR", help="a directory of 'ethogram run'")
    p.add_argument("--out", type=Path, metavar="FILE.html",
                   help="where to write the page (default RUN_DIR/view.html)")
    p.add_argument("--serve", action="store_true",
                   help=f"serve the page on {HOST} and follow the run as it goes (Ctrl-C stops)")
    p.add_argument("--port", type=int, metavar="N",
                   help=f"with --serve: the port (default {DEFAULT_PORT}; 0 picks a free one)")


@command("view", "one interactive HTML page: playback, ethogram, curves, learned structures",
         _view_args)
def _view(args: argparse.Namespace) -> int:
    from ethogram.runner.commands import plugin_manager

    pm = plugin_manager()
    if not args.serve:
        if args.port is not None:
            raise UserError("--port: only with --serve (the page itself needs no server)")
        out = view.write_view(args.run_dir, args.out, pm)
        size = out.stat().st_size
        print(f"{out} ({size / 1e6:.1f} MB): open it in a browser")
        return 0
    if args.out is not None:
        raise UserError("--out: not with --serve, which writes nothing; serve, or write the "
                        "page with --out")
    if not args.run_dir.is_dir():
        raise UserError(f"{args.run_dir}: no such directory; give a directory written by "
                        f"'ethogram run'")
    port = DEFAULT_PORT if args.port is None else args.port
    if not 0 <= port < 65536:
        raise UserError(f"--port {port}: a port is 0 to 65535")
    server = ViewServer(args.run_dir, pm, port)
    print(f"serving {args.run_dir} at {server.url} (only this machine can connect; Ctrl-C stops)",
          flush=True)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.close()
    return 0
