"""Traces: schema, deterministic files, queries and exact replay."""

from rtgp_lab.trace.schema import LEVELS, SCHEMA_VERSION, TABLES
from rtgp_lab.trace.store import TraceError
from rtgp_lab.trace.trace import PixelEvent, Trace

__all__ = ["LEVELS", "SCHEMA_VERSION", "TABLES", "PixelEvent", "Trace", "TraceError"]
