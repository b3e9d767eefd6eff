"""A real HTTP server on 127.0.0.1 speaking the two wire protocols our backends use
(OpenAI chat-completions and Gemini generateContent), answering from a script."""

from __future__ import annotations

import json
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer


@dataclass
class Reply:
    content: str | None = None  # model text for a 200
    status: int = 200
    delay_s: float = 0.0
    error: str = "scripted error"
    headers: dict[str, str] = field(default_factory=dict)
    raw: bytes | None = (
        None  # sent as the body as-is (HTML, truncated JSON, ...) instead of a reply
    )
    content_type: str = "application/json"


@dataclass
class Seen:
    path: str
    headers: dict[str, str]
    body: dict


def _openai_body(text: str) -> dict:
    return {
        "id": "chatcmpl-test",
        "object": "chat.completion",
        "created": 0,
        "model": "test",
        "choices": [
            {"index": 0, "finish_reason": "stop", "message": {"role": "assistant", "content": text}}
        ],
        "usage": {"prompt_tokens": 120, "completion_tokens": 30, "total_tokens": 150},
    }


def _gemini_body(text: str) -> dict:
    return {
        "candidates": [
            {
                "index": 0,
                "finishReason": "STOP",
                "content": {"role": "model", "parts": [{"text": text}]},
            }
        ],
        "usageMetadata": {
            "promptTokenCount": 200,
            "candidatesTokenCount": 20,
            "totalTokenCount": 220,
        },
    }


class ScriptedServer:
    def __init__(self) -> None:
        self.script: deque[Reply] = deque()
        self.seen: list[Seen] = []
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args) -> None:  # keep test output quiet
                pass

            def do_POST(self) -> None:
                raw = self.rfile.read(int(self.headers.get("Content-Length", 0)))
                headers = {k.lower(): v for k, v in self.headers.items()}
                outer.seen.append(Seen(self.path, headers, json.loads(raw or b"{}")))
                reply = (
                    outer.script.popleft()
                    if outer.script
                    else Reply(status=500, error="script empty")
                )
                time.sleep(reply.delay_s)
                if reply.status == 200:
                    body = (_gemini_body if ":generateContent" in self.path else _openai_body)(
                        reply.content or ""
                    )
                else:
                    body = {
                        "error": {
                            "code": reply.status,
                            "message": reply.error,
                            "status": "SCRIPTED",
                            "type": "scripted",
                        }
                    }
                data = json.dumps(body).encode() if reply.raw is None else reply.raw
                try:
                    self.send_response(reply.status)
                    self.send_header("Content-Type", reply.content_type)
                    self.send_header("Content-Length", str(len(data)))
                    for k, v in reply.headers.items():
                        self.send_header(k, v)
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the client gave up (timeout test)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.thread = threading.Thread(target=self.httpd.serve_forever, args=(0.05,), daemon=True)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.httpd.server_address[1]}"

    @property
    def count(self) -> int:
        return len(self.seen)

    def push(self, *replies: Reply | str) -> None:
        self.script.extend(Reply(content=r) if isinstance(r, str) else r for r in replies)

    def __enter__(self) -> ScriptedServer:
        self.thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()
