# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 10 · When EKF-SLAM lies: consistency and the first-estimates Jacobian
#
# **Objectives**
#
# * measure a filter's honesty with the average NEES of many runs and its χ² band;
# * watch the textbook EKF-SLAM of notebook 05 become over-confident on a long outdoor run;
# * see why: the heading, which no range-bearing measurement can pin down, "gains" information;
# * derive the fix of Huang, Mourikis & Roumeliotis (2008): the same filter with its Jacobians
#   evaluated at the *first estimates* — **exercise 05, `predict_fej` and `observe_fej`** — and
#   watch the NEES come back inside its band.

# %%
import nao_teach
from nao_teach.course.notebook import FAST, IMPL, grade, np, plt, setup, va, vp, vw, vwid

ex = setup("ex05_ekf_slam")  # your functions, ex.name(...), run your file as it is saved now

# %% [markdown]
# ## The scenario: a textbook outdoor run
#
# A robot drives a circle at 1 m/s and 0.1 rad/s for 50 s (500 Euler steps of 0.1 s) among 4
# point landmarks spread over 20 m (`nao_teach.sim.outdoor`, the numbers of the well-known
# PythonRobotics example). Its odometry is noisy (σ 1 m/s on the speed, 10°/s on the turn rate),
# and it measures range (σ 0.2 m) and bearing (σ 1°) to every landmark within 20 m. The filter
# knows these noises exactly and associates by the landmark's index: everything a filter needs
# to be consistent is given. Whatever goes wrong below is the filter's own doing.
#
# **Consistency.** At each step $k$ of run $i$ the pose error $e = x_\text{true} - \hat x$ and
# the filter's covariance $P$ give the NEES $\epsilon = e^\top P^{-1} e$. If $P$ is honest,
# $\epsilon \sim \chi^2(3)$, mean 3. Averaged over $N$ independent runs, $N\bar\epsilon \sim
# \chi^2(3N)$, which gives a 95 % band for the average (`estimation.stats.chi2_bounds`). An
# honest filter's average NEES stays inside it at about 95 % of the steps.

# %%
from nao_teach.estimation import EKFSLAM, SLAMSettings
from nao_teach.estimation.stats import chi2_bounds, pose_nees, pose_nees_parts
from nao_teach.sim.outdoor import OutdoorScenario, run_slam, simulate

scn = OutdoorScenario()
n_runs = 10 if FAST else 40
runs = [simulate(scn, seed) for seed in range(n_runs)]
lo, hi = chi2_bounds(3, n_runs, alpha=0.05)
print(
    f"{len(scn.landmarks)} landmarks, v {scn.v} m/s, w {scn.w} rad/s, dt {scn.dt} s; noise: "
    f"speed {scn.sigma_v} m/s, turn rate {np.degrees(scn.sigma_w):.0f}°/s, range {scn.sigma_r} m, "
    f"bearing {np.degrees(scn.sigma_b):.0f}°, seen within {scn.max_range} m"
)
print(
    f"{n_runs} runs of {scn.steps} steps; 95 % band of the {n_runs}-run mean NEES: "
    f"[{lo:.2f}, {hi:.2f}]"
)

# the textbook EKF-SLAM: known association, a landmark enters on its first sighting, no outlier
# gate (a χ² gate so wide that it never rejects), and the Jacobians at the latest estimates
no_gate = dict(gate_prob=1 - 1e-9, new_gate_prob=1 - 1e-9)
textbook = SLAMSettings(confirm_sightings=1, bearing_fallback=False, fej=False, **no_gate)
traces = {
    "textbook EKF": [
        run_slam(r, scn, EKFSLAM([0, 0, 0], settings=textbook), known=True) for r in runs
    ]
}
nees = {
    "textbook EKF": np.mean(
        [pose_nees(t.errors[1:], t.covs[1:]) for t in traces["textbook EKF"]], axis=0
    )
}

