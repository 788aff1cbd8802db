"""Tests for scripts/serve.py, the playground's static server.

    python3 -m unittest tests/test_serve.py

Stdlib only. The server runs as a subprocess (port 0, the URL read from its
first line of output, as tests/lib.mjs does) on a copy of itself placed in a
temporary tree (scripts/, web/, models/, and files outside them that must
never be served), so that symbolic links and the like can be set up without
touching the repository; one test also reads the real models/ (read-only).
"""
import json
import os
import re
import select
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import unittest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SERVE = os.path.join(REPO, "scripts", "serve.py")
URL_LINE = re.compile(r"playground: http://127\.0\.0\.1:(\d+)/\n")
SECRET = b"SECRET-OUTSIDE-THE-SERVED-FOLDERS"

FILES = {  # path in the tree -> bytes
    "Cargo.toml": SECRET + b" (Cargo.toml)",
    "outside/secret.txt": SECRET + b" (secret.txt)",
    "outside/secret.onnx": SECRET + b" (secret.onnx)",
    "outside/x.onnx": SECRET + b" (x.onnx)",
    "web/index.html": b"<!doctype html><title>page</title><script type=module src=app.js></script>",
    "web/app.js": b"import init from './pkg/sttw.js';\n",
    "web/style.css": b"body { margin: 0 }\n",
    "web/data.json": b"{\"a\": 1}\n",
    "web/pic.png": b"\x89PNG\r\n\x1a\n" + bytes(range(256)),
    "web/pkg/sttw.js": b"export default function init() {}\n",
    "web/pkg/sttw_bg.wasm": b"\0asm\1\0\0\0" + bytes(5000),
    "web/sub/index.html": b"<!doctype html><title>sub</title>",
    "models/td3_actor.onnx": b"onnx-committed" + bytes(100),
    "models/td3_actor.json": b"{\"note\": \"committed\"}",
    "models/td3-training/record/a.onnx": b"onnx-record-a",
    "models/td3-training/record/a.json": b"{\"note\": \"a\"}",
}
LINKS = {  # symbolic link in the tree -> its target
    "web/leak.txt": "../outside/secret.txt",
    "web/linked": "../outside",
    "models/evil.onnx": "../outside/secret.onnx",
    "models/alias.onnx": "td3_actor.onnx",  # inside models/, still not followed
    "models/linked": "../outside",
    "models/td3-training/record/evil.onnx": "../../../outside/secret.onnx",
}
SERVED = ["td3_actor.onnx", "td3-training/record/a.onnx"]  # what index.json must list


def start(script, *args):
    """Starts script on port 0; returns (process, port, stderr file path)."""
    err = tempfile.NamedTemporaryFile("w+b", prefix="serve-stderr-", delete=False)
    proc = subprocess.Popen([sys.executable, script, "--port", "0", "--quiet", *args],
                            stdout=subprocess.PIPE, stderr=err, text=True)
    err.close()
    ready, _, _ = select.select([proc.stdout], [], [], 10)
    line = proc.stdout.readline() if ready else ""
    m = URL_LINE.fullmatch(line)
    if not m:
        proc.kill()
        proc.wait()
        raise AssertionError(f"unexpected first line {line!r}; stderr: {open(err.name, 'rb').read()[-2000:]!r}")
    return proc, int(m.group(1)), err.name


def stop(proc):
    if proc.poll() is None:
        proc.kill()
    proc.wait()
    proc.stdout.close()


def connect(port, timeout=5.0):
    return socket.create_connection(("127.0.0.1", port), timeout=timeout)


def read_all(sock):
    data = b""
    try:
        while chunk := sock.recv(65536):
            data += chunk
    except ConnectionResetError:
        pass
    return data


def parse(data):
    """(status or None, {header: value} lower-cased names, body)."""
    head, _, body = data.partition(b"\r\n\r\n")
    lines = head.decode("iso-8859-1").split("\r\n")
    m = re.match(r"HTTP/1\.[01] (\d{3}) ", lines[0] + " ")
    if not m:
        return None, {}, data
    headers = {}
    for line in lines[1:]:
        name, _, value = line.partition(":")
        headers[name.strip().lower()] = value.strip()
    return int(m.group(1)), headers, body


def raw(port, request, timeout=5.0):
    """Sends request (bytes) on a new connection; (status, headers, body)."""
    with connect(port, timeout) as s:
        s.sendall(request)
        return parse(read_all(s))


