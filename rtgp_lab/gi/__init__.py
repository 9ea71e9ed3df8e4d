"""Global illumination as a rasterizer fakes it (notes: "Shadows and global illumination"):
environment maps (``cubemap``, ``envmap``), spherical-harmonic irradiance (``sh``) and
ambient occlusion (``ao``)."""