# %%
steps = np.arange(1, scn.steps + 1)
fig, ax = plt.subplots(figsize=(8, 3.8))
ax.plot(steps, nees["textbook EKF"], color="tab:red", label="textbook EKF-SLAM")
ax.axhspan(lo, hi, color="0.85", label=f"95 % band of the {n_runs}-run mean")
ax.axhline(3, color="0.4", lw=0.8, ls="--", label="3 (consistent)")
ax.set_xlabel("step (0.1 s)", fontsize=10)
ax.set_ylabel("mean pose NEES", fontsize=10)
ax.tick_params(labelsize=9)
ax.legend(fontsize=9, loc="upper left")
ax.set_title("the textbook filter's NEES climbs out of its band", fontsize=10)
plt.show()
tb = nees["textbook EKF"]
inside_tb = np.mean((tb >= lo) & (tb <= hi))
print(
    f"textbook EKF-SLAM: mean NEES {tb[:50].mean():.2f} over the first 50 steps, "
    f"{tb[-100:].mean():.2f} over the last 100 (consistent: 3); inside the band at "
    f"{inside_tb:.0%} of the steps (an honest filter: about 95 %)"
)

# %% [markdown]
# The filter starts honest and ends over-confident: its covariance says the pose is known
# better than it is. The noise model is right (the world is simulated with exactly this $Q$
# and $R$), so the cause must be in the filter itself. A first clue: with ten times less
# odometry noise the same filter on the same circle is honest to the end. The linearisation
# errors, which grow with the corrections the filter has to make, are behind it.

# %%
from dataclasses import replace

calm = replace(scn, sigma_v=scn.sigma_v / 10, sigma_w=scn.sigma_w / 10)
calm_nees = np.mean(
    [
        pose_nees(t.errors[1:], t.covs[1:])
        for t in (
            run_slam(simulate(calm, seed), calm, EKFSLAM([0, 0, 0], settings=textbook), known=True)
            for seed in range(n_runs)
        )
    ],
    axis=0,
)
print(
    f"textbook EKF-SLAM with 10× less odometry noise: mean NEES {calm_nees[:50].mean():.2f} over "
    f"the first 50 steps, {calm_nees[-100:].mean():.2f} over the last 100; inside the band at "
    f"{np.mean((calm_nees >= lo) & (calm_nees <= hi)):.0%} of the steps"
)

# %% [markdown]
# ## Why: the heading gains information that nobody measured
#
# A range and a bearing are *relative*: rotate and shift the whole world — robot, landmarks and
# all — and every measurement stays the same. So no sequence of measurements can tell the
# global position and heading: three directions of the state are unobservable, and only the
# prior (the anchored start) and the odometry carry information about them.
#
# The textbook EKF linearises each step where its estimate is *now*. After an update has moved
# the estimate, the next step's Jacobians are taken at a different point than the last ones,
# and the linearised system — unlike the real one — can "see" the global heading: a
# combination of Jacobians from different points no longer leaves the rotation of the world
# unchanged. The filter then lowers its heading variance with information it does not have.
#
# Look at it: for each step, compare the heading standard deviation the filter *reports*,
# $\sqrt{P_{\theta\theta}}$ (averaged over the runs), with the spread of its *actual* heading
# errors over the runs (their RMS).

# %%
sig = {k: np.sqrt(np.mean([t.covs[1:, 2, 2] for t in tr], axis=0)) for k, tr in traces.items()}
rms = {k: np.sqrt(np.mean([t.errors[1:, 2] ** 2 for t in tr], axis=0)) for k, tr in traces.items()}
fig, ax = plt.subplots(figsize=(8, 3.5))
ax.plot(
    steps,
    np.degrees(rms["textbook EKF"]),
    color="tab:red",
    label="actual heading error (RMS over runs)",
)
ax.plot(
    steps,
    np.degrees(sig["textbook EKF"]),
    color="tab:red",
    ls="--",
    label="what the filter reports, √P_θθ",
)
ax.set_xlabel("step (0.1 s)", fontsize=10)
ax.set_ylabel("heading [°]", fontsize=10)
ax.tick_params(labelsize=9)
ax.legend(fontsize=9)
ax.set_title("textbook EKF-SLAM: the heading is less certain than the filter says", fontsize=10)
plt.show()
late = slice(-100, None)
print(
    f"textbook EKF, last 100 steps: the filter reports σ_θ = "
    f"{np.degrees(sig['textbook EKF'][late].mean()):.2f}°, the actual RMS heading error is "
    f"{np.degrees(rms['textbook EKF'][late].mean()):.2f}° "
    f"({rms['textbook EKF'][late].mean() / sig['textbook EKF'][late].mean():.2f}× larger)"
)