def get(port, path, method="GET"):
    req = f"{method} ".encode() + (path if isinstance(path, bytes) else path.encode("latin-1"))
    return raw(port, req + b" HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n")


class Serve(unittest.TestCase):
    TIMEOUT_S = 1

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="sttw-serve-test-")
        os.makedirs(os.path.join(cls.tmp, "scripts"))
        shutil.copy(SERVE, os.path.join(cls.tmp, "scripts", "serve.py"))
        for path, data in FILES.items():
            full = os.path.join(cls.tmp, path)
            os.makedirs(os.path.dirname(full), exist_ok=True)
            with open(full, "wb") as f:
                f.write(data)
        for path, target in LINKS.items():
            os.symlink(target, os.path.join(cls.tmp, path))
        cls.proc, cls.port, cls.stderr = start(os.path.join(cls.tmp, "scripts", "serve.py"),
                                               "--timeout-s", str(cls.TIMEOUT_S))

    @classmethod
    def tearDownClass(cls):
        stop(cls.proc)
        os.unlink(cls.stderr)
        shutil.rmtree(cls.tmp)

    def setUp(self):
        self.err_at = os.path.getsize(self.stderr)

    def tearDown(self):
        with open(self.stderr, "rb") as f:
            f.seek(self.err_at)
            new = f.read()
        if b"Traceback" in new:
            self.fail(f"the server printed a traceback:\n{new[-2000:].decode(errors='replace')}")
        self.assertIsNone(self.proc.poll(), "the server exited")

    # ---- what the page relies on ----

    def test_page_files_and_content_types(self):
        status, headers, body = get(self.port, "/")
        self.assertEqual(status, 200)
        self.assertEqual(body, FILES["web/index.html"])
        self.assertTrue(headers["content-type"].startswith("text/html"))
        self.assertEqual(headers["cache-control"], "no-store")
        for path, file, ctype in [
                ("/app.js", "web/app.js", "text/javascript"), ("/style.css", "web/style.css", "text/css"),
                ("/data.json", "web/data.json", "application/json"), ("/pic.png", "web/pic.png", "image/png"),
                ("/pkg/sttw.js", "web/pkg/sttw.js", "text/javascript"),
                ("/pkg/sttw_bg.wasm", "web/pkg/sttw_bg.wasm", "application/wasm"),
                ("/index.html", "web/index.html", "text/html"), ("/app.js?v=1", "web/app.js", "text/javascript"),
                ("/models/td3_actor.onnx", "models/td3_actor.onnx", "application/octet-stream"),
                ("/models/td3_actor.json", "models/td3_actor.json", "application/json"),
                ("/models/td3-training/record/a.onnx", "models/td3-training/record/a.onnx", "application/octet-stream"),
                ("/models/index.json", None, "application/json")]:
            with self.subTest(path=path):
                status, headers, body = get(self.port, path)
                self.assertEqual(status, 200)
                self.assertEqual(headers["content-type"].split(";")[0], ctype)
                self.assertEqual(int(headers["content-length"]), len(body))
                if file:
                    self.assertEqual(body, FILES[file])

    # ---- 1. NUL in the path ----

    def test_nul_in_path_is_400(self):
        for method in ("GET", "HEAD"):
            for path in ["/models/%00x", "/%00", "/models/td3_actor.onnx%00.json", "/pkg/%00/x",
                         b"/models/\x00x", b"/\x00"]:
                with self.subTest(method=method, path=path):
                    status, _, _ = get(self.port, path, method)
                    self.assertEqual(status, 400)

    # ---- 2. HEAD answers as GET, without the body ----

    def test_head_matches_get(self):
        for path in ["/", "/app.js", "/pkg/sttw_bg.wasm", "/models/index.json", "/models/td3_actor.onnx",
                     "/models/td3-training/record/a.onnx", "/sub", "/sub/", "/nope", "/models/nope.onnx",
                     "/models/evil.onnx", "/pkg/", "/models/%00"]:
            with self.subTest(path=path):
                g_status, g_headers, g_body = get(self.port, path, "GET")
                h_status, h_headers, h_body = get(self.port, path, "HEAD")
                self.assertIsNotNone(h_status)
                self.assertEqual(h_status, g_status)
                g_headers.pop("date", None)
                h_headers.pop("date", None)
                self.assertEqual(h_headers, g_headers)
                self.assertEqual(h_body, b"")
                self.assertEqual(int(g_headers["content-length"]), len(g_body))

    # ---- 3. no directory listings ----

    def test_directories_are_not_listed(self):
        for path in ["/pkg/", "/pkg", "/models/", "/models", "/models/td3-training/",
                     "/models/td3-training/record/", "/models/td3-training/record", "/linked/", "/models/linked/"]:
            with self.subTest(path=path):
                status, headers, body = get(self.port, path)
                self.assertIn(status, (403, 404))
                for name in (b"sttw_bg.wasm", b"td3_actor", b"a.onnx", b"record", b"secret", b"Directory listing"):
                    self.assertNotIn(name, body)
        # A directory with an index.html serves it (after a redirect to the slash form).
        status, headers, _ = get(self.port, "/sub")
        self.assertEqual((status, headers.get("location")), (301, "/sub/"))
        status, _, body = get(self.port, "/sub/")
        self.assertEqual((status, body), (200, FILES["web/sub/index.html"]))

    # ---- 4. index.json lists exactly what is served; links are not followed ----

    def test_index_json_lists_only_what_is_served(self):
        status, headers, body = get(self.port, "/models/index.json")
        self.assertEqual(status, 200)
        names = json.loads(body)
        for name in names:
            with self.subTest(name=name):
                status, _, data = get(self.port, "/models/" + name)
                self.assertEqual(status, 200)
                self.assertNotIn(SECRET, data)
        self.assertEqual(names, SERVED)

    def test_symbolic_links_are_not_followed(self):
        for path in ["/leak.txt", "/linked/secret.txt", "/models/evil.onnx", "/models/alias.onnx",
                     "/models/linked/x.onnx", "/models/td3-training/record/evil.onnx"]:
            with self.subTest(path=path):
                status, _, body = get(self.port, path)
                self.assertEqual(status, 404)
                self.assertNotIn(SECRET, body)

    # ---- traversal ----

    def test_traversal_is_refused(self):
        for path in ["/models/../Cargo.toml", "/../Cargo.toml", "/%2e%2e/Cargo.toml", "/%2E%2E/Cargo.toml",
                     "/models/%2e%2e/Cargo.toml", "/models/..%2fCargo.toml", "/..%2fCargo.toml",
                     "/%2e%2e%2fCargo.toml", "/pkg/../../Cargo.toml", "/models/%2e%2e%2f%2e%2e%2fCargo.toml",
                     "/models/td3-training/../../Cargo.toml", "/./../outside/secret.txt",
                     "/..%5cCargo.toml", "//Cargo.toml", "/models//../Cargo.toml",
                     "http://127.0.0.1/../Cargo.toml", "../Cargo.toml"]:
            with self.subTest(path=path):
                status, _, body = get(self.port, path)
                self.assertIsNotNone(status, "no answer")
                self.assertGreaterEqual(status, 400)
                self.assertLess(status, 500)
                self.assertNotIn(SECRET, body)

    # ---- malformed requests: a 4xx, never a traceback ----

    def test_malformed_requests_get_4xx(self):
        for req in [b"GARBAGE\r\n\r\n", b"GET\r\n\r\n", b"GET / HTTP/x.y\r\n\r\n", b"GET / FTP/1.0\r\n\r\n",
                    b"GET /%ff HTTP/1.0\r\n\r\n", b"GET /%c0%ae%c0%ae/Cargo.toml HTTP/1.0\r\n\r\n",
                    b"GET * HTTP/1.0\r\n\r\n", b"GET / / HTTP/1.0\r\n\r\n",
                    b"GET /" + b"a" * 70000 + b" HTTP/1.0\r\n\r\n",
                    b"GET / HTTP/1.0\r\n" + b"".join(b"X-%d: y\r\n" % i for i in range(150)) + b"\r\n",
                    b"GET / HTTP/1.0\r\nX: " + b"y" * 70000 + b"\r\n\r\n",
                    b"\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03" + bytes(40) + b"\r\n\r\n"]:
            with self.subTest(req=req[:40]):
                status, _, body = raw(self.port, req)
                self.assertIsNotNone(status, "no answer")
                self.assertGreaterEqual(status, 400)
                self.assertLess(status, 500)
                self.assertNotIn(b"Traceback", body)
        self.assertEqual(get(self.port, "/")[0], 200)

    # ---- 5. many connections at once ----

    def test_200_concurrent_gets_are_all_answered(self):
        n, results = 200, [None] * 200
        barrier = threading.Barrier(n)

        def one(i):
            try:
                barrier.wait(10)
                with connect(self.port, timeout=8) as s:
                    s.sendall(b"GET /pkg/sttw_bg.wasm HTTP/1.0\r\n\r\n")
                    status, _, body = parse(read_all(s))
                results[i] = (status, len(body))
            except (OSError, threading.BrokenBarrierError) as e:
                results[i] = e

        threads = [threading.Thread(target=one, args=(i,)) for i in range(n)]
        t = time.monotonic()
        for th in threads:
            th.start()
        for th in threads:
            th.join(30)
        elapsed = time.monotonic() - t
        bad = [r for r in results if r != (200, len(FILES["web/pkg/sttw_bg.wasm"]))]
        self.assertEqual(len(bad), 0, f"{len(bad)} of {n} not answered well in {elapsed:.1f} s, e.g. {bad[:3]}")
        self.assertLess(elapsed, 5, f"200 concurrent GETs took {elapsed:.1f} s")

    # ---- 6. a slow or stalled client is dropped after the timeout ----

    def test_half_sent_requests_are_dropped_and_do_not_block(self):
        n = 50
        t0 = time.monotonic()
        stalled = []
        for _ in range(n):
            s = connect(self.port, timeout=self.TIMEOUT_S + 4)
            s.sendall(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n")  # no blank line: the head never ends
            stalled.append(s)
        trickler = connect(self.port, timeout=0.2)
        trickler.sendall(b"GET / HTTP/1.1\r\nX-Slow: ")
        # Others are served meanwhile.
        t = time.monotonic()
        self.assertEqual(get(self.port, "/app.js")[0], 200)
        self.assertLess(time.monotonic() - t, 1.0)
        # The trickler sends a byte every 0.2 s (each read finds data well
        # within the timeout) and must still be dropped about TIMEOUT_S after it began.
        dropped_at = None
        while time.monotonic() - t0 < self.TIMEOUT_S + 4:
            try:
                trickler.recv(4096)  # end of stream (or an error answer): the server gave up on it
                dropped_at = time.monotonic()
                break
            except socket.timeout:
                try:
                    trickler.sendall(b"y")
                except OSError:
                    dropped_at = time.monotonic()
                    break
            except OSError:
                dropped_at = time.monotonic()
                break
        trickler.close()
        self.assertIsNotNone(dropped_at, "a client trickling its headers was never dropped")
        self.assertLess(dropped_at - t0, self.TIMEOUT_S + 2)
        for s in stalled:
            with s:
                try:
                    data = read_all(s)
                except socket.timeout:
                    self.fail("a half-sent request was not closed by the server")
                self.assertIn(parse(data)[0], (None, 408))  # closed, maybe with a 408
        self.assertLess(time.monotonic() - t0, self.TIMEOUT_S + 3)
        self.assertEqual(get(self.port, "/")[0], 200)


class Lifecycle(unittest.TestCase):
    def test_sigterm_exits_at_once_with_connections_open(self):
        # A long timeout so that the connections are still held when it stops.
        proc, port, err = start(SERVE, "--timeout-s", "60")
        socks = []
        try:
            for _ in range(5):
                s = connect(port)
                s.sendall(b"GET / HTTP/1.1\r\n")
                socks.append(s)
            self.assertIsNotNone(get(port, "/models/index.json")[0])  # the five were accepted before this
            proc.send_signal(signal.SIGTERM)
            proc.wait(3)
        finally:
            for s in socks:
                s.close()
            stop(proc)
            with open(err, "rb") as f:
                stderr = f.read()
            os.unlink(err)
        if b"Traceback" in stderr:
            self.fail(f"the server printed a traceback:\n{stderr[-2000:].decode(errors='replace')}")

    def test_real_models_index_is_all_served(self):
        # The repository's own models/ (read only): every entry is served as an actor.
        proc, port, err = start(SERVE)
        try:
            status, _, body = get(port, "/models/index.json")
            self.assertEqual(status, 200)
            for name in json.loads(body):
                with self.subTest(name=name):
                    status, headers, _ = get(port, "/models/" + name, "HEAD")
                    self.assertEqual(status, 200)
                    self.assertEqual(headers["content-type"], "application/octet-stream")
        finally:
            stop(proc)
            os.unlink(err)


if __name__ == "__main__":
    unittest.main()
