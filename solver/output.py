"""Output files written whole or not at all, with the user's umask, into folders checked first."""

import csv
import errno
import io
import os
import secrets
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from railsim.errors import RailsimOutputError


def _umask():
    """The process's file-creation mask (read without changing it where the system allows)."""
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except OSError:
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def plain_file_mode():
    """The mode a plain ``open`` gives a new file: 0666 less the umask (``mkstemp``'s files are 0600)."""
    return 0o666 & ~_umask()


def check_writable_folder(folder, what):
    """Refuse a folder that is missing, not a folder, or in which a file cannot be created.

    The check creates and removes a temporary file, since permission bits do
    not tell (root, read-only mounts, immutable folders, ACLs).

    Raises
    ------
    RailsimOutputError
    """
    folder = Path(folder)
    if not folder.is_dir():
        reason = "is not a folder" if folder.exists() else "does not exist; create it first"
        raise RailsimOutputError(f"{what}: folder '{folder}' {reason}")
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise RailsimOutputError(f"{what}: cannot write into folder '{folder}' ({exc.strerror}); "
                                 "choose a writable folder") from None


def check_output_path(path, suffixes):
    """The output path as a Path, after checking its suffix, its folder and what is in its place.

    Parameters
    ----------
    path : str or Path
    suffixes : tuple of str
        Accepted suffixes, lower case with the dot (``(".csv", ".npz")``).

    Raises
    ------
    RailsimOutputError
        If the suffix is not one of ``suffixes``, a folder stands at ``path``,
        or the folder is missing or not writable.
    """
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        raise RailsimOutputError(f"output file '{path}': expected a name ending in {' or '.join(suffixes)}")
    if path.is_dir():
        raise RailsimOutputError(f"output file '{path}' is a folder; give a file name")
    check_writable_folder(path.parent, f"output file '{path}'")
    return path


def check_output_folder(folder, what="output folder"):
    """The output folder as a Path: an existing writable folder, or one whose parent is writable.

    Raises
    ------
    RailsimOutputError
    """
    folder = Path(folder)
    if folder.exists():
        if not folder.is_dir():
            raise RailsimOutputError(f"{what} {folder}: a file of that name exists; expected a folder")
        check_writable_folder(folder, f"{what} {folder}")
    else:
        check_writable_folder(folder.parent, f"{what} {folder}")
    return folder


def _write_error(path, exc, outcome="nothing was written"):
    """The one-line RailsimOutputError of a write of ``path`` the system refused with ``exc`` (an OSError).

    ``outcome`` says what is left; a full disk also gets its fix. The error keeps ``exc`` as
    ``os_error``, so that `write_together` words it once for a file written among others.
    """
    fix = ": free some space on its disk or choose another folder, and run again" if exc.errno == errno.ENOSPC else ""
    error = RailsimOutputError(f"cannot write '{path}' ({exc.strerror or exc}); {outcome}{fix}")
    error.os_error = exc
    return error


def atomic_write(path, write):
    """Call ``write(file_object)`` on a temporary file, then move it to ``path``.

    The file gets the mode a plain ``open`` would give it (0666 less the
    umask). A failure at any point leaves ``path`` as it was and no
    temporary file.

    Raises
    ------
    RailsimOutputError
        If the system refuses the write (a full disk, a lost permission).
    """
    path = Path(path)
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        with os.fdopen(fd, "wb") as handle:
            write(handle)
        os.chmod(tmp, plain_file_mode())
        os.replace(tmp, path)
    except OSError as exc:
        raise _write_error(path, exc) from None
    finally:
        if tmp is not None and Path(tmp).exists():
            Path(tmp).unlink()


