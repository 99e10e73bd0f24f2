"""What makes a store's episodes trustworthy: the schema check of every array and attribute
(``mtpi.core.schema.ARRAYS``), the chunk files and sizes checked whenever an episode is opened,
the CRC-32 of every file that ``verify`` recomputes, and the one-line ``StoreError``."""

from __future__ import annotations

import dataclasses
import json
import os
import re
import zlib
from collections import Counter
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from mtpi.core import schema
from mtpi.core.errors import UserError
from mtpi.data.store import codecs

CHECKSUMS = ".checksums.json"  # per episode: {relative file path: [size in bytes, crc32]}

_EPISODE_RE = re.compile(rf"^{re.escape(schema.EPISODE_PREFIX)}(\d{{6,}})$")

_KEY_SEGMENT_RE = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.\-]*$")

_COLLECT_HINT = "run `python -m mtpi.collect ... out={path}` first, or check the path"

_N_HAND_JOINTS = len(schema.HAND_JOINT_NAMES)

_ARRAY_SPECS = tuple(  # schema.ARRAYS, compiled
    (re.compile(pattern), None if dtype is None else np.dtype(dtype), trailing, only)
    for pattern, dtype, trailing, only, _ in schema.ARRAYS
)


class StoreError(UserError):
    """A user-facing store problem; ``str(err)`` is one line: what is wrong and what to do."""

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).split()))


class ForeignCodecError(StoreError):
    """An array declares a codec mtpi's writer never uses: a refusal (exit 2), not damage."""


def refuse_a_file(path: Path) -> None:
    """StoreError if ``path`` is a file (a store is a directory); touches nothing."""
    if Path(path).exists() and not Path(path).is_dir():
        raise StoreError(
            f"{path} is a file, not an episode store (pass the store directory, or choose "
            f"another out= path)"
        )


def _read_json(path: Path) -> Any:
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def _spec_for(key: str):
    for pattern, dtype, trailing, only in _ARRAY_SPECS:
        if pattern.fullmatch(key):
            return dtype, trailing, only
    return None


def _check_array_meta(
    key: str, dtype: np.dtype, shape: tuple[int, ...], attrs: schema.EpisodeAttrs
) -> str | None:
    """Why an array of this dtype/shape violates the schema, or None when it is fine."""
    T = attrs.length
    if len(shape) == 0 or shape[0] != T:
        return f"{key} has shape {tuple(shape)}, expected {T} frames (attrs.length) first"
    spec = _spec_for(key)
    if spec is None:
        return None
    want_dtype, trailing, only = spec
    if only is not None and attrs.embodiment != only:
        return f"{key} is {only}-only but this is a {attrs.embodiment} episode"
    if want_dtype is not None and np.dtype(dtype) != want_dtype:
        return f"{key} has dtype {np.dtype(dtype)}, expected {want_dtype}"
    if trailing is not None:
        sizes = {"K": len(attrs.keypoint_names), "J": _N_HAND_JOINTS}
        want = tuple(sizes.get(d, d) if isinstance(d, str) else d for d in trailing)
        got = tuple(shape[1:])
        if len(got) != len(want) or any(
            w is not None and w != g for w, g in zip(want, got, strict=True)
        ):
            pretty = ", ".join("?" if w is None else str(w) for w in (T, *want))
            return f"{key} has shape {tuple(shape)}, expected ({pretty})"
        if key.endswith("/rgb"):
            cam = key.split("/")[1]
            cam_params = attrs.cameras.get(cam)
            if cam_params and "height" in cam_params and "width" in cam_params:
                hw = (int(cam_params["height"]), int(cam_params["width"]))
                if tuple(got[:2]) != hw:
                    return (
                        f"{key} has images of {got[0]}x{got[1]} (HxW) but camera {cam} is "
                        f"{hw[0]}x{hw[1]}"
                    )
    return None


