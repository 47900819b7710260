"""The Meshcat server process, bound to one address: ``python -m wip_pin.viewer.server_process``.

meshcat 0.3.2's own server (``meshcat.servers.zmqserver``) binds its ZMQ
socket to 127.0.0.1 but calls tornado's ``Application.listen(port)`` with
no address, so its HTTP/WebSocket server listens on every interface while
the URL it prints says 127.0.0.1. This module runs the same bridge with two
changes:

* the HTTP/WebSocket server listens on ``--host`` only (127.0.0.1 unless the
  user asked otherwise), and the ZMQ socket, which only our own Python
  process talks to, always listens on 127.0.0.1;
* it answers one more ZMQ request, ``clients``, with the number of browser
  pages connected (meshcat's own ``wait`` request blocks every later
  command), and it exits by itself within :data:`PARENT_POLL_PERIOD` once the
  process that started it is gone (a parent killed with SIGKILL cannot stop
  its server).

It prints ``zmq_url=...`` and ``web_url=...`` on standard output once both
sockets listen, like meshcat's server, then serves until SIGTERM.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from pathlib import Path

import tornado.ioloop
import tornado.web
from meshcat.servers.zmqserver import VIEWER_HTML, VIEWER_ROOT, ZMQWebSocketBridge
from tornado.routing import PathMatches, Rule

from wip_pin.viewer.hud import OVERLAY_SCRIPT

#: How often the server checks that its parent process is still alive [ms].
PARENT_POLL_PERIOD = 500

#: Address of the ZMQ command socket (only our own process connects to it).
ZMQ_HOST = "127.0.0.1"

#: ZMQ request answered with the number of connected browser pages.
CLIENTS_REQUEST = b"clients"


def url_host(host: str) -> str:
    """``host`` as written in a URL (IPv6 literals in brackets)."""
    return f"[{host}]" if ":" in host and not host.startswith("[") else host


class OverlayPageHandler(tornado.web.RequestHandler):
    """meshcat's index.html with :data:`wip_pin.viewer.hud.OVERLAY_SCRIPT` added (never cached)."""

    def get(self, _name=None):
        """The page."""
        page = (Path(VIEWER_ROOT) / VIEWER_HTML).read_text(encoding="utf-8")
        page = page.replace("</body>", f"<script>\n{OVERLAY_SCRIPT}\n</script>\n</body>", 1)
        self.set_header("Cache-Control", "no-store")
        self.set_header("Content-Type", "text/html; charset=utf-8")
        self.write(page)


class BoundBridge(ZMQWebSocketBridge):
    """meshcat's ZMQ/WebSocket bridge with its HTTP server listening on ``http_host`` only.

    Args:
        http_host: Address the HTTP/WebSocket server listens on.
        port: HTTP port, or None for the first free one from 7000.
        display_host: Host written in the URL (``http_host`` unless that is a
            wildcard address).
    """

    def __init__(self, http_host: str, port: int | None, display_host: str):
        self._http_host = http_host
        super().__init__(host=ZMQ_HOST, port=port)
        self.web_url = f"http://{url_host(display_host)}:{self.fileserver_port}/static/"

    def make_app(self):
        """The tornado application, whose ``listen`` binds ``http_host`` only, and whose page has the overlay."""
        app = super().make_app()
        # meshcat's page with the replay's caption and heads-up display (wip_pin.viewer.hud), before its
        # static files: the first matching rule serves a request
        app.wildcard_router.rules.insert(0, Rule(PathMatches(r"/static/(index\.html)?"), OverlayPageHandler))
        unbound_listen = app.listen
        host = self._http_host

        def listen(port, **kwargs):
            return unbound_listen(port, address=host, **kwargs)

        app.listen = listen
        return app

    def handle_zmq(self, frames):
        """Answer meshcat's requests, plus ``clients``: the number of connected pages."""
        if frames[0] == CLIENTS_REQUEST:
            self.zmq_socket.send(str(len(self.websocket_pool)).encode("ascii"))
            return
        super().handle_zmq(frames)


def main(argv: list[str] | None = None) -> int:
    """Run the server until SIGTERM, or until the parent process is gone."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--host", default="127.0.0.1", help="address of the HTTP/WebSocket server")
    parser.add_argument("--display-host", default=None, help="host written in the URL")
    parser.add_argument("--port", type=int, default=None, help="HTTP port (default: first free from 7000)")
    parser.add_argument("--parent-pid", type=int, default=None, help="exit when this process is gone")
    args = parser.parse_args(argv)

    # SIGTERM keeps its default action (the kernel closes the sockets); Ctrl-C
    # in the terminal is for the parent, which then stops us explicitly.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        bridge = BoundBridge(args.host, args.port, args.display_host or args.host)
    except OSError as exc:
        print(f"error=cannot listen on {args.host} port {args.port}: {exc.strerror or exc}", flush=True)
        return 1
    if args.parent_pid is not None:
        parent = args.parent_pid

        def check_parent() -> None:
            if os.getppid() != parent:
                bridge.ioloop.stop()

        tornado.ioloop.PeriodicCallback(check_parent, PARENT_POLL_PERIOD).start()
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    bridge.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
