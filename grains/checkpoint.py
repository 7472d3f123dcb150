"""Checkpoints of the full run state (pymunk space, grains, monitor history).

File layout: the magic line ``MAGIC``, the hex sha256 of the payload and a
newline, then the pickled payload. Written atomically. A missing magic, a hash
mismatch or an unpicklable payload raises :class:`grains.errors.CheckpointError`.

pymunk does not export its cached contact impulses (warm starting), so a
resumed run is close to, but not bitwise identical with, an uninterrupted one.
Only load checkpoints this package wrote: the payload is a pickle.
"""

import hashlib
import os
import pickle

from .atomic import atomic_path
from .errors import CheckpointError

MAGIC = b"GRAINS-CHECKPOINT-1\n"
CHECKPOINT_NAME = "checkpoint.pkl"


def save_checkpoint(path, state) -> None:
    """Atomically write ``state`` (any picklable object) to ``path``."""
    payload = pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)
    digest = hashlib.sha256(payload).hexdigest().encode()
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(MAGIC + digest + b"\n" + payload)


def load_checkpoint(path):
    """Return the state stored at ``path``; raise CheckpointError naming it if corrupted."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as fh:
            blob = fh.read()
    except OSError as exc:
        raise CheckpointError(f"cannot read checkpoint {path}: {exc.strerror}") from None
    head = len(MAGIC)
    if not blob.startswith(MAGIC) or len(blob) < head + 65 or blob[head + 64:head + 65] != b"\n":
        raise CheckpointError(f"corrupted checkpoint {path}: bad header")
    digest, payload = blob[head:head + 64], blob[head + 65:]
    if hashlib.sha256(payload).hexdigest().encode() != digest:
        raise CheckpointError(f"corrupted checkpoint {path}: checksum mismatch")
    try:
        return pickle.loads(payload)
    except Exception as exc:
        raise CheckpointError(f"corrupted checkpoint {path}: {exc}") from None
