"""Aftertreatment model ``none``: no exhaust aftertreatment (tailpipe = engine-out)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict

from engine_sim.registry import register


class NoCatalystParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    model: Literal["none"] = "none"


class NoCatalyst:
    """Passes the engine-out exhaust through unchanged."""

    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ()

    def summary(self, distance_m: float | None = None) -> dict[str, tuple[float, str, str]]:
        """No KPIs: nothing was computed."""
        return {}


@register("aftertreatment", "none", NoCatalystParams, "no catalyst: tailpipe emissions equal engine-out")
def build_no_catalyst(params: NoCatalystParams, ctx) -> NoCatalyst:
    return NoCatalyst()
