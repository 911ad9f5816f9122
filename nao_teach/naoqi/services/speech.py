"""ALTextToSpeech: the robot's voice, recorded instead of spoken."""

from __future__ import annotations

import re
import sys
from typing import Any

from .backend import SimBackend
from .base import Service
from .errors import NAOqiError, parse_args

__all__ = [
    "Languages",
    "ALTextToSpeech",
    "ALAnimatedSpeech",
    "LANGUAGES",
    "BODY_LANGUAGE_MODES",
    "plain_text",
    "spoken_text",
]

#: languages a NAO ships with (the simulator accepts these for setLanguage)
LANGUAGES = ("English", "French", "Japanese", "Chinese", "Spanish", "German", "Italian")


class Languages:
    """``setLanguage``/``getLanguage``/``getAvailableLanguages`` of the audio modules
    (ALTextToSpeech, ALSpeechRecognition): a mixin over their ``_call``; English at first."""

    _language = "English"

    def setLanguage(self, *args: Any) -> None:  # noqa: N802
        call = self._call("setLanguage")  # type: ignore[attr-defined]
        (lang,) = parse_args(call, args, [("language", "str")])
        if lang not in LANGUAGES:
            raise NAOqiError(f"{call}: language {lang!r} not installed ({', '.join(LANGUAGES)})")
        self._language = lang

    def getLanguage(self, *args: Any) -> str:  # noqa: N802
        parse_args(self._call("getLanguage"), args, [])  # type: ignore[attr-defined]
        return self._language

    def getAvailableLanguages(self, *args: Any) -> list[str]:  # noqa: N802
        parse_args(self._call("getAvailableLanguages"), args, [])  # type: ignore[attr-defined]
        return list(LANGUAGES)


class ALTextToSpeech(Languages, Service):
    """ALTextToSpeech (NAOqi 2.x API page, doc.aldebaran.com/2-8/naoqi/audio/altexttospeech-api).

    The simulator has no loudspeaker: ``say`` records the sentence (``getSaid()`` returns them,
    a simulator-only call) and prints it when the server runs with ``--verbose``; it takes the
    time a robot would take to say it (about 0.07 s a character at speed 100) and raises
    ``ALTextToSpeech/TextStarted`` and ``ALTextToSpeech/TextDone`` as the robot does.
    """

    NAME = "ALTextToSpeech"

    def __init__(self, backend: SimBackend) -> None:
        super().__init__(backend)
        self._volume = 1.0
        self._params: dict[str, float] = {"speed": 100.0, "pitchShift": 1.0, "volume": 100.0}

    def say(self, *args: Any) -> None:
        """``say(text)`` or ``say(text, language)``: blocks while the robot speaks."""
        call = self._call("say")
        text, *lang = parse_args(
            call, args, [("stringToSay", "str")], [("stringToSay", "str"), ("language", "str")]
        )
        if lang and lang[0] not in LANGUAGES:
            raise NAOqiError(f"{call}: language {lang[0]!r} not installed ({', '.join(LANGUAGES)})")
        b = self._b
        text = spoken_text(text)  # what is heard: the TTS tags (\rspd=80\ ...) are not said
        with b.lock:
            b.said.append(text)
        if b.verbose:
            print(f"[ALTextToSpeech] {text}", file=sys.stderr, flush=True)
        b.raise_event("ALTextToSpeech/TextStarted", 1)
        b.dispatch()
        b.sleep(0.07 * len(text) * 100.0 / max(self._params["speed"], 50.0))
        b.raise_event("ALTextToSpeech/TextDone", 1)
        b.dispatch()

    def sayToFile(self, *args: Any) -> None:  # noqa: N802
        """``sayToFile(text, fileName)``: recorded like ``say`` (no file is written)."""
        text, _ = parse_args(self._call("sayToFile"), args, [("text", "str"), ("fileName", "str")])
        with self._b.lock:
            self._b.said.append(text)

    def getSaid(self, *args: Any) -> list[str]:  # noqa: N802
        """Simulator only: every sentence said so far, in order."""
        parse_args(self._call("getSaid"), args, [])
        with self._b.lock:
            return list(self._b.said)

    def stopAll(self, *args: Any) -> None:  # noqa: N802
        parse_args(self._call("stopAll"), args, [])

    def getSupportedLanguages(self, *args: Any) -> list[str]:  # noqa: N802
        return self.getAvailableLanguages(*args)

    def setVolume(self, *args: Any) -> None:  # noqa: N802
        """``setVolume(volume)`` in [0, 1]."""
        call = self._call("setVolume")
        (v,) = parse_args(call, args, [("volume", "float")])
        if not 0.0 <= v <= 1.0:
            raise NAOqiError(f"{call}: volume {v} outside [0, 1]")
        self._volume = v

    def getVolume(self, *args: Any) -> float:  # noqa: N802
        parse_args(self._call("getVolume"), args, [])
        return self._volume

    def setParameter(self, *args: Any) -> None:  # noqa: N802
        """``setParameter(name, value)``: speed [50, 400], pitchShift [1, 4], volume [0, 100]..."""
        name, value = parse_args(
            self._call("setParameter"), args, [("parameter", "str"), ("value", "float")]
        )
        self._params[name] = value

    def getParameter(self, *args: Any) -> float:  # noqa: N802
        call = self._call("getParameter")
        (name,) = parse_args(call, args, [("parameter", "str")])
        if name not in self._params:
            raise NAOqiError(f"{call}: unknown parameter {name!r} ({', '.join(self._params)})")
        return self._params[name]


