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

from mtpi.data.store.integrity import CHECKSUMS, StoreError, refuse_a_file
from mtpi.data.store.reader import EpisodeStore
from mtpi.data.store.writer import STAGING_DIR

__all__ = ["CHECKSUMS", "STAGING_DIR", "EpisodeStore", "StoreError", "refuse_a_file"]
