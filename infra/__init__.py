"""infra: what ``shallow`` and ``grains`` both need, so that neither imports the other.

Imports neither ``shallow``, ``grains`` nor ``compare``; both solver packages
(and ``compare``) import it.

Modules
-------
files       atomic writes (temporary file + fsync + rename, mode ``0o666 & ~umask``),
            sha256 of files, writability probe
storage     checksummed npz files and CSV tables with a JSON sidecar
provenance  library versions, git commit, source hashes
cluster     Dask: a LocalCluster of single-threaded workers or an existing scheduler
fits        power-law fits y = A a^n with 95 % intervals (one rule, documented)
paper       the numbers Larrieu, Staron & Hinch (2006) report (the targets)
"""
