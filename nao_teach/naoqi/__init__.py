"""The NAOqi layer (DESIGN.md §2, §4): NAOqi-shaped services on the simulator, served in process
(``sim://``) or over real libqi (``nao-teach serve``), and the client for both and a real NAO.

* :mod:`~nao_teach.naoqi.services`: ``SimBackend``, the services, ``SimSession`` (no qi);
* :mod:`~nao_teach.naoqi.client`: ``connect(url)``, ``TcpSession``, ``ALProxy`` (qi lazily);
* :mod:`~nao_teach.naoqi.server`: ``nao-teach serve`` (qi lazily).
"""

from __future__ import annotations

from nao_teach.naoqi.client import (
    ALProxy,
    NAOqiConnectionError,
    NAOqiTimeout,
    connect,
)
from nao_teach.naoqi.services import NAOqiError, SimBackend, SimSession

__all__ = [
    "ALProxy",
    "NAOqiConnectionError",
    "NAOqiError",
    "NAOqiTimeout",
    "SimBackend",
    "SimSession",
    "connect",
]
