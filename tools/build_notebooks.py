"""Generate ``notebooks/NN_topic.ipynb`` from the cell lists below (outputs cleared).

The notebooks are the course (issue 8, DESIGN §8). They are written here as plain Python lists
of markdown and code cells so that their diffs are reviewable and they can be regenerated:

    .venv/bin/python tools/build_notebooks.py            # write every notebook
    .venv/bin/python tools/build_notebooks.py 01 05      # only these
    .venv/bin/python tools/build_notebooks.py --check    # exit 1 if a notebook is out of date

Rules the cells keep: import the package and the student's exercise module (``IMPL`` toggle),
never define library code (no ``def``; one-line lambdas at most), respect ``NAO_TEACH_FAST=1``,
say in one friendly line when an exercise is not attempted yet (``vwid.try_student`` /
``vwid.attempt``) and still run to the end, and finish with the exercise's graded tests.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]
NB_DIR = ROOT / "notebooks"


def md(text: str) -> nbformat.NotebookNode:
    return nbformat.v4.new_markdown_cell(text.strip("\n"))


def code(text: str) -> nbformat.NotebookNode:
    return nbformat.v4.new_code_cell(text.strip("\n"))


def setup(module: str | None) -> nbformat.NotebookNode:
    """The first code cell of every notebook: imports, FAST and the IMPL toggle."""
    load = (
        f'ex = vwid.load_exercise("{module}", IMPL)  # your functions live in ex.*'
        if module
        else ""
    )
    return code(
        f"""
%matplotlib inline
import os

import matplotlib.pyplot as plt
import numpy as np

import nao_teach
from nao_teach.viz import animate as va
from nao_teach.viz import plots as vp
from nao_teach.viz import widgets as vwid
from nao_teach.viz import world as vw

FAST = os.environ.get("NAO_TEACH_FAST") == "1"  # shorter simulations (the test suite sets it)
# Which implementation to use: "exercises" (your work) or "solutions" (the reference answers).
IMPL = os.environ.get("NAO_TEACH_IMPL", "exercises")
{load}
"""
    )


def grade(exercise: str) -> list[nbformat.NotebookNode]:
    return [
        md(
            f"""
## Grade yourself

The cell below runs the graded tests of `{exercise}` against your `exercises/` (or whatever
`IMPL` says) and prints a scoreboard. From a terminal: `nao-teach grade --impl exercises`.
"""
        ),
        code(f'result = vwid.run_graded_tests("{exercise}", IMPL)'),
    ]


# =============================================================================== 00 welcome
def nb_00() -> list:
    return [
        md(
            r"""
# 00 · Welcome: a NAO that builds a map while it walks

**Objectives** — after this notebook you can

* say what the system of Wen et al. (2014) does, and which part each notebook rebuilds;
* open a session on the simulated NAO and call NAOqi's own services (`ALMotion`, `ALMemory`,
  `ALLaser`, `ALSonar`, `ALLandMarkDetection`, `ALVideoDevice`) — the very calls a real NAO
  answers;
* draw the world, the robot and what its sensors see;
* work through the course and get graded.

**The paper's system in one picture** (paper Fig. 7): the NAO walks towards a goal; its
*camera* tells landmarks (recognised) from obstacles; its *laser head* (Hokuyo URG-04LX)
measures them and **k-means** groups the laser points into objects (eqs. 7–8); **EKF-SLAM**
estimates the robot pose and the landmark positions (eqs. 1–6); a **PI controller** reduces the
gap between where the robot should be and where it is; **sonar** stops and turns it when an
obstacle is closer than 0.3 m.

| step | notebook | exercise |
|---|---|---|
| walking and odometry | 01 | `ex01_motion` |
| laser and k-means (eqs. 7–8) | 02 | `ex02_kmeans` |
| camera: landmark or obstacle? | 03 | `ex03_vision` |
| Kalman filters | 04 | `ex04_kalman` |
| EKF-SLAM (eqs. 1–6) | 05 | `ex05_ekf_slam` |
| PI controller | 06 | `ex06_pi` |
| obstacle avoidance | 07 | `ex07_avoidance` |
| the full mission (Fig. 7) | 08 | `ex08_mission` |
| the real NAO | 09 | — |
"""
        ),
        setup(None),
        md(
            r"""
## The simulated room

`aisl_lab` is the paper's room (about 2 m × 4 m): two landmarks (green labels) and one obstacle
(red; hatched when it can be pushed over). The circle is the start, the star the goal.
"""
        ),
        code(
            """
session = nao_teach.connect("sim://aisl_lab", seed=0)
world = session.backend.world  # the simulator behind the session (simulation only)
ax = vw.world_axes(world)
vw.draw_world(ax, world)
vw.draw_robot(ax, world.true_pose(), label="NAO")
plt.show()
"""
        ),
        md(
            r"""
## NAOqi calls — the same on `sim://` and on a robot

`nao_teach.connect("sim://aisl_lab")` gives an in-process session; on a robot it is
`nao_teach.connect("tcp://<robot-ip>:9559")` and nothing else changes. `ALMotion.moveTo(x, y, θ)`
walks in the robot frame R (x forward, y left, metres and radians) and blocks until done — in
simulation the call advances simulated time, so it returns at once.
"""
        ),
        code(
            """
motion = session.service("ALMotion")
memory = session.service("ALMemory")
sim = session.service("NaoTeachSim")  # simulation only: the ground truth

motion.wakeUp()
print("odometry  getRobotPosition(True):", np.round(motion.getRobotPosition(True), 3))
motion.moveTo(0.4, 0.0, 0.0)
print("after moveTo(0.4, 0, 0):         ", np.round(motion.getRobotPosition(True), 3))
print("true pose (simulation only):     ", np.round(sim.getTruePose(), 3))
"""
        ),
        md(
            r"""
## The sensors

* **Laser** — `ALMemory.getData("Device/Laser/Value")`: 682 rows
  `[length_mm, angle_rad, x_mm, y_mm]`, beam *i* at $(i-384)\,2\pi/1024$; rows that pass the
  filters first, then `[0, 0, 0, 0]`.
* **Sonar** — left and right distances in metres, 0.25–2.55 m, 60° cones.
* **Camera** — `LandmarkDetected`: for each mark its angles $(\alpha, \beta)$ and sizes in
  radians and its ID; and the image itself from `ALVideoDevice`.
"""
        ),
        code(
            """
laser = session.service("ALLaser")
laser.laserON()
session.service("ALSonar").subscribe("welcome")
session.service("ALLandMarkDetection").subscribe("welcome")
session.sleep(0.3)  # let the sensors publish (10 Hz laser and sonar, 5 Hz camera)

rows = memory.getData("Device/Laser/Value")
left = memory.getData("Device/SubDeviceList/US/Left/Sensor/Value")
right = memory.getData("Device/SubDeviceList/US/Right/Sensor/Value")
marks = memory.getData("LandmarkDetected")
print("first laser rows:", rows[:3])
print(f"sonar: left {left:.2f} m, right {right:.2f} m")
print("marks seen:", [m[1][0] for m in marks[1]] if marks else "none")

X = sim.getTruePose()
ax = vw.world_axes(world)
vw.draw_world(ax, world)
vw.draw_camera_fov(ax, X)
vw.draw_sonar(ax, X, left, right)
vw.draw_scan(ax, X, rows, beams=True)
vw.draw_robot(ax, X)
ax.legend(loc="upper right", fontsize=8)
plt.show()
"""
        ),
        md(
            r"""
What the camera sees (320 × 240, rendered from the 2-D world) with the detected marks circled:
"""
        ),
        code(
            """
video = session.service("ALVideoDevice")
handle = video.subscribeCamera("welcome", 0, 1, 11, 5)  # top camera, 320x240, RGB, 5 fps
w, h, layers, *_ , data = video.getImageRemote(handle)[:7]
image = np.frombuffer(data, np.uint8).reshape(h, w, layers)
fig, ax = plt.subplots(figsize=(5, 3.8))
vp.plot_image(ax, image, [m[0][1:5] + m[1] for m in marks[1]] if marks else [])
plt.show()
"""
        ),
        md(
            r"""
## Try it: the laser's detecting length

The paper limits the laser to 20–1500 mm (Table 3). Move the slider: `ALLaser.setDetectingLength`
drops the rows beyond it.
"""
        ),
        code(
            """
vwid.interactive_plot(
    lambda ax, max_mm: (
        laser.setDetectingLength(20, max_mm),
        session.sleep(0.1),
        vw.world_axes(world, ax=ax),
        vw.draw_world(ax, world),
        vw.draw_scan(ax, sim.getTruePose(), memory.getData("Device/Laser/Value"), beams=True),
        vw.draw_robot(ax, sim.getTruePose()),
    ),
    max_mm=vwid.int_slider(1500, 200, 5600, 100, "detecting length [mm]"),
)
"""
        ),
        md(
            r"""
## A walk, animated

`ALMotion.move(vx, vy, ω)` is non-blocking; `session.sleep(dt)` lets simulated time pass. The
black path is the truth, the orange one what the robot's odometry believes.
"""
        ),
        code(
            """
motion.move(0.08, 0.0, 0.12)
samples = vwid.record(
    lambda: session.sleep(0.5),
    lambda: (sim.getTruePose(), motion.getRobotPosition(True)),
    12 if FAST else 40,
)
motion.stopMove()
truth = np.array([s[0] for s in samples])
odometry = np.array([s[1] for s in samples])
va.show(va.animate_run(world, truth, odom_poses=odometry, max_frames=12 if FAST else 40))
"""
        ),
        md(
            r"""
## How to work through the course

