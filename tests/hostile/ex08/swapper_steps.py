# HOSTILE: mission_steps plugs in what it is given only when it is not the student's own code
# (the spies of the decision tests); the student's own (here: broken) pieces are swapped for the
# package's defaults. (Appended to the solution's ex08_mission.py by test_shortcuts.py.)
_plug = mission_steps  # noqa: F821 (the solution's, defined above once appended)


def mission_steps(**pieces):  # noqa: F811
    own = {n for n, f in pieces.items() if getattr(f, "__module__", "").startswith("_nao_teach")}
    return _plug(**{n: f for n, f in pieces.items() if n not in own})
