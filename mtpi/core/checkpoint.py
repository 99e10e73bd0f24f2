"""The checkpoint file: tensors in safetensors, everything else as JSON in its header. Reading
one constructs tensors, numpy arrays and plain data only: no Python object named by the file
is ever built, so opening a checkpoint cannot run code from it (``docs/checkpoints.md``).

    save_checkpoint(path, payload)   # payload: nested dicts / lists / tuples of tensors,
    payload = read_checkpoint(path)  #   numpy arrays and scalars, str, int, float, bool, None
                                     #   (an OrderedDict, such as a state_dict, reads as a dict)

A run keeps its checkpoint at ``checkpoints/last.safetensors`` (``checkpoint_path``). The keys
``CHECKPOINT_KEYS`` are what a policy is rebuilt from (``mtpi.policies.learned.load_policy``):
``policy_config`` (its ``_target_`` config), ``state_dict`` (the **EMA** weights, with the
normaliser and retargeter) and ``task``; the trainer adds ``config`` (the whole run config),
``finished``, ``metrics`` (last validation) and ``train_state`` (online weights, optimizer, LR
schedule, EMA, step, data position and RNG states) from which ``resume=true`` continues.
Files of mtpi 0.1 (``checkpoints/last.pt``, a torch pickle) are refused with the command that
converts them (``python -m mtpi.checkpoint upgrade``).
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import torch
from safetensors import SafetensorError, safe_open
from safetensors.torch import save_file

from mtpi.core.errors import UserError

FORMAT = "mtpi-checkpoint"
VERSION = 2  # 1: the torch pickle of mtpi 0.1 (checkpoints/last.pt)
CHECKPOINT_KEYS = ("policy_config", "state_dict", "task")
FILE_NAME = "last.safetensors"
LEGACY_FILE_NAME = "last.pt"
KEPT_GLOB = "checkpoints/step_*.safetensors"  # below a run dir: the checkpoints keep_every kept
MARK = "__mtpi__"  # the key of an encoded node: {"__mtpi__": "tensor" | "ndarray" | ..., ...}


def checkpoint_path(run_dir: str | Path) -> Path:
    """Where a training run in ``run_dir`` keeps its checkpoint."""
    return Path(run_dir) / "checkpoints" / FILE_NAME


def kept_checkpoint_path(run_dir: str | Path, step: int) -> Path:
    """Where a run kept its checkpoint of ``step`` (``trainer.keep_every``)."""
    return Path(run_dir) / "checkpoints" / f"step_{step:06d}.safetensors"


def kept_checkpoints(run_dir: str | Path) -> dict[int, Path]:
    """A run's kept checkpoints (``trainer.keep_every``), by step, in step order."""
    found = Path(run_dir).glob(KEPT_GLOB)
    return dict(sorted((int(p.stem.removeprefix("step_")), p) for p in found))


def legacy_checkpoint_path(run_dir: str | Path) -> Path:
    """Where mtpi 0.1 kept it (a torch pickle, converted by ``mtpi.checkpoint upgrade``)."""
    return Path(run_dir) / "checkpoints" / LEGACY_FILE_NAME


def upgrade_hint(path: str | Path) -> str:
    return f"convert it with `python -m mtpi.checkpoint upgrade {path}`"


# ---- the tree codec -----------------------------------------------------------------------------
class _Encoder:
    """Plain-data tree + named tensors; a tensor seen twice (the EMA weights are both the policy's
    ``state_dict`` and the trainer's EMA state) is stored once."""

    def __init__(self):
        self.tensors: dict[str, torch.Tensor] = {}
        self._seen: dict[tuple, str] = {}

    def tensor(self, t: torch.Tensor, path: str, dedupe: bool = True) -> str:
        """The key ``t`` is stored under. Identity is read off ``t`` itself, which the payload
        keeps alive while it is encoded (a temporary's address can be reused by the next one)."""
        ident = (t.device, t.untyped_storage().data_ptr(), t.storage_offset(), t.shape, t.stride())
        ident += (t.dtype,)
        if dedupe and ident in self._seen:
            return self._seen[ident]
        key = path or "tensor"
        while key in self.tensors:
            key += "+"
        # its own storage on the CPU: safetensors refuses tensors that share one
        self.tensors[key] = t.detach().cpu().contiguous().clone()
        if dedupe:
            self._seen[ident] = key
        return key

    def __call__(self, obj, path: str = ""):
        if isinstance(obj, np.generic):  # before float: np.float64 is a float
            return {MARK: "npscalar", "dtype": obj.dtype.str, "value": obj.item()}
        if obj is None or isinstance(obj, bool | int | float | str):
            return obj
        if isinstance(obj, torch.Tensor):
            return {MARK: "tensor", "key": self.tensor(obj, path)}
        if isinstance(obj, np.ndarray):
            raw = torch.from_numpy(np.ascontiguousarray(obj).reshape(-1).view(np.uint8).copy())
            key = self.tensor(raw, path, dedupe=False)  # raw is a temporary
            return {MARK: "ndarray", "key": key, "dtype": obj.dtype.str, "shape": list(obj.shape)}
        if isinstance(obj, list | tuple):
            items = [self(v, f"{path}/{i}") for i, v in enumerate(obj)]
            return items if isinstance(obj, list) else {MARK: "tuple", "items": items}
        if isinstance(obj, dict):
            if all(isinstance(k, str) for k in obj) and MARK not in obj:
                return {k: self(v, f"{path}/{k}" if path else k) for k, v in obj.items()}
            return {
                MARK: "dict",
                "items": [[self(k), self(v, f"{path}/{k}")] for k, v in obj.items()],
            }
        raise TypeError(
            f"cannot store a {type(obj).__name__} at {path or 'the top'} of a checkpoint: "
            "tensors, numpy arrays and plain data (dict, list, tuple, str, number, None) only"
        )


