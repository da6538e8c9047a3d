"""The FastAPI app: POST /v1/chat/completions, GET /v1/models, GET /health; errors in OpenAI's shape."""

from __future__ import annotations

import asyncio
import contextlib
import time
from collections.abc import AsyncIterator
from dataclasses import dataclass

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse

from graphthink.server.batcher import Batcher, Busy, GrammarError, PromptTooLong
from graphthink.server.guard import BodyGuard
from graphthink.server.schema import ChatRequest, ChatResponse, Choice, ChoiceMessage, Usage

MODEL_ALIASES = ("default",)  # what OpenAIBackend sends when no model is named


@dataclass(frozen=True)
class ServeConfig:
    """Limits of the server (docs/planner.md, "graphthink serve")."""

    max_body_bytes: int = 1_000_000
    body_timeout_s: float = 10.0
    request_timeout_s: float = 120.0
    max_batch: int = 8
    batch_window_s: float = 0.02
    max_pending: int = 256
    max_prompt_tokens: int = 4096


def error(status: int, message: str, kind: str = "invalid_request_error", param: str | None = None) -> JSONResponse:
    return JSONResponse({"error": {"message": message, "type": kind, "param": param, "code": status}},
                        status_code=status)


def _validation_message(err: RequestValidationError) -> tuple[str, str | None]:
    first = err.errors()[0]
    loc = [str(x) for x in first.get("loc", ()) if x != "body"]
    where = ".".join(loc)
    if first.get("type") == "extra_forbidden":
        return f"unsupported field '{where}'", where
    if first.get("type") == "missing":
        return f"'{where}' is required", where
    if first.get("type") in ("json_invalid", "model_attributes_type", "dict_type"):
        return "the body must be a JSON object", None
    return f"{where or 'body'}: {first.get('msg', 'invalid value')}", where or None


def create_app(backend, model_name: str, config: ServeConfig = ServeConfig()):
    """The ASGI app (FastAPI behind BodyGuard) over `backend` (Backend.generate)."""
    batcher = Batcher(backend, config.max_batch, config.batch_window_s, config.max_pending, config.max_prompt_tokens)

    @contextlib.asynccontextmanager
    async def lifespan(_: FastAPI) -> AsyncIterator[None]:
        batcher.start()
        yield
        await batcher.stop()

    app = FastAPI(title="graphthink serve", lifespan=lifespan, docs_url=None, redoc_url=None, openapi_url=None)
    app.state.batcher = batcher

    @app.exception_handler(RequestValidationError)
    async def invalid(_: Request, err: RequestValidationError) -> JSONResponse:
        message, param = _validation_message(err)
        return error(400, message, param=param)

    @app.exception_handler(404)
    async def no_route(request: Request, _: Exception) -> JSONResponse:
        return error(404, f"no route {request.method} {request.url.path}")

    @app.exception_handler(405)
    async def bad_method(request: Request, _: Exception) -> JSONResponse:
        return error(405, f"{request.method} is not allowed on {request.url.path}")

    @app.get("/health")
    async def health() -> dict:
        return {"status": "ok", "pending": batcher.pending(), "batches": batcher.calls,
                "largest_batch": batcher.largest}

    @app.get("/v1/models")
    async def models() -> dict:
        return {"object": "list", "data": [{"id": model_name, "object": "model", "owned_by": "local"}]}

    @app.post("/v1/chat/completions", response_model=ChatResponse)
    async def chat(req: ChatRequest):
        if req.model is not None and req.model not in (model_name, *MODEL_ALIASES):
            return error(404, f"model '{req.model}' is not served here (this server serves '{model_name}')",
                         param="model")
        if req.grammar and req.guided_grammar:
            return error(400, "give 'grammar' or 'guided_grammar', not both", param="grammar")
        messages = [m.model_dump() for m in req.messages]
        try:
            done = await batcher.submit(messages, req.max_tokens, req.temperature, req.constraint(),
                                        config.request_timeout_s)
        except Busy as err:
            return error(503, f"server busy: {err}", kind="server_error")
        except asyncio.TimeoutError:
            return error(504, f"generation did not finish within {config.request_timeout_s:g} s", kind="server_error")
        except GrammarError as err:
            return error(400, str(err), param="grammar")
        except PromptTooLong as err:
            return error(400, str(err), param="messages")
        except Exception as err:
            return error(500, f"generation failed: {' '.join(str(err).split())[:300]}", kind="server_error")
        finish = "length" if done.completion_tokens >= req.max_tokens else "stop"
        return ChatResponse(id=f"chatcmpl-{time.time_ns()}", created=int(time.time()), model=model_name,
                            usage=Usage(prompt_tokens=done.prompt_tokens, completion_tokens=done.completion_tokens,
                                        total_tokens=done.prompt_tokens + done.completion_tokens),
                            choices=[Choice(finish_reason=finish, message=ChoiceMessage(content=done.text))])

    return BodyGuard(app, config.max_body_bytes, config.body_timeout_s)
