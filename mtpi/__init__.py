"""mtpi: Motion Track Policy (MT-pi) experiment framework.

Data flow (docs/architecture.md): sim -> data (zarr episode store) -> models/policies -> control
-> evaluation -> analysis.
"""

__version__ = "0.1.0"
