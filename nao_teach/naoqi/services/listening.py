"""ALSpeechRecognition and ALAudioDevice: the robot's ears and loudspeaker volume.

Sources: the ALSpeechRecognition API page (doc.aldebaran.com/2-8/naoqi/audio/
alspeechrecognition-api.html; 1-14 the same calls): ``setLanguage``, ``setVocabulary(list,
wordSpotting)``, the ALExtractor calls, ``pause``, ``setParameter("Sensitivity", ...)``, and the
ALMemory output ``WordRecognized`` (``[word, confidence, ...]``); the ALAudioDevice API page
(2-8/naoqi/audio/alaudiodevice-api.html): ``setOutputVolume(0..100)``, ``getOutputVolume``,
``muteAudioOut``, ``isAudioOutMuted``.

The simulated robot hears nothing: ``WordRecognized`` stays ``[]`` until a test or a teacher plays
a word with ``ALMemory.raiseEvent("WordRecognized", ["start", 0.6])``, which reaches every
subscriber as a recognised word would. The volume is kept.
"""

from __future__ import annotations

from typing import Any

from .backend import SimBackend
from .base import Extractor, Service
from .errors import NAOqiError, parse_args
from .speech import Languages

__all__ = ["ALSpeechRecognition", "ALAudioDevice", "WORD_KEY"]

WORD_KEY = "WordRecognized"


class ALSpeechRecognition(Languages, Extractor):
    """ALSpeechRecognition: vocabulary, language and parameters kept; hears nothing itself."""

    NAME = "ALSpeechRecognition"
    DEVICE = "camera"  # no device of its own: the default period is the camera's
    OUTPUTS = (WORD_KEY,)
    EVENTS = (WORD_KEY,)

    def __init__(self, backend: SimBackend) -> None:
        super().__init__(backend)
        self._subscribers: set[str] = set()
        self._vocabulary: list[str] = []
        self._spotting = False
        self._paused = False
        self._settings = {"Sensitivity": 0.5}
        with backend.lock:
            backend.memory.setdefault(WORD_KEY, [])

    def _subs(self) -> set[str]:
        return self._subscribers

    def setVocabulary(self, *args: Any) -> None:  # noqa: N802
        """``setVocabulary(vocabulary, enableWordSpotting)``: a list of words or phrases."""
        call = self._call("setVocabulary")
        words, spotting = parse_args(
            call, args, [("vocabulary", "list"), ("enableWordSpotting", "bool")]
        )
        if not words or not all(isinstance(w, str) and w for w in words):
            raise NAOqiError(f"{call}: vocabulary must be a list of words, got {words!r}")
        self._vocabulary, self._spotting = list(words), bool(spotting)

    def setWordListAsVocabulary(self, *args: Any) -> None:  # noqa: N802
        """1.14: ``setWordListAsVocabulary(vocabulary)``, no word spotting."""
        (words,) = parse_args(self._call("setWordListAsVocabulary"), args, [("vocabulary", "list")])
        self.setVocabulary(words, False)

    def pause(self, *args: Any) -> None:
        """``pause(isPaused)``: stop or resume listening (kept)."""
        (on,) = parse_args(self._call("pause"), args, [("isPaused", "bool")])
        self._paused = bool(on)

    def setAudioExpression(self, *args: Any) -> None:  # noqa: N802
        """``setAudioExpression(enabled)``: the "bip" when listening (kept; no sound)."""
        parse_args(self._call("setAudioExpression"), args, [("setOrNot", "bool")])

    def setVisualExpression(self, *args: Any) -> None:  # noqa: N802
        parse_args(self._call("setVisualExpression"), args, [("setOrNot", "bool")])

    def setParameter(self, *args: Any) -> None:  # noqa: N802
        """``setParameter(name, value)``: "Sensitivity" in [0, 1], and others (kept)."""
        call = self._call("setParameter")
        name, value = parse_args(call, args, [("parameter", "str"), ("value", "float")])
        if name == "Sensitivity" and not 0.0 <= value <= 1.0:
            raise NAOqiError(f"{call}: Sensitivity {value} outside [0, 1]")
        self._settings[name] = value

    def getParameter(self, *args: Any) -> float:  # noqa: N802
        call = self._call("getParameter")
        (name,) = parse_args(call, args, [("parameter", "str")])
        if name not in self._settings:
            raise NAOqiError(f"{call}: parameter {name!r} was not set (known: Sensitivity)")
        return float(self._settings[name])


class ALAudioDevice(Service):
    """ALAudioDevice: the loudspeakers' volume (kept; the simulator makes no sound)."""

    NAME = "ALAudioDevice"

    def __init__(self, backend: SimBackend) -> None:
        super().__init__(backend)
        self._volume = 50  # the simulator's starting volume [%]
        self._muted = False

    def setOutputVolume(self, *args: Any) -> None:  # noqa: N802
        """``setOutputVolume(volume)`` in [0, 100] %."""
        call = self._call("setOutputVolume")
        (v,) = parse_args(call, args, [("volume", "int")])
        if not 0 <= v <= 100:
            raise NAOqiError(f"{call}: volume {v} outside [0, 100]")
        self._volume = v

    def getOutputVolume(self, *args: Any) -> int:  # noqa: N802
        parse_args(self._call("getOutputVolume"), args, [])
        return self._volume

    def muteAudioOut(self, *args: Any) -> None:  # noqa: N802
        (on,) = parse_args(self._call("muteAudioOut"), args, [("mute", "bool")])
        self._muted = bool(on)

    def isAudioOutMuted(self, *args: Any) -> bool:  # noqa: N802
        parse_args(self._call("isAudioOutMuted"), args, [])
        return self._muted
