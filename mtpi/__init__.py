"""mtpi: Motion Track Policy (MT-pi) experiment framework.

Data flow (docs/architecture.md): sim -> data (zarr episode store) -> models/policies -> control
-> evaluation -> analysis.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("mtpi")  # one version string: pyproject.toml's
except PackageNotFoundError:  # a checkout on sys.path that was never installed
    __version__ = "unknown"
