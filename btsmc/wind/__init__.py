"""Wind: the mean wind, Dryden turbulence and 1-cos gusts the translational drag sees
(docs/wind.md, docs/model.md#wind)."""

from btsmc.wind.field import WindField, gust_rows, wind_advance, wind_at, wind_row, wind_start
from btsmc.wind.spec import WindSpec

__all__ = [
    "WindField",
    "WindSpec",
    "gust_rows",
    "wind_advance",
    "wind_at",
    "wind_row",
    "wind_start",
]