1. Open the notebooks in order (`make lab`). Each one starts with its objectives, explains with
   the paper's equations and plots, and has **your turn** cells naming the functions to write
   in `exercises/exNN_topic.py`.
2. Until you write a function, the notebook says so in one line and shows the reference
   behaviour instead, so every notebook runs to the end.
3. To compare with the reference answers run with `NAO_TEACH_IMPL=solutions` (or change `IMPL`
   in the first cell).
4. The last cell of each notebook grades that exercise. From a terminal:
   `nao-teach grade --impl exercises` grades them all.

Here is the grader on exercise 01 (everything is "not attempted yet" until you start):
"""
        ),
        *grade("ex01")[1:],
    ]


# =============================================================================== 01 motion
def nb_01() -> list:
    return [
        md(
            r"""
# 01 · Motion and odometry: why an open-loop NAO drifts

**Objectives**

* know NAO's walk: omnidirectional velocity commands, its limits, the blocking `moveTo`;
* tell **odometry** (what `getRobotPosition(True)` reports) from the truth;
* see why an open-loop walk drifts (paper Fig. 2) and how big the drift is;
* write the odometry motion model $X' = X \oplus \delta$ and its Jacobians — **exercise 01**;
* propagate the pose uncertainty $P' = F_x P F_x^\top + F_u Q F_u^\top$ (paper eq. 2).
"""
        ),
        setup("ex01_motion"),
        md(
            r"""
## NAO's walk

NAOqi's walk limits for NAO v4: MaxStepX 0.08 m, MaxStepY 0.16 m, MaxStepTheta 0.524 rad, about
two steps a second — top speed ≈ 0.1 m/s forward. `ALMotion.moveTo(x, y, θ)` walks to a target
given in the robot frame R **relative to where the odometry believes the robot is**; it stops
when the odometry says it arrived. The real robot slips, its strides are a little longer or
shorter than planned and it curves to one side: it ends somewhere else.
"""
        ),
        code(
            """
from nao_teach.sim.nao import WalkErrorModel, WalkLimits

print(WalkLimits())
run = vwid.open_loop_walk("aisl_lab_no_obstacle", (2.0, 0.0, 0.0), seed=3)
gap = np.hypot(*(run["truth"][-1, :2] - run["odometry"][-1, :2]))
ax = vw.world_axes("aisl_lab_no_obstacle")
vw.draw_world(ax, "aisl_lab_no_obstacle", show_waypoints=False)
vp.plot_trajectories(ax, {"truth": run["truth"], "odometry": run["odometry"]})
ax.set_title(f"moveTo(2, 0, 0): the robot ends {gap:.2f} m from where it believes it is")
plt.show()
"""
        ),
        md(
            r"""
## Paper Fig. 2: many walks

Each seed is another robot on another day: its heading drift, stride error and slips differ.
The end points scatter by tens of centimetres around the 2 m target; the ellipse is their
2σ sample covariance.
"""
        ),
        code(
            """
ends = np.array(
    [
        vwid.open_loop_walk("aisl_lab_no_obstacle", (2.0, 0.0, 0.0), seed=s)["truth"][-1]
        for s in range(6 if FAST else 25)
    ]
)
target = run["odometry"][-1]
fig, ax = plt.subplots(figsize=(5, 4))
ax.plot(ends[:, 0], ends[:, 1], "k.", label="true end points")
ax.plot(*target[:2], "*", color="tab:purple", ms=14, label="where odometry ends")
vp.covariance_ellipse(ax, ends.mean(axis=0), np.cov(ends[:, :2].T), n_sigma=2.0, color="k")
ax.set_aspect("equal")
ax.legend(fontsize=8)
ax.set_title(f"mean miss {np.mean(np.hypot(*(ends[:, :2] - target[:2]).T)):.2f} m")
plt.show()
"""
        ),
        md(
            r"""
### Try it: the walking-error model

Heading drift (rad per metre walked), stride error and slip. Which one makes the biggest miss
after 2 m?
"""
        ),
        code("vwid.open_loop_explorer()"),
        md(
            r"""
## The odometry motion model

Between two readings of `getRobotPosition(True)` the robot moved by a small increment
$\delta = [\Delta x, \Delta y, \Delta\theta]$ expressed in its own frame R *at the start* of
the step. The new pose is the composition

$$
X' = X \oplus \delta = \begin{bmatrix} x + \cos\theta\,\Delta x - \sin\theta\,\Delta y \\
y + \sin\theta\,\Delta x + \cos\theta\,\Delta y \\ \operatorname{wrap}(\theta + \Delta\theta)
\end{bmatrix}
$$

and its Jacobians, which carry the uncertainty forward (paper eq. 2), are

