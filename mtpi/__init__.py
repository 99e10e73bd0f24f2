"""mtpi: Motion Track Policy (MT-pi) experiment framework.

Data flow (see DESIGN.md): sim -> data (zarr episode store) -> models/policies -> control -> eval.
"""

__version__ = "0.1.0"