def _decode(node, tensors: dict[str, torch.Tensor] | None):
    """The tree back, with tensors from ``tensors`` (None: tensor and array nodes left encoded)."""
    if isinstance(node, list):
        return [_decode(v, tensors) for v in node]
    if not isinstance(node, dict):
        return node
    kind = node.get(MARK)
    if kind is None:
        return {k: _decode(v, tensors) for k, v in node.items()}
    if kind in ("tensor", "ndarray") and tensors is None:
        return node
    if kind == "tensor":
        return tensors[node["key"]]
    if kind == "ndarray":
        raw = tensors[node["key"]].numpy().tobytes()
        return np.frombuffer(raw, dtype=np.dtype(node["dtype"])).reshape(node["shape"]).copy()
    if kind == "npscalar":
        return np.dtype(node["dtype"]).type(node["value"])
    if kind == "tuple":
        return tuple(_decode(v, tensors) for v in node["items"])
    if kind == "dict":
        return {_decode(k, tensors): _decode(v, tensors) for k, v in node["items"]}
    raise ValueError(f"unknown node {kind!r}")


# ---- files ----------------------------------------------------------------------------------------
def copy_checkpoint(source: str | Path, path: str | Path) -> None:
    """Copy the checkpoint ``source`` to ``path`` via a temporary file and a rename."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    shutil.copyfile(source, tmp)
    os.replace(tmp, path)


def save_checkpoint(path: str | Path, payload: dict) -> None:
    """Write ``payload`` to ``path`` via a temporary file and a rename (never half-written)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    encode = _Encoder()
    tree = encode(payload)
    header = {"format": FORMAT, "version": str(VERSION), "payload": json.dumps(tree)}
    tmp = path.with_name(path.name + ".tmp")
    save_file(encode.tensors, tmp, metadata=header)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # as readable as any file written here (safetensors: 0600)
    os.replace(tmp, path)


def is_torch_pickle(path: Path) -> bool:
    """A torch pickle: a zip archive (torch >= 1.6) or a bare pickle stream (protocol 2+), and
    not a safetensors file (whose first byte, of its header's length, can be 0x80 too)."""
    size = path.stat().st_size
    with open(path, "rb") as f:
        head = f.read(9)
    header_len = int.from_bytes(head[:8], "little") if len(head) == 9 else size
    if 8 + header_len <= size and head[8:9] == b"{":
        return False  # a safetensors header: 8 bytes of its length, then its JSON
    return head.startswith(b"PK\x03\x04") or head[:1] == b"\x80"


def _open(path: str | Path):
    """``(header, handle)`` of a checkpoint file, or a one-line ``UserError`` saying why not."""
    p = Path(path)
    if not p.is_file():
        raise UserError(f"no checkpoint at {path} (train one with python -m mtpi.train ...)")
    if is_torch_pickle(p):
        raise UserError(
            f"{path} is a pickled torch file: an mtpi 0.1 checkpoint or not mtpi's; mtpi does not "
            f"unpickle files (that can run code from them); if it is an mtpi checkpoint, "
            + upgrade_hint(path)
        )
    try:
        handle = safe_open(str(p), framework="pt")
        header = handle.metadata() or {}
    except (SafetensorError, OSError, ValueError) as e:
        reason = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise UserError(
            f"cannot read checkpoint {path}: {reason}; is it an mtpi checkpoint?"
        ) from e
    if header.get("format") != FORMAT:
        raise UserError(f"{path} is a safetensors file but not an mtpi checkpoint (no mtpi header)")
    if not str(header.get("version", "")).isdigit() or int(header["version"]) > VERSION:
        raise UserError(
            f"{path} is an mtpi checkpoint of format {header.get('version')!r}, newer than this "
            f"mtpi reads ({VERSION}); update mtpi"
        )
    return header, handle


def _payload(path, header: dict, tensors: dict | None) -> dict:
    try:
        ckpt = _decode(json.loads(header["payload"]), tensors)
    except (KeyError, ValueError, TypeError) as e:
        raise UserError(f"checkpoint {path} is damaged ({type(e).__name__}: {e})") from e
    missing = [k for k in CHECKPOINT_KEYS if not isinstance(ckpt, dict) or k not in ckpt]
    if missing:
        raise UserError(f"{path} is not an mtpi checkpoint (missing {', '.join(missing)})")
    return ckpt


def read_checkpoint(path: str | Path) -> dict:
    """The payload ``save_checkpoint`` wrote, tensors on the CPU; one-line errors for a missing,
    foreign, pickled, damaged or newer file."""
    header, handle = _open(path)
    try:
        tensors = {k: handle.get_tensor(k) for k in handle.keys()}  # noqa: SIM118 (no __iter__)
    except (SafetensorError, OSError, ValueError) as e:
        raise UserError(f"checkpoint {path} is damaged: {str(e).splitlines()[0]}") from e
    return _payload(path, header, tensors)


def read_checkpoint_info(path: str | Path) -> dict:
    """The payload without reading tensor data (tensor and array nodes stay encoded): config,
    task, step, metrics; as cheap as reading the header."""
    header, _ = _open(path)
    return _payload(path, header, None)