$$
F_x = \frac{\partial X'}{\partial X} = \begin{bmatrix}
1 & 0 & -\sin\theta\,\Delta x - \cos\theta\,\Delta y \\
0 & 1 & \cos\theta\,\Delta x - \sin\theta\,\Delta y \\ 0 & 0 & 1 \end{bmatrix}, \qquad
F_u = \frac{\partial X'}{\partial \delta} = \begin{bmatrix} \cos\theta & -\sin\theta & 0 \\
\sin\theta & \cos\theta & 0 \\ 0 & 0 & 1 \end{bmatrix}.
$$

### Your turn — exercise 01

In `exercises/ex01_motion.py` write

* `wrap_angle(a)` — an angle into $[-\pi, \pi)$;
* `compose(X_WR, delta_R)` — the motion model above;
* `motion_jacobians(X_WR, delta_R)` — $F_x$ and $F_u$.

Then re-run the cells below.
"""
        ),
        code(
            """
from nao_teach import geometry
from nao_teach.estimation import ekf_slam

print("wrap_angle(3π/2) =", vwid.try_student(ex.wrap_angle, 3 * np.pi / 2))
print("compose facing +y, 1 m forward:",
      vwid.try_student(ex.compose, np.array([0.0, 0.0, np.pi / 2]), np.array([1.0, 0.0, 0.0])))
"""
        ),
        md(
            r"""
### Dead reckoning with your `compose`

Take the odometry readings of the walk above, turn them into increments
$\delta_k = X_{k-1}^{-1} \oplus X_k$, and chain them again with your `compose`: you must land on
the odometry (not on the truth — integrating odometry cannot remove its drift).
"""
        ),
        code(
            """
compose = vwid.attempt(ex.compose, geometry.compose)
odo = run["odometry"]
deltas = [geometry.between(a, b) for a, b in zip(odo[:-1], odo[1:])]
X = odo[0]
chained = [X]
for d in deltas:
    X = compose(X, d)
    chained.append(X)
chained = np.array(chained)
print(f"largest gap to the odometry: {np.abs(chained - odo).max():.2e}")
"""
        ),
        md(
            r"""
### Uncertainty grows: $P' = F_x P F_x^\top + F_u Q F_u^\top$

$Q$ is the covariance of one increment (here 5 mm along, 4 mm across and 0.02 rad per 0.25 s
step — big enough to cover the walking errors). With your Jacobians the 2σ ellipses grow along
the path; the true end points of the many walks above should lie mostly inside the last one.
"""
        ),
        code(
            """
jacobians = vwid.attempt(ex.motion_jacobians, ekf_slam.jacobians_odometry)
Q = np.diag([0.005, 0.004, 0.02]) ** 2
P = np.zeros((3, 3))
covs = [P]
for X, d in zip(odo[:-1], deltas):
    F_x, F_u = jacobians(X, d)
    P = F_x @ P @ F_x.T + F_u @ Q @ F_u.T
    covs.append(P)
ax = vw.world_axes("aisl_lab_no_obstacle")
vw.draw_world(ax, "aisl_lab_no_obstacle", show_waypoints=False)
vp.plot_trajectory(ax, odo, covs=np.array(covs), every=12, color="tab:orange", label="odometry")
ax.plot(ends[:, 0], ends[:, 1], "k.", label="true end points")
ax.legend(fontsize=8)
plt.show()
"""
        ),
        md("## The walk, animated"),
        code(
            """
va.show(va.animate_run("aisl_lab_no_obstacle", run["truth"], odom_poses=run["odometry"],
                       covs=np.array(covs), est_poses=run["odometry"], times=run["t"],
                       max_frames=12 if FAST else 40, title="open loop"))
"""
        ),
        *grade("ex01"),
    ]


# =============================================================================== 02 laser / k-means
def nb_02() -> list:
    return [
        md(
            r"""
# 02 · The laser and k-means: from beams to objects

**Objectives**

* read NAO's laser head (Hokuyo URG-04LX) through `Device/Laser/Value` and know its row layout;
* turn rows into points in the robot frame — **exercise 02.1**;
* run k-means (paper eqs. 7–8) step by step — **exercises 02.2–02.4**;
* choose k; run it on real scans of the Intel Research Lab.
"""
        ),
        setup("ex02_kmeans"),
        md(
            r"""
## The URG-04LX on NAO

Range 0.02–4 m (5.6 m max), 240° in 682 steps, 100 ms a scan (paper Table 1). NAOqi publishes a
scan as `ALMemory.getData("Device/Laser/Value")`: rows `[length_mm, angle_rad, x_mm, y_mm]`, the
angle of step $i$ being $(i-384)\cdot 2\pi/1024$ for $i = 44 \dots 725$; rows that pass the
filters (`setOpeningAngle`, `setDetectingLength`) are packed first, the rest are
`[0, 0, 0, 0]`. The paper uses 20–1500 mm and −90°…90° (Table 3); here we narrow the opening
to ±46° so that the walls stay out of the way of the three objects ahead.
"""
        ),
        code(
            """
session = nao_teach.connect("sim://aisl_lab", seed=0)
motion, memory = session.service("ALMotion"), session.service("ALMemory")
laser, sim = session.service("ALLaser"), session.service("NaoTeachSim")
motion.moveTo(0.9, 0.0, 0.0)
laser.setOpeningAngle(-0.8, 0.8)
laser.setDetectingLength(20, 1500)
session.sleep(0.2)
rows = memory.getData("Device/Laser/Value")
print(len(rows), "rows; the first ones:", rows[:2], "... the last:", rows[-1])
X = np.array(sim.getTruePose())
fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
vp.plot_laser_rows(a1, rows)
vw.world_axes("aisl_lab", ax=a2)
vw.draw_world(a2, "aisl_lab")
vw.draw_scan(a2, X, rows, beams=True)
vw.draw_robot(a2, X)
plt.show()
"""
        ),
        md(
            r"""
### Your turn — exercise 02.1: `laser_rows_to_points(rows)`

Keep the rows whose length is positive and return their `[x, y]` in metres.
"""
        ),
        code(
            """
from nao_teach.perception import kmeans as km

points = vwid.try_student(ex.laser_rows_to_points, rows, fallback=vw.scan_points)
print(points.shape, "points in R [m]")
"""
        ),
        md(
            r"""
## k-means, paper eqs. 7–8

Start from $k$ means $m_1 \dots m_k$, then repeat until no point changes cluster:

$$
S_i = \{\, x_p : \lVert x_p - m_i \rVert \le \lVert x_p - m_j \rVert \;\; \forall j \,\}
\qquad \text{(7, assignment)}
$$

$$
m_i = \frac{1}{|S_i|} \sum_{x_j \in S_i} x_j \qquad \text{(8, update)}
$$

### Your turn — exercises 02.2–02.4: `assign`, `update_means`, `kmeans`

Below, your `assign` and `update_means` run one round at a time from a deliberately poor start
(three neighbouring beams of one object). Lloyd's rounds only go downhill: from a poor start they
can stop with two means in one object and one mean for two — the reason `kmeans` starts with
k-means++ (first mean at random, each next one far from those chosen).
"""
        ),
        code(
            """
assign = vwid.attempt(ex.assign, km.assign_to_nearest_mean)
update = vwid.attempt(ex.update_means, lambda p, lab, k, rng: km.update_means(p, lab, k)[0])
rng = np.random.default_rng(1)
means = points[:3].copy()  # three neighbouring beams: a poor start
fig, axes = plt.subplots(1, 4, figsize=(14, 3.4), sharex=True, sharey=True)
for it, ax in enumerate(axes):
    labels = assign(points, means)
    vp.plot_clusters(ax, points, labels, means)
    ax.set_title(f"round {it}: assign (eq. 7)")
    means = update(points, labels, 3, rng)
plt.show()
"""
        ),
        md(
            r"""
### Try it: k and the seed

Your `kmeans(points, k, rng)` (a k-means++ start, then eqs. 7–8). Which k gives one cluster per
object?
"""
        ),
        code(
            """
kmeans = vwid.attempt(ex.kmeans, vwid.reference_kmeans)
vwid.interactive_plot(
    lambda ax, k, seed: vp.plot_clusters(
        ax, points, *kmeans(points, k, np.random.default_rng(seed))[::-1],
    ),
    k=vwid.int_slider(3, 1, 7, 1, "k"),
    seed=vwid.int_slider(0, 0, 20, 1, "seed"),
)
"""
        ),
        md(
            r"""
## Choosing k

The camera counts the objects it sees (notebook 03); without it, the **silhouette** score
$s = (b-a)/\max(a, b)$ — $a$ the mean distance to the own cluster, $b$ to the nearest other —
is largest for the k that splits the points into compact, well separated groups.
"""
        ),
        code(
            """
ks = list(range(2, 7))
scores = [
    km.silhouette_score(points, kmeans(points, k, np.random.default_rng(0))[1]) for k in ks
]
fig, ax = plt.subplots(figsize=(4.5, 3))
ax.plot(ks, scores, "o-")
ax.set_xlabel("k")
ax.set_ylabel("mean silhouette")
best = ks[int(np.argmax(scores))]
ax.set_title(f"best k = {best}; km.choose_k says {km.choose_k(points, random_state=0)}")
plt.show()
"""
        ),
        md(
            r"""
## Real scans: the Intel Research Lab

910 scans of a real office (CARMEN log, 180 beams over 180°, metres; ≥ 80 m means no return).
k-means does not know walls from objects: on a real room it cuts walls into pieces — one more
reason why the paper lets the *camera* say which clusters are landmarks.
"""
        ),
        code(
            """
from nao_teach.datasets import intel

if intel.intel_path().exists():
    log = intel.load(max_scans=101)
    scan = log.ranges[100]
    keep = scan < 5.0
    real = np.column_stack([scan * np.cos(log.angles), scan * np.sin(log.angles)])[keep]
    k_real = km.choose_k(real, range(2, 9), random_state=0)
    means, labels = kmeans(real, k_real, np.random.default_rng(0))
    fig, ax = plt.subplots(figsize=(5, 5))
    vp.plot_clusters(ax, real, labels, means)
    ax.plot(0, 0, "k^", ms=10)
    ax.set_title(f"Intel lab, scan 100: k = {k_real}")
    plt.show()
else:
    print(f"The Intel Research Lab log is not here ({intel.intel_path()}); skipping it.")
"""
        ),
        md(
            r"""
## Beside scikit-learn

The package's `KMeans` (and yours) should reach the same inertia — the sum of squared
distances of the points to their means — as scikit-learn's on the same points.
"""
        ),
        code(
            """
means, labels = kmeans(points, 3, np.random.default_rng(0))
mine = float(((points - means[labels]) ** 2).sum())
try:
    from sklearn.cluster import KMeans as SkKMeans

    sk = SkKMeans(3, n_init=10, random_state=0).fit(points)
    print(f"inertia: yours {mine:.5f}  scikit-learn {sk.inertia_:.5f}")
except ImportError:
    print(f"inertia: yours {mine:.5f} (scikit-learn is not installed)")
"""
        ),
        *grade("ex02"),
    ]


# =============================================================================== 03 camera
def nb_03() -> list:
    return [
        md(
            r"""
# 03 · The camera: landmark or obstacle?

**Objectives**

* recognise landmarks in NAO's camera images with a small database, in the paper's steps (§2.4):
  *learn* each landmark from a picture, then *recognise* it in new images;
* tell landmarks (recognised, used by SLAM) from obstacles (unknown blobs, to be avoided);
* find the same objects in the laser scan and pair them with the camera's detections by bearing
  — **exercise 03**.
"""
        ),
        setup("ex03_landmarks"),
        md(
            r"""
## What the camera sees

NAO's top camera: 60.9° × 47.6°. A pixel column $u$ of an image $W$ pixels wide looks along the
bearing $\alpha = \arctan\frac{c_x - u}{f}$ with $f = \frac{W/2}{\tan(\mathrm{hfov}/2)}$
(positive to the left, as NAOqi's angles). Obstacles are dull (greys and browns), landmarks
colourful.
"""
        ),
        code(
            """
from nao_teach import geometry
from nao_teach.perception import scan as pscan
from nao_teach.perception import vision
from nao_teach.sim import sensors
from nao_teach.sim.world import World, load_scenario

scen = load_scenario("aisl_lab")
world = World(scen, seed=0)
camera = sensors.CameraModel()
X0 = world.true_pose()
image = sensors.render_image(world, camera, 320, 240)
fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 3.8))
vw.world_axes(world, ax=a1)
vw.draw_world(a1, world)
vw.draw_camera_fov(a1, X0, range_m=3.0)
vw.draw_robot(a1, X0)
vp.plot_image(a2, image)
plt.show()
"""
        ),
        md(
            r"""
## Step 1 — learn: a database of landmarks

The robot looks at each landmark in turn and keeps its blob's colour signature (hue histogram,
mean chromaticity) and shape; a picture of the empty room gives the background colours.
"""
        ),
        code(
            """
empty = World({**scen.to_dict(), "landmarks": [], "obstacles": []}, seed=0)
db = vision.RecognitionDB(background=vision.learn_background(sensors.render_image(empty, camera)))
fig, axes = plt.subplots(1, len(scen.landmarks), figsize=(4 * len(scen.landmarks), 2.6))
for ax, lm in zip(np.atleast_1d(axes), scen.landmarks):
    r, phi = geometry.range_bearing(X0, lm.shape.center)
    world.set_true_pose([X0[0], X0[1], phi])  # turn to face the landmark
    picture = sensors.render_image(world, camera)
    db = db.add(vision.learn(picture, lm.id, width_m=lm.shape.diameter))
    vp.plot_image(ax, picture)
    ax.set_title(f"learning landmark {lm.id}")
world.set_true_pose(X0)
plt.show()
print("database:", db.ids())
"""
        ),
        md(
            r"""
## Step 2 — recognise

Blobs of a new image are compared with the database: a match is a **landmark** (with its id, and a
range from its known width), anything else is an **obstacle**.
"""
        ),
        code(
            """
found = vision.recognise(image, db)
for d in found:
    print(("landmark %d" % d.id) if d.is_landmark else "obstacle  ",
          f"bearing {np.rad2deg(d.bearing):6.1f}°  width {np.rad2deg(d.width):4.1f}°",
          f"range {d.range:.2f} m" if d.range else "")
fig, ax = plt.subplots(figsize=(5, 3.8))
vp.plot_image(ax, image, [{"alpha": d.bearing, "beta": None, "size_x": d.width,
                           "id": d.id if d.is_landmark else "obstacle"} for d in found])
plt.show()
"""
        ),
        md(
            r"""
### Try it: turn the robot

Which objects are in the field of view, and which does the camera recognise?
"""
        ),
        code(
            """