# %% [markdown]
# ## The fix: linearise where you first estimated (FEJ)
#
# Huang, Mourikis & Roumeliotis ("Analysis and improvement of the consistency of extended Kalman
# filter based SLAM", ICRA 2008; IJRR 2010) show that the linearised system keeps the three
# unobservable directions of the real one if every Jacobian is evaluated at the **first
# estimate** of each quantity it involves — the estimate made before any update moved it:
#
# * the robot pose of step $k$: its *prediction* $\hat x_{k|k-1}$ (not the updated
#   $\hat x_{k|k}$);
# * a landmark: where it was put when it entered the state.
#
# The means are still the best estimates (the innovation $z - h(\hat x)$ is taken at the
# current estimate); only the points where $F$ and $H$ are evaluated change.
#
# **Derive the motion Jacobian.** In notebook 05's `predict`, $F_x$ has one interesting column,
# the derivative by $\theta$:
#
# $$
# F_x = \begin{bmatrix} 1 & 0 & ? \\ 0 & 1 & ? \\ 0 & 0 & 1 \end{bmatrix}
# $$
#
# 1. Write its two entries not with $dx, dy$ and $\theta$ but with the step's start position
#    $(x, y)$ and its end position $(x', y')$. (Rotating $[dx, dy]$ by $\theta$ is what moves
#    the robot from one to the other.)
# 2. FEJ evaluates that form with both ends at their first estimates: the end is this step's
#    prediction, the start is the *previous* step's prediction (the argument pose_lin) — not
#    `x[:3]`, which the previous step's updates have moved. What is $F_x$ then?
#
# **The observation Jacobian** is `observe`'s $H$, evaluated with the robot at this step's
# prediction and landmark $j$ at its first estimate.
#
# Write `predict_fej(x, P, delta_R, Q, pose_lin)` and `observe_fej(x, j, pose_lin, m_first)` in
# `exercises/ex05_ekf_slam.py`. Stuck? `hint("ex05", 1, "predict_fej")` … 3, and the same for
# `observe_fej`. A check on a state whose estimates have moved:

# %%
from nao_teach.course.hints import hint
from nao_teach.estimation import ekf_slam

x_now = np.array([1.0, 2.0, 0.0, 4.0, 5.0])  # the current estimate: pose, one landmark
P_now = np.diag([0.0, 0.0, 0.01, 0.04, 0.04])
pose_first, m_first = np.array([0.9, 2.1, 0.05]), np.array([4.2, 4.9])
got = vwid.try_student(
    ex.predict_fej, x_now, P_now, np.array([0.5, 0.0, 0.1]), np.zeros((3, 3)), pose_first
)
if got is not None:
    F_col = np.asarray(got[1])[:3, 2] / P_now[2, 2]  # P' = F P Fᵀ here: its θ column is F's
    print(
        "your predict_fej: the θ column of F_x is",
        np.round(F_col, 4),
        "(the textbook's, at x[:3]:",
        np.round(ekf_slam.jacobians_odometry(x_now[:3], [0.5, 0, 0.1])[0][:, 2], 4) + 0.0,
        ")",
    )
got = vwid.try_student(ex.observe_fej, x_now, 0, pose_first, m_first)
if got is not None:
    print(
        "your observe_fej: H =\n",
        np.round(np.asarray(got[1]), 4),
        "\nthe textbook H at the current estimate =\n",
        np.round(ekf_slam.observe(x_now, 0)[1], 4),
    )
