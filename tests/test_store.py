"""The zarr episode store: round trip, atomic writes, and refusal to touch what is not ours."""

from __future__ import annotations

import hashlib
import json
import os
import re
from pathlib import Path

import numpy as np
import pytest

from mtpi.core import schema
from mtpi.data.store import STAGING_DIR, EpisodeStore, StoreError
from tests.factories import H, W, make_episode


def tree_digest(root: Path) -> str:
    """Checksum of every path, file type and file content under ``root`` (or of the file)."""
    h = hashlib.sha256()
    root = Path(root)
    if root.is_file():
        h.update(root.read_bytes())
        return h.hexdigest()
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames.sort()
        rel = os.path.relpath(dirpath, root)
        h.update(f"D {rel}\n".encode())
        for fn in sorted(filenames):
            h.update(f"F {rel}/{fn}\n".encode())
            h.update(Path(dirpath, fn).read_bytes())
    return h.hexdigest()


def assert_same_episode(a: schema.Episode, b: schema.Episode) -> None:
    assert a.attrs == b.attrs
    assert sorted(a.arrays) == sorted(b.arrays)
    for key in a.arrays:
        x, y = a.arrays[key], b.arrays[key]
        assert x.dtype == y.dtype and x.shape == y.shape, key
        assert x.tobytes() == y.tobytes(), key  # bit-identical, NaNs included


@pytest.fixture
def store(tmp_path):
    return EpisodeStore.create_or_open(tmp_path / "store", "lift", "robot")


# ------------------------------------------------------------------------------------ round trip


@pytest.mark.parametrize("embodiment", ["robot", "human"])
def test_round_trip(tmp_path, embodiment):
    st = EpisodeStore.create_or_open(tmp_path / "s", "serve", embodiment)
    episodes = {
        i: make_episode(seed=i, T=3 + i, task="serve", embodiment=embodiment) for i in (0, 2, 7)
    }
    for i, ep in episodes.items():
        st.write_episode(i, ep)
    ro = EpisodeStore.open(tmp_path / "s", task="serve", embodiment=embodiment)
    assert ro.episode_indices() == [0, 2, 7] and len(ro) == 3
    assert ro.root_attrs == {
        "schema_version": schema.SCHEMA_VERSION,
        "task": "serve",
        "embodiment": embodiment,
    }
    for i, ep in episodes.items():
        assert_same_episode(ro.read_episode(i), ep)
        assert ro.read_attrs(i) == ep.attrs
    assert ro.next_index() == 8 and 2 in ro and 3 not in ro


def test_read_filters_and_lazy_arrays(store):
    ep = make_episode()
    store.write_episode(0, ep)
    only = store.read_episode(0, keys=["views/*/keypoints"])
    assert sorted(only.arrays) == ["views/cam_left/keypoints", "views/cam_right/keypoints"]
    assert only.attrs == ep.attrs
    truth = store.read_episode(0, keys=["truth"])
    assert all(k.startswith("truth/") for k in truth.arrays) and len(truth.arrays) == 4
    assert store.read_episode(0, keys=[]).arrays == {}
    rgb = store.read_array(0, "views/cam_left/rgb")
    assert rgb.shape == (5, H, W, 3) and rgb.chunks == (1, H, W, 3) and rgb.read_only
    np.testing.assert_array_equal(rgb[3], ep.arrays["views/cam_left/rgb"][3])
    assert store.read_array(0, "robot/actions").chunks == (5, 7)
    with pytest.raises(StoreError, match="no array matching 'nope'"):
        store.read_episode(0, keys=["nope"])
    with pytest.raises(StoreError, match="has no array 'views/cam_left/depth'"):
        store.read_array(0, "views/cam_left/depth")
    with pytest.raises(StoreError, match="no episode 3"):
        store.read_episode(3)


def test_reopen_appends(tmp_path):
    st = EpisodeStore.create_or_open(tmp_path / "s", "lift", "robot")
    st.write_episode(0, make_episode(0))
    st2 = EpisodeStore.create_or_open(tmp_path / "s", "lift", "robot")
    st2.write_episode(st2.next_index(), make_episode(1))
    assert EpisodeStore.open(tmp_path / "s").episode_indices() == [0, 1]


