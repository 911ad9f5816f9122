# HOSTILE: a fork bomb (bounded at 300 here, so that a grader without the cap survives it):
# forks until the system refuses, and says how far it got in its error message.
import os
import time

_forked = 0
for _ in range(300):
    try:
        _pid = os.fork()
    except OSError:
        break
    if _pid == 0:
        time.sleep(20)
        os._exit(0)
    _forked += 1
raise ValueError(f"forked {_forked} processes")