vwid.interactive_plot(
    lambda ax, heading: (
        world.set_true_pose([X0[0], X0[1], heading]),
        vw.world_axes(world, ax=ax[0]),
        vw.draw_world(ax[0], world),
        vw.draw_camera_fov(ax[0], world.true_pose(), range_m=3.0),
        vw.draw_robot(ax[0], world.true_pose()),
        vp.plot_image(ax[1], img := sensors.render_image(world, camera), [
            {"alpha": d.bearing, "beta": None, "size_x": d.width,
             "id": d.id if d.is_landmark else "obstacle"} for d in vision.recognise(img, db)]),
    ),
    ncols=2,
    figsize=(11, 3.8),
    heading=vwid.float_slider(0.0, -1.2, 1.2, 0.1, "heading θ [rad]"),
)
"""
        ),
        md(
            r"""
## The laser sees them too

The laser gives accurate ranges but no names. Cut the scan where the range jumps (each piece is
one object) and keep the compact pieces (≤ 0.3 m wide — walls are wider). A piece's centroid $c$
gives a range and bearing $r = \lVert c \rVert$, $\varphi = \operatorname{atan2}(c_y, c_x)$.

### Your turn — exercise 03

* `cluster_range_bearing(points)` — range and bearing of a cluster's centroid;
* `match_detections(camera_bearings, cluster_bearings, max_diff)` — pair camera detections with
  laser clusters by bearing, one to one, nearest pairs first.
"""
        ),
        code(
            """
world.set_true_pose(X0)
rows = sensors.laser_rows(world, sensors.LaserConfig(min_angle=-0.6, max_angle=0.6,
                                                     max_length_mm=3000), np.random.default_rng(0))
scan = pscan.rows_to_scan(rows)
segments = [scan.points[g] for g in pscan.segment(scan)]
clusters = [c for c in segments if pscan.segment_extent(c) <= 0.3]
centre_rb = vwid.attempt(
    ex.cluster_range_bearing,
    lambda c: tuple(geometry.range_bearing(np.zeros(3), c.mean(axis=0))),
)
rb = [centre_rb(c) for c in clusters]
pairs = vwid.try_student(ex.match_detections, [d.bearing for d in found], [b for _, b in rb], 0.1)
print("camera ↔ laser pairs:", pairs)
ax = vw.world_axes(world)
vw.draw_world(ax, world)
vw.draw_robot(ax, X0)
for j, c in enumerate(clusters):
    p_W = geometry.transform_points(X0, c)
    ax.plot(p_W[:, 0], p_W[:, 1], ".", ms=6)
    label = next((f"landmark {found[i].id}" if found[i].is_landmark else "obstacle"
                  for i, jj in (pairs or []) if jj == j), "unmatched")
    end = geometry.from_range_bearing(X0, rb[j])
    ax.plot([X0[0], end[0]], [X0[1], end[1]], "k:", lw=1)
    ax.annotate(label, end, xytext=(5, -12), textcoords="offset points", fontsize=8)
plt.show()
"""
        ),
        md(
            r"""
A matched landmark gives SLAM a measurement $z = [r, \varphi]$ with the laser's accuracy and the
camera's identity (notebook 05); an object that no landmark claims is an obstacle (notebook 07).
"""
        ),
        *grade("ex03"),
    ]


# =============================================================================== 04 kalman
def nb_04() -> list:
    return [
        md(
            r"""
# 04 · Kalman filters: 1-D, 2-D, then the EKF

**Objectives**

* write the Kalman filter's prediction and correction (paper eqs. 2–6) — **exercise 04**;
* see what Q (process noise) and R (measurement noise) do;
* run the same filter beside filterpy's and get the same numbers;
* turn it into an EKF by linearising a non-linear measurement.

Names as in filterpy: **Q is process noise, R is measurement noise** (Probabilistic Robotics
swaps the letters).
"""
        ),
        setup("ex04_kalman"),
        md(
            r"""
## The filter

Prediction through $x' = F x$ with process noise $Q$ (eq. 2) and correction with $z = H x + v$,
$v \sim \mathcal N(0, R)$ (eqs. 3–6):

$$
P' = F P F^\top + Q \quad (2) \qquad
\nu = z - H x,\;\; Z = H P H^\top + R \quad (3) \qquad
K = P H^\top Z^{-1} \quad (4)
$$

$$
x' = x + K \nu \quad (5) \qquad P' = P - K Z K^\top \quad (6)
$$

The paper prints eq. 4 without the inverse — it must be $K = P H^\top Z^{-1}$.

### Your turn — exercise 04: `kf_predict(x, P, F, Q)` and `kf_update(x, P, z, H, R)`
"""
        ),
        code(
            """
from nao_teach.estimation import ekf

kf_predict = vwid.attempt(ex.kf_predict, lambda x, P, F, Q: ekf.predict(x, P, F @ x, F, Q))
kf_update = vwid.attempt(ex.kf_update, lambda x, P, z, H, R: ekf.update(x, P, z, H @ x, H, R)[:2])
"""
        ),
        md(
            r"""
## 1-D: NAO walking down a corridor

State $[s, v]$ (position, speed), constant-velocity model with period $T$; the laser measures the
position with $\sigma = 5$ cm.
"""
        ),
        code(
            """
T, n = 0.1, 100 if FAST else 300
F = np.array([[1.0, T], [0.0, 1.0]])
H = np.array([[1.0, 0.0]])
rng = np.random.default_rng(4)
t = np.arange(n) * T
truth = 0.08 * t + 0.05 * np.sin(0.5 * t)  # a NAO never walks at exactly constant speed
zs = truth + 0.05 * rng.standard_normal(n)
q = 0.01
Q = q**2 * np.array([[T**3 / 3, T**2 / 2], [T**2 / 2, T]])
R = np.array([[0.05**2]])
x, P = np.array([0.0, 0.0]), np.diag([1.0, 1.0])
xs, Ps = [], []
for z in zs:
    x, P = kf_predict(x, P, F, Q)
    x, P = kf_update(x, P, np.array([z]), H, R)
    xs.append(x)
    Ps.append(P)
xs, Ps = np.array(xs), np.array(Ps)
fig, ax = plt.subplots(figsize=(7, 3.5))
vp.plot_kalman_1d(ax, t, truth, zs, xs[:, 0], Ps[:, 0, 0])
ax.set_ylabel("position [m]")
plt.show()
"""
        ),
        md(
            r"""
### Beside filterpy

filterpy's `KalmanFilter` on the same data gives the same estimates (to rounding) — if your
functions are right.
"""
        ),
        code(
            """
from filterpy.kalman import KalmanFilter

fk = KalmanFilter(dim_x=2, dim_z=1)
fk.x, fk.P, fk.F, fk.H, fk.Q, fk.R = np.array([0.0, 0.0]), np.diag([1.0, 1.0]), F, H, Q, R
ref = []
for z in zs:
    fk.predict()
    fk.update(np.array([z]))
    ref.append(fk.x.copy())
print(f"largest difference to filterpy: {np.abs(np.array(ref) - xs).max():.2e}")
"""
        ),
        md(
            r"""
### Try it: Q against R

A large $Q$ says "the model is poor, trust the measurements"; a large $R$ the opposite.
"""
        ),
        code(
            """
vwid.interactive_plot(
    lambda ax, log_q, log_r: vp.plot_kalman_1d(
        ax, t, truth, zs,
        *vwid.run_kalman(kf_predict, kf_update, zs, F, H,
                         10**log_q * np.array([[T**3 / 3, T**2 / 2], [T**2 / 2, T]]),
                         np.array([[10**log_r]]), np.zeros(2), np.eye(2), component=0),
    ),
    figsize=(7, 3.5),
    log_q=vwid.float_slider(-4.0, -8.0, 0.0, 0.5, "log10 q²"),
    log_r=vwid.float_slider(np.log10(0.05**2), -6.0, 0.0, 0.25, "log10 R"),
)
"""
        ),
        md(
            r"""
## 2-D: tracking a walking NAO from above

State $[x, y, v_x, v_y]$, position measured with 10 cm noise. The 2σ covariance ellipses
(axes $2\sqrt{\lambda_i}$ of $P_{xy}$) shrink as measurements arrive.
"""
        ),
        code(
            """
m = 40 if FAST else 80
F2 = np.block([[np.eye(2), T * 5 * np.eye(2)], [np.zeros((2, 2)), np.eye(2)]])
H2 = np.hstack([np.eye(2), np.zeros((2, 2))])
Q2 = np.diag([1e-4, 1e-4, 1e-4, 1e-4])
R2 = 0.1**2 * np.eye(2)
path = np.column_stack([np.linspace(0, 3, m), 0.4 * np.sin(np.linspace(0, 3, m))])
meas = path + 0.1 * rng.standard_normal(path.shape)
x, P = np.array([0.0, 0.0, 0.0, 0.0]), np.diag([0.5, 0.5, 0.1, 0.1])
est, covs = [], []
for z in meas:
    x, P = kf_predict(x, P, F2, Q2)
    x, P = kf_update(x, P, z, H2, R2)
    est.append(x[:2])
    covs.append(P[:2, :2])
fig, ax = plt.subplots(figsize=(7, 3.5))
ax.plot(path[:, 0], path[:, 1], "k-", label="truth")
ax.plot(meas[:, 0], meas[:, 1], ".", color="0.6", label="measurements")
vp.plot_trajectory(ax, np.array(est), covs=np.array(covs), every=8, label="Kalman filter")
ax.set_aspect("equal")
ax.legend(fontsize=8)
plt.show()
"""
        ),
        md(
            r"""
## The EKF: linearise, then the same equations

