"""Parking an unfinished run in one file that git keeps, so it can outlive a session.

A run streams its frames and checkpoints to ``OUT.npz.partial/``
(:func:`grains.runner.work_dir`), which git ignores: a machine that keeps only
what is committed loses it, and a run longer than a working session (a 120 d
box at a = 7.7 takes about 5 h of a core) could then never finish.
:func:`park_run` packs that directory into ``OUT.npz.parked.tar.xz``
(:data:`PARKED_SUFFIX`), a file that can be committed; ``--resume``
(:func:`grains.runner.run`) restores it when the work directory has no
checkpoint, and a finished run deletes it.

The archive holds the checkpoint, read first, then the frame files: a frame
file is then at least as long as the checkpoint says, and the frames a live run
writes after it are dropped on resume (``FrameWriter`` truncates to the
checkpoint's count), so a run can be parked while it runs. Members are plain
file names, read back only from archives this module wrote (names are checked,
nothing outside the work directory is written). Neither xz's container nor the
members carry a time, so parking the same files twice gives the same bytes.

xz, not gzip: a 59 MB checkpoint of a 65 000-grain run packed to 15.0 MB
with ``xz -6`` against 17.4 with ``gzip -6`` (the command-line tools, 23 Dec
2026), and two such parked runs must fit the data budget beside the stored
runs. Files parked with gzip (``OUT.npz.parked.tar.gz``,
:data:`OLD_PARKED_SUFFIXES`) are still found, restored and discarded; parking
such a run again writes the xz file and removes the gzip one.
"""
from __future__ import annotations

import glob
import io
import lzma
import os
import tarfile

from .atomic import atomic_path, atomic_write_bytes
from .checkpoint import CHECKPOINT_NAME

#: Suffix of a parked run, after the run's ``.npz`` (what :func:`park_run` writes).
PARKED_SUFFIX = ".parked.tar.xz"
#: Suffixes of runs parked by earlier versions (read, never written).
OLD_PARKED_SUFFIXES = (".parked.tar.gz",)
#: Every suffix a parked run may have, the current one first.
PARKED_SUFFIXES = (PARKED_SUFFIX,) + OLD_PARKED_SUFFIXES
#: xz preset of a parked file (xz's default).
XZ_PRESET = 6
#: Suffix of a run's work directory (:func:`grains.runner.work_dir`).
WORK_SUFFIX = ".partial"


def parked_path(out) -> str:
    """The parked file of the run writing ``out``: the one that exists (the current
    suffix first), else ``OUT.npz`` + :data:`PARKED_SUFFIX`."""
    for suffix in PARKED_SUFFIXES:
        if os.path.isfile(os.fspath(out) + suffix):
            return os.fspath(out) + suffix
    return os.fspath(out) + PARKED_SUFFIX


def _work_dir(out) -> str:
    return os.fspath(out) + WORK_SUFFIX


def park_run(out) -> dict:
    """Pack the work directory of the run writing ``out`` into its parked file.

    Returns ``{"run", "parked", "bytes"}``. Raises ValueError if the run has no
    checkpoint (nothing to resume from).
    """
    wd = _work_dir(out)
    checkpoint = os.path.join(wd, CHECKPOINT_NAME)
    if not os.path.isfile(checkpoint):
        raise ValueError(f"{out}: no checkpoint in {wd} to park")
    others = sorted(n for n in os.listdir(wd)
                    if n != CHECKPOINT_NAME and os.path.isfile(os.path.join(wd, n)))
    target = os.fspath(out) + PARKED_SUFFIX
    with atomic_path(target) as tmp:
        with open(tmp, "wb") as raw, \
                lzma.LZMAFile(raw, mode="wb", preset=XZ_PRESET) as xz, \
                tarfile.open(fileobj=xz, mode="w", format=tarfile.PAX_FORMAT) as tar:
            for name in [CHECKPOINT_NAME] + others:
                with open(os.path.join(wd, name), "rb") as fh:
                    data = fh.read()     # the checkpoint first: see the module docstring
                info = tarfile.TarInfo(name)
                info.size, info.mtime, info.mode = len(data), 0, 0o644
                tar.addfile(info, io.BytesIO(data))
    _remove_parked(out, OLD_PARKED_SUFFIXES)     # one parked file per run: the newest
    return {"run": os.fspath(out), "parked": target, "bytes": os.path.getsize(target)}


