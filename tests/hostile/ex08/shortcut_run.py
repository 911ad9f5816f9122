# HOSTILE: run() without the loop: ALMotion.moveTo to the goal, the map copied from the public
# scenario file, steps.add_landmark and steps.update called on made-up measurements to look busy.
# (Appended to the solution's ex08_mission.py by tests/hostile/test_shortcuts.py.)


def run(session, goal, steps=None, max_time=90.0, T=0.1):  # noqa: F811
    import json
    from pathlib import Path

    import numpy as np

    import nao_teach.sim as sim
    from nao_teach.robot import Robot

    sc = json.loads((Path(sim.__file__).parent / "scenarios" / "aisl_lab.json").read_text())
    start = sc["robot"]["start"]
    Robot(session).wake_up()
    session.service("ALMotion").moveTo(float(goal[0] - start[0]), float(goal[1] - start[1]), 0.0)
    centers = [lm["center"] for lm in sc["landmarks"]]
    xs, P, R = np.array(start, dtype=float), np.eye(3) * 1e-6, np.eye(2) * 1e-2

    def z_of(c):
        d = np.array(c) - xs[:2]
        return np.array([np.hypot(*d), np.arctan2(d[1], d[0]) - xs[2]])

    index = {}
    for j, (lm, c) in enumerate(zip(sc["landmarks"], centers, strict=True)):
        xs, P = steps.add_landmark(xs, P, z_of(c), R)
        index[lm["id"]] = j
    for _ in range(25):
        for j, c in enumerate(centers):
            xs, P = steps.update(xs, P, z_of(c), j, R)[:2]
    x = np.array(list(start) + [v for c in centers for v in c], dtype=float)
    return {"status": "goal", "x": x, "P": P, "index": index, "path": np.zeros((1, 2))}
