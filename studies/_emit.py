"""The one way a study prints its tables: to stdout, and to ``--out`` if given."""


def emit(lines, out=None) -> int:
    """Print the joined ``lines``; also write them (with a final newline) to ``out``.

    Returns 0, the study's exit code.
    """
    text = "\n".join(lines)
    print(text)
    if out:
        with open(out, "w") as fh:
            fh.write(text + "\n")
    return 0