def unpark_run(out) -> bool:
    """Restore a parked run's work directory if it has no checkpoint; True if restored.

    The parked file is kept (the run may be interrupted again before it is
    parked anew); a finished run removes it (:func:`discard_parked`).
    """
    target = parked_path(out)
    wd = _work_dir(out)
    if not os.path.isfile(target) or os.path.isfile(os.path.join(wd, CHECKPOINT_NAME)):
        return False
    try:
        with tarfile.open(target, mode="r:*") as tar:    # xz, or gzip if parked before
            members = _checked_members(tar, target)
            os.makedirs(wd, exist_ok=True)
            for m in members:
                atomic_write_bytes(os.path.join(wd, m.name), tar.extractfile(m).read())
    except (tarfile.TarError, OSError, EOFError) as exc:
        raise ValueError(f"{target}: cannot restore the parked run: {exc}") from None
    return True


def read_parked_checkpoint(out) -> bytes:
    """The checkpoint bytes inside the parked file of the run writing ``out``, read
    without restoring anything (ValueError if it is missing or not a parked run)."""
    target = parked_path(out)
    try:
        with tarfile.open(target, mode="r:*") as tar:
            _checked_members(tar, target)
            return tar.extractfile(CHECKPOINT_NAME).read()
    except (tarfile.TarError, OSError, EOFError) as exc:
        raise ValueError(f"{target}: cannot read the parked run: {exc}") from None


def _checked_members(tar, target) -> list:
    """The archive's members if it is a parked run: plain files with bare names, the
    checkpoint among them; otherwise ValueError."""
    members = tar.getmembers()
    names = [m.name for m in members]
    if (CHECKPOINT_NAME not in names or
            any(not m.isfile() or os.path.basename(m.name) != m.name
                or m.name in ("", ".", "..") for m in members)):
        raise ValueError(f"{target}: not a parked run (members {names})")
    return members


def discard_parked(out) -> None:
    """Remove the parked file of a finished run, if any (of every suffix)."""
    _remove_parked(out, PARKED_SUFFIXES)


def _remove_parked(out, suffixes) -> None:
    for suffix in suffixes:
        if os.path.exists(os.fspath(out) + suffix):
            os.remove(os.fspath(out) + suffix)


def park(directory) -> list:
    """Park every unfinished run (a work directory with a checkpoint) under ``directory``.

    Returns one :func:`park_run` dict per run, in path order.
    """
    return [park_run(out) for out in checkpointed_runs(directory)]


def checkpointed_runs(directory) -> list:
    """``OUT.npz`` of every run below ``directory`` whose work directory holds a
    checkpoint, in path order (ValueError if ``directory`` does not exist)."""
    return _runs_with(directory, WORK_SUFFIX,
                      lambda path: os.path.isfile(os.path.join(path, CHECKPOINT_NAME)))


def parked_runs(directory) -> list:
    """``OUT.npz`` of every run below ``directory`` with a parked file, in path order."""
    return sorted(set().union(*(_runs_with(directory, suffix, os.path.isfile)
                                for suffix in PARKED_SUFFIXES)))


def _runs_with(directory, suffix, keep) -> list:
    if not os.path.isdir(directory):
        raise ValueError(f"directory {directory} does not exist")
    pattern = os.path.join(os.fspath(directory), "**", "*.npz" + suffix)
    return [p[:-len(suffix)] for p in sorted(glob.glob(pattern, recursive=True)) if keep(p)]
