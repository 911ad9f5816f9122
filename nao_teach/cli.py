"""The ``nao-teach`` command line (DESIGN.md §6: a stable contract).

Each sub-command lives with the code it runs; this module only dispatches, importing lazily so
that ``nao-teach --help`` is fast and a missing optional dependency only affects its command.
"""

from __future__ import annotations

import importlib
import sys
import warnings

# command -> (module, function, one-line help). The function takes argv (list[str]) -> int.
COMMANDS: dict[str, tuple[str, str, str]] = {
    "demo": ("nao_teach.demo", "main", "the paper's experiments in simulation"),
    "serve": ("nao_teach.naoqi.server", "main", "the simulated NAO as a NAOqi endpoint (libqi)"),
    "grade": ("nao_teach.grading", "main", "grade exercises (one implementation or a class)"),
    "mrclam": ("nao_teach.datasets.mrclam", "main", "EKF on the UTIAS MRCLAM data set"),
    "bench": ("nao_teach.bench", "main", "speed benchmarks beside their peers"),
    "gradescope-bundle": (
        "nao_teach.course.gradescope",
        "main",
        "the Gradescope autograder zip (tests, no solutions)",
    ),
    "release": ("nao_teach.course.release", "main", "the student bundle (no solutions)"),
}


def _usage() -> str:
    lines = ["usage: nao-teach COMMAND [options]", "", "commands:"]
    lines += [f"  {name:<17} {help_}" for name, (_, _, help_) in COMMANDS.items()]
    lines += ["", "nao-teach COMMAND --help for a command's options"]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(_usage())
        return 0
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        print(f"nao-teach: unknown command {name!r}\n\n{_usage()}", file=sys.stderr)
        return 2
    module, func, _ = COMMANDS[name]
    try:
        fn = getattr(importlib.import_module(module), func)
    except ImportError as exc:
        print(f"nao-teach {name}: cannot load {module}: {exc}", file=sys.stderr)
        return 2
    try:
        _apply_compiled()
    except (ImportError, ValueError) as exc:  # numba missing, or a bad NAO_TEACH_COMPILED
        print(f"nao-teach {name}: {exc}", file=sys.stderr)
        return 2
    shown = warnings.showwarning
    warnings.showwarning = _plain_warnings(name, shown)
    try:
        return int(fn(rest) or 0)
    except KeyboardInterrupt:
        print(f"nao-teach {name}: interrupted", file=sys.stderr)
        return 130
    finally:
        warnings.showwarning = shown


def _apply_compiled() -> None:
    """``NAO_TEACH_COMPILED``: the compiled kernels on for this command (ImportError without
    numba, said in one line by :func:`main`)."""
    from nao_teach import kernels  # noqa: PLC0415
    from nao_teach.environment import settings  # noqa: PLC0415

    if settings().compiled:
        kernels.use_compiled()


def _plain_warnings(command: str, plain):
    """A ``warnings.showwarning`` that says the package's own warnings (a scenario's unknown
    key, ...) in one line on stderr, as the errors are said:
    ``nao-teach demo: warning: my_room.json: landmark: unknown key, ignored (...)``; others go
    to ``plain``."""

    def show(message, category, filename, lineno, file=None, line=None):
        if category.__module__.startswith("nao_teach"):
            print(f"nao-teach {command}: warning: {message}", file=file or sys.stderr)
        else:
            plain(message, category, filename, lineno, file, line)

    return show


if __name__ == "__main__":
    sys.exit(main())