def _check_attrs(attrs: schema.EpisodeAttrs) -> str | None:
    if not isinstance(attrs, schema.EpisodeAttrs):
        return f"attrs is a {type(attrs).__name__}, expected schema.EpisodeAttrs"
    if attrs.schema_version != schema.SCHEMA_VERSION:
        return f"attrs.schema_version is {attrs.schema_version}, expected {schema.SCHEMA_VERSION}"
    if isinstance(attrs.length, bool) or not isinstance(attrs.length, int | np.integer):
        return f"attrs.length is {attrs.length!r}, expected an int"
    if attrs.length < 1:
        return f"attrs.length is {attrs.length}, expected at least 1 frame"
    if not isinstance(attrs.views, list | tuple) or not all(
        isinstance(v, str) for v in attrs.views
    ):
        return f"attrs.views is {attrs.views!r}, expected a list of camera names"
    for name, cam in attrs.cameras.items():
        try:
            schema.CameraParams(**cam)
        except TypeError as e:
            return f"attrs.cameras[{name!r}] is not a CameraParams dict ({e})"
    return None


def _tree_files(root: Path) -> Iterable[Path]:
    for dirpath, _, filenames in os.walk(root):
        for fn in filenames:
            yield Path(dirpath) / fn


def _crc32(path: Path) -> int:
    crc = 0
    with open(path, "rb") as f:
        while block := f.read(1 << 20):
            crc = zlib.crc32(block, crc)
    return crc


def _episode_files(ep_dir: Path) -> dict[str, Path]:
    """Relative path -> file, every file of an episode but its checksum list."""
    return {f.relative_to(ep_dir).as_posix(): f for f in _tree_files(ep_dir) if f.name != CHECKSUMS}


