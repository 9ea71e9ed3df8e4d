"""The rasterization pipeline, one module per stage, wired by ``frame``."""

from rtgp_lab.pipeline.frame import Frame, FrameSettings, RenderError, render, run_frame
from rtgp_lab.pipeline.rules import GL, RULES, Rules

__all__ = ["GL", "RULES", "Frame", "FrameSettings", "RenderError", "Rules", "render", "run_frame"]