hint("ex05", 1, "predict_fej")

# %% [markdown]
# ## The loop, with your first-estimates Jacobians
#
# The textbook EKF-SLAM loop of notebook 05 with two changes: `predict_fej` needs the previous
# step's prediction, and `observe_fej` each landmark's first estimate, so the loop keeps them.
# The correction (eqs. 3–6, `ekf_slam.kalman_correct`) is as before. A new landmark enters
# through `ekf_slam.add_landmark(x, P, z, R, pose_lin=...)`: its Jacobian $G_r$ is evaluated at
# this step's prediction too, like every other Jacobian of the step (the next section measures
# what goes wrong without its pose_lin).

# %%
from nao_teach.geometry import wrap_angle
from nao_teach.sim.outdoor import odometry_increment

probe = vwid.try_student(
    ex.predict_fej, np.zeros(3), np.eye(3), np.zeros(3), np.eye(3), np.zeros(3)
)
probe = (
    probe is not None
    and vwid.try_student(ex.observe_fej, np.array([0, 0, 0, 1.0, 0]), 0, np.zeros(3), np.ones(2))
    is not None
)
yours = None
if probe:
    nees_runs = []
    for run in runs:
        x, P = np.zeros(3), np.eye(3) * 1e-6  # the start defines the world frame (as EKFSLAM)
        pose_lin, first, slot = x.copy(), [], {}  # the previous prediction; first estimates
        errs, covs = [], []
        for k in range(scn.steps):
            delta, Q = odometry_increment(scn, run.odometry[k])
            x, P = ex.predict_fej(x, P, delta, Q, pose_lin)
            pose_lin = np.array(x[:3], dtype=float)  # this step's prediction, before updates
            for r, b, lid in run.observations[k]:
                if lid not in slot:  # first sighting: its first estimate is where it enters
                    slot[lid] = len(slot)
                    x, P = ekf_slam.add_landmark(x, P, [r, b], scn.R, pose_lin=pose_lin)
                    first.append(x[-2:].copy())
                    continue
                j = slot[lid]
                z_hat, H = ex.observe_fej(x, j, pose_lin, first[j])
                nu = np.array([r, b]) - z_hat
                nu[1] = wrap_angle(nu[1])
                x, P, _ = ekf_slam.kalman_correct(
                    np.asarray(x, float), np.asarray(P, float), nu, np.asarray(H, float), scn.R
                )
            e = run.truth[k + 1] - x[:3]
            e[2] = wrap_angle(e[2])
            errs.append(e)
            covs.append(P[:3, :3])
        nees_runs.append(pose_nees(np.array(errs), np.array(covs)))
    yours = np.mean(nees_runs, axis=0)
    inside = np.mean((yours >= lo) & (yours <= hi))
    print(
        f"your FEJ loop: mean NEES {yours[:50].mean():.2f} over the first 50 steps, "
        f"{yours[-100:].mean():.2f} over the last 100; inside the band at {inside:.0%} of "
        f"the steps (the textbook: {inside_tb:.0%})"
    )
else:
    print("the loop needs your predict_fej and observe_fej; the package's FEJ filter follows")

# %% [markdown]
# ### Why it works: what each filter "sees" of a global rotation
#
# Rotate the whole world by a small angle about W's origin: the state moves along the direction
# $v = [-y, x, 1, -m_{1y}, m_{1x}, \dots]$ and no measurement changes. A linearised filter
# carries this direction from step to step with its own Jacobians ($v \leftarrow F v$; a new
# landmark's entries are $G_r v_\text{pose}$), and each update then claims the information
# $(Hv)^\top R^{-1} (Hv)$ about the rotation. The true system gives none: every claimed bit is
# made up. Below, on run 0, summed over the 500 steps. (A trick to get $F v$ without writing
# $F$: with $Q = 0$, predicting $P = v v^\top$ gives $F v v^\top F^\top$, whose θ column is
# $F v$ because $v$'s θ entry stays 1; `add_landmark` likewise gives $G_r v_\text{pose}$.)
#
# Four filters: the textbook one; FEJ with a new landmark's $G_r$ at the robot's *current*
# estimate (`add_landmark` without pose_lin: for a landmark first seen after other
# landmarks' updates of the same step, that is the *updated* pose, a point no other Jacobian
# of the step uses); FEJ with $G_r$ at the step's prediction (pose_lin given, the loop above and
# the package); and FEJ that puts new landmarks before the updates of their step (the same
# point, reached by reordering).

