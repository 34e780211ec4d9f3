"""Local east/north metres around the GS take-off point <-> WGS84 latitude and longitude.

The projection is azimuthal equidistant, centred on the instance's geodetic origin (pyproj,
``+proj=aeqd +datum=WGS84``): distances and bearings from the origin are exact, which is what a
relay network measured in metres from the GS needs. A flat-earth scaling is off by metres at
1 km (MISSIONS.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from pyproj import CRS, Transformer

from skyhaul_opt.instance.model import GeodeticOrigin


@dataclass(frozen=True)
class LocalFrame:
    """The east/north frame of an instance, anchored at its geodetic origin."""

    origin: GeodeticOrigin
    _transformer: Transformer = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        local = CRS.from_proj4(
            f"+proj=aeqd +lat_0={self.origin.lat!r} +lon_0={self.origin.lon!r}"
            " +datum=WGS84 +units=m +no_defs"
        )
        transformer = Transformer.from_crs(local, CRS.from_epsg(4326), always_xy=True)
        object.__setattr__(self, "_transformer", transformer)

    def to_geodetic(self, east: ArrayLike, north: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Latitude and longitude (degrees) of local points (metres east and north)."""
        lon, lat = self._transformer.transform(
            np.asarray(east, dtype=float), np.asarray(north, dtype=float)
        )
        return np.asarray(lat, dtype=float), np.asarray(lon, dtype=float)

    def to_local(self, lat: ArrayLike, lon: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """East and north (metres) of geodetic points (degrees)."""
        east, north = self._transformer.transform(
            np.asarray(lon, dtype=float), np.asarray(lat, dtype=float), direction="INVERSE"
        )
        return np.asarray(east, dtype=float), np.asarray(north, dtype=float)