def write_together(jobs):
    """Write several output files so that a failure leaves none of them half-done.

    Each file is first written whole under a hidden temporary name beside its target (same
    suffix), and only when every one is written are they all moved into place.

    Parameters
    ----------
    jobs : list of (path, write)
        ``write(path)`` writes one file at ``path`` (``SimulationResult.save``, ``save_figure``).

    Returns
    -------
    list of Path
        The targets, in order.

    Raises
    ------
    RailsimOutputError
        If one cannot be written, in one line naming it (a full disk: with the fix); no target
        has then been changed, unless a move into place fails after others (the line names them).
    """
    staged, moved = [], []
    try:
        for path, write in jobs:
            path = Path(path)
            temporary = path.with_name(f".{path.stem}.{secrets.token_hex(4)}.partial{path.suffix}")
            staged.append((temporary, path))
            write(temporary)
        for temporary, path in staged:
            os.replace(temporary, path)
            moved.append(str(path))
    except (OSError, RailsimOutputError) as exc:
        # a move that fails after others (rare: all are renames in place) leaves those written
        outcome = f"only {', '.join(moved)} written" if moved else "none of the outputs was written"
        failure = exc if isinstance(exc, OSError) else getattr(exc, "os_error", None)
        if failure is not None:
            raise _write_error(path, failure, outcome) from None
        detail = str(exc).replace(str(temporary), str(path))
        raise RailsimOutputError(f"cannot write '{path}' ({detail}); {outcome}") from None
    finally:
        for temporary, _ in staged:
            temporary.unlink(missing_ok=True)
    return [path for _, path in staged]


@contextmanager
def output_folder(folder):
    """Make ``folder`` (already checked by `check_output_folder`) for the writes in the ``with`` block.

    A folder this call makes is removed again if the block fails (its files are written
    together, `write_together`, so none is left in it); one that existed is left as it was.

    Raises
    ------
    RailsimOutputError
        If the folder cannot be made.
    """
    folder = Path(folder)
    try:
        folder.mkdir()
        made = True
    except FileExistsError:
        made = False
    except OSError as exc:
        raise _write_error(folder, exc) from None
    try:
        yield folder
    except BaseException:
        if made:
            try:
                folder.rmdir()
            except OSError:  # not empty: something else wrote into it meanwhile
                pass
        raise


def write_arrays(path, arrays):
    """Write named arrays to ``path`` as .npz (numpy) or .mat (MATLAB) by its suffix, atomically.

    Parameters
    ----------
    path : Path
        Already checked by `check_output_path`.
    arrays : dict of str to ndarray
    """
    if Path(path).suffix.lower() == ".npz":
        atomic_write(path, lambda handle: np.savez(handle, **arrays))
    else:
        from scipy.io import savemat

        atomic_write(path, lambda handle: savemat(handle, arrays))


def csv_text(header, rows, comments=(), number_format=None):
    """The text of a CSV table: ``#`` comment lines, a header line, one line per row.

    Parameters
    ----------
    header : sequence of str
    rows : ndarray of shape (k, len(header)), or iterable of sequences, or of dicts keyed by
        ``header`` (a missing key: an empty field)
    comments : sequence of str
        Lines written first, each after ``# ``.
    number_format : str, optional
        printf-style format of floats (e.g. ``"%.10g"``); default: Python's shortest exact form.
    """
    buffer = io.StringIO()
    for line in comments:
        buffer.write(f"# {line}\n")
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    if isinstance(rows, np.ndarray):  # a numeric table: numpy's writer, much faster
        np.savetxt(buffer, rows, delimiter=",", fmt=number_format or "%.17g")
        return buffer.getvalue()
    for row in rows:
        values = [row.get(name, "") for name in header] if isinstance(row, dict) else row
        if number_format is not None:
            values = [number_format % v if isinstance(v, (float, np.floating)) else v for v in values]
        writer.writerow(values)
    return buffer.getvalue()


def write_csv(path, header, rows, comments=(), number_format=None):
    """Write `csv_text` to ``path`` whole or not at all (`atomic_write`); returns the path."""
    text = csv_text(header, rows, comments, number_format)
    atomic_write(path, lambda handle: handle.write(text.encode()))
    return Path(path)