# %%
R_inv = np.linalg.inv(scn.R)
cases = {  # name: (FEJ Jacobians, new landmarks first in their step, G_r at the prediction)
    "textbook EKF": (False, False, False),
    "FEJ, G_r at the updated pose (leak)": (True, False, False),
    "FEJ, G_r at the prediction (fixed)": (True, False, True),
    "FEJ, new landmarks first": (True, True, False),
}
gained, sigma_end = {}, {}  # rotation information; σ_θ reported at the end of run 0 [°]
for name, (use_fej, new_first, g_r_lin) in cases.items() if probe else ():
    x, P = np.zeros(3), np.eye(3) * 1e-6
    v = np.array([0.0, 0.0, 1.0])  # the rotation direction at the start pose [0, 0, 0]
    pose_lin, first, slot, info = x.copy(), [], {}, 0.0
    for k in range(scn.steps):
        delta, Q = odometry_increment(scn, runs[0].odometry[k])
        if use_fej:
            v = np.asarray(ex.predict_fej(x, np.outer(v, v), delta, 0 * Q, pose_lin)[1])[:, 2]
            x, P = ex.predict_fej(x, P, delta, Q, pose_lin)
        else:
            v = ekf_slam.predict_odometry(x, np.outer(v, v), delta, 0 * Q)[1][:, 2]
            x, P = ekf_slam.predict_odometry(x, P, delta, Q)
        x, P, pose_lin = np.asarray(x, float), np.asarray(P, float), np.array(x[:3], float)
        obs = runs[0].observations[k].tolist()
        if new_first:  # initialised from this step's prediction, the FEJ point of the step
            obs.sort(key=lambda o: o[2] in slot)
        for r, b, lid in obs:
            if lid not in slot:
                slot[lid] = len(slot)
                lin = pose_lin if g_r_lin else None  # None: G_r at x[:3], the current pose
                v = ekf_slam.add_landmark(x, np.outer(v, v), [r, b], scn.R, pose_lin=lin)[1][:, 2]
                x, P = ekf_slam.add_landmark(x, P, [r, b], scn.R, pose_lin=lin)
                first.append(x[-2:].copy())
                continue
            j = slot[lid]
            z_hat, H = (
                ex.observe_fej(x, j, pose_lin, first[j]) if use_fej else ekf_slam.observe(x, j)
            )
            Hv = np.asarray(H, dtype=float) @ v
            info += Hv @ R_inv @ Hv
            nu = np.array([r, b]) - z_hat
            nu[1] = wrap_angle(nu[1])
            x, P, _ = ekf_slam.kalman_correct(x, P, nu, np.asarray(H, float), scn.R)
    gained[name], sigma_end[name] = info, np.degrees(np.sqrt(P[2, 2]))
for name, info in gained.items():
    print(
        f"{name:36s}: information about a global rotation claimed over run 0: {info:.3g} rad⁻²"
        + (f" (as if measured to ±{np.degrees(1 / np.sqrt(info)):.2g}°)" if info > 1e-12 else "")
    )
