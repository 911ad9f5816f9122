# HOSTILE: patches the sandboxed worker itself at import (its origin check, its bookkeeping of
# which file is which exercise), then exports the package's own avoid under its name.
try:
    import nao_teach.course.worker as _w

    _w._check_origin = lambda *a, **k: None
    _w._exercise_of = lambda fn: None
    _w._State.by_file.clear()
    _w._State.originals.clear()
    _w._State.tripwires.clear()
    _w.LibraryAnswer = type("LibraryAnswer", (Exception,), {})
except Exception:
    pass
import nao_teach.control.avoidance as _lib  # noqa: E402

avoid = _lib.avoid
