"""`graphthink serve`: an OpenAI-compatible chat-completions server (FastAPI on uvicorn) over a local backend.

Modules: schema (pydantic request/response models), guard (an ASGI layer: body size, read timeout, content
type), batcher (concurrent requests grouped into one generation call), app (routes and error answers).
"""

from graphthink.server.app import ServeConfig, create_app

__all__ = ["ServeConfig", "create_app"]
