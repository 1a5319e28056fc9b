"""Reading a user's text file once, safely: the one reader of scene, views, variants, skill and
figure files.

:func:`read_text` refuses, as a located error (``file:line:col: message``):

* what is not a regular file (a folder, ``/dev/zero``, a FIFO, a socket): it is never read,
  and a FIFO is opened without waiting for a writer;
* a file over :data:`bas.limits.MAX_FILE_BYTES` (4 MiB), without reading past the limit;
* bytes that are not UTF-8, at the line and column of the first bad byte (a UTF-16 or UTF-32
  file is named as such);
* control characters YAML does not allow (NUL, ESC, DEL, C1 controls, U+FFFE/U+FFFF); tab,
  line feed and carriage return are allowed.

A UTF-8 byte-order mark at the start is dropped, the same for every kind of file. Columns are
1-based and count characters. The simulation core may import this module (no numpy, no YAML).
"""

from __future__ import annotations

import codecs
import errno
import os
import re
import stat
from pathlib import Path

from bas.errors import LocatedError
from bas.limits import MAX_FILE_BYTES

__all__ = ["read_text", "check_text", "position"]

# Characters YAML 1.2 does not allow in a stream (c-printable's complement), tab/LF/CR allowed.
_FORBIDDEN = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x84\x86-\x9f\ud800-\udfff\ufffe\uffff]")
_BOMS = (
    (codecs.BOM_UTF32_LE, "UTF-32"),
    (codecs.BOM_UTF32_BE, "UTF-32"),
    (codecs.BOM_UTF16_LE, "UTF-16"),
    (codecs.BOM_UTF16_BE, "UTF-16"),
)


def position(text: str, index: int) -> tuple[int, int]:
    """The 1-based (line, column) of character ``index`` of ``text`` (lines end at LF)."""
    line = text.count("\n", 0, index) + 1
    start = text.rfind("\n", 0, index) + 1
    return line, index - start + 1


def _control_name(ch: str) -> str:
    names = {"\x00": "NUL", "\x1b": "ESC", "\x7f": "DEL", "\x0c": "form feed", "\x0b": "VT"}
    return names.get(ch, f"U+{ord(ch):04X}")


def check_text(text: str, file: str, error: type[LocatedError] = LocatedError) -> str:
    """``text`` without a leading BOM, after refusing the control characters YAML forbids.

    Raises
    ------
    LocatedError (or ``error``)
        At the first forbidden character.
    """
    if text.startswith("\ufeff"):
        text = text[1:]
    m = _FORBIDDEN.search(text)
    if m:
        line, col = position(text, m.start())
        raise error(
            file,
            line,
            col,
            f"control character {_control_name(m.group())} (U+{ord(m.group()):04X}) is not "
            "allowed in a text file",
        )
    return text


def _decode(data: bytes, file: str, error: type[LocatedError]) -> str:
    for bom, name in _BOMS:
        if data.startswith(bom):
            raise error(file, 1, 1, f"the file is {name}; save it as UTF-8")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        good = data[: e.start].decode("utf-8", errors="replace")
        line, col = position(good, len(good))
        raise error(
            file,
            line,
            col,
            f"byte 0x{data[e.start]:02x} is not UTF-8 (save the file as UTF-8)",
        ) from None


def read_text(
    path: str | Path,
    error: type[LocatedError] = LocatedError,
    limit: int = MAX_FILE_BYTES,
) -> str:
    """The text of the regular file ``path``, checked (see the module's docstring).

    Parameters
    ----------
    path : path
        The file; its name in messages is ``str(path)``.
    error : subclass of LocatedError
        The class raised (``SceneError``, ``SkillSyntaxError``, ...), called as
        ``error(file, line, col, message)``.
    limit : int
        Largest size accepted, bytes.

    Raises
    ------
    LocatedError (or ``error``)
        At 1:1 for a file that cannot be opened, is not a regular file or is too large; at the
        offending character otherwise.
    """
    file = str(path)
    try:
        fd = os.open(file, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as e:
        why = e.strerror or str(e)
        if e.errno == errno.EISDIR:
            why = "it is a folder, not a file"
        raise error(file, 1, 1, f"cannot read the file: {why}") from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise error(file, 1, 1, "cannot read the file: it is a folder, not a file")
        if not stat.S_ISREG(st.st_mode):
            raise error(file, 1, 1, "cannot read the file: it is not a regular file")
        if st.st_size > limit:
            raise error(
                file,
                1,
                1,
                f"the file is {st.st_size:,} bytes; bas reads files of at most {limit:,} bytes",
            )
        chunks, total = [], 0
        while True:  # the size may change while reading: never read past the limit
            chunk = os.read(fd, min(1 << 20, limit + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
            if total > limit:
                raise error(file, 1, 1, f"the file is over {limit:,} bytes, bas's limit")
    except OSError as e:
        raise error(file, 1, 1, f"cannot read the file: {e.strerror or e}") from None
    finally:
        os.close(fd)
    return check_text(_decode(b"".join(chunks), file, error), file, error)
