"""Speeds: m/s inside railsim, km/h where people read them (the command line, tables, figures)."""

KMH = 3.6  # km/h per m/s


def kmh_to_ms(kmh):
    """A speed in km/h -> m/s (float or ndarray)."""
    return kmh / KMH


def ms_to_kmh(ms):
    """A speed in m/s -> km/h (float or ndarray)."""
    return ms * KMH
