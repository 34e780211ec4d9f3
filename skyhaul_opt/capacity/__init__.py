"""Link capacity: the model, radio profiles (bundled and fitted) and measurement data."""

from skyhaul_opt.capacity.profile import RadioProfile
from skyhaul_opt.capacity.profile_file import (
    bundled_profile_names,
    load_bundled_profile,
    read_profile,
    write_profile,
)

__all__ = [
    "RadioProfile",
    "bundled_profile_names",
    "load_bundled_profile",
    "read_profile",
    "write_profile",
]
