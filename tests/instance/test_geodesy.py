"""Local metres <-> WGS84: the azimuthal equidistant frame against pyproj's geodesic solver."""

from __future__ import annotations

import numpy as np
from pyproj import Geod

from skyhaul_opt.instance.geodesy import LocalFrame
from skyhaul_opt.instance.model import GeodeticOrigin

ORIGIN = GeodeticOrigin(40.3573, -74.6672, 30.0)


def test_round_trip_is_lossless_to_a_micrometre():
    """to_local(to_geodetic(p)) == p within 1e-6 m for points up to 5 km away."""
    rng = np.random.default_rng(1)
    east, north = rng.uniform(-5000, 5000, (2, 500))
    frame = LocalFrame(ORIGIN)
    back = frame.to_local(*frame.to_geodetic(east, north))
    np.testing.assert_allclose(back, (east, north), atol=1e-6)


def test_distances_and_bearings_from_the_origin_are_geodesic():
    """The projection keeps the geodesic distance and azimuth from the GS (Geod.inv) to 1 mm."""
    rng = np.random.default_rng(2)
    east, north = rng.uniform(-3000, 3000, (2, 200))
    lat, lon = LocalFrame(ORIGIN).to_geodetic(east, north)
    azimuth, _, dist = Geod(ellps="WGS84").inv(
        np.full(200, ORIGIN.lon), np.full(200, ORIGIN.lat), lon, lat
    )
    np.testing.assert_allclose(dist, np.hypot(east, north), atol=1e-3)
    np.testing.assert_allclose(dist * np.sin(np.radians(azimuth)), east, atol=1e-3)
    np.testing.assert_allclose(dist * np.cos(np.radians(azimuth)), north, atol=1e-3)
