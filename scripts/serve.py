#!/usr/bin/env python3
"""A tiny static server for the playground: web/ at /, models/ at /models/.

Usage: serve.py [--port N] [--quiet] [--timeout-s S]. Binds 127.0.0.1 only
and prints the URL.

GET and HEAD only (HEAD answers as GET does, without the body). A path is
served only when every part of it below web/ or models/ is a plain directory
or file: symbolic links are never followed there (and never listed in
models/index.json), so nothing outside those two folders can be reached.
Directories are never listed; one with an index.html serves that (/ is
web/index.html). A request whose head (request line and headers) has not
arrived within --timeout-s seconds is dropped, as is a reader that stalls
that long.
"""
import argparse
import http.server
import io
import json
import mimetypes
import os
import signal
import stat
import sys
import time
import urllib.parse

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WEB = os.path.join(ROOT, "web")
MODELS = os.path.join(ROOT, "models")

# Actors kept for the record beside the committed one (not chosen by the
# selection rule, but worth watching: e.g. one that passes all five terrains).
RECORDS = ("td3-training", "record")

TYPES = {".html": "text/html", ".js": "text/javascript", ".mjs": "text/javascript", ".css": "text/css",
         ".json": "application/json", ".wasm": "application/wasm", ".onnx": "application/octet-stream",
         ".png": "image/png", ".svg": "image/svg+xml", ".csv": "text/csv", ".md": "text/markdown",
         ".txt": "text/plain"}

_DIR = os.O_RDONLY | os.O_DIRECTORY | getattr(os, "O_CLOEXEC", 0)
# O_NONBLOCK: opening a FIFO must not hang the thread (reads of plain files ignore it).
_STEP = os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0)


def open_under(root, parts):
    """Opens root/parts[0]/parts[1]/..., one part at a time relative to the
    last, refusing a symbolic link at every step (so no link, and no link
    swapped in meanwhile, can lead outside root). Returns (fd, stat) of a
    plain file or directory, or None."""
    try:
        fd = os.open(root, _DIR)
    except OSError:
        return None
    try:
        for name in parts:
            if name in ("", ".", "..") or "/" in name or "\0" in name:
                return None
            nfd = os.open(name, _STEP, dir_fd=fd)
            os.close(fd)
            fd = nfd
        st = os.fstat(fd)
        if not (stat.S_ISREG(st.st_mode) or stat.S_ISDIR(st.st_mode)):
            return None
        fd, keep = -1, fd
        return keep, st
    except OSError:
        return None
    finally:
        if fd >= 0:
            os.close(fd)


def is_served_file(root, parts):
    opened = open_under(root, parts)
    if opened is None:
        return False
    os.close(opened[0])
    return stat.S_ISREG(opened[1].st_mode)


def _url_safe(name):
    """Whether the page's fetch(`models/${name}`) comes back to this name
    (no %, ?, #, backslash; valid UTF-8)."""
    if any(c in name for c in "%?#\\"):
        return False
    try:
        name.encode("utf-8")
    except UnicodeEncodeError:  # an undecodable file name (surrogate escapes)
        return False
    return True


def model_names(models=None):
    """The committed actors at the top of models/, then the record actors,
    as paths relative to models/: exactly those that /models/PATH serves."""
    models = MODELS if models is None else models

    def onnx(parts):
        try:
            names = sorted(n for n in os.listdir(os.path.join(models, *parts)) if n.endswith(".onnx"))
        except OSError:
            return []
        return ["/".join((*parts, n)) for n in names
                if _url_safe(n) and is_served_file(models, (*parts, n))]

    return onnx(()) + onnx(RECORDS)


def content_type(name):
    ext = os.path.splitext(name)[1].lower()
    return TYPES.get(ext) or mimetypes.guess_type(name)[0] or "application/octet-stream"


class BadRequest(Exception):
    pass


class _HeadReader(io.RawIOBase):
    """The connection's reading side with one deadline for the whole request
    head: a client that trickles a byte now and then is dropped as surely as
    a silent one (a per-recv timeout alone would keep it)."""

    def __init__(self, sock, seconds):
        super().__init__()
        self.sock, self.end = sock, time.monotonic() + seconds

    def readable(self):
        return True

    def readinto(self, b):
        left = self.end - time.monotonic()
        if left <= 0:
            raise TimeoutError("request head not received in time")
        self.sock.settimeout(left)
        return self.sock.recv_into(b)


