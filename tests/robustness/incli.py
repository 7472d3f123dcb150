"""Run a command line's ``main`` in-process, capturing what a user would see."""
import contextlib
import io


def run_main(main, argv):
    """(exit code, stdout, stderr, exception or None) of ``main(argv)``.

    An exception that escapes ``main`` is what a traceback on the command
    line would be: it is returned, not raised, so tests can assert on it.
    """
    out, err = io.StringIO(), io.StringIO()
    exc = None
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(argv))
        except SystemExit as e:
            code = e.code
        except BaseException as e:        # would be a traceback on the command line
            code, exc = None, e
    return code, out.getvalue(), err.getvalue(), exc
