"""Request and response models of the chat-completions API; every field is validated, unknown ones refused."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

MAX_MESSAGES = 64
MAX_CONTENT_CHARS = 32_000
MAX_GRAMMAR_CHARS = 64_000
MAX_TOKENS = 1024


class Message(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)

    role: Literal["system", "user", "assistant"]
    content: str = Field(max_length=MAX_CONTENT_CHARS)


class ChatRequest(BaseModel):
    """POST /v1/chat/completions. `grammar` (or vLLM's `guided_grammar`): an EBNF grammar the answer must
    follow, as llama.cpp's server takes it."""

    model_config = ConfigDict(extra="forbid")

    model: str | None = Field(default=None, max_length=200)
    messages: list[Message] = Field(min_length=1, max_length=MAX_MESSAGES)
    max_tokens: int = Field(default=256, ge=1, le=MAX_TOKENS, strict=True)
    temperature: float = Field(default=0.0, ge=0.0, le=2.0)
    grammar: str | None = Field(default=None, min_length=1, max_length=MAX_GRAMMAR_CHARS)
    guided_grammar: str | None = Field(default=None, min_length=1, max_length=MAX_GRAMMAR_CHARS)
    stream: Literal[False] = False
    n: Literal[1] = 1

    def constraint(self) -> str | None:
        return self.grammar or self.guided_grammar


class Usage(BaseModel):
    prompt_tokens: int
    completion_tokens: int
    total_tokens: int


class ChoiceMessage(BaseModel):
    role: Literal["assistant"] = "assistant"
    content: str


class Choice(BaseModel):
    index: int = 0
    finish_reason: Literal["stop", "length"]
    message: ChoiceMessage


class ChatResponse(BaseModel):
    id: str
    object: Literal["chat.completion"] = "chat.completion"
    created: int
    model: str
    usage: Usage
    choices: list[Choice]