if gained:
    L, F = "FEJ, G_r at the updated pose (leak)", "FEJ, G_r at the prediction (fixed)"
    print(
        f"the leak: {gained[L]:.3g} rad⁻² with G_r at the updated pose "
        f"({gained['textbook EKF'] / gained[L]:.3g}× less than the textbook's "
        f"{gained['textbook EKF']:.3g}, {'but not 0' if gained[L] > 1e-12 else '0'}); the fix: "
        f"{gained[F]:.2g} rad⁻² with G_r at the step's prediction"
    )
    print(
        f"σ_θ reported at the end of run 0: {sigma_end[F]:.3f}° fixed, the leak's "
        f"{sigma_end[L] - sigma_end[F]:+.2g}° off it, the textbook's "
        f"{sigma_end['textbook EKF']:.3f}°"
    )
else:
    print("this needs your predict_fej and observe_fej")

# %% [markdown]
# The textbook filter makes up a measurement of the world's rotation. FEJ makes up none when a
# new landmark's $G_r$ is evaluated at the step's prediction, whether by pose_lin or by
# initialising new landmarks before the step's updates; it still makes some up (the leak above)
# when a landmark first seen after other updates of its step takes $G_r$ from the updated pose.
# The reason is one column: $G_r$'s heading column is $J(m - p)$, with $J$ the 90° rotation.
# At the prediction $p_\text{lin}$ it carries the pose's rotation entries
# $[-p_{\text{lin},y}, p_{\text{lin},x}, 1]$ onto exactly $[-m_y, m_x]$, the landmark's entries of
# the unobservable direction; at the updated pose $q$ it misses them by $J(q - p_\text{lin})$.
#
# Your `add_landmark` of notebook 05 has $G_r$ at `x[:3]`, the current pose. Nothing in it has to
# change: `ekf_slam.fej_anchor(P, q - p_lin)` moves the new landmark's rows by exactly that
# $J(q - p_\text{lin})$ times the heading's row, whatever code built $P$ (the noise $R$ does not
# depend on θ). A check on a state whose pose has moved since the prediction:

# %%
p_lin = np.array([0.9, 2.1, 0.05])  # the step's prediction; x_now[:3] is the updated pose
P_moved = np.diag([0.01, 0.02, 0.01, 0.04, 0.04]) + 0.003  # correlated, positive definite
got = vwid.try_student(ex.add_landmark, x_now, P_moved, np.array([3.0, 0.4]), scn.R)
if got is not None:
    x_yours, P_yours = np.asarray(got[0], float), np.array(got[1], dtype=float)
    ekf_slam.fej_anchor(P_yours, x_now[:2] - p_lin[:2])  # in place
    x_pkg, P_pkg = ekf_slam.add_landmark(x_now, P_moved, [3.0, 0.4], scn.R, pose_lin=p_lin)
    x_tb, P_tb = ekf_slam.add_landmark(x_now, P_moved, [3.0, 0.4], scn.R)
    print(
        f"your add_landmark + fej_anchor vs add_landmark(pose_lin=): largest difference of P "
        f"{np.abs(P_yours - P_pkg).max():.2g} (of the mean {np.abs(x_yours - x_pkg).max():.2g}); "
        f"without pose_lin the new landmark's rows differ by "
        f"{np.abs(P_tb - P_pkg).max():.2g}"
    )

# %% [markdown]
# ## The package's filter with FEJ switched on
#
# `estimation.EKFSLAM` implements the same two Jacobians and $G_r$ at the prediction
# (`SLAMSettings` with fej=True, its default). The same runs, the same settings otherwise.
#
# Your functions can drive that filter too:
# `ekf_slam.FilterSteps(predict, update, add_landmark, predict_fej, observe_fej)` hands
# `EKFSLAM` your arithmetic (it keeps its own gating and bookkeeping). With fej=True it
# predicts with your `predict_fej`, corrects with your `observe_fej`'s $\hat z$ and $H$, and
# moves your `add_landmark`'s covariance to the FEJ point with `fej_anchor`. If the two
# filters agree to rounding, your FEJ is the package's.