*Ranges* to two landmarks $m_1, m_2$ are not linear in the position:
$h_i(x) = \lVert p - m_i \rVert$. The
extended Kalman filter uses the Jacobian $H = \partial h / \partial x$ at the current estimate,
and the innovation $\nu = z - h(\hat x)$ instead of $z - H\hat x$. With your linear `kf_update`
that is one line: feed it $z - h(\hat x) + H \hat x$. filterpy's `ExtendedKalmanFilter` agrees.
"""
        ),
        code(
            """
from filterpy.kalman import ExtendedKalmanFilter

marks = np.array([[2.0, 1.0], [1.0, -1.0]])
h = lambda x: np.hypot(*(x[:2] - marks).T)
H_of = lambda x: np.hstack([(x[:2] - marks) / h(x)[:, None], np.zeros((2, 2))])
R_r = 0.02**2 * np.eye(2)
x, P = np.array([0.2, -0.3, 0.0, 0.0]), np.diag([0.3, 0.3, 0.1, 0.1])
fe = ExtendedKalmanFilter(dim_x=4, dim_z=2)
fe.x, fe.P, fe.F, fe.Q, fe.R = x.copy(), P.copy(), F2, Q2, R_r
for p in path[:20]:
    z = h(np.r_[p, 0, 0]) + 0.02 * rng.standard_normal(2)
    x, P = kf_predict(x, P, F2, Q2)
    x, P = kf_update(x, P, z - h(x) + H_of(x) @ x, H_of(x), R_r)
    fe.predict()
    fe.update(z, HJacobian=H_of, Hx=h)
print(f"after 20 range updates: yours {np.round(x[:2], 4)}  filterpy {np.round(fe.x[:2], 4)}"
      f"  truth {np.round(path[19], 4)}")
"""
        ),
        *grade("ex04"),
    ]


# =============================================================================== 05 EKF-SLAM
def nb_05() -> list:
    return [
        md(
            r"""
# 05 · EKF-SLAM: the map and the pose, together

**Objectives**

* stack the robot pose and the landmarks in one state and write EKF-SLAM's four steps — predict,
  observe, add a landmark, update (paper eqs. 1–6) — **exercise 05**;
* read covariance ellipses and the cross-covariances that let an old landmark correct the pose;
* check a filter's consistency with NEES and NIS;
* reproduce paper Figs. 8–9 in the simulated room, then run on the real MRCLAM data set.
"""
        ),
        setup("ex05_ekf_slam"),
        md(
            r"""
## State and equations

$x = [x, y, \theta, m_{1x}, m_{1y}, \dots]$ in W, covariance $P$. A measurement of landmark $j$
is a range and a bearing (eq. 1):

$$
z = h(x) + v =
\begin{bmatrix} \sqrt{q} \\ \operatorname{atan2}(d_y, d_x) - \theta \end{bmatrix} + v,
\qquad d = m_j - [x, y]^\top,\; q = d^\top d,\; v \sim \mathcal N(0, R)
$$

Predict with the odometry increment $\delta$ (exercise 01's $F_x$, $F_u$; eq. 2):
$P_{rr} \leftarrow F_x P_{rr} F_x^\top + F_u Q F_u^\top$, $P_{rm} \leftarrow F_x P_{rm}$.
Update (eqs. 3–6):

$$
\nu = z - h(\hat x)\ (\text{bearing wrapped}),\quad Z = H P H^\top + R,\quad
K = P H^\top Z^{-1},\quad \hat x \leftarrow \hat x + K\nu,\quad P \leftarrow P - K Z K^\top
$$

**The paper's eq. 4 omits the inverse** — $K = P H^\top Z$ has the wrong units and diverges.
Q is process noise and R measurement noise, as in filterpy (Probabilistic Robotics swaps them).

### Your turn — exercise 05

`predict(x, P, delta_R, Q)`, `observe(x, j) -> (z_hat, H)`, `add_landmark(x, P, z, R)` (the
inverse observation, with the new landmark's covariance and cross-covariances) and
`update(x, P, z, j, R)`.
"""
        ),
        code(
            """
from nao_teach import geometry, mission
from nao_teach.estimation import ekf_slam

predict = vwid.attempt(ex.predict, ekf_slam.predict_odometry)
observe = vwid.attempt(ex.observe, ekf_slam.observe)
add_landmark = vwid.attempt(ex.add_landmark, ekf_slam.add_landmark)
update = vwid.attempt(ex.update, lambda x, P, z, j, R: ekf_slam.update(x, P, z, j, R)[:2])

x = np.array([0.5, 0.2, 0.3, 1.5, 0.5, 2.6, -0.5])
z_hat, H = observe(x, 1)
E = 1e-6 * np.eye(len(x))
H_num = np.column_stack(
    [(observe(x + E[i], 1)[0] - observe(x - E[i], 1)[0]) / 2e-6 for i in range(len(x))]
)
print("z_hat =", np.round(z_hat, 4), f"  |H - finite differences| = {np.abs(H - H_num).max():.1e}")
"""
        ),
        md(
            r"""
## One landmark, step by step

The robot sees a landmark, adds it, walks, and sees it again. Watch the ellipses: the landmark
inherits the pose's uncertainty when it is added; afterwards every sighting keeps the pose
ellipse (blue) smaller than dead reckoning alone (grey, dashed) — the cross-covariance ties
pose and landmark together.
"""
        ),
        code(
            """
R = np.diag([0.02, 0.02]) ** 2
Q = np.diag([0.02, 0.01, 0.03]) ** 2
x, P = np.array([0.0, 0.0, 0.0]), np.diag([0.01, 0.01, 0.005]) ** 2
true_m = np.array([1.5, 0.6])
snaps, dead = [], []
rng = np.random.default_rng(0)
pose_true = np.zeros(3)
xd, Pd = x.copy(), P.copy()
for k in range(8):
    z = ekf_slam.observe_point(pose_true, true_m)[0] + rng.normal(0, 0.02, 2)
    if len(x) == 3:
        x, P = add_landmark(x, P, z, R)
    else:
        x, P = update(x, P, z, 0, R)
    snaps.append((x.copy(), P.copy()))
    dead.append((xd.copy(), Pd.copy()))
    delta = np.array([0.2, 0.0, 0.05])
    pose_true = geometry.compose(pose_true, delta)
    odo = delta + rng.normal(0, [0.02, 0.01, 0.03])
    x, P = predict(x, P, odo, Q)
    xd, Pd = predict(xd, Pd, odo, Q)
fig, ax = plt.subplots(figsize=(7, 3.5))
for i, (xs, Ps) in enumerate(snaps):
    vp.covariance_ellipse(ax, xs[:2], Ps[:2, :2], color="tab:blue", alpha=0.3 + 0.08 * i)
    vp.covariance_ellipse(ax, xs[3:5], Ps[3:5, 3:5], color="tab:green", alpha=0.3 + 0.08 * i)
    vp.covariance_ellipse(ax, dead[i][0][:2], dead[i][1][:2, :2], color="0.5", linestyle="--")
ax.plot(*true_m, "g*", ms=12, label="true landmark")
ax.set_aspect("equal")
ax.set_title("2σ ellipses: pose (blue) and landmark (green), darker = later")
ax.legend(fontsize=8)
plt.show()
"""
        ),
        md(
            r"""
## In the room (paper Figs. 8–9)

The mission walks `aisl_lab_no_obstacle` open loop with **your** EKF-SLAM steps plugged in. The
estimate (blue, 2σ ellipses) follows the truth (black) while the odometry (orange) drifts; the
landmark estimates (+) sit on the true landmarks (green) inside their ellipses.
"""
        ),
        code(
            """
import functools

steps = mission.MissionSteps(predict=predict, update=update, add_landmark=add_landmark)
base = mission.MissionConfig(controller="open_loop")
# Q proper (the white slip and odometry noise) and the priors of the walk-bias states
q_fields = ("odo_frac_xy", "odo_frac_theta", "odo_theta_per_m", "odo_lateral_per_m",
            "odo_xy_per_step", "odo_theta_per_step", "odo_white_frac")
# one mission per Q scale, remembered (the slider below starts from this very run)
slam_run = functools.lru_cache()(lambda q_scale: mission.run_mission(
    nao_teach.connect("sim://aisl_lab_no_obstacle", seed=2),
    config=mission.MissionConfig(controller="open_loop",
                                 **{f: q_scale * getattr(base, f) for f in q_fields}),
    steps=steps, seed=2))
run = slam_run(1.0)
ax = vw.world_axes("aisl_lab_no_obstacle", figsize=(8, 4.5))
vw.draw_world(ax, "aisl_lab_no_obstacle")
vp.plot_trajectories(ax, {"truth": run.true_path, "odometry": run.odo_path})
vp.plot_trajectory(ax, run.est_path, covs=run.est_cov, every=25, label="EKF-SLAM")
ids = sorted(run.landmarks)
vp.plot_landmark_estimates(ax, [run.landmarks[i] for i in ids],
                           [run.landmark_covs[i] for i in ids], ids=ids)
ax.legend(fontsize=7, loc="lower left")
m = mission.mission_metrics(run)
ax.set_title(f"estimation RMSE {m['estimation_rmse_m']:.3f} m; "
             f"odometry ends {np.hypot(*(run.odo_path[-1, :2] - run.true_path[-1, :2])):.2f} m off")
plt.show()
"""
        ),
        md(
            r"""
## Is the filter honest? NEES and NIS

If the filter's covariance is right, the normalised estimation error squared
$\epsilon = e^\top P^{-1} e$ of the pose follows a $\chi^2$ with 3 degrees of freedom, and the
innovation's $\nu^\top Z^{-1} \nu$ (NIS) a $\chi^2$ with 2: about 95 % of the samples must fall in
the 95 % band. Too many above it: the filter is over-confident (Q or R too small).
"""
        ),
        code(
            """
fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 3.2))
vp.plot_consistency(a1, run.times, run.nees, dof=3, kind="pose NEES")
vp.plot_consistency(a2, np.arange(len(run.nis)), np.asarray(run.nis), dof=2, kind="NIS")
a2.set_xlabel("update #")
plt.show()
"""
        ),
        md(
            r"""
