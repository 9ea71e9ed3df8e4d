"""The debugger's widgets, one per module; each draws what the model says and posts intents."""
