"""Dependencies of the route handlers, as ``Annotated`` aliases."""
from __future__ import annotations

from typing import Annotated, Iterator

from fastapi import Depends, HTTPException, Request, status
from fastapi.security import APIKeyHeader
from sqlalchemy.orm import Session

from .db import User
from .engine import JobEngine
from .security import user_for_key
from .settings import Settings

api_key_header = APIKeyHeader(name="X-API-Key", auto_error=False,
                              description="The key printed by `humanvib serve` or `humanvib users create`")


def get_settings(request: Request) -> Settings:
    return request.app.state.settings


def get_session(request: Request) -> Iterator[Session]:
    with request.app.state.sessions() as session:
        yield session


def get_engine(request: Request) -> JobEngine:
    return request.app.state.engine


SettingsDep = Annotated[Settings, Depends(get_settings)]
SessionDep = Annotated[Session, Depends(get_session)]
EngineDep = Annotated[JobEngine, Depends(get_engine)]


def current_user(session: SessionDep, key: Annotated[str | None, Depends(api_key_header)]) -> User:
    if not key:
        raise HTTPException(status.HTTP_401_UNAUTHORIZED, "missing API key: send it in the X-API-Key header",
                            headers={"WWW-Authenticate": "APIKey"})
    user = user_for_key(session, key)
    if user is None:
        raise HTTPException(status.HTTP_401_UNAUTHORIZED, "invalid API key",
                            headers={"WWW-Authenticate": "APIKey"})
    return user


CurrentUser = Annotated[User, Depends(current_user)]


async def read_limited_body(request: Request, limit_bytes: int) -> bytes:
    """The request body, refusing more than ``limit_bytes`` with 413 before reading it all."""
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > limit_bytes:
        raise HTTPException(status.HTTP_413_CONTENT_TOO_LARGE,
                            f"request body is {int(declared)} bytes; the limit is {limit_bytes} bytes")
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit_bytes:
            raise HTTPException(status.HTTP_413_CONTENT_TOO_LARGE,
                                f"request body exceeds the limit of {limit_bytes} bytes")
        chunks.append(chunk)
    return b"".join(chunks)
