"""The zarr (v2) episode store: one directory group per task x embodiment, one child group per episode.

Layout (see ``schema.py`` for the arrays)::

    <root>/.zgroup, .zattrs        root marker; attrs schema_version, task, embodiment
    <root>/ep_000000/...           complete episodes (only ever appear via os.rename)
    <root>/ep_000000/.checksums.json
                                   size and CRC-32 of every file of the episode, written with it
    <root>/.staging/<name>-<pid>-<hex>/
                                   episodes being written; ``.staging`` has no ``.zgroup`` so zarr
                                   never lists it, and leftovers of dead writers are removed by
                                   ``EpisodeStore.create_or_open``

Writes are atomic: an episode is written completely under ``.staging`` and then renamed into place,
so readers (and a crashed collector's successor) only ever see whole episodes. Damage after the
fact is detected: opening a store checks that every array has all its chunk files, at the sizes
``.checksums.json`` lists (zarr alone would return fill values for a missing chunk); ``verify``
(``python -m mtpi.data.verify STORE``) also recomputes every file's CRC-32. Every problem a user
can cause or meet raises :class:`StoreError` with a one-line message saying what to do.
"""

from __future__ import annotations

import dataclasses
import errno
import fnmatch
import json
import os
import re
import secrets
import shutil
import zlib
from collections import Counter
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import zarr
from numcodecs import Blosc

from mtpi.core import schema
from mtpi.core.errors import UserError

STAGING_DIR = ".staging"
CHECKSUMS = ".checksums.json"  # per episode: {relative file path: [size in bytes, crc32]}
_EPISODE_RE = re.compile(rf"^{re.escape(schema.EPISODE_PREFIX)}(\d{{6,}})$")
_KEY_SEGMENT_RE = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.\-]*$")
_COLLECT_HINT = "run `python -m mtpi.collect ... out={path}` first, or check the path"


def refuse_a_file(path: Path) -> None:
    """StoreError if ``path`` is a file (a store is a directory); touches nothing."""
    if Path(path).exists() and not Path(path).is_dir():
        raise StoreError(
            f"{path} is a file, not an episode store (pass the store directory, or choose "
            f"another out= path)"
        )


# rgb: one chunk per frame, fast to decode; everything else: one chunk, a little stronger.
RGB_COMPRESSOR = Blosc(cname="lz4", clevel=5, shuffle=Blosc.SHUFFLE)
ARRAY_COMPRESSOR = Blosc(cname="zstd", clevel=3, shuffle=Blosc.SHUFFLE)

_N_HAND_JOINTS = len(schema.HAND_JOINT_NAMES)
_ARRAY_SPECS = tuple(  # schema.ARRAYS, compiled
    (re.compile(pattern), None if dtype is None else np.dtype(dtype), trailing, only)
    for pattern, dtype, trailing, only, _ in schema.ARRAYS
)


class StoreError(UserError):
    """A user-facing store problem; ``str(err)`` is one line: what is wrong and what to do."""

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).split()))


# --------------------------------------------------------------------------------------------------
# helpers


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


# --------------------------------------------------------------------------------------------------
# the store


class EpisodeStore:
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

    # ---------------------------------------------------------------------------- opening

    @classmethod
    def create_or_open(cls, path: str | os.PathLike, task: str, embodiment: str) -> EpisodeStore:
        """A writable store at ``path``: created if missing (or an empty dir), else checked."""
        path = Path(path)
        if task not in schema.TASKS:
            raise StoreError(f"unknown task {task!r} (expected one of {', '.join(schema.TASKS)})")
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

    # ---------------------------------------------------------------------------- properties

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

    # ---------------------------------------------------------------------------- writing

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

    # ---------------------------------------------------------------------------- reading

    def _corrupt(self, name: str, why: str) -> StoreError:
        return StoreError(
            f"episode {name} in {self.path} is corrupt: {why} (delete {self.path / name} and "
            f"re-collect it)"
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
        damage. Episodes written before checksums existed get all checks but the CRC."""
        problems = []
        for index in self.episode_indices():
            try:
                self._array_metas(index, self._load_attrs(index), crc=True)
            except StoreError as e:
                problems.append(str(e))
        return problems

    def _check_episodes(self) -> None:
        for index in self.episode_indices():
            self._array_metas(index, self._load_attrs(index))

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