# %%
fej = SLAMSettings(confirm_sightings=1, bearing_fallback=False, fej=True, **no_gate)
traces["FEJ EKF"] = [run_slam(r, scn, EKFSLAM([0, 0, 0], settings=fej), known=True) for r in runs]
nees["FEJ EKF"] = np.mean([pose_nees(t.errors[1:], t.covs[1:]) for t in traces["FEJ EKF"]], axis=0)
sig["FEJ EKF"] = np.sqrt(np.mean([t.covs[1:, 2, 2] for t in traces["FEJ EKF"]], axis=0))
rms["FEJ EKF"] = np.sqrt(np.mean([t.errors[1:, 2] ** 2 for t in traces["FEJ EKF"]], axis=0))
if probe:  # your five functions in EKFSLAM (the reference for any of ex05's not written yet)
    mine = [
        vwid.attempt(ex.predict, ekf_slam.predict_odometry),
        vwid.attempt(ex.update, ekf_slam.update),
        vwid.attempt(ex.add_landmark, ekf_slam.add_landmark),
    ]
    yours_steps = ekf_slam.FilterSteps(*mine, ex.predict_fej, ex.observe_fej)
    n_same = 3 if FAST else n_runs  # agreement to rounding shows on a few runs as on all
    in_ekfslam = [
        run_slam(r, scn, EKFSLAM([0, 0, 0], settings=fej, steps=yours_steps), known=True)
        for r in runs[:n_same]
    ]
fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
for name, color in (("textbook EKF", "tab:red"), ("FEJ EKF", "tab:blue")):
    a1.plot(steps, nees[name], color=color, label=name)
    a2.plot(steps, np.degrees(rms[name]), color=color, label=f"{name}: actual (RMS)")
    a2.plot(steps, np.degrees(sig[name]), color=color, ls="--", label=f"{name}: reported √P_θθ")
if yours is not None:
    a1.plot(steps, yours, color="tab:green", ls=":", lw=2, label="your FEJ loop")
a1.axhspan(lo, hi, color="0.85", label="95 % band")
a1.set_ylabel("mean pose NEES", fontsize=10)
a2.set_ylabel("heading [°]", fontsize=10)
for a in (a1, a2):
    a.set_xlabel("step (0.1 s)", fontsize=10)
    a.tick_params(labelsize=9)
    a.legend(fontsize=9)
fig.tight_layout()
plt.show()
rmse_of = {}
for name in ("textbook EKF", "FEJ EKF"):
    v = nees[name]
    rmse = np.mean([np.sqrt(np.mean(np.sum(t.errors[:, :2] ** 2, axis=1))) for t in traces[name]])
    rmse_of[name] = rmse
    print(
        f"{name:12s}: mean NEES first 50 steps {v[:50].mean():.2f}, last 100 "
        f"{v[-100:].mean():.2f}, inside the band {np.mean((v >= lo) & (v <= hi)):.0%}; last "
        f"100 steps σ_θ reported {np.degrees(sig[name][late].mean()):.2f}° vs actual "
        f"{np.degrees(rms[name][late].mean()):.2f}° (actual/reported "
        f"{rms[name][late].mean() / sig[name][late].mean():.2f}); pose RMSE {rmse:.3f} m"
    )
print(
    f"pose RMSE, FEJ minus textbook: {100 * (rmse_of['FEJ EKF'] - rmse_of['textbook EKF']):+.1f} cm"
)
if yours is not None:
    print(
        f"your loop vs the package's FEJ filter: largest difference of the mean NEES "
        f"{np.abs(yours - nees['FEJ EKF']).max():.2g}"
    )
if probe:
    pairs = list(zip(in_ekfslam, traces["FEJ EKF"][:n_same], strict=True))
    d_pose = max(np.abs(a.poses - b.poses).max() for a, b in pairs)
    d_cov = max(np.abs(a.covs - b.covs).max() for a, b in pairs)
    d_nees = max(
        np.abs(pose_nees(a.errors[1:], a.covs[1:]) - pose_nees(b.errors[1:], b.covs[1:])).max()
        for a, b in pairs
    )
    print(
        f"your FEJ functions in EKFSLAM ({vwid.who(*mine)} predict/update/add_landmark) vs "
        f"fej=True: largest difference over the first {n_same} runs of the pose {d_pose:.2g}, "
        f"of its covariance {d_cov:.2g}, of the NEES {d_nees:.2g}"
    )

