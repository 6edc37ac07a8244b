"""Parameter sets as the API lists them (the sets themselves use the core's JSON format)."""
from __future__ import annotations

from datetime import datetime
from typing import Literal

from pydantic import BaseModel


class ParameterSetOut(BaseModel):
    id: str
    url: str
    name: str
    model: str
    origin: Literal["reference", "stored"]
    source_job_id: str | None
    created_at: datetime | None