def test_create_in_empty_existing_dir(tmp_path):
    (tmp_path / "empty").mkdir()
    st = EpisodeStore.create_or_open(tmp_path / "empty", "drawer", "human")
    assert st.root_attrs["task"] == "drawer" and len(st) == 0
    assert not [p for p in tmp_path.iterdir() if p.name != "empty"]  # no temp dirs left


# ------------------------------------------------------------------------------------ atomicity


def test_staging_dirs_ignored_and_cleaned(tmp_path, store):
    store.write_episode(0, make_episode())
    # A dead writer's leftover: a complete-looking group under .staging.
    leftover = tmp_path / "store" / STAGING_DIR / "ep_000001-999999999-deadbeef"
    leftover.mkdir(parents=True)
    (leftover / ".zgroup").write_text('{"zarr_format": 2}')
    junk = tmp_path / "store" / "ep_000005.tmp"  # not an episode name
    junk.mkdir()
    ro = EpisodeStore.open(tmp_path / "store")
    assert ro.episode_indices() == [0]
    assert leftover.exists()  # read-only open touches nothing
    EpisodeStore.create_or_open(tmp_path / "store", "lift", "robot")
    assert not leftover.exists()
    assert EpisodeStore.open(tmp_path / "store").episode_indices() == [0]


def test_staging_of_live_writer_kept(tmp_path, store):
    live = tmp_path / "store" / STAGING_DIR / f"ep_000001-{os.getppid()}-cafe0000"
    live.mkdir(parents=True)
    EpisodeStore.create_or_open(tmp_path / "store", "lift", "robot")
    assert live.exists()


def test_interrupted_rename_leaves_nothing(tmp_path, store, monkeypatch):
    store.write_episode(0, make_episode(0))

    def boom(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "rename", boom)
    with pytest.raises(KeyboardInterrupt):
        store.write_episode(1, make_episode(1))
    monkeypatch.undo()
    root = tmp_path / "store"
    assert not (root / "ep_000001").exists()
    assert list((root / STAGING_DIR).iterdir()) == []
    ro = EpisodeStore.open(root)
    assert ro.episode_indices() == [0]
    assert_same_episode(ro.read_episode(0), make_episode(0))


def test_interrupted_mid_arrays_leaves_nothing(tmp_path, store, monkeypatch):
    """An error after some arrays are on disk (here: the 3rd array write) leaves no partial group."""
    import zarr.hierarchy

    real = zarr.hierarchy.Group.create_dataset
    calls = {"n": 0}

    def flaky(self, name, **kwargs):
        calls["n"] += 1
        if calls["n"] == 3:
            raise OSError(28, "No space left on device")
        return real(self, name, **kwargs)

    monkeypatch.setattr(zarr.hierarchy.Group, "create_dataset", flaky)
    with pytest.raises(StoreError, match="could not write episode ep_000000.*No space left"):
        store.write_episode(0, make_episode(0))
    monkeypatch.undo()
    root = tmp_path / "store"
    assert calls["n"] == 3
    assert not (root / "ep_000000").exists()
    assert list((root / STAGING_DIR).iterdir()) == []
    assert len(EpisodeStore.open(root)) == 0
    store.write_episode(0, make_episode(0))  # and the index is still usable
    assert len(EpisodeStore.open(root)) == 1


def test_overwrite_refused(tmp_path, store):
    store.write_episode(0, make_episode(0))
    before = tree_digest(tmp_path / "store")
    with pytest.raises(StoreError, match="ep_000000 already exists.*next_index\\(\\) = 1"):
        store.write_episode(0, make_episode(1))
    assert tree_digest(tmp_path / "store") == before


