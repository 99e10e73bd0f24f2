"""The oracle: ground-truth future tracks from the scripted robot demonstrator.

``config.py`` declares what it observes, predicts and learns from (torch-free: sweeps and tables
read it before anything is built); ``policy.py`` is the class the ``_target_`` names.
"""

from mtpi.core.lazy import lazy_exports

__getattr__ = lazy_exports(__name__, {"OraclePolicy": "policy"})