#: ALAnimatedSpeech's body language modes, by number (setBodyLanguageMode)
BODY_LANGUAGE_MODES = ("disabled", "random", "contextual")
#: ALTextToSpeech's tags, such as ``\pau=500\`` and ``\rspd=80\``
_TTS_TAG = re.compile(r"\\\w+=?[^\\]*\\")
#: the annotations of an animated text: ``^start(animations/...)``, ``^wait(...)``, ``^run(...)``,
#: ``^mode(...)``, ``^stop(...)``, ``^call(...)``
_ANNOTATION = re.compile(r"\^\w+\([^)]*\)")


def spoken_text(text: str) -> str:
    """A text without its ALTextToSpeech tags (``\\pau=500\\``, ``\\rspd=80\\``: the 2.8
    "Using tags for voice tuning" page), spaces collapsed: the words the robot says."""
    return " ".join(_TTS_TAG.sub(" ", text).split())


def plain_text(text: str) -> str:
    """The words of an animated text: its ``^start(...)`` annotations and TTS tags removed."""
    return spoken_text(_ANNOTATION.sub(" ", text))


class ALAnimatedSpeech(Service):
    """ALAnimatedSpeech (doc.aldebaran.com/2-8/naoqi/audio/alanimatedspeech-api.html).

    ``say(text[, configuration])`` says the text without its annotations through
    :class:`ALTextToSpeech` (recorded, timed, its events raised); the 2-D robot makes no
    gestures, so the animations are dropped. The body language mode is kept.
    """

    NAME = "ALAnimatedSpeech"

    def __init__(self, backend: SimBackend) -> None:
        super().__init__(backend)
        self._tts = ALTextToSpeech(backend)
        self._mode = "contextual"

    def say(self, *args: Any) -> None:
        """``say(text)`` or ``say(text, configuration)`` (a dict such as
        ``{"bodyLanguageMode": "contextual"}``); blocks while the robot speaks."""
        call = self._call("say")
        text, *cfg = parse_args(
            call, args, [("text", "str")], [("text", "str"), ("configuration", "any")]
        )
        if cfg and not isinstance(cfg[0], dict):
            raise NAOqiError(f"{call}: configuration must be a dict, got {cfg[0]!r}")
        mode = cfg[0].get("bodyLanguageMode", self._mode) if cfg else self._mode
        if mode not in BODY_LANGUAGE_MODES:
            raise NAOqiError(
                f"{call}: bodyLanguageMode must be one of disabled, random, contextual"
            )
        self._tts.say(plain_text(text))

    def setBodyLanguageMode(self, *args: Any) -> None:  # noqa: N802
        """``setBodyLanguageMode(mode)``: 0 disabled, 1 random, 2 contextual."""
        call = self._call("setBodyLanguageMode")
        (mode,) = parse_args(call, args, [("bodyLanguageMode", "int")])
        if not 0 <= mode < len(BODY_LANGUAGE_MODES):
            raise NAOqiError(f"{call}: bodyLanguageMode must be 0, 1 or 2, got {mode}")
        self._mode = BODY_LANGUAGE_MODES[mode]

    def getBodyLanguageMode(self, *args: Any) -> int:  # noqa: N802
        parse_args(self._call("getBodyLanguageMode"), args, [])
        return BODY_LANGUAGE_MODES.index(self._mode)

    def setBodyLanguageModeFromStr(self, *args: Any) -> None:  # noqa: N802
        call = self._call("setBodyLanguageModeFromStr")
        (mode,) = parse_args(call, args, [("stringBodyLanguageMode", "str")])
        if mode not in BODY_LANGUAGE_MODES:
            raise NAOqiError(f"{call}: mode must be one of disabled, random, contextual")
        self._mode = mode

    def getBodyLanguageModeToStr(self, *args: Any) -> str:  # noqa: N802
        parse_args(self._call("getBodyLanguageModeToStr"), args, [])
        return self._mode