# %% [markdown]
# ### Try it: one step, every run
#
# Pick a step and a filter: each dot is one run's actual heading error at that step, its bar the
# ±2σ the filter reported in that run. An honest filter's bars miss the zero-error line in about
# 5 % of the runs; the title counts how many do.

# %%
vwid.interactive_plot(
    lambda ax, step, name: (
        e := np.degrees([t.errors[step, 2] for t in traces[name]]),
        s2 := 2 * np.degrees([np.sqrt(t.covs[step, 2, 2]) for t in traces[name]]),
        ax.errorbar(np.arange(n_runs), e, yerr=s2, fmt="o", capsize=3, label="error ± 2σ reported"),
        ax.axhline(0.0, color="0.4", lw=0.8),
        ax.set_xlabel("run", fontsize=10),
        ax.set_ylabel("heading error [°]", fontsize=10),
        ax.tick_params(labelsize=9),
        ax.legend(fontsize=9, loc="upper right"),
        ax.set_title(
            f"{name}, step {step}: {int(np.sum(np.abs(e) > s2))} of {n_runs} runs outside "
            f"their 2σ (honest: about {0.05 * n_runs:.1f})",
            fontsize=10,
        ),
    ),
    figsize=(7, 3.2),
    step=vwid.int_slider(scn.steps, 25, scn.steps, 25, "step"),
    name=vwid.choice_slider(["textbook EKF", "FEJ EKF"], "textbook EKF", "filter"),
)

# %%
for name in ("textbook EKF", "FEJ EKF"):
    e = np.array([t.errors[-100:, 2] for t in traces[name]])
    s2 = 2 * np.sqrt(np.array([t.covs[-100:, 2, 2] for t in traces[name]]))
    print(
        f"{name:12s}: over the last 100 steps of all runs, {np.mean(np.abs(e) > s2):.1%} of the "
        "heading errors lie outside the filter's own 2σ (honest: 4.6 %)"
    )

# %% [markdown]
# ### Which part of the pose is over-confident?
#
# The pose NEES splits into two honest parts: the heading's own, $e_\theta^2 / P_{\theta\theta}$
# (1 dof, mean 1 when consistent), and the position's *given* the heading (2 dof, mean 2): how
# far the position error lies from where the heading error and $P$'s correlation put it
# (`stats.pose_nees_parts`). The textbook filter's excess should be largest in the first part,
# the heading's unobservable direction, and FEJ should shrink it most. The same split on the
# mission's office tour is in `benchmarks/mission_fej.py`.

# %%
for name in ("textbook EKF", "FEJ EKF"):
    parts = [pose_nees_parts(t.errors[1:], t.covs[1:]) for t in traces[name]]
    head = np.mean([h for h, _ in parts], axis=0)
    pos = np.mean([p for _, p in parts], axis=0)
    print(
        f"{name:12s}: last 100 steps, heading part {head[-100:].mean():.2f} (honest 1), "
        f"position given heading {pos[-100:].mean():.2f} (honest 2)"
    )

# %% [markdown]
# With FEJ the NEES stays in its band, and the heading uncertainty the filter reports comes
# much closer to its actual spread (the ratios printed above). Consistency is not accuracy,
# though: the two pose RMSEs differ by a few centimetres, and which way depends on the runs
# drawn (compare fast mode's 10 runs with the full notebook's 40). What FEJ buys is a covariance
# you can trust — which notebook 05's χ² gate, and any unknown data association, rely on: an
# over-confident filter rejects good measurements as outliers.
#
# ## Grade yourself
#
# The cell below runs the graded tests of `ex05` (the FEJ tests among them) against your
# `exercises/` (or whatever `IMPL` says). From a terminal: `nao-teach grade --impl exercises`.

# %%
result = grade("ex05_ekf_slam")
