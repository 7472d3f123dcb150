"""Atomic file writes for grain runs: the names of :mod:`infra.files` (the one implementation).

Kept so that ``grains`` modules import their file helpers from one place.
"""

from infra.files import (atomic_path, atomic_write_bytes, check_writable, file_mode,
                         sha256_bytes, sha256_file, write_json, write_text)

#: Permissions of written files under the umask at import (``0o666 & ~umask``).
FILE_MODE = file_mode()

__all__ = ["atomic_path", "atomic_write_bytes", "write_text", "write_json", "sha256_file",
           "sha256_bytes", "check_writable", "file_mode", "FILE_MODE"]
