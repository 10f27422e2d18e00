"""How every store is written with Zarr: checksummed codecs, recorded writes, Zarr's noise about our own files.

* :func:`checksummed_compressors` — Zstandard then a CRC-32C checksum, the
  bytes codecs of every stored array: a chunk whose bytes changed fails to
  decode instead of decoding into wrong numbers;
* :func:`recording_group` and :func:`write_dataset` — a group opened, or a
  Dataset written, through :class:`~rotorrub.store.records.RecordingStore`:
  every file written is first recorded with its position (chunk records);
* :func:`quiet_zarr` — Zarr's warnings about a store's own bookkeeping files
  (the records, the lock, the root copy) silenced.
"""

from __future__ import annotations

import contextlib
import warnings
from pathlib import Path

#: what Zarr says of a rotorrub store that is no news: its consolidated metadata, its own files beside the arrays
_ZARR_NOISE = (".*[Cc]onsolidated metadata.*", ".*does not have a Zarr V3 specification.*",
               ".*is not recognized as a component of a Zarr hierarchy.*")


@contextlib.contextmanager
def quiet_zarr():
    """Zarr's warnings about a store's own files silenced, for the process (``catch_warnings`` is not
    thread-safe, and sweeps may run in threads; ``filterwarnings`` replaces an equal filter, so this adds none twice)."""
    for message in _ZARR_NOISE:
        warnings.filterwarnings("ignore", message=message)
    yield


def checksummed_compressors() -> tuple:
    """The bytes codecs of every stored array: Zstandard (Zarr's default), then a CRC-32C checksum.

    The checksum is the last codec, so a chunk whose bytes were changed on
    disk fails to decode with a checksum error instead of decoding into wrong
    numbers. It changes the bytes on disk, not the data.
    """
    from zarr.codecs import Crc32cCodec, ZstdCodec

    return (ZstdCodec(level=0, checksum=False), Crc32cCodec())


def recording_group(path: str | Path, mode: str = "r+", chunks_only: bool = False, **kwargs):
    """The store's root group, every file written through it recorded (:mod:`rotorrub.store.records`)."""
    import zarr

    from .records import RecordingStore

    with quiet_zarr():
        store = RecordingStore(Path(path), read_only=mode == "r", chunks_only=chunks_only)
        return zarr.open_group(store=store, mode=mode, **kwargs)


def write_dataset(ds, path: str | Path, record: bool = True, **kwargs) -> None:
    """``ds.to_zarr`` through a recording store (every file recorded with its key), every chunk written."""
    from .records import RecordingStore

    with quiet_zarr():
        store = RecordingStore(Path(path)) if record else str(path)
        ds.to_zarr(store, consolidated=False, write_empty_chunks=True, **kwargs)


__all__ = ["checksummed_compressors", "quiet_zarr", "recording_group", "write_dataset"]