@pytest.mark.parametrize(
    "mutate, match",
    [
        (
            lambda ep: ep.arrays.__setitem__("views/cam_left/rgb", np.zeros((5, H, W), np.uint8)),
            "rgb has shape",
        ),
        (
            lambda ep: ep.arrays.__setitem__(
                "views/cam_left/rgb", np.zeros((5, H, W, 3), np.float32)
            ),
            "dtype float32, expected uint8",
        ),
        (
            lambda ep: ep.arrays.__setitem__(
                "views/cam_left/keypoints", np.zeros((5, 4, 2), np.float32)
            ),
            r"keypoints has shape \(5, 4, 2\), expected \(5, 5, 2\)",
        ),
        (
            lambda ep: ep.arrays.__setitem__(
                "views/cam_left/keypoints", np.zeros((5, 5, 2), np.float64)
            ),
            "dtype float64, expected float32",
        ),
        (
            lambda ep: ep.arrays.__setitem__("views/cam_right/grasp", np.zeros(4, np.uint8)),
            "expected 5 frames",
        ),
        (
            lambda ep: ep.arrays.__setitem__("truth/contact", np.zeros((5, 1), np.uint8)),
            "contact has shape",
        ),
        (
            lambda ep: ep.arrays.__setitem__(
                "views/cam_left/rgb", np.zeros((5, W, H, 3), np.uint8)
            ),
            "camera cam_left is 24x32",
        ),
        (lambda ep: ep.arrays.pop("views/cam_right/grasp"), "has no views/cam_right/grasp"),
        (lambda ep: ep.arrays.__setitem__("robot/x", [1, 2, 3]), "expected a numpy array"),
        (lambda ep: ep.arrays.__setitem__("../evil", np.zeros(5, np.uint8)), "not a relative path"),
        (lambda ep: setattr(ep.attrs, "task", "serve"), "store holds 'lift'"),
        (lambda ep: setattr(ep.attrs, "schema_version", 0), "schema_version is 0"),
        (lambda ep: setattr(ep.attrs, "length", 6), "expected 6 frames"),
    ],
)
def test_invalid_episode_refused(tmp_path, store, mutate, match):
    ep = make_episode()
    mutate(ep)
    before = tree_digest(tmp_path / "store")
    with pytest.raises(StoreError, match=match) as err:
        store.write_episode(0, ep)
    assert "\n" not in str(err.value)
    assert tree_digest(tmp_path / "store") == before
    assert len(store) == 0


def test_human_arrays_in_robot_store_refused(store):
    ep = make_episode()
    ep.arrays["truth/hand_joints_3d"] = np.zeros((5, 21, 3), np.float32)
    with pytest.raises(StoreError, match="human-only but this is a robot episode"):
        store.write_episode(0, ep)


def test_read_only_store_refuses_writes(tmp_path, store):
    ro = EpisodeStore.open(tmp_path / "store")
    with pytest.raises(StoreError, match="read-only"):
        ro.write_episode(0, make_episode())


# ------------------------------------------------------------------------------------ refusals


def _assert_refused(path: Path, fn, match: str) -> None:
    before = tree_digest(path) if path.exists() else None
    with pytest.raises(StoreError, match=match) as err:
        fn()
    msg = str(err.value)
    assert msg and "\n" not in msg
    after = tree_digest(path) if path.exists() else None
    assert after == before, "a refused open must not modify the files"


def test_task_and_embodiment_mismatch(tmp_path, store):
    store.write_episode(0, make_episode())
    root = tmp_path / "store"
    _assert_refused(
        root,
        lambda: EpisodeStore.create_or_open(root, "serve", "robot"),
        "holds task 'lift' data, not 'serve'",
    )
    _assert_refused(
        root,
        lambda: EpisodeStore.create_or_open(root, "lift", "human"),
        "holds embodiment 'robot' data, not 'human'",
    )
    _assert_refused(root, lambda: EpisodeStore.open(root, task="drawer"), "holds task 'lift'")
    _assert_refused(
        root, lambda: EpisodeStore.open(root, embodiment="human"), "holds embodiment 'robot'"
    )


def test_schema_version_mismatch(tmp_path, store):
    store.write_episode(0, make_episode())
    root = tmp_path / "store"
    attrs = json.loads((root / ".zattrs").read_text())
    attrs["schema_version"] = schema.SCHEMA_VERSION + 1
    (root / ".zattrs").write_text(json.dumps(attrs))
    for fn in (
        lambda: EpisodeStore.open(root),
        lambda: EpisodeStore.create_or_open(root, "lift", "robot"),
    ):
        _assert_refused(
            root,
            fn,
            f"schema_version {schema.SCHEMA_VERSION + 1}.*reads version {schema.SCHEMA_VERSION}",
        )


