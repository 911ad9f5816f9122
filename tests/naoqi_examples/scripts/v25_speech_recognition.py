# ruff: noqa  (written as the NAOqi documentation writes it, not in this project's style)
#! /usr/bin/env python
# -*- encoding: UTF-8 -*-
"""ALSpeechRecognition "Getting started" (NAOqi 2.5) and the loudspeaker volume."""
import argparse
import time

import qi


def main(session):
    asr_service = session.service("ALSpeechRecognition")
    memory_service = session.service("ALMemory")
    audio_service = session.service("ALAudioDevice")

    audio_service.setOutputVolume(70)
    print("volume", audio_service.getOutputVolume(), "muted", audio_service.isAudioOutMuted())

    asr_service.pause(True)
    asr_service.setLanguage("English")

    # Example: Adds "yes", "no" and "please" to the vocabulary (without wordspotting)
    vocabulary = ["yes", "no", "please"]
    asr_service.setVocabulary(vocabulary, False)
    asr_service.pause(False)

    heard = []
    subscriber = memory_service.subscriber("WordRecognized")
    subscriber.signal.connect(lambda value: heard.append(value))

    # Start the speech recognition engine with user Test_ASR
    asr_service.subscribe("Test_ASR")
    print("Speech recognition engine started")
    time.sleep(1)
    print("word", memory_service.getData("WordRecognized"), "heard", heard)
    # what a recognised word looks like (played into ALMemory, as the engine would write it)
    memory_service.raiseEvent("WordRecognized", ["yes", 0.62])
    for _ in range(20):
        if heard:
            break
        time.sleep(0.05)
    print("heard", heard)
    asr_service.unsubscribe("Test_ASR")
    print("OK asr", asr_service.getSubscribersInfo())


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--ip", type=str, default="127.0.0.1")
    parser.add_argument("--port", type=int, default=9559)
    args = parser.parse_args()
    session = qi.Session()
    session.connect("tcp://" + args.ip + ":" + str(args.port))
    main(session)