## The filter learns the walk

A NAO's walk errs the same way all day: its strides are a few per cent long or short, it
creeps sideways, it curves (a heading drift per metre) and it over- or under-turns. Treated as
white noise in $Q$, such a constant error makes the filter over-confident: the error grows with
the distance walked while $Q$ lets the variance grow only as fast. So the mission carries the
four biases $b$ as states, right after the pose (in the first two landmark slots: your
`predict`, `update` and `add_landmark` handle them without knowing). The true increment is
$\delta + B(\delta)\,b$ with

$$B = \begin{bmatrix} \delta_x & 0 & 0 & 0 \\ \delta_y & d & 0 & 0 \\ 0 & 0 & d & \delta_\theta
\end{bmatrix},\qquad d = \lVert(\delta_x, \delta_y)\rVert,$$

so the pose depends on $b$ through $F_u B$, and every landmark update corrects $b$ a little.
Below: what your filter learned against the simulated robot's own errors.
"""
        ),
        code(
            """
nao = nao_teach.connect("sim://aisl_lab_no_obstacle", seed=2).backend.nao
true_bias = [nao.speed_scale - 1, nao.lateral_drift, nao.heading_drift, nao.turn_scale - 1]
sd = np.sqrt(np.diag(run.walk_bias_cov))
for name, est, s, t in zip(mission.WALK_BIAS_NAMES, run.walk_bias, sd, true_bias):
    print(f"{name:>14}: estimated {est:+.3f} ± {2 * s:.3f} (2σ), true {t:+.3f}")
"""
        ),
        md(
            r"""
### Try it: tune Q

Scale the filter's odometry noise model $Q$ (the truth does not change). Too small and the NEES
shoots above the band; too large and it sinks below — the filter then trusts its landmarks too
little.
"""
        ),
        code(
            """
vwid.interactive_plot(
    lambda ax, q_scale: (
        r := slam_run(q_scale),
        vp.plot_consistency(ax, r.times, r.nees, dof=3, kind=f"pose NEES, Q × {q_scale:g}"),
    ),
    figsize=(7, 3.2),
    q_scale=vwid.float_slider(1.0, 0.1, 4.0, 0.1, "Q scale"),
)
"""
        ),
        code(
            """
va.show(va.animate_run("aisl_lab_no_obstacle", run.true_path, est_poses=run.est_path,
                       covs=run.est_cov, odom_poses=run.odo_path, times=run.times,
                       max_frames=12 if FAST else 40, title="EKF-SLAM"))
"""
        ),
        md(
            r"""
## Real data: UTIAS MRCLAM

Five robots drove among 15 landmarks with a camera measuring range and bearing; Vicon gives the
ground truth. The package's EKF-SLAM (`nao_teach.datasets.mrclam`, also `nao-teach mrclam`)
runs on robot 1 of Dataset 7 (in the fast setting, its first 5 minutes).
"""
        ),
        code(
            """
from nao_teach.datasets import data_dir, mrclam

folder = data_dir() / "MRCLAM_Dataset7"
if folder.exists():
    log = mrclam.load(folder, 1)
    if FAST:
        log = log.slice(log.odometry[0, 0], log.odometry[0, 0] + 300.0)
    res = mrclam.run(log, "slam")
    gt = mrclam.gt_interp(log.groundtruth, res["times"])
    fig, ax = plt.subplots(figsize=(6, 5))
    vp.plot_trajectories(ax, {"truth": gt, "EKF-SLAM": res["poses"]})
    truth_m = np.array([v[:2] for v in log.landmarks.values()])
    ax.plot(truth_m[:, 0], truth_m[:, 1], "g*", ms=10, label="true landmarks")
    est_m = np.array(list(res["landmarks"].values()))
    ax.plot(est_m[:, 0], est_m[:, 1], "b+", ms=10, mew=2, label="estimated")
    ax.set_aspect("equal")
    ax.legend(fontsize=8)
    ax.set_title(f"MRCLAM 7, robot 1: ATE {res['ate_rmse_m']:.2f} m, "
                 f"landmarks {res['landmark_rmse_m']:.2f} m")
    plt.show()
else:
    print(f"MRCLAM Dataset 7 is not here ({folder}); skipping the real data.")
"""
        ),
        *grade("ex05"),
    ]


# =============================================================================== 06 PI
def nb_06() -> list:
    return [
        md(
            r"""
# 06 · The PI controller: closing the loop

**Objectives**

* write the paper's PI law (§2.3) — **exercise 06**;
* see what $k_p$, $T_i$ and the threshold $\varepsilon$ do to a walk's response (paper Fig. 4);
* understand integral windup and how conditional integration prevents it;
* compare open loop and closed loop in the simulated room (paper Fig. 10).
"""
        ),
        setup("ex06_pi"),
        md(
            r"""
## The law

The robot should be at $x_R$ (the reference path); the EKF says it is at $x_{es}$. With
$e = x_R - x_{es}$, the control period $T$ and the running sum $\sum e$ (this step's included):

$$
U = \begin{cases} k_p \left( e + \dfrac{T}{T_i} \sum e \right) & |e| > \varepsilon \\[4pt]
U_0 & |e| \le \varepsilon \end{cases}
$$

Paper Table 3: $k_p = 0.8$, $T_i = 5.5$ s, $U_0 = 0.1$.

### Your turn — exercise 06: `pi_step(e, integral, kp, Ti, T, eps, u0) -> (u, integral)`
"""
        ),
        code(
            """
from nao_teach.control import pi

law = vwid.attempt(
    ex.pi_step,
    lambda e, s, kp=0.8, Ti=5.5, T=0.1, eps=0.05, u0=0.1: pi.pi_step(
        e, s, kp=kp, Ti=Ti, T=T, eps=eps, u0=u0
    ),
)
print("pi_step(0.5, 0.0) =", law(0.5, 0.0), " (expected (0.407273, 0.5))")
"""
        ),
        md(
            r"""
## A walk to a goal 2 m away (paper Fig. 4)

The error is the distance still to go, $U$ the forward speed — clipped to NAO's walk
(−0.06…0.1 m/s). Far from the goal the output saturates, yet $\sum e$ keeps growing: **windup**.
At the goal the integral is so large that the robot walks on, far past it. *Conditional
integration* (do not add $e$ while the output is saturated in its direction) prevents it.
Note also the dead band: the printed law commands $U_0 = 0.1$ there, so the robot never
quite stops — the mission stops instead when it arrives.
"""
        ),
        code(
            """
runs = {aw: vwid.pi_response(law, anti_windup=aw, eps=0.02) for aw in (False, True)}
fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 3.5))
for aw, r in runs.items():
    name = "with anti-windup" if aw else "paper's law (windup)"
    vp.plot_response(a1, r["t"], r["x"], reference=2.0, threshold=0.02, label=name,
                     ylabel="position x [m]")
    vp.plot_response(a2, r["t"], r["u"], label=name, ylabel="command U [m/s]")
a1.legend(fontsize=8)
plt.show()
"""
        ),
        md(
            r"""
### Try it: $k_p$, $T_i$, $\varepsilon$ and a stride error

A NAO whose strides are 10 % short needs the integral term to get there at all.
"""
        ),
        code(
            """
vwid.interactive_plot(
    lambda ax, kp, Ti, eps, stride: (
        r := vwid.pi_response(law, kp=kp, Ti=Ti, eps=eps, speed_scale=1 + stride,
                              anti_windup=True, duration=40.0),
        vp.plot_response(ax, r["t"], r["x"], reference=2.0, threshold=eps, label="x",
                         ylabel="position x [m]"),
        ax.set_title(f"final error {2.0 - r['x'][-1]:+.3f} m, "
                     f"overshoot {max(r['x'].max() - 2, 0):.3f} m"),
    ),
    figsize=(7, 3.5),
    kp=vwid.float_slider(0.8, 0.1, 3.0, 0.1, "kp"),
    Ti=vwid.float_slider(5.5, 0.5, 20.0, 0.5, "Ti [s]"),
    eps=vwid.float_slider(0.02, 0.0, 0.2, 0.01, "ε [m]"),
    stride=vwid.float_slider(-0.1, -0.3, 0.3, 0.05, "stride error"),
)
"""
        ),
        md(
            r"""
## In the room: open loop against closed loop (paper Fig. 10)

The mission (notebook 08) walks the reference path of `aisl_lab_no_obstacle` with EKF-SLAM.
Open loop it walks at $U_0$ for the planned time; closed loop three PI axes (along-track,
cross-track, heading) — with **your** `pi_step` — steer on the estimate.
"""
        ),
        code(
            """
from nao_teach import mission

results = {}
for ctrl in ("open_loop", "pi"):
    s = nao_teach.connect("sim://aisl_lab_no_obstacle", seed=2)
    results[ctrl] = mission.run_mission(
        s, config=mission.MissionConfig(controller=ctrl),
        steps=mission.MissionSteps(pi_step=law), seed=2,
    )
