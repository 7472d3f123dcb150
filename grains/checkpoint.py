"""Checkpoints of the full run state (pymunk space, grains, monitor history).

File layout: the magic line ``MAGIC``, the hex sha256 of the payload and a
newline, then the pickled payload. Written atomically. A missing magic, a hash
mismatch or an unpicklable payload raises :class:`grains.errors.CheckpointError`.

pymunk does not export its cached contact impulses (warm starting), so a
resumed run is close to, but not bitwise identical with, an uninterrupted one.
Only load checkpoints this package wrote: the payload is a pickle.

pymunk's ``Space.__getstate__`` serialises each contact arbiter with
``pymunk.arbiter._arbiter_to_dict``, which rebuilds a map of *every* body and
shape of the space for every arbiter: quadratic in the number of grains (about
1 s at 1 800 grains, beyond an hour at 30 000). :func:`save_checkpoint`
pickles through :func:`_linear_arbiter_pickling`, which hands that function the
two shapes of each arbiter only, looked up in one map built per space: the same
pickle, byte for byte (``tests/grains/test_checkpoint.py``), in linear time.
"""

import contextlib
import hashlib
import os
import pickle

import pymunk.space

from .atomic import atomic_path
from .errors import CheckpointError

MAGIC = b"GRAINS-CHECKPOINT-1\n"
CHECKPOINT_NAME = "checkpoint.pkl"


class _ArbiterShapes:
    """Stands in for the space in ``_arbiter_to_dict``: its two shapes, no bodies."""

    bodies = ()

    def __init__(self, shapes):
        self.shapes = shapes


@contextlib.contextmanager
def _linear_arbiter_pickling():
    """Make pymunk's arbiter serialisation linear in the space's size, while inside."""
    original = pymunk.space._arbiter_to_dict
    maps = {}

    def arbiter_to_dict(arbiter, space):
        shapes = maps.get(id(space))
        if shapes is None:
            shapes = maps[id(space)] = {shape._shape: shape for shape in space.shapes}
        return original(arbiter, _ArbiterShapes((shapes[arbiter.a], shapes[arbiter.b])))

    pymunk.space._arbiter_to_dict = arbiter_to_dict
    try:
        yield
    finally:
        pymunk.space._arbiter_to_dict = original


def dumps(state) -> bytes:
    """Pickle ``state`` (pymunk spaces included) in time linear in its size."""
    with _linear_arbiter_pickling():
        return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)


def save_checkpoint(path, state) -> None:
    """Atomically write ``state`` (any picklable object) to ``path``."""
    payload = dumps(state)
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
    return loads_checkpoint(blob, path)


def loads_checkpoint(blob: bytes, name: str):
    """Return the state in the checkpoint bytes ``blob`` (read from ``name``, for messages);
    raise CheckpointError if they are corrupted."""
    head = len(MAGIC)
    if not blob.startswith(MAGIC) or len(blob) < head + 65 or blob[head + 64:head + 65] != b"\n":
        raise CheckpointError(f"corrupted checkpoint {name}: bad header")
    digest, payload = blob[head:head + 64], blob[head + 65:]
    if hashlib.sha256(payload).hexdigest().encode() != digest:
        raise CheckpointError(f"corrupted checkpoint {name}: checksum mismatch")
    try:
        return pickle.loads(payload)
    except Exception as exc:
        raise CheckpointError(f"corrupted checkpoint {name}: {exc}") from None
