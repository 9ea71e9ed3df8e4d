"""The debugger's extra screens: help and 3D snapshots."""
