"""Writing a store: created atomically, each episode staged under ``.staging`` and renamed
into place with its checksums, leftovers of dead writers removed when a store is opened to
write."""

from __future__ import annotations

import errno
import json
import os
import secrets
import shutil
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import zarr

from mtpi.core import schema
from mtpi.data.store.codecs import ARRAY_COMPRESSOR, RGB_COMPRESSOR
from mtpi.data.store.integrity import (
    _KEY_SEGMENT_RE,
    CHECKSUMS,
    StoreError,
    _check_array_meta,
    _check_attrs,
    _crc32,
    _episode_files,
)
from mtpi.sim.tasks import task_names

if TYPE_CHECKING:
    from mtpi.data.store.reader import EpisodeStore

STAGING_DIR = ".staging"


def _jsonable(value: Any) -> Any:
    """Plain JSON types from numpy scalars/arrays, tuples and nested containers."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value


def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except OSError:
        return False
    return True


class Writer:
    """Creating a store and adding episodes to it, mixed into ``EpisodeStore``."""

    @classmethod
    def create_or_open(cls, path: str | os.PathLike, task: str, embodiment: str) -> EpisodeStore:
        """A writable store at ``path``: created if missing (or an empty dir), else checked."""
        path = Path(path)
        if task not in task_names():
            raise StoreError(f"unknown task {task!r} (expected one of {', '.join(task_names())})")
        if embodiment not in schema.EMBODIMENTS:
            raise StoreError(
                f"unknown embodiment {embodiment!r} (expected one of {', '.join(schema.EMBODIMENTS)})"
            )
        if not path.exists() or (path.is_dir() and not any(path.iterdir())):
            cls._create_root(path, task, embodiment)
        root_attrs = cls._check_root(path, task, embodiment)
        store = cls(path, root_attrs, writable=True)
        store._check_episodes()
        store._clean_staging()
        return store

    @staticmethod
    def _create_root(path: Path, task: str, embodiment: str) -> None:
        """Create the root group atomically: build it in a sibling temp dir, then rename."""
        if path.is_symlink() and not path.exists():
            raise StoreError(
                f"{path} is a dangling symlink (remove it or choose another out= path)"
            )
        parent = path.parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise StoreError(f"cannot create {parent}: {e.strerror} (check the out= path)") from e
        tmp = parent / f".{path.name}.creating-{os.getpid()}-{secrets.token_hex(4)}"
        try:
            group = zarr.open_group(zarr.DirectoryStore(str(tmp)), mode="w-")
            group.attrs.put(
                {"schema_version": schema.SCHEMA_VERSION, "task": task, "embodiment": embodiment}
            )
            try:
                os.rename(tmp, path)  # also replaces an empty directory
            except OSError as e:
                # Lost a race with another writer creating the same store: use theirs.
                if not (path / ".zgroup").exists():
                    raise StoreError(f"cannot create store at {path}: {e.strerror}") from e
        except OSError as e:
            raise StoreError(f"cannot create store at {path}: {e.strerror or e}") from e
        finally:
            shutil.rmtree(tmp, ignore_errors=True)

    def write_episode(self, index: int, episode: schema.Episode) -> None:
        """Write one episode atomically; refuses to overwrite and to write invalid data."""
        if not self.writable:
            raise StoreError(
                f"store {self.path} was opened read-only (use EpisodeStore.create_or_open to write)"
            )
        if isinstance(index, bool) or not isinstance(index, int | np.integer) or index < 0:
            raise StoreError(f"episode index must be a non-negative int, got {index!r}")
        index = int(index)
        name = schema.episode_name(index)
        target = self._episode_dir(index)
        self._validate(name, episode)
        if os.path.lexists(target):
            raise StoreError(
                f"episode {name} already exists in {self.path} (refusing to overwrite; use "
                f"another index, e.g. store.next_index() = {self.next_index()})"
            )

        staging_root = self.path / STAGING_DIR
        staging_root.mkdir(exist_ok=True)
        staging = staging_root / f"{name}-{os.getpid()}-{secrets.token_hex(4)}"
        try:
            group = zarr.open_group(zarr.DirectoryStore(str(staging)), mode="w-")
            group.attrs.put(_jsonable(episode.attrs.to_dict()))
            for key in sorted(episode.arrays):
                arr = np.ascontiguousarray(episode.arrays[key])
                is_rgb = key.endswith("/rgb") and arr.ndim == 4
                group.create_dataset(
                    key,
                    data=arr,
                    chunks=(1, *arr.shape[1:]) if is_rgb else arr.shape,
                    compressor=RGB_COMPRESSOR if is_rgb else ARRAY_COMPRESSOR,
                    fill_value=None,
                    write_empty_chunks=True,
                )
            sums = {k: [f.stat().st_size, _crc32(f)] for k, f in _episode_files(staging).items()}
            (staging / CHECKSUMS).write_text(json.dumps(sums, sort_keys=True))
            try:
                os.rename(staging, target)
            except OSError as e:
                if e.errno in (errno.EEXIST, errno.ENOTEMPTY):
                    raise StoreError(
                        f"episode {name} was written by another process while this one was "
                        f"writing it (refusing to overwrite; use another index)"
                    ) from e
                raise
        except StoreError:
            raise
        except OSError as e:
            raise StoreError(
                f"could not write episode {name} to {self.path}: {e.strerror or e} (check disk "
                f"space and permissions; nothing was added)"
            ) from e
        finally:
            if staging.exists():
                shutil.rmtree(staging, ignore_errors=True)

    def _validate(self, name: str, episode: schema.Episode) -> None:
        def bad(why: str) -> StoreError:
            return StoreError(f"refusing to write episode {name}: {why} (see mtpi/core/schema.py)")

        if not isinstance(episode, schema.Episode):
            raise bad(f"got a {type(episode).__name__}, expected schema.Episode")
        attrs = episode.attrs
        why = _check_attrs(attrs)
        if why:
            raise bad(why)
        for field in ("task", "embodiment"):
            if getattr(attrs, field) != self._root_attrs[field]:
                raise bad(
                    f"attrs.{field} is {getattr(attrs, field)!r} but this store holds "
                    f"{self._root_attrs[field]!r} data"
                )
        if not isinstance(episode.arrays, dict) or not episode.arrays:
            raise bad("episode.arrays is empty")
        for key, arr in episode.arrays.items():
            if not isinstance(key, str) or not all(
                _KEY_SEGMENT_RE.match(seg) for seg in key.split("/")
            ):
                raise bad(f"array key {key!r} is not a relative path like views/cam_left/rgb")
            if not isinstance(arr, np.ndarray):
                raise bad(f"{key} is a {type(arr).__name__}, expected a numpy array")
            why = _check_array_meta(key, arr.dtype, arr.shape, attrs)
            if why:
                raise bad(why)
        keys = set(episode.arrays)
        for prefix in {k.rsplit("/", 1)[0] for k in keys}:
            if prefix in keys:
                raise bad(f"{prefix} is both an array and a group")
        for view in attrs.views:
            for leaf in schema.REQUIRED_PER_VIEW:
                if f"views/{view}/{leaf}" not in keys:
                    raise bad(f"view {view} (in attrs.views) has no views/{view}/{leaf} array")

    def _clean_staging(self) -> None:
        """Remove leftovers of interrupted writes (skipping those of live writers on this host)."""
        staging_root = self.path / STAGING_DIR
        if not staging_root.is_dir():
            return
        for entry in staging_root.iterdir():
            parts = entry.name.rsplit("-", 2)
            pid = int(parts[1]) if len(parts) == 3 and parts[1].isdigit() else -1
            if pid != os.getpid() and _pid_alive(pid):
                continue
            if entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry, ignore_errors=True)
            else:
                entry.unlink(missing_ok=True)
