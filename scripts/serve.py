#!/usr/bin/env python3
"""A tiny static server for the playground: web/ at /, models/ at /models/.

Usage: serve.py [--port N] [--quiet]. Binds 127.0.0.1 only and prints the URL.
"""
import argparse
import functools
import http.server
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WEB = os.path.join(ROOT, "web")
MODELS = os.path.join(ROOT, "models")


# Actors kept for the record beside the committed one (not chosen by the
# selection rule, but worth watching: e.g. one that passes all five terrains).
RECORDS = os.path.join("td3-training", "record")


def model_names():
    """The committed actors at the top of models/, then the record actors,
    as paths relative to models/ (what /models/PATH serves)."""
    if not os.path.isdir(MODELS):
        return []
    names = sorted(n for n in os.listdir(MODELS) if n.endswith(".onnx"))
    rec = os.path.join(MODELS, RECORDS)
    if os.path.isdir(rec):
        names += [f"{RECORDS}/{n}".replace(os.sep, "/") for n in sorted(os.listdir(rec)) if n.endswith(".onnx")]
    return names


def model_path(rel):
    """models/REL, or a path that does not exist when REL would leave models/."""
    root = os.path.realpath(MODELS)
    target = os.path.realpath(os.path.join(root, rel))
    if os.path.commonpath([target, root]) != root:
        return os.path.join(MODELS, "__outside_models__")
    return target


class Handler(http.server.SimpleHTTPRequestHandler):
    extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map,
                      ".wasm": "application/wasm", ".js": "text/javascript", ".onnx": "application/octet-stream"}

    def translate_path(self, path):
        clean = path.split("?", 1)[0].split("#", 1)[0]
        if clean.startswith("/models/"):
            return model_path(clean[len("/models/"):])
        return super().translate_path(path)

    def do_GET(self):
        # The page asks which models exist instead of probing (a 404 would
        # be a console error in the browser).
        if self.path.split("?", 1)[0] == "/models/index.json":
            body = json.dumps(model_names()).encode()
            self.send_response(200)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)
            return
        super().do_GET()

    def end_headers(self):
        self.send_header("Cache-Control", "no-store")
        super().end_headers()

    def log_message(self, fmt, *args):
        if not self.server.quiet:
            super().log_message(fmt, *args)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--port", type=int, default=8080)
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args()
    handler = functools.partial(Handler, directory=WEB)
    http.server.ThreadingHTTPServer.allow_reuse_address = True
    srv = http.server.ThreadingHTTPServer(("127.0.0.1", args.port), handler)
    srv.quiet = args.quiet
    print(f"playground: http://127.0.0.1:{srv.server_address[1]}/", flush=True)
    try:
        srv.serve_forever()
    except KeyboardInterrupt:
        pass


if __name__ == "__main__":
    sys.exit(main())
