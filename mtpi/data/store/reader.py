"""``EpisodeStore``: opening a store (its root checked, every episode's metadata checked once)
and reading episodes; writing and the integrity checks are its ``Writer`` and ``Integrity``
parts."""

from __future__ import annotations

import fnmatch
import os
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import zarr

from mtpi.core import schema
from mtpi.data.store.integrity import (
    _COLLECT_HINT,
    _EPISODE_RE,
    Integrity,
    StoreError,
    _read_json,
    refuse_a_file,
)
from mtpi.data.store.writer import Writer


class EpisodeStore(Writer, Integrity):
    """A zarr directory store of episodes for one task and one embodiment.

    Use :meth:`create_or_open` to collect (writable) and :meth:`open` to read (read-only).
    """

    def __init__(self, path: Path, root_attrs: dict, writable: bool):
        # Private: go through create_or_open / open, which validate the directory first.
        self.path = Path(path)
        self._root_attrs = dict(root_attrs)
        self.writable = writable
        self._zstore = zarr.DirectoryStore(str(self.path))
        # Reads go through a read-only root group even when writable: episodes are only ever
        # added by write_episode's staging + rename, never through this handle.
        self._root = zarr.open_group(self._zstore, mode="r")

    @classmethod
    def open(
        cls,
        path: str | os.PathLike,
        task: str | None = None,
        embodiment: str | None = None,
        verify: bool = True,
    ) -> EpisodeStore:
        """A read-only store; ``task``/``embodiment`` (when given) must match the store's.

        ``verify`` checks every episode's metadata up front (cheap: small JSON files only), so a
        corrupt episode is reported at open time rather than in the middle of training.
        """
        path = Path(path)
        root_attrs = cls._check_root(path, task, embodiment)
        store = cls(path, root_attrs, writable=False)
        if verify:
            store._check_episodes()
        return store

    @staticmethod
    def _check_root(path: Path, task: str | None, embodiment: str | None) -> dict:
        """Validate the root marker without modifying anything; return the root attrs."""
        if not path.exists():
            raise StoreError(f"no episode store at {path} ({_COLLECT_HINT.format(path=path)})")
        refuse_a_file(path)
        zgroup, zattrs = path / ".zgroup", path / ".zattrs"
        if not zgroup.is_file():
            what = "an empty directory" if not any(path.iterdir()) else "a directory"
            raise StoreError(
                f"{path} is {what} without a zarr root group (.zgroup), not an episode store "
                f"(nothing was changed; {_COLLECT_HINT.format(path=path)})"
            )
        try:
            meta = _read_json(zgroup)
            attrs = _read_json(zattrs) if zattrs.exists() else {}
        except (OSError, ValueError) as e:
            raise StoreError(
                f"store {path} is corrupt: cannot read its root metadata ({e}); restore or "
                f"re-collect it"
            ) from e
        if not isinstance(meta, dict) or meta.get("zarr_format") != 2:
            raise StoreError(
                f"{path}/.zgroup is not zarr v2 group metadata (got {meta!r:.80}); this code "
                f"reads zarr v2 stores only"
            )
        if not isinstance(attrs, dict) or "schema_version" not in attrs:
            raise StoreError(
                f"{path} is a zarr group but not an mtpi episode store (no schema_version in "
                f".zattrs; nothing was changed, choose another path)"
            )
        version = attrs.get("schema_version")
        if version != schema.SCHEMA_VERSION:
            raise StoreError(
                f"store {path} has schema_version {version!r} but this code reads version "
                f"{schema.SCHEMA_VERSION} (re-collect the data, or use the mtpi version that "
                f"wrote it)"
            )
        for field, want in (("task", task), ("embodiment", embodiment)):
            have = attrs.get(field)
            if not isinstance(have, str):
                raise StoreError(
                    f"store {path} is corrupt: root attrs have no {field} (got {have!r})"
                )
            if want is not None and have != want:
                raise StoreError(
                    f"store {path} holds {field} {have!r} data, not {want!r} (use a separate "
                    f"out= path per task and embodiment, or pass {field}={have})"
                )
        return attrs

    @property
    def root_attrs(self) -> dict:
        return dict(self._root_attrs)

    @property
    def task(self) -> str:
        return self._root_attrs["task"]

    @property
    def embodiment(self) -> str:
        return self._root_attrs["embodiment"]

    def __repr__(self) -> str:
        mode = "rw" if self.writable else "r"
        return f"EpisodeStore({str(self.path)!r}, task={self.task!r}, embodiment={self.embodiment!r}, mode={mode!r})"

    def episode_indices(self) -> list[int]:
        """Sorted indices of complete episodes (staging dirs and other entries are ignored)."""
        indices = []
        try:
            entries = list(os.scandir(self.path))
        except OSError as e:
            raise StoreError(f"cannot list store {self.path}: {e.strerror}") from e
        for entry in entries:
            m = _EPISODE_RE.match(entry.name)
            if m and entry.is_dir() and os.path.isfile(os.path.join(entry.path, ".zgroup")):
                indices.append(int(m.group(1)))
        return sorted(indices)

    def __len__(self) -> int:
        return len(self.episode_indices())

    def __contains__(self, index: object) -> bool:
        return isinstance(index, int | np.integer) and self._episode_dir(int(index)).is_dir()

    def next_index(self) -> int:
        """One past the highest episode index (0 for an empty store)."""
        indices = self.episode_indices()
        return indices[-1] + 1 if indices else 0

    def _episode_dir(self, index: int) -> Path:
        return self.path / schema.episode_name(index)

    def read_attrs(self, index: int) -> schema.EpisodeAttrs:
        return self._load_attrs(index)

    def array_keys(self, index: int) -> list[str]:
        """Sorted array paths of one episode, e.g. ``views/cam_left/rgb``."""
        return sorted(self._array_metas(index, self._load_attrs(index)))

    def read_array(self, index: int, key: str) -> zarr.Array:
        """One array, lazily (a read-only ``zarr.Array``; index it to get numpy)."""
        name = schema.episode_name(index)
        attrs = self._load_attrs(index)
        ep_dir = self._episode_dir(index)
        if not (ep_dir / key / ".zarray").is_file():
            available = ", ".join(sorted(self._array_metas(index, attrs)))
            raise StoreError(f"episode {name} has no array {key!r} (it has: {available})")
        try:
            meta = _read_json(ep_dir / key / ".zarray")
        except (OSError, ValueError) as e:
            raise self._corrupt(name, f"cannot read {key}/.zarray ({e})") from e
        if isinstance(meta, dict):
            self._refuse_foreign_codec(name, key, meta)
        try:
            return self._root[f"{name}/{key}"]
        except Exception as e:  # zarr raises assorted errors on bad metadata
            raise self._corrupt(name, f"cannot open {key} ({e})") from e

    def read_episode(self, index: int, keys: Iterable[str] | None = None) -> schema.Episode:
        """Attrs and arrays (numpy) of one episode.

        ``keys`` selects arrays: exact paths (``views/cam_left/keypoints``), group prefixes
        (``truth``) or glob patterns (``views/*/keypoints``); each must match something.
        ``keys=[]`` reads attrs only.
        """
        name = schema.episode_name(index)
        attrs = self._load_attrs(index)
        metas = self._array_metas(index, attrs)
        if keys is None:
            selected = sorted(metas)
        else:
            if isinstance(keys, str):
                keys = [keys]
            selected_set: set[str] = set()
            for pattern in keys:
                hits = [
                    k
                    for k in metas
                    if k == pattern
                    or k.startswith(pattern.rstrip("/") + "/")
                    or fnmatch.fnmatchcase(k, pattern)
                ]
                if not hits:
                    raise StoreError(
                        f"episode {name} has no array matching {pattern!r} (it has: "
                        f"{', '.join(sorted(metas))})"
                    )
                selected_set.update(hits)
            selected = sorted(selected_set)
        arrays: dict[str, np.ndarray] = {}
        for key in selected:
            try:
                arr = self._root[f"{name}/{key}"]
                if arr.nchunks_initialized != arr.nchunks:
                    raise self._corrupt(
                        name, f"{key} has {arr.nchunks_initialized} of {arr.nchunks} chunks"
                    )
                arrays[key] = arr[...]
            except StoreError:
                raise
            except Exception as e:  # decompression / metadata errors from zarr / numcodecs
                raise self._corrupt(name, f"cannot read {key} ({type(e).__name__}: {e})") from e
        return schema.Episode(attrs=attrs, arrays=arrays)
