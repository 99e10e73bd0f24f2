"""Diffusion Policy (Chi et al. 2023): action chunks denoised from images and proprioception.

``config.py`` declares what it observes, predicts and learns from (torch-free: sweeps and tables
read it before anything is built); ``policy.py`` is the class the ``_target_`` names.
"""

from mtpi.core.lazy import lazy_exports

__getattr__ = lazy_exports(__name__, {"DiffusionPolicy": "policy"})
