"""Picture parameters shared by every endpoint that draws: format and size."""

from typing import Literal

from pydantic import Field

ImageFormat = Literal["svg", "png"]

MIN_PX = 200
"""Smallest picture side (px)."""
MAX_PX = 2000
"""Largest picture side (px)."""

FORMAT_DESCRIPTION = (
    "Picture format: svg (image/svg+xml) or png (image/png). When absent, the Accept header decides "
    "(image/svg+xml or image/png); SVG by default."
)


def width_field(default: int):
    return Field(
        default, ge=MIN_PX, le=MAX_PX, strict=True,
        description=f"Picture width (px), {MIN_PX} to {MAX_PX}; text and lines scale with the picture.",
    )


def height_field(default: int):
    return Field(default, ge=MIN_PX, le=MAX_PX, strict=True, description=f"Picture height (px), {MIN_PX} to {MAX_PX}.")