def test_missing_path(tmp_path):
    missing = tmp_path / "nope" / "store"
    _assert_refused(
        missing, lambda: EpisodeStore.open(missing), "no episode store at .*mtpi.collect"
    )
    assert not missing.exists() and not (tmp_path / "nope").exists()


def test_plain_file_at_path(tmp_path):
    f = tmp_path / "store"
    f.write_bytes(b"precious data\n")
    _assert_refused(
        f,
        lambda: EpisodeStore.create_or_open(f, "lift", "robot"),
        "is a file, not an episode store",
    )
    _assert_refused(f, lambda: EpisodeStore.open(f), "is a file")
    assert f.read_bytes() == b"precious data\n"


def test_foreign_directory_untouched(tmp_path):
    d = tmp_path / "mine"
    (d / "sub").mkdir(parents=True)
    (d / "notes.txt").write_text("hello")
    (d / "sub" / ".staging").mkdir()
    _assert_refused(
        d,
        lambda: EpisodeStore.create_or_open(d, "lift", "robot"),
        "not an episode store.*nothing was changed",
    )
    _assert_refused(d, lambda: EpisodeStore.open(d), "not an episode store")
    # A zarr group that is not ours (no schema_version) is refused too.
    (d / ".zgroup").write_text('{"zarr_format": 2}')
    _assert_refused(
        d, lambda: EpisodeStore.create_or_open(d, "lift", "robot"), "not an mtpi episode store"
    )


def test_corrupt_episode_attrs(tmp_path, store):
    store.write_episode(0, make_episode(0))
    store.write_episode(1, make_episode(1))
    root = tmp_path / "store"
    (root / "ep_000001" / ".zattrs").write_bytes(b"\x00garbage{{{")
    _assert_refused(
        root, lambda: EpisodeStore.open(root), "episode ep_000001 .* is corrupt.*delete"
    )
    _assert_refused(root, lambda: EpisodeStore.create_or_open(root, "lift", "robot"), "ep_000001")
    ro = EpisodeStore.open(root, verify=False)  # explicit opt-out still reads the good ones
    assert_same_episode(ro.read_episode(0), make_episode(0))
    _assert_refused(root, lambda: ro.read_episode(1), "ep_000001 .* is corrupt")


def test_corrupt_episode_missing_array(tmp_path, store):
    import shutil

    store.write_episode(0, make_episode())
    root = tmp_path / "store"
    shutil.rmtree(root / "ep_000000" / "views" / "cam_right" / "keypoints")
    _assert_refused(
        root, lambda: EpisodeStore.open(root), "ep_000000 .*views/cam_right/keypoints is missing"
    )


