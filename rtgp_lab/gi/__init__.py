"""Global illumination as a rasterizer fakes it (notes: "Shadows and global illumination"):
environment maps (``cubemap``, ``envmap``), spherical-harmonic irradiance (``sh``), ambient
occlusion (``ao``) and light maps (``lightmap``), with the hemisphere sampling they share
(``sampling``)."""
