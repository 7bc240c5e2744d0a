"""A loopback HTTP server that answers every POST as a test scripts it (not topoctl)."""

from __future__ import annotations

import http.server
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager

__all__ = ["Answer", "stub_server"]

#: (status, body, extra headers) of one answer.
Answer = tuple[int, bytes, dict[str, str]]


@contextmanager
def stub_server(answer: Callable[[], Answer]) -> Iterator[str]:
    """Serve on 127.0.0.1 (a free port) until the block ends; yield the base URL.

    ``answer`` is called once per POST (from the server's threads) for what to send back;
    the body is JSON unless a ``content-type`` header says otherwise.
    """

    class Handler(http.server.BaseHTTPRequestHandler):
        def do_POST(self) -> None:
            self.rfile.read(int(self.headers.get("content-length", 0)))
            status, body, headers = answer()
            self.send_response(status)
            for name, value in {"content-type": "application/json", **headers}.items():
                self.send_header(name, value)
            self.send_header("content-length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, *args: object) -> None:
            pass

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()
