"""Routes: holds in the wall frame and the ordered contact sets to climb them (``route.yaml``)."""

from pipeline.route._io import load_route, route_from_tables
from pipeline.route._schema import HOLD_TYPES, LIMBS, ContactSet, Hold, Route

__all__ = ["HOLD_TYPES", "LIMBS", "ContactSet", "Hold", "Route", "load_route", "route_from_tables"]