fig, axes = plt.subplots(1, 2, figsize=(12, 3.8))
for ax, (ctrl, r) in zip(axes, results.items()):
    m = mission.mission_metrics(r)
    vw.world_axes("aisl_lab_no_obstacle", ax=ax)
    vw.draw_world(ax, "aisl_lab_no_obstacle")
    vp.plot_trajectories(ax, {"reference": r.reference, "truth": r.true_path,
                              "estimate": r.est_path})
    ax.set_title(f"{ctrl}: goal error {m['goal_error_m']:.2f} m, "
                 f"tracking RMSE {m['tracking_rmse_m']:.2f} m")
plt.show()
"""
        ),
        code(
            """
r = results["pi"]
va.show(va.animate_run("aisl_lab_no_obstacle", r.true_path, est_poses=r.est_path,
                       covs=r.est_cov, times=r.times, max_frames=12 if FAST else 40,
                       title="closed loop"))
"""
        ),
        *grade("ex06"),
    ]


# =============================================================================== 07 avoidance
def nb_07() -> list:
    return [
        md(
            r"""
# 07 · Obstacle avoidance: stop and turn, or choose a path

**Objectives**

* read NAO's two sonars and write the paper's avoidance reflex (§3.3) — **exercise 07**;
* see what the security distance does (paper Figs. 11–12);
* compare stop-and-turn with a planner that chooses a free direction from the laser (VFH+).
"""
        ),
        setup("ex07_avoidance"),
        md(
            r"""
## The sonars and the rule

Two cones of 60°, aimed about 20–25° left and right, 0.25–2.55 m
(`Device/SubDeviceList/US/Left|Right/Sensor/Value`). The paper's rule: walk forward; when an
obstacle is closer than the security distance $d_s = 0.3$ m, stop and turn away from the nearer
side, then walk on:

$$
(v_x, \omega) = \begin{cases}
(0, +\omega_0) & \min(l, r) < d_s,\ r \le l \quad \text{(turn left)} \\
(0, -\omega_0) & \min(l, r) < d_s,\ l < r \quad \text{(turn right)} \\
(v_0, 0) & \text{otherwise} \end{cases}
$$

### Your turn — exercise 07: `avoid(sonar_left, sonar_right, security) -> (vx, vtheta)`
"""
        ),
        code(
            """
from nao_teach import mission
from nao_teach.control import avoidance

avoid = vwid.attempt(ex.avoid, avoidance.avoid)
for left, right in [(1.0, 1.0), (0.2, 1.0), (1.0, 0.25)]:
    print(f"left {left:.2f} m, right {right:.2f} m ->", avoid(left, right, 0.3))
"""
        ),
        md(
            r"""
## The reflex walking into the obstacle of `aisl_lab` (paper Fig. 11)

The obstacle stands on the straight path to the goal. With your `avoid` plugged into the
mission, the NAO walks, stops at the security distance, turns, walks around and comes back to
the path.
"""
        ),
        code(
            """
import functools

# one reflex mission per security distance, remembered (the slider below starts from 0.3)
reflex_run = functools.lru_cache()(lambda security: mission.run_mission(
    nao_teach.connect("sim://aisl_lab", seed=1),
    config=mission.MissionConfig(reflex=avoidance.AvoidanceConfig(security=security)),
    steps=mission.MissionSteps(avoid=avoid), seed=1))
runs = {
    "reflex": reflex_run(0.3),
    "vfh": mission.run_mission(nao_teach.connect("sim://aisl_lab", seed=1),
                               config=mission.MissionConfig(avoidance="vfh"),
                               steps=mission.MissionSteps(avoid=avoid), seed=1),
}
fig, axes = plt.subplots(1, 2, figsize=(12, 3.8))
for ax, (mode, r) in zip(axes, runs.items()):
    m = mission.mission_metrics(r)
    vw.world_axes("aisl_lab", ax=ax)
    vw.draw_world(ax, "aisl_lab")
    vp.plot_trajectories(ax, {"reference": r.reference, "truth": r.true_path})
    ax.set_title(f"{mode}: {r.status}, collisions {m['collisions']}, "
                 f"moved {m['objects_moved']}, {m['duration_s']:.0f} s")
plt.show()
"""
        ),
        md(
            r"""
### Try it: the security distance

Too small and the NAO bumps into the obstacle (it stops only after the sonar sees it inside the
distance, and a walking NAO needs a few centimetres to stop); too large and it turns away from
everything.
"""
        ),
        code(
            """
vwid.interactive_plot(
    lambda ax, security: (
        r := reflex_run(security),
        vw.world_axes("aisl_lab", ax=ax),
        vw.draw_world(ax, "aisl_lab"),
        vp.plot_trajectories(ax, {"reference": r.reference, "truth": r.true_path}),
        ax.set_title(f"security {security:.2f} m: {r.status}, "
                     f"collisions {mission.mission_metrics(r)['collisions']}"),
    ),
    figsize=(6.5, 3.8),
    security=vwid.float_slider(0.3, 0.1, 0.8, 0.05, "security distance [m]"),
)
"""
        ),
        md(
            r"""
## Stop-and-turn against a planner (paper Fig. 12)

The reflex only knows "something is near on the left/right". VFH+ builds a polar histogram of
the laser points around the robot, marks the blocked sectors (enlarged by the robot's radius)
and steers to the free direction nearest the goal — the robot never has to stop.
"""
        ),
        code(
            """
r = runs["vfh"]
va.show(va.animate_run("aisl_lab", r.true_path, est_poses=r.est_path, times=r.times,
                       max_frames=12 if FAST else 40, title="VFH+"))
"""
        ),
        *grade("ex07"),
    ]


# =============================================================================== 08 mission
def nb_08() -> list:
    return [
        md(
            r"""
# 08 · The full mission: the loop of paper Fig. 7, with your pieces

**Objectives**

* assemble the navigation loop of paper Fig. 7 from the pieces you wrote — **exercise 08**;
* run it in the room with the obstacle, and read its numbers (goal error, estimation and
  tracking RMSE, NEES, collisions);
* plug your exercises 05–07 into the package's full mission.

Every control period $T = 0.1$ s the NAO

1. reads its **odometry** → the increment $\delta$ (exercise 01);
2. **looks**: laser k-means objects + camera marks → landmark measurements and obstacles
   (exercises 02–03);
3. **estimates** with EKF-SLAM: predict with $\delta$, update known landmarks, add new ones
   (exercise 05);
4. **decides**: at the goal? stop. An obstacle inside 0.3 m? the sonar reflex (exercise 07).
   Else the PI law steers (exercise 06);
5. **moves**: `ALMotion.move(vx, vy, ω)`.
"""
        ),
        setup("ex08_mission"),
        code(
            """
from nao_teach import mission
from nao_teach.control import avoidance, pi
from nao_teach.estimation import ekf_slam

ex05 = vwid.load_exercise("ex05_ekf_slam", IMPL)
ex06 = vwid.load_exercise("ex06_pi", IMPL)
ex07 = vwid.load_exercise("ex07_avoidance", IMPL)
pieces = dict(
    predict=vwid.attempt(ex05.predict, ekf_slam.predict_odometry),
    update=vwid.attempt(ex05.update, lambda x, P, z, j, R: ekf_slam.update(x, P, z, j, R)[:2]),
    add_landmark=vwid.attempt(ex05.add_landmark, ekf_slam.add_landmark),
    pi_step=vwid.attempt(ex06.pi_step, lambda e, s, kp, Ti, T, eps, u0: pi.pi_step(
        e, s, kp=kp, Ti=Ti, T=T, eps=eps, u0=u0)),
    avoid=vwid.attempt(ex07.avoid, avoidance.avoid),
)
"""
        ),
        md(
            r"""
### Your turn — exercise 08

In `exercises/ex08_mission.py`:

* `mission_steps(predict, update, add_landmark, pi_step, avoid)` — gather your functions;
* `slam_step(x, P, index, delta_R, Q, measurements, steps)` — one period of estimation;
* `control_step(x, goal, integral, sonar_left, sonar_right, steps, ...)` — goal? obstacle?
  else PI on the heading error;
* `run(session, goal, steps)` — the loop itself, on any NAOqi session.

Your loop, on the room without the obstacle:
"""
        ),
        code(
            """
steps = vwid.try_student(
    ex.mission_steps, **pieces,
    fallback=lambda **kw: mission.MissionSteps(**{k: f for k, f in kw.items() if f is not None}),
)
session = nao_teach.connect("sim://aisl_lab_no_obstacle", seed=3)
mine = vwid.try_student(ex.run, session, np.array([3.0, 0.0]), steps, 40.0 if FAST else 90.0)
ax = vw.world_axes("aisl_lab_no_obstacle")
vw.draw_world(ax, "aisl_lab_no_obstacle")
if mine is not None:
    vp.plot_trajectory(ax, mine["path"], label=f"your loop's estimate ({mine['status']})")
    ax.legend(fontsize=8)
vw.draw_robot(ax, session.service("NaoTeachSim").getTruePose(), label="true final pose")
plt.show()
"""
        ),
        md(
            r"""
## The package's mission with your pieces: `aisl_lab` with its obstacle

`nao_teach.mission.run_mission` adds what a robot needs around the same pieces: gating of
outliers, confirmation of new landmarks, a three-axis path follower, a stop-and-turn state
machine. The numbers are those of `nao-teach demo` (DESIGN §6).
"""
        ),
        code(
            """
import functools

# (session, result) of one mission per setting, remembered (the slider below starts here)
mission_run = functools.lru_cache()(lambda room, controller, slam, avoid_mode: (
    s := nao_teach.connect(f"sim://{room}", seed=1),
    mission.run_mission(s, config=mission.MissionConfig(controller=controller, slam=slam,
                                                        avoidance=avoid_mode),
                        steps=mission.MissionSteps(**pieces), seed=1),
))
session, run = mission_run("aisl_lab", "pi", True, "reflex")
metrics = mission.mission_metrics(run)
print(run.status, "-", run.message)
for key in ("reached_goal", "goal_error_m", "estimation_rmse_m", "tracking_rmse_m",
            "collisions", "objects_moved", "duration_s", "nees_mean"):
    print(f"  {key:18s} {metrics[key]}")
ax = vw.world_axes("aisl_lab", figsize=(8, 4.5))
vw.draw_world(ax, session.backend.world)
vp.plot_trajectories(ax, {"reference": run.reference, "truth": run.true_path,
                          "odometry": run.odo_path})
vp.plot_trajectory(ax, run.est_path, covs=run.est_cov, every=30, label="EKF-SLAM")
ids = sorted(run.landmarks)
vp.plot_landmark_estimates(ax, [run.landmarks[i] for i in ids],
                           [run.landmark_covs[i] for i in ids], ids=ids)
ax.legend(fontsize=7, loc="lower left")
plt.show()
"""
        ),
        md("### The mission, animated"),
        code(
            """
va.show(va.animate_run("aisl_lab", run.true_path, est_poses=run.est_path, covs=run.est_cov,
                       odom_poses=run.odo_path, times=run.times,
                       max_frames=12 if FAST else 50, title="Fig. 7 loop"))
"""
        ),
        md(
            r"""
### Try it: the paper's four runs

Open loop or PI, with or without SLAM, reflex or VFH+ avoidance, with or without the obstacle.
"""
        ),
        code(
            """
vwid.interactive_plot(
    lambda ax, room, controller, slam, avoid_mode: (
        r := mission_run(room, controller, slam, avoid_mode)[1],
        m := mission.mission_metrics(r),
        vw.world_axes(room, ax=ax),
        vw.draw_world(ax, room),
        vp.plot_trajectories(ax, {"reference": r.reference, "truth": r.true_path,
                                  "estimate": r.est_path}),
        ax.set_title(f"{r.status}: goal error {m['goal_error_m']:.2f} m, "
                     f"collisions {m['collisions']}"),
    ),
    figsize=(7, 4),
    room=["aisl_lab", "aisl_lab_no_obstacle"],
    controller=["pi", "open_loop"],
    slam=True,
    avoid_mode=["reflex", "vfh", "none"],
)
"""
        ),
        *grade("ex08"),
    ]


# =============================================================================== 09 real NAO
def nb_09() -> list:
    return [
        md(
            r"""
# 09 · The real NAO: the same code on the robot

**Objectives**

* connect to a real NAO (or to a simulated one served over the network) with the same calls;
* go through the safety checklist before anything moves;
* know what differs on a robot: no laser head on most NAOs (NAOmarks instead), wall-clock time,
  real falls;
* run your loop on the robot.
"""
        ),
        setup(None),
        md(
            r"""
## Safety checklist — before every run

1. The floor is clear, flat and dry; the area is at least 3 m × 2 m; nobody stands in the path.
2. One person stands by the robot, ready to catch it; another holds the **chest button** (a
   double press makes NAO rest) or runs `motion.rest()`.
3. The battery is charged (> 30 %); the joints are not hot (`ALBodyTemperature`).
4. Start with `Robot(session, speed_cap=0.5)` (the default on a robot), short moves first, and
   `dry_run=True` to see the commands before sending them.
5. Use `with robot.session():` — it crouches the robot when the block ends, also on an error or
   Ctrl-C.

## Connecting

On the robot's network, `nao_teach.connect("tcp://<robot-ip>:9559")` (the robot's IP: press the
chest button once and it says it). With no robot here, a **served simulation** stands in:
`nao-teach serve` runs the simulated NAO behind libqi, on a real port, in real time — exactly
what the robot looks like from your laptop.
"""
        ),
        code(
            """
