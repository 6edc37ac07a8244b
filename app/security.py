"""API keys: random 256-bit tokens, stored as their SHA-256 digest.

A fast digest is enough because the keys are long random tokens, not passwords:
nobody can brute-force a 2^256 space, and lookup stays a single indexed query.
"""
from __future__ import annotations

import hashlib
import secrets

from sqlalchemy import select
from sqlalchemy.orm import Session

from .db import User

KEY_PREFIX = "hv_"


def new_key() -> str:
    return KEY_PREFIX + secrets.token_urlsafe(32)


def hash_key(key: str) -> str:
    return hashlib.sha256(key.encode()).hexdigest()


def create_user(session: Session, name: str, *, is_admin: bool = False) -> tuple[User, str]:
    """Create a user and return it with its key (the only time the key is seen)."""
    if not name or len(name) > 64 or not name.replace("-", "").replace("_", "").isalnum():
        raise ValueError(f"user name must be 1-64 letters, digits, '-' or '_', got {name!r}")
    if session.scalar(select(User).where(User.name == name)) is not None:
        raise ValueError(f"user {name!r} already exists")
    key = new_key()
    user = User(name=name, key_hash=hash_key(key), is_admin=is_admin)
    session.add(user)
    session.commit()
    return user, key


def user_for_key(session: Session, key: str) -> User | None:
    return session.scalar(select(User).where(User.key_hash == hash_key(key)))