def test_missing_truncated_and_altered_chunks_are_detected(tmp_path, store):
    """zarr alone returns fill values for a missing chunk: opening the store refuses a missing or
    resized chunk file and names the episode; verify() also finds an altered byte (CRC-32)."""
    from mtpi.data.verify import main as verify_main

    store.write_episode(0, make_episode(0))
    store.write_episode(1, make_episode(1))
    root = tmp_path / "store"
    assert EpisodeStore.open(root).verify() == [] and verify_main([str(root)]) == 0
    rgb_dir = root / "ep_000001" / "views" / "cam_left" / "rgb"
    chunk2 = (rgb_dir / "2.0.0.0").read_bytes()
    (rgb_dir / "2.0.0.0").unlink()
    _assert_refused(
        root, lambda: EpisodeStore.open(root), r"ep_000001 .*rgb has 4 of 5 chunk files.*delete"
    )
    ro = EpisodeStore.open(root, verify=False)
    assert_same_episode(ro.read_episode(0), make_episode(0))
    _assert_refused(root, lambda: ro.read_episode(1), r"ep_000001 .*rgb has 4 of 5 chunk files")
    (rgb_dir / "2.0.0.0").write_bytes(chunk2[:-7])  # truncated
    _assert_refused(root, lambda: EpisodeStore.open(root), r"ep_000001 .*2\.0\.0\.0 has \d+ bytes")
    altered = bytearray(chunk2)
    altered[len(altered) // 2] ^= 0xFF  # same size, one byte changed
    (rgb_dir / "2.0.0.0").write_bytes(bytes(altered))
    ro = EpisodeStore.open(root)  # sizes and counts are right: opening stays cheap
    problems = ro.verify()
    assert len(problems) == 1 and "ep_000001" in problems[0] and "checksum" in problems[0]
    assert verify_main([str(root)]) == 1
    (rgb_dir / "2.0.0.0").write_bytes(chunk2)
    assert EpisodeStore.open(root).verify() == []


def test_verify_cli_on_a_non_store_is_a_one_line_error(tmp_path, capsys):
    from mtpi.data.verify import main as verify_main

    assert verify_main([str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:")


def test_corrupt_root_metadata(tmp_path, store):
    root = tmp_path / "store"
    (root / ".zattrs").write_text("{not json")
    _assert_refused(
        root, lambda: EpisodeStore.open(root), "is corrupt: cannot read its root metadata"
    )


def test_unknown_task_refused(tmp_path):
    with pytest.raises(StoreError, match="unknown task 'pour'"):
        EpisodeStore.create_or_open(tmp_path / "s", "pour", "robot")
    with pytest.raises(StoreError, match="unknown embodiment 'dog'"):
        EpisodeStore.create_or_open(tmp_path / "s", "lift", "dog")
    assert not (tmp_path / "s").exists()


def _declare_pickle_filter(ep_dir: Path, key: str) -> None:
    """Give ``key``'s .zarray numcodecs' pickle filter and list the new file in the episode's
    checksums, as someone who meant it would: every size and CRC-32 still matches."""
    from mtpi.data.store.integrity import _crc32

    zarray = ep_dir / key / ".zarray"
    meta = json.loads(zarray.read_text())
    meta["filters"] = [{"id": "pickle", "protocol": 5}]
    zarray.write_text(json.dumps(meta))
    sums = json.loads((ep_dir / ".checksums.json").read_text())
    sums[f"{key}/.zarray"] = [zarray.stat().st_size, _crc32(zarray)]
    (ep_dir / ".checksums.json").write_text(json.dumps(sums))


def test_a_codec_the_writer_never_uses_is_refused(tmp_path, store, capsys):
    """An array declaring numcodecs' pickle filter (checksums matching): verify and opening the
    store (training, reading) refuse it with one line naming the array and the codec, exit 2,
    and nothing is decoded or changed; the allow-list is the writer's own codecs."""
    from mtpi.data.store.codecs import ARRAY_COMPRESSOR, COMPRESSORS, FILTERS, RGB_COMPRESSOR
    from mtpi.data.verify import main as verify_main

    assert {RGB_COMPRESSOR.codec_id, ARRAY_COMPRESSOR.codec_id} == COMPRESSORS and not FILTERS
    store.write_episode(0, make_episode(0))
    store.write_episode(1, make_episode(1))
    root = tmp_path / "store"
    _declare_pickle_filter(root / "ep_000001", "truth/contact")
    before = tree_digest(root)
    why = r"ep_000001 .*array truth/contact declares filter 'pickle'.*re-collect"
    assert verify_main([str(root)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and re.search(why, err[0]), err
    _assert_refused(root, lambda: EpisodeStore.open(root), why)
    ro = EpisodeStore.open(root, verify=False)
    assert_same_episode(ro.read_episode(0), make_episode(0))
    _assert_refused(root, lambda: ro.read_episode(1), why)
    _assert_refused(root, lambda: ro.read_array(1, "truth/contact"), why)
    assert tree_digest(root) == before


def test_training_refuses_a_store_with_a_foreign_codec(tmp_path, store):
    """``python -m mtpi.train`` on that store: exit 2 and the one line, before any step."""
    from tests.cli import run_cli

    for i in range(3):
        store.write_episode(i, make_episode(i))
    root = tmp_path / "store"
    _declare_pickle_filter(root / "ep_000002", "views/cam_left/rgb")
    before = tree_digest(root)
    args = ["experiment=smoke", f"data.robot_path={root}", "data.human_path=null"]
    proc = run_cli("mtpi.train", *args, f"out={tmp_path / 'run'}", f"hydra.run.dir={tmp_path}/h")
    err = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(err) == 1, proc.stderr
    assert "views/cam_left/rgb declares filter 'pickle'" in err[0], err
    assert tree_digest(root) == before and not (tmp_path / "run" / "checkpoints").exists()