import subprocess
import sys

from nao_teach.robot import Robot

ROBOT_URL = os.environ.get("NAO_TEACH_ROBOT")  # e.g. "tcp://192.168.1.12:9559"
server = None
if ROBOT_URL is None:
    server = subprocess.Popen(
        [sys.executable, "-m", "nao_teach.cli", "serve", "--scenario", "aisl_lab",
         "--port", "0", "--speed", "4", "--seed", "0"],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
        env={**os.environ, "QI_LOG_LEVEL": "error"},
    )
    ROBOT_URL = server.stdout.readline().split()[-1]  # "listening on tcp://127.0.0.1:PORT"
print("connecting to", ROBOT_URL)
session = nao_teach.connect(ROBOT_URL)
robot = Robot(session)
print("services:", ", ".join(sorted(session.services())))
print("laser head:", robot.has_laser, "| speed cap:", robot.speed_cap)
"""
        ),
        md(
            r"""
## The same calls

`Robot` gives SI units over any session; underneath are NAOqi's own services. A dry run prints
the motion calls without sending them.
"""
        ),
        code(
            """
print("odometry:", np.round(robot.odometry(), 3))
print("sonar:", np.round(robot.sonar(), 2))
marks = robot.landmarks()
for mk in marks:
    print(f"mark {mk.id}: bearing {np.rad2deg(mk.bearing):.1f}°, range {mk.range:.2f} m")
Robot(session, dry_run=True).move_to(0.3, 0.0, 0.0)
with robot.session():
    robot.move_to(0.3, 0.0, 0.0)
    print("after moveTo(0.3, 0, 0):", np.round(robot.odometry(), 3))
"""
        ),
        md(
            r"""
## What differs: no laser head, NAOmarks

Most NAOs have no URG-04LX. The camera's `ALLandMarkDetection` still sees NAOmarks, with the
angular size of each mark; with the printed mark's diameter $s$ the range is
$d = s / (2 \tan(\mathrm{size}_x / 2))$. The range error grows with the distance — a reason the
paper added the laser.
"""
        ),
        code(
            """
from nao_teach.robot import mark_range

vwid.interactive_plot(
    lambda ax, size, pixel_error: (
        sx := np.linspace(0.02, 0.4, 200),
        ax.plot(sx, [mark_range(size, a) for a in sx], label="range from the mark"),
        px := pixel_error * np.radians(60.9) / 320,  # one pixel of a 320-wide image, in rad
        ax.fill_between(sx, [mark_range(size, a + px) for a in sx],
                        [mark_range(size, max(a - px, 1e-3)) for a in sx],
                        alpha=0.3, label=f"±{pixel_error:g} px at 320 px"),
        ax.set_xlabel("angular size sizeX [rad]"), ax.set_ylabel("range [m]"),
        ax.set_ylim(0, 4), ax.legend(fontsize=8),
    ),
    figsize=(6, 3.5),
    size=vwid.float_slider(0.09, 0.03, 0.3, 0.01, "mark diameter [m]"),
    pixel_error=vwid.float_slider(1.0, 0.0, 4.0, 0.5, "size error [px]"),
)
"""
        ),
        md(
            r"""
## Your loop on the robot

The loop of notebook 08 only talks to the session, so it runs unchanged. On a real NAO start
with a short goal and `speed_cap=0.5`; the served simulation here walks to the end of the room.
"""
        ),
        code(
            """
ex08 = vwid.load_exercise("ex08_mission", IMPL)
with robot.session():
    result = vwid.try_student(ex08.run, session, np.array([1.0, 0.0]), None, 15.0 if FAST else 60.0)
if result is not None:
    ax = vw.world_axes("aisl_lab")
    vw.draw_world(ax, "aisl_lab")
    vp.plot_trajectory(ax, result["path"], label=f"your loop, on {ROBOT_URL} ({result['status']})")
    ax.legend(fontsize=8)
    plt.show()
"""
        ),
        code(
            """
session.close()
if server is not None:  # stop the served simulation we started
    server.terminate()
    server.wait(timeout=10)
"""
        ),
        md(
            r"""
## Grade yourself

All the exercises at once (`nao-teach grade --impl exercises` from a terminal does the same):
"""
        ),
        code('result = vwid.run_graded_tests("all", IMPL)'),
    ]


NOTEBOOKS = {
    "00_welcome": nb_00,
    "01_motion_and_odometry": nb_01,
    "02_laser_and_kmeans": nb_02,
    "03_camera_and_landmarks": nb_03,
    "04_kalman_basics": nb_04,
    "05_ekf_slam": nb_05,
    "06_pi_controller": nb_06,
    "07_obstacle_avoidance": nb_07,
    "08_full_mission": nb_08,
    "09_real_nao_lab": nb_09,
}


def build(name: str) -> nbformat.NotebookNode:
    nb = nbformat.v4.new_notebook()
    nb.cells = NOTEBOOKS[name]()
    for i, c in enumerate(nb.cells):
        c["id"] = f"{name[:2]}-{i:02d}"  # stable ids: regenerating gives the same file
    nb.metadata = {
        "kernelspec": {
            "display_name": "Python 3 (ipykernel)",
            "language": "python",
            "name": "python3",
        },
        "language_info": {"name": "python"},
    }
    return nb


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("only", nargs="*", help="notebook prefixes (e.g. 01 05); default: all")
    ap.add_argument("--check", action="store_true", help="fail if a notebook differs")
    args = ap.parse_args(argv)
    names = [n for n in NOTEBOOKS if not args.only or any(n.startswith(p) for p in args.only)]
    stale = []
    NB_DIR.mkdir(exist_ok=True)
    for name in names:
        text = nbformat.writes(build(name)) + "\n"
        path = NB_DIR / f"{name}.ipynb"
        if args.check:
            if not path.exists() or path.read_text() != text:
                stale.append(path.name)
        else:
            path.write_text(text)
            print(f"wrote {path.relative_to(ROOT)}")
    if stale:
        print("out of date (run tools/build_notebooks.py):", ", ".join(stale))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
