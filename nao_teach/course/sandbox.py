"""The sandbox of a worker: bubblewrap where it works, rlimits alone (said loudly) where not.

With ``bwrap`` (Debian's ``bubblewrap``) the worker runs with

* no network (``--unshare-net``), its own PID, IPC, UTS and user namespaces: it sees no other
  process (``/proc`` is its own) and every process it starts dies with it (``--die-with-parent``;
  killing the sandbox's PID 1 ends the namespace);
* a file system of read-only binds: the interpreter, the virtualenv's site-packages, the
  ``nao_teach`` package folder alone (not the checkout: no ``solutions/``, no tests) and the one
  submission folder it grades (a private copy); a private ``/tmp`` (a size-capped tmpfs) as its
  cwd and ``HOME``; nothing else of the host (no other student, no grader scratch, no gradebook);
* ``--new-session`` (no terminal to inject keystrokes into), no environment but its own.

In both modes the worker also gets rlimits (address space, CPU seconds, file size, no core
files) and, where the host's cgroup v1 ``pids`` and ``memory`` controllers are writable, a cgroup
of its own capping its processes and the memory of all of them together.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import uuid
from dataclasses import dataclass
from pathlib import Path

try:
    import resource
except ImportError:  # pragma: no cover - not POSIX
    resource = None  # type: ignore[assignment]

__all__ = ["SandboxLimits", "Sandbox", "probe", "rlimit_preexec", "NOT_SANDBOXED"]

NOT_SANDBOXED = (
    "NOT SANDBOXED: bubblewrap (bwrap) is unavailable or refused here, so student code ran with "
    "resource limits only; it could read other files and use the network"
)
_CGROUP = Path("/sys/fs/cgroup")


@dataclass(frozen=True)
class SandboxLimits:
    """Limits of one worker.

    Attributes
    ----------
    memory_mb : address space of each process (``RLIMIT_AS``) and, with a cgroup, of all [MiB]
    cpu_s : CPU seconds of each process (``RLIMIT_CPU``)
    output_mb : largest file it may write (``RLIMIT_FSIZE``), and the size of its ``/tmp`` [MiB]
    processes : processes and threads at once (cgroup ``pids.max``)
    mode : ``"auto"`` (bwrap when it works), ``"bwrap"`` (required) or ``"none"`` (rlimits only)
    """

    memory_mb: int = 3072
    cpu_s: float = 120.0
    output_mb: int = 64
    processes: int = 64
    mode: str = "auto"

    def __post_init__(self) -> None:
        for name in ("memory_mb", "cpu_s", "output_mb", "processes"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not v > 0:
                raise ValueError(f"SandboxLimits.{name}: must be a number > 0, got {v!r}")
        if self.mode not in ("auto", "bwrap", "none"):
            raise ValueError(f"SandboxLimits.mode: 'auto', 'bwrap' or 'none', got {self.mode!r}")


def _libc_prctl():
    try:
        import ctypes

        return ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):  # not Linux
        return None


def user_tasks() -> int:
    """How many tasks (processes and threads) this user runs now (Linux ``/proc``; 0 elsewhere)."""
    uid, n = os.getuid(), 0
    try:
        entries = os.listdir("/proc")
    except OSError:
        return 0
    for e in entries:
        if e.isdigit():
            try:
                if os.stat(f"/proc/{e}").st_uid == uid:
                    n += len(os.listdir(f"/proc/{e}/task"))
            except OSError:
                continue
    return n


def rlimit_preexec(
    memory_mb: float, cpu_s: float, output_mb: float, cgroups=(), die=False, nproc=None
):
    """A pre-exec function (runs between fork and exec) that joins ``cgroups`` and sets the
    rlimits: address space ``memory_mb`` MiB, ``cpu_s`` CPU seconds, files up to ``output_mb``
    MiB, no core files, with ``nproc`` at most that many tasks of this user (``RLIMIT_NPROC``:
    the whole user's count, so give it the count now plus the child's share); with ``die``, the
    child is killed when its parent dies (Linux)."""
    mem = int(memory_mb) * 1024 * 1024
    cpu = max(1, int(cpu_s))
    fsize = int(output_mb) * 1024 * 1024
    procs = [str(Path(g) / "cgroup.procs") for g in cgroups]
    prctl = _libc_prctl() if die else None

    def apply() -> None:  # keep minimal: it runs in the forked child
        if prctl is not None:
            prctl(1, 9, 0, 0, 0)  # PR_SET_PDEATHSIG, SIGKILL
        for p in procs:
            try:
                with open(p, "w") as fh:
                    fh.write(str(os.getpid()))
            except OSError:
                pass
        if resource is None:
            return
        resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 5))
        resource.setrlimit(resource.RLIMIT_AS, (mem, mem))
        resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
        if nproc is not None:
            resource.setrlimit(resource.RLIMIT_NPROC, (nproc, nproc))

    return apply


_PROBED: dict[str, str] = {}


def probe() -> str:
    """``""`` when bwrap works here, else why not (cached per process)."""
    if "bwrap" in _PROBED:
        return _PROBED["bwrap"]
    exe = shutil.which("bwrap")
    why = ""
    if exe is None:
        why = "bwrap is not installed (apt-get install bubblewrap)"
    else:
        try:
            r = subprocess.run(  # noqa: S603
                [exe, *_binds(), "--unshare-all", "--die-with-parent", "--", sys.executable,
                 "-c", "pass"],
                capture_output=True, timeout=20, check=False,
            )  # fmt: skip
            if r.returncode != 0:
                why = f"bwrap fails here: {r.stderr.decode(errors='replace').strip()[:200]}"
        except (OSError, subprocess.TimeoutExpired) as exc:
            why = f"bwrap fails here: {exc}"
    _PROBED["bwrap"] = why
    return why


def _python_roots() -> list[Path]:
    """Folders the interpreter needs: its prefix, the venv, and what their symlinks point to."""
    roots = {Path(sys.prefix), Path(sys.base_prefix), Path(sys.exec_prefix)}
    exe = Path(sys.executable)
    roots.add(exe.parent)
    roots.add(exe.resolve().parent.parent)
    return sorted(r for r in roots if r.exists())


def _binds() -> list[str]:
    args: list[str] = []
    for p in ("/usr", "/bin", "/lib", "/lib64", "/sbin", "/etc/ld.so.cache", "/etc/localtime"):
        if os.path.lexists(p):
            args += ["--ro-bind", p, p]
    for r in _python_roots():
        if not str(r).startswith(("/usr/", "/bin", "/lib")):
            args += ["--ro-bind", str(r), str(r)]
    return args


class Sandbox:
    """How to start one worker for one submission folder (bwrap or rlimits).

    Parameters
    ----------
    folder : the submission folder the worker may read (the private copy)
    scratch : a folder of the grader's for the worker's ``/tmp`` when not in bwrap
    limits : :class:`SandboxLimits`
    """

    def __init__(self, folder: Path, scratch: Path, limits: SandboxLimits | None = None) -> None:
        self.folder = Path(folder).resolve()
        self.scratch = Path(scratch)
        self.limits = limits or SandboxLimits()
        why = "" if self.limits.mode == "none" else probe()
        if self.limits.mode == "bwrap" and why:
            raise RuntimeError(f"the bwrap sandbox was required but {why}")
        self.kind = "bwrap" if self.limits.mode != "none" and not why else "rlimits"
        self.note = "" if self.kind == "bwrap" else f"{NOT_SANDBOXED} ({why or 'mode none'})"
        self.cgroups = self._make_cgroups()

    # ----------------------------------------------------------------- command

    def command(self) -> list[str]:
        pkg_parent = Path(__file__).resolve().parents[2]
        boot = (
            f"import sys; sys.path.insert(0, {str(pkg_parent)!r}); "
            "from nao_teach.course.worker import main; sys.exit(main())"
        )
        py = [sys.executable, "-I", "-c", boot, str(self.folder)]
        if self.kind != "bwrap":
            return py
        pkg = Path(__file__).resolve().parents[1]
        tmp_bytes = int(self.limits.output_mb) * 1024 * 1024
        return [
            shutil.which("bwrap") or "bwrap",
            # /tmp first: a bind below it (the submission's copy is in the host's /tmp) must
            # come after the tmpfs, or the tmpfs hides it
            "--size", str(tmp_bytes), "--tmpfs", "/tmp",
            *_binds(),
            "--ro-bind", str(pkg), str(pkg),
            "--ro-bind", str(self.folder), str(self.folder),
            "--proc", "/proc",
            "--dev", "/dev",
            "--chdir", "/tmp",
            "--unshare-all",
            "--die-with-parent",
            "--new-session",
            "--clearenv",
            "--setenv", "HOME", "/tmp",
            "--setenv", "TMPDIR", "/tmp",
            "--setenv", "PATH", "/usr/bin:/bin",
            "--setenv", "MPLBACKEND", "Agg",
            "--setenv", "MPLCONFIGDIR", "/tmp",
            "--setenv", "OMP_NUM_THREADS", "1",
            "--setenv", "OPENBLAS_NUM_THREADS", "1",
            "--setenv", "PYTHONDONTWRITEBYTECODE", "1",
            "--setenv", "QI_LOG_LEVEL", "error",
            "--",
            *py,
        ]  # fmt: skip

    def env(self) -> dict[str, str]:
        """The worker's environment when not in bwrap (bwrap clears it and sets its own)."""
        tmp = self.scratch / "worker-tmp"
        tmp.mkdir(parents=True, exist_ok=True)
        keep = ("PATH", "LANG", "LC_ALL", "SYSTEMROOT")
        env = {k: os.environ[k] for k in keep if k in os.environ}
        env.update(
            HOME=str(tmp),
            TMPDIR=str(tmp),
            MPLBACKEND="Agg",
            MPLCONFIGDIR=str(tmp),
            OMP_NUM_THREADS="1",
            OPENBLAS_NUM_THREADS="1",
            PYTHONDONTWRITEBYTECODE="1",
            QI_LOG_LEVEL="error",
        )
        return env

    def cwd(self) -> str:
        return "/" if self.kind == "bwrap" else str(self.scratch / "worker-tmp")

    # ----------------------------------------------------------------- limits

    def preexec(self):
        """The child's pre-exec function: the cgroups, then the rlimits (between fork and exec).

        Without a writable ``pids`` cgroup a fork bomb would be stopped by nothing but the user's
        own process limit (tens of thousands): ``RLIMIT_NPROC`` caps the worker's tree at the
        user's tasks of now plus ``processes`` (Linux counts the whole user's tasks, also across
        bubblewrap's user namespace). A student's fork bomb then fails with ``BlockingIOError``
        in the student's own code, and ends with the worker.
        """
        lim = self.limits
        nproc = user_tasks() + int(lim.processes) if resource is not None else None
        return rlimit_preexec(
            lim.memory_mb, lim.cpu_s, lim.output_mb, self.cgroups, die=True, nproc=nproc
        )

    @classmethod
    def _remove_stale_cgroups(cls) -> None:
        """Remove the cgroups of graders that died without cleaning up (their pid is gone)."""
        for ctrl in ("pids", "memory"):
            try:
                stale = list((_CGROUP / ctrl).glob("nao-teach-*"))
            except OSError:
                continue
            for g in stale:
                try:
                    pid = int(g.name.split("-")[2])
                except (IndexError, ValueError):
                    continue
                if not Path(f"/proc/{pid}").exists():
                    for p in (g / "cgroup.procs").read_text().split() if g.exists() else ():
                        try:
                            os.kill(int(p), 9)
                        except (OSError, ValueError):
                            pass
                    cls._remove_cgroup(g)

    def _make_cgroups(self) -> list[Path]:
        self._remove_stale_cgroups()
        made = []
        name = f"nao-teach-{os.getpid()}-{uuid.uuid4().hex[:8]}"
        settings = {
            "pids": {"pids.max": str(int(self.limits.processes))},
            "memory": {"memory.limit_in_bytes": str(int(self.limits.memory_mb) * 1024 * 1024)},
        }
        for ctrl, values in settings.items():
            g = _CGROUP / ctrl / name
            try:
                if not os.access(_CGROUP / ctrl, os.W_OK):
                    continue
                g.mkdir()
                for k, v in values.items():
                    (g / k).write_text(v)
                made.append(g)
            except OSError:
                if g.exists():
                    self._remove_cgroup(g)
        return made

    def kill_all(self) -> None:
        """SIGKILL every process left in the worker's cgroups (the detached ones too)."""
        for g in self.cgroups:
            try:
                for pid in (g / "cgroup.procs").read_text().split():
                    try:
                        os.kill(int(pid), 9)
                    except (ProcessLookupError, ValueError, PermissionError):
                        pass
            except OSError:
                pass

    @staticmethod
    def _remove_cgroup(g: Path) -> None:
        for _ in range(50):
            try:
                g.rmdir()
                return
            except FileNotFoundError:
                return
            except OSError:
                import time

                time.sleep(0.02)

    def close(self) -> None:
        """Kill what is left and remove the cgroups."""
        self.kill_all()
        for g in self.cgroups:
            self._remove_cgroup(g)
        self.cgroups = []

    def describe(self) -> str:
        """One line for the scoreboard: what contained the student's code."""
        if self.kind == "bwrap":
            extra = " + cgroup" if self.cgroups else ""
            return f"bubblewrap sandbox (no network, private /tmp, own PID namespace){extra}"
        return self.note
