#!/usr/bin/env python3
"""Writes the fuzz targets' seed corpora (tests/fuzz/corpus/<target>/) from the
OpenAPI document (one request per operation, with a body made from its schema),
the shipped recipes and sample clouds, and the hostile cases of
tests/server/hostile_input_test.cpp. Run it again after the API changes; the
regression inputs (corpus/<target>/crash-*) are left alone."""

import json
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests" / "fuzz" / "corpus"


def example(schema, components):
    """A value that fits a JSON schema (the first choice of every choice)."""
    if "$ref" in schema:
        return example(components[schema["$ref"].split("/")[-1]], components)
    if "example" in schema:
        return schema["example"]
    if "enum" in schema:
        return schema["enum"][0]
    if "oneOf" in schema:
        return example(schema["oneOf"][0], components)
    kind = schema.get("type")
    if kind == "object":
        return {k: example(v, components) for k, v in schema.get("properties", {}).items()}
    if kind == "array":
        return [example(schema.get("items", {}), components)]
    if kind == "integer":
        return schema.get("minimum", 1)
    if kind == "number":
        return schema.get("minimum", 0.5)
    if kind == "boolean":
        return True
    if kind == "string":
        return "x" * max(schema.get("minLength", 1), 8)
    return None


def request(method, target, body=None, token=True, extra=""):
    head = f"{method} {target} HTTP/1.1\r\nHost: 127.0.0.1\r\n"
    if token:
        head += "Authorization: Bearer @TOKEN@\r\n"
    head += extra
    if body is None:
        return head + "\r\n"
    text = body if isinstance(body, str) else json.dumps(body)
    return head + f"Content-Type: application/json\r\nContent-Length: {len(text.encode())}\r\n\r\n{text}"


def write(target, name, data):
    folder = CORPUS / target
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_bytes(data if isinstance(data, bytes) else data.encode("utf-8", "surrogateescape"))


def request_corpus():
    api = json.loads((ROOT / "server" / "openapi.json").read_text())
    components = api.get("components", {}).get("schemas", {})
    base = api["servers"][0]["url"]
    n = 0
    for path, operations in api["paths"].items():
        for method, op in operations.items():
            if not isinstance(op, dict):
                continue
            target = base + path.replace("{id}", "1").replace("{name}", "admin")
            query = [p for p in op.get("parameters", []) if isinstance(p, dict) and p.get("in") == "query"]
            if query:
                target += "?" + "&".join(f"{p['name']}=1" for p in query)
            body = None
            content = op.get("requestBody", {}).get("content", {}).get("application/json")
            if content:
                body = example(content["schema"], components)
            write("request", f"api-{n:02d}-{method}", request(method.upper(), target, body))
            n += 1
    recipe = json.loads((ROOT / "data" / "recipes" / "belly-flat.json").read_text())
    recipe["name"] = "fuzz-recipe"
    write("request", "recipe-post", request("POST", base + "/recipes", recipe))
    write("request", "recipe-put", request("PUT", base + "/recipes/1", json.loads((ROOT / "data" / "recipes" / "belly-rolling.json").read_text())))
    write("request", "login", request("POST", base + "/login", {"username": "admin", "password": "wrong-password"}, token=False))
    write("request", "static-index", request("GET", "/", token=False))
    write("request", "static-etag", request("GET", "/js/main.js", token=False, extra='If-None-Match: "x"\r\n'))
    write("request", "chunked", "POST " + base + "/cycles HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer @TOKEN@\r\n"
          "Content-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n5\r\n{\"tri\r\n9\r\nals\": 1}\r\n0\r\n\r\n")
    # The hostile cases of the raw-socket test.
    for i, target in enumerate(["/%ff", "/%c0%af", "/%ed%a0%80", "/vendor/%ff", "/api/v1/%ff",
                                "/api/v1/trials?outcome=%ff", "/api/v1/health%00", "/%2e%2e/README.md"]):
        write("request", f"hostile-path-{i}", request("GET", target, token=i % 2 == 0))
    write("request", "hostile-deep", request("POST", base + "/recipes", "[" * 100 + "]" * 100))
    # Stream handshakes: token in the query or the header, a foreign or other-scheme origin.
    upgrade = ("Upgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Version: 13\r\n"
               "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n")
    write("request", "stream-query-token", request("GET", base + "/stream?token=@TOKEN@", token=False, extra=upgrade))
    write("request", "stream-header-token", request("GET", base + "/stream", extra=upgrade))
    write("request", "stream-bad-token", request("GET", base + "/stream?token=%ff%00", token=False, extra=upgrade))
    write("request", "stream-origin", request("GET", base + "/stream", extra=upgrade + "Origin: https://127.0.0.1\r\n"))


def json_corpora():
    for name in ("belly-flat", "belly-rolling"):
        write("recipe", name, (ROOT / "data" / "recipes" / f"{name}.json").read_text())
    write("recipe", "unknown-field", '{"name":"x","gripper":{"spacing_m":0.1,"nozzle":1}}')
    write("recipe", "out-of-range", '{"gripper":{"spacing_m":5},"place":{"position_m":[0,0,9]}}')
    write("recipe", "deep", "[" * 70 + "]" * 70)
    write("config", "full", json.dumps({
        "host": "127.0.0.1", "port": 8080, "io_threads": 2, "db": "pickcell.db", "web": "web/public",
        "allowed_origins": ["https://hmi"], "speed": "max", "seed": 7,
        "drivers": {"robot": "sim", "vacuum": "sim", "camera": "sim"},
        "limits": {"read_timeout_s": 2, "ws_queue_frames": 32, "header_limit_bytes": 8192,
                   "body_limit_bytes": 1048576, "max_connections": 512, "ws_message_limit_bytes": 65536,
                   "ws_handshake_timeout_s": 5, "ws_idle_timeout_s": 30, "ws_send_buffer_bytes": 65536,
                   "session_ttl_s": 3600, "login_failures_per_minute": 5}}))
    write("config", "unknown", '{"limits":{"nope":1}}')
    write("subscribe", "all", '{"subscribe":["vacuum","phase","trial","state","alarm"]}')
    write("subscribe", "none", '{"subscribe":[]}')
    write("subscribe", "unknown", '{"subscribe":["vacuum",{"a":[1,2]}]}')
    write("subscribe", "not-json", "subscribe vacuum")


def cloud_corpora():
    pcd_head = ("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\n")
    write("pcd", "ascii", pcd_head + "DATA ascii\n0 0 0\n0.1 0 0\n0 0.1 0.01\n")
    write("pcd", "binary", pcd_head.encode() + b"DATA binary\n" + bytes(36))
    write("pcd", "short-binary", pcd_head.encode() + b"DATA binary\n" + bytes(20))
    write("pcd", "rgb", "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
          "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3 4\n")
    ply_head = "ply\nformat {}\ncomment pickcell\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
    write("ply", "ascii", ply_head.format("ascii 1.0") + "0 0 0\n0.1 0 0\n0 0.1 0.01\n")
    write("ply", "binary", ply_head.format("binary_little_endian 1.0").encode() + bytes(36))
    write("ply", "big-endian", ply_head.format("binary_big_endian 1.0").encode() + bytes(36))
    write("ply", "faces", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
          "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
          "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")


if __name__ == "__main__":
    request_corpus()
    json_corpora()
    cloud_corpora()