def _expected_chunks(meta: dict) -> int:
    shape, chunks = meta["shape"], meta["chunks"]
    return int(np.prod([-(-int(s) // max(int(c), 1)) for s, c in zip(shape, chunks, strict=True)]))


class Integrity:
    """The checked reads of an episode's metadata, mixed into ``EpisodeStore``."""

    def _corrupt(self, name: str, why: str) -> StoreError:
        return StoreError(
            f"episode {name} in {self.path} is corrupt: {why} (delete {self.path / name} and "
            f"re-collect it)"
        )

    def _refuse_foreign_codec(self, name: str, key: str, meta: dict) -> None:
        """ForeignCodecError if the array ``key`` declares a codec off ``codecs``' allow-list."""
        what = codecs.foreign_codec(meta)
        if what:
            raise ForeignCodecError(
                f"episode {name} in {self.path}: array {key} declares {what}, which mtpi's "
                f"writer never uses ({codecs.allowed()}); refusing to decode it (delete "
                f"{self.path / name} and re-collect it)"
            )

    def _load_attrs(self, index: int) -> schema.EpisodeAttrs:
        name = schema.episode_name(index)
        ep_dir = self._episode_dir(index)
        if not ep_dir.is_dir():
            raise StoreError(
                f"no episode {index} ({name}) in {self.path} (it has {len(self)} episodes; see "
                f"store.episode_indices())"
            )
        try:
            meta = _read_json(ep_dir / ".zgroup")
            raw = _read_json(ep_dir / ".zattrs")
        except (OSError, ValueError) as e:
            raise self._corrupt(name, f"cannot read its group metadata ({e})") from e
        if not isinstance(meta, dict) or meta.get("zarr_format") != 2:
            raise self._corrupt(name, ".zgroup is not zarr v2 group metadata")
        if not isinstance(raw, dict):
            raise self._corrupt(name, ".zattrs is not a JSON object")
        field_names = {f.name for f in dataclasses.fields(schema.EpisodeAttrs)}
        unknown = sorted(set(raw) - field_names)
        if unknown:
            raise self._corrupt(name, f"unknown attrs {unknown}")
        try:
            attrs = schema.EpisodeAttrs(**raw)
        except TypeError as e:
            raise self._corrupt(name, f"attrs do not match EpisodeAttrs ({e})") from e
        why = _check_attrs(attrs)
        if why:
            raise self._corrupt(name, why)
        for field in ("task", "embodiment"):
            if getattr(attrs, field) != self._root_attrs[field]:
                raise self._corrupt(
                    name,
                    f"attrs.{field} is {getattr(attrs, field)!r}, store holds "
                    f"{self._root_attrs[field]!r}",
                )
        return attrs

    def _array_metas(
        self, index: int, attrs: schema.EpisodeAttrs, crc: bool = False
    ) -> dict[str, dict]:
        """Array path -> parsed .zarray metadata, checked against the schema and the files on
        disk (``crc``: their contents too)."""
        name = schema.episode_name(index)
        ep_dir = self._episode_dir(index)
        metas: dict[str, dict] = {}
        for file in _tree_files(ep_dir):
            if file.name != ".zarray":
                continue
            key = file.parent.relative_to(ep_dir).as_posix()
            try:
                meta = _read_json(file)
                dtype = np.dtype(meta["dtype"])
                shape = tuple(int(s) for s in meta["shape"])
            except (OSError, ValueError, KeyError, TypeError) as e:
                raise self._corrupt(name, f"cannot read {key}/.zarray ({e})") from e
            self._refuse_foreign_codec(name, key, meta)
            why = _check_array_meta(key, dtype, shape, attrs)
            if why:
                raise self._corrupt(name, why)
            metas[key] = meta
        for view in attrs.views:
            for leaf in schema.REQUIRED_PER_VIEW:
                if f"views/{view}/{leaf}" not in metas:
                    raise self._corrupt(name, f"array views/{view}/{leaf} is missing")
        self._check_files(name, ep_dir, metas, crc)
        return metas

    def _check_files(self, name: str, ep_dir: Path, metas: dict[str, dict], crc: bool) -> None:
        """Every chunk file present, and (for episodes written with checksums) every listed file
        at its size: cheap (directory listings and stats), done whenever an episode is opened.
        ``crc``: also read every listed file and compare its CRC-32 (``verify``)."""
        files = _episode_files(ep_dir)
        # chunk files of an array: the files directly in its directory but its .zarray/.zattrs
        chunks = Counter(
            rel.rpartition("/")[0] for rel in files if not Path(rel).name.startswith(".")
        )
        for key, meta in metas.items():
            if chunks[key] != _expected_chunks(meta):
                raise self._corrupt(
                    name, f"{key} has {chunks[key]} of {_expected_chunks(meta)} chunk files"
                )
        for rel, (size, crc32) in (self._checksums(name, ep_dir) or {}).items():
            if rel not in files:
                raise self._corrupt(name, f"file {rel} is missing")
            actual = files[rel].stat().st_size
            if actual != size:
                raise self._corrupt(name, f"file {rel} has {actual} bytes, was written with {size}")
            if crc and _crc32(files[rel]) != crc32:
                raise self._corrupt(name, f"file {rel} does not match its checksum")

    def _checksums(self, name: str, ep_dir: Path) -> dict | None:
        path = ep_dir / CHECKSUMS
        if not path.exists():
            return None  # written before checksums existed: chunk counts are still checked
        try:
            return {k: (int(v[0]), int(v[1])) for k, v in _read_json(path).items()}
        except (OSError, ValueError, TypeError, IndexError, AttributeError) as e:
            raise self._corrupt(name, f"cannot read {CHECKSUMS} ({e})") from e

    def verify(self) -> list[str]:
        """Full check of every episode: metadata, chunk files and each file's CRC-32.

        Returns one line per damaged episode (empty if the store is intact); never raises on
        damage, but raises ForeignCodecError for an array it must not decode. Episodes written
        before checksums existed get all checks but the CRC."""
        problems = []
        for index in self.episode_indices():
            try:
                self._array_metas(index, self._load_attrs(index), crc=True)
            except ForeignCodecError:
                raise
            except StoreError as e:
                problems.append(str(e))
        return problems

    def _check_episodes(self) -> None:
        for index in self.episode_indices():
            self._array_metas(index, self._load_attrs(index))
