"""Measured curves: upload (JSON form; CSV goes as a text/csv body) and read back."""
from __future__ import annotations

from datetime import datetime
from typing import Annotated

from pydantic import BaseModel, Field, model_validator

from .common import Label, Node, Quantity, Strict

Number = Annotated[float, Field(allow_inf_nan=False, ge=-1e12, le=1e12)]
Points = Annotated[list[Number], Field(min_length=5)]


class CurveIn(Strict):
    """One measured FRF: frequency_hz with real/imag, or with modulus/phase_deg."""

    name: Label = ""
    quantity: Quantity = "nams"
    node: Node | None = Field(None, description="Transmissibility node (quantity tr only)")
    frequency_hz: Points
    real: Points | None = None
    imag: Points | None = None
    modulus: Points | None = None
    phase_deg: Points | None = None
    weight: Points | None = None

    @model_validator(mode="after")
    def _one_form(self):
        cartesian = self.real is not None or self.imag is not None
        polar = self.modulus is not None or self.phase_deg is not None
        if cartesian == polar:
            raise ValueError("give either real and imag, or modulus and phase_deg")
        pair = (self.real, self.imag) if cartesian else (self.modulus, self.phase_deg)
        if None in pair:
            raise ValueError("real needs imag (and modulus needs phase_deg)")
        return self


class CurveOut(BaseModel):
    id: str
    url: str
    name: str
    quantity: Quantity
    node: str | None
    n_points: int
    created_at: datetime


class CurveDetailOut(CurveOut):
    frequency_hz: list[float]
    real: list[float]
    imag: list[float]
    modulus: list[float]
    phase_deg: list[float]
    weight: list[float]