class Handler(http.server.BaseHTTPRequestHandler):
    server_version = "sttw-serve"
    # Errors found before the version is read (a garbled request line) get a
    # status line and headers too, not an HTTP/0.9 bare body.
    default_request_version = "HTTP/1.0"

    def setup(self):
        self.timeout = self.server.timeout_s  # per-operation socket timeout
        super().setup()
        self.rfile.close()  # replaced by one with a deadline for the head
        self.rfile = io.BufferedReader(_HeadReader(self.connection, self.timeout))

    def do_GET(self):
        self.respond(with_body=True)

    def do_HEAD(self):
        self.respond(with_body=False)

    def parts(self):
        """The request path as its parts (decoded, empty parts dropped) and
        whether it ends with '/'; BadRequest for anything odd."""
        path = self.path
        if not path.startswith("/"):
            raise BadRequest("the path must start with /")
        path = path.split("?", 1)[0].split("#", 1)[0]
        try:
            path = urllib.parse.unquote(path, errors="strict")
        except UnicodeDecodeError:
            raise BadRequest("the path is not UTF-8") from None
        if "\0" in path:
            raise BadRequest("NUL in the path")
        parts = path.split("/")
        if any(p in (".", "..") for p in parts):
            raise BadRequest("'.' or '..' in the path")
        return [p for p in parts if p], path.endswith("/")

    def respond(self, with_body):
        self.connection.settimeout(self.timeout)  # the head is in: back to the per-operation timeout
        try:
            parts, slash = self.parts()
        except BadRequest as e:
            self.send_error(400, str(e))
            return
        # The page asks which models exist instead of probing (a 404 would
        # be a console error in the browser).
        if parts == ["models", "index.json"]:
            body = json.dumps(model_names(self.server.models)).encode()
            self.send_head(200, "application/json", len(body))
            if with_body:
                self.wfile.write(body)
            return
        root, rel = (self.server.models, parts[1:]) if parts[:1] == ["models"] else (self.server.web, parts)
        opened = open_under(root, rel)
        if opened is not None and stat.S_ISDIR(opened[1].st_mode):
            os.close(opened[0])
            opened, rel = open_under(root, [*rel, "index.html"]), [*rel, "index.html"]
            if opened is not None and not stat.S_ISREG(opened[1].st_mode):
                os.close(opened[0])
                opened = None
            if opened is not None and not slash:  # so that the page's relative URLs resolve
                os.close(opened[0])
                query = self.path.partition("?")[2]
                location = urllib.parse.quote("/" + "/".join(parts) + "/") + ("?" + query if query else "")
                self.send_response(301)
                self.send_header("Location", location)
                self.send_header("Content-Length", "0")
                self.end_headers()
                return
        if opened is None:
            self.send_error(404)
            return
        fd, st = opened
        with os.fdopen(fd, "rb") as f:
            self.send_head(200, content_type(rel[-1]), st.st_size, self.date_time_string(int(st.st_mtime)))
            if with_body:
                while chunk := f.read(1 << 16):
                    self.wfile.write(chunk)

    def send_head(self, code, ctype, length, modified=None):
        self.send_response(code)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(length))
        if modified:
            self.send_header("Last-Modified", modified)
        self.end_headers()

    def end_headers(self):
        self.send_header("Cache-Control", "no-store")
        super().end_headers()

    def log_message(self, fmt, *args):
        if not self.server.quiet:
            super().log_message(fmt, *args)


class Server(http.server.ThreadingHTTPServer):
    allow_reuse_address = True
    daemon_threads = True       # a stuck connection never holds the process up
    block_on_close = False      # nor does closing the server wait for them
    request_queue_size = 1024   # the listen backlog (the kernel caps it at somaxconn)

    def handle_error(self, request, client_address):
        if isinstance(sys.exc_info()[1], OSError):
            return  # the client went away or stalled: nothing to report
        super().handle_error(request, client_address)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--port", type=int, default=8080)
    ap.add_argument("--quiet", action="store_true")
    ap.add_argument("--timeout-s", type=float, default=10.0,
                    help="seconds a connection may take to send its request, or stall a read (default 10)")
    args = ap.parse_args()
    srv = Server(("127.0.0.1", args.port), Handler)
    srv.quiet, srv.timeout_s, srv.web, srv.models = args.quiet, args.timeout_s, WEB, MODELS
    print(f"playground: http://127.0.0.1:{srv.server_address[1]}/", flush=True)

    def stop(*_):
        raise KeyboardInterrupt
    try:
        signal.signal(signal.SIGTERM, stop)  # e.g. the tests' p.kill(): exit as Ctrl-C does
        srv.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        srv.server_close()


if __name__ == "__main__":
    sys.exit(main())
