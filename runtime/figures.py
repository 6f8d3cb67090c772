"""PNG figures like the paper's: joint responses, errors with a zoomed inset and torques per
joint (Figures 5-10 and 13-18), the Monte Carlo workspace (Figure 11), the planned
trajectory (Figure 12) and the arm reaching the leaf (Figure 19)."""
from __future__ import annotations

import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.axes_grid1.inset_locator import inset_axes  # noqa: E402

from .metrics import STEADY_AFTER  # noqa: E402

MAX_POINTS = 15_000        # per line: plotting every sample of a 10 kHz run is slow and no clearer
STYLES = {"bfasmc_nn": dict(color="tab:red"), "fntsmc_leso": dict(color="tab:blue"),
          "ladrc": dict(color="tab:green"), "computed_torque": dict(color="tab:gray")}
OTHER_COLORS = ("tab:purple", "tab:orange", "tab:brown", "tab:pink", "tab:olive", "tab:cyan")


def style(law: str, index: int) -> dict:
    """The paper's laws keep their colours; any other law takes the next free one."""
    return STYLES.get(law, dict(color=OTHER_COLORS[index % len(OTHER_COLORS)]))


def _stride(n: int) -> int:
    return max(1, int(np.ceil(n / MAX_POINTS)))


def _save(fig, path: Path) -> Path:
    with warnings.catch_warnings():      # insets are not laid out by tight_layout; that is fine
        warnings.simplefilter("ignore")
        fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _lines(ax, runs, values, **extra):
    for i, run in enumerate(runs):
        k = _stride(len(run.t))
        ax.plot(run.t[::k], values(run)[::k], lw=1.0, label=run.label or run.law,
                **style(run.law, i), **extra)


def joint_response(runs, joint: int, path: Path, case_title: str) -> Path:
    fig, ax = plt.subplots(figsize=(7, 4))
    ref = runs[0]
    k = _stride(len(ref.t))
    ax.plot(ref.t[::k], np.degrees(ref.qr[::k, joint]), "k--", lw=1.2, label="reference")
    _lines(ax, runs, lambda r: np.degrees(r.q[:, joint]))
    ax.set(xlabel="t [s]", ylabel=f"q{joint + 1} [deg]", title=f"{case_title}: response of q{joint + 1}")
    _legend_below(ax)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def tracking_error(runs, joint: int, path: Path, case_title: str) -> Path:
    """e = q_r - q, with an inset zoomed on t >= 1 s (the steady window of the metrics)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    _lines(ax, runs, lambda r: np.degrees(r.qr[:, joint] - r.q[:, joint]))
    ax.set(xlabel="t [s]", ylabel=f"e{joint + 1} [deg]", title=f"{case_title}: tracking error e{joint + 1}")
    ax.grid(alpha=0.3)
    _legend_below(ax)
    t_end = runs[0].t[-1]
    if t_end > STEADY_AFTER:
        inset = inset_axes(ax, width="45%", height="40%", loc="upper right", borderpad=1.0)
        steady = [np.abs(np.degrees(r.qr[r.t >= STEADY_AFTER, joint] - r.q[r.t >= STEADY_AFTER, joint]))
                  for r in runs]
        peaks = [np.nanmax(s) for s in steady if np.isfinite(s).any()]
        by_size = sorted(zip(runs, steady), key=lambda pair: -np.nan_to_num(np.nanmax(pair[1]), nan=np.inf))
        # largest errors first, so the small ones are drawn on top
        _lines(inset, [r for r, _ in by_size], lambda r: np.degrees(r.qr[:, joint] - r.q[:, joint]))
        # the median controller's peak: one controller with a large error must not flatten the zoom
        peak = float(np.median(peaks)) if peaks else 1.0
        inset.set_xlim(STEADY_AFTER, t_end)
        inset.set_ylim(-1.15 * peak, 1.15 * peak)
        inset.tick_params(labelsize=7)
        inset.grid(alpha=0.3)
        inset.set_title(f"zoom: t >= {STEADY_AFTER:g} s", fontsize=7)
    return _save(fig, path)


def _legend_below(ax):
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.17), ncol=5, frameon=False)


def torque(runs, joint: int, path: Path, case_title: str) -> Path:
    """Applied torque, with an inset on the first 0.5 s (the transient)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    _lines(ax, runs, lambda r: r.tau_applied[:, joint], alpha=0.85)
    ax.set(xlabel="t [s]", ylabel=f"tau{joint + 1} [N m]", title=f"{case_title}: torque tau{joint + 1}")
    ax.grid(alpha=0.3)
    _legend_below(ax)
    inset = inset_axes(ax, width="35%", height="38%", loc="upper right", borderpad=1.0)
    for i, run in enumerate(runs):
        early = run.t <= 0.5
        inset.plot(run.t[early], run.tau_applied[early, joint], lw=0.8, **style(run.law, i))
    inset.set_title("first 0.5 s", fontsize=7)
    inset.tick_params(labelsize=7)
    return _save(fig, path)


def case_figures(runs, folder: Path, case_title: str, layout: str = "per_joint") -> list[Path]:
    """q, e and tau of every joint (q1.png, e1.png, tau1.png, ...), every controller in each;
    with layout "per_controller" the error and torque figures have one panel per controller,
    so that a chattering or saturating law cannot hide the others.  Beyond two joints, an
    overview of the errors with one panel per joint (errors.png)."""
    paths = []
    n = runs[0].q.shape[1]
    for joint in range(n):
        paths.append(joint_response(runs, joint, folder / f"q{joint + 1}.png", case_title))
        if layout == "per_controller":
            paths.append(per_controller(runs, joint, "e", folder / f"e{joint + 1}.png", case_title))
            paths.append(per_controller(runs, joint, "tau", folder / f"tau{joint + 1}.png", case_title))
        else:
            paths.append(tracking_error(runs, joint, folder / f"e{joint + 1}.png", case_title))
            paths.append(torque(runs, joint, folder / f"tau{joint + 1}.png", case_title))
    if n > 2:
        paths.append(errors_by_joint(runs, folder / "errors.png", case_title))
    return paths


def per_controller(runs, joint: int, quantity: str, path: Path, case_title: str) -> Path:
    """One panel per controller, each on its own scale: e (deg) or the applied torque."""
    fig, axes = plt.subplots(len(runs), 1, figsize=(7, 1.9 * len(runs) + 0.6), sharex=True, squeeze=False)
    for i, (run, ax) in enumerate(zip(runs, axes[:, 0])):
        k = _stride(len(run.t))
        values = np.degrees(run.qr[:, joint] - run.q[:, joint]) if quantity == "e" else run.tau_applied[:, joint]
        ax.plot(run.t[::k], values[::k], lw=0.9, **style(run.law, i))
        ax.set_ylabel(f"{quantity}{joint + 1} [{'deg' if quantity == 'e' else 'N m'}]", fontsize=8)
        ax.set_title(run.label or run.law, fontsize=8)
        ax.grid(alpha=0.3)
    axes[0, 0].figure.suptitle(f"{case_title}: {'tracking error' if quantity == 'e' else 'torque'} "
                               f"{quantity}{joint + 1}, one panel per controller", fontsize=9)
    axes[-1, 0].set_xlabel("t [s]")
    return _save(fig, path)


def errors_by_joint(runs, path: Path, case_title: str) -> Path:
    """Tracking error of every joint, one panel per joint, every controller in each."""
    n = runs[0].q.shape[1]
    fig, axes = plt.subplots(n, 1, figsize=(7, 1.6 * n + 0.8), sharex=True, squeeze=False)
    for joint, ax in enumerate(axes[:, 0]):
        _lines(ax, runs, lambda r: np.degrees(r.qr[:, joint] - r.q[:, joint]))
        ax.set_ylabel(f"e{joint + 1} [deg]", fontsize=8)
        ax.grid(alpha=0.3)
    axes[0, 0].set_title(f"{case_title}: tracking errors")
    axes[-1, 0].set_xlabel("t [s]")
    _legend_below(axes[-1, 0])
    return _save(fig, path)


def workspace(tips: np.ndarray, start_xy, target_xy, path: Path, samples_note: str) -> Path:
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    ax.scatter(tips[:, 0], tips[:, 1], s=1, c="tab:blue", alpha=0.35, label=f"tip, {samples_note}")
    ax.plot(*start_xy, "ks", label="start (q = 0)")
    ax.plot(*target_xy, "r*", ms=14, label="target leaf")
    ax.set(xlabel="x [m]", ylabel="y [m]", title="Monte Carlo workspace (eq. (41))", aspect="equal")
    ax.legend(fontsize=8, loc="lower left")
    ax.grid(alpha=0.3)
    return _save(fig, path)


def planned_trajectory(reference, path: Path) -> Path:
    fig, axes = plt.subplots(3, 1, figsize=(7, 6), sharex=True)
    for values, ax, label in zip((reference.q, reference.dq, reference.ddq), axes,
                                 ("q [deg]", "dq [deg/s]", "ddq [deg/s^2]")):
        for joint in range(values.shape[1]):
            ax.plot(reference.t, np.degrees(values[:, joint]), label=f"joint {joint + 1}")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[0].set_title("Planned cycloidal joint trajectory (eq. (42))")
    axes[-1].set_xlabel("t [s]")
    return _save(fig, path)


def _arm_points(lengths, q) -> np.ndarray:
    """Base, elbow, tip of a planar 2R arm."""
    angles = np.cumsum(q)
    steps = np.stack([lengths * np.cos(angles), lengths * np.sin(angles)], axis=1)
    return np.vstack([[0.0, 0.0], np.cumsum(steps, axis=0)])


def _draw_arm(ax, lengths, q, target_xy, alpha=1.0, trail=None):
    points = _arm_points(lengths, q)
    ax.plot(points[:, 0], points[:, 1], "-o", color="tab:orange", lw=3, ms=5, alpha=alpha)
    if trail is not None:
        ax.plot(trail[:, 0], trail[:, 1], ":", color="tab:red", lw=1)
    ax.plot(*target_xy, "g*", ms=14)


def _quadrotor(ax):
    """The hovering body above the base: a bar with two rotors (drawing only)."""
    ax.plot([-0.12, 0.12], [0.03, 0.03], color="0.3", lw=4)
    for x in (-0.12, 0.12):
        ax.plot([x - 0.05, x + 0.05], [0.05, 0.05], color="0.5", lw=2)


def arm_frames(lengths, t, q, target_xy, folder: Path, title: str, frames: int = 6) -> list[Path]:
    """Snapshots at successive times (one PNG), and an animated GIF if pillow is there."""
    reach = float(np.sum(lengths)) * 1.1
    tips = np.array([_arm_points(lengths, qk)[-1] for qk in q[::_stride(len(t))]])
    fig, axes = plt.subplots(1, frames, figsize=(2.6 * frames, 2.9))
    picks = np.linspace(0, len(t) - 1, frames).astype(int)
    for ax, k in zip(axes, picks):
        _quadrotor(ax)
        _draw_arm(ax, lengths, q[k], target_xy, trail=tips[: max(1, k // _stride(len(t)))])
        ax.set(xlim=(-reach * 0.4, reach), ylim=(-reach * 0.4, reach), aspect="equal")
        ax.set_title(f"t = {t[k]:.2f} s", fontsize=9)
        ax.tick_params(labelsize=6)
    fig.suptitle(title, fontsize=10)
    paths = [_save(fig, folder / "arm_frames.png")]
    gif = _arm_gif(lengths, t, q, target_xy, folder / "arm.gif", reach)
    return paths + ([gif] if gif else [])


def _arm_gif(lengths, t, q, target_xy, path: Path, reach: float, fps: int = 10):
    try:
        import PIL  # noqa: F401
        from matplotlib.animation import FuncAnimation, PillowWriter
    except ImportError:
        return None
    picks = np.linspace(0, len(t) - 1, int(t[-1] * fps) + 1).astype(int)
    fig, ax = plt.subplots(figsize=(4, 4))

    def frame(i):
        ax.clear()
        _quadrotor(ax)
        k = picks[i]
        trail = np.array([_arm_points(lengths, q[j])[-1] for j in picks[: i + 1]])
        _draw_arm(ax, lengths, q[k], target_xy, trail=trail)
        ax.set(xlim=(-reach * 0.4, reach), ylim=(-reach * 0.4, reach), aspect="equal")
        ax.set_title(f"t = {t[k]:.2f} s", fontsize=9)
    FuncAnimation(fig, frame, frames=len(picks)).save(path, writer=PillowWriter(fps=fps))
    plt.close(fig)
    return path


def robustness_bars(table: dict, path: Path) -> Path:
    """RMSE over t >= 1 s per scenario and controller (log scale), one panel per joint."""
    keys = list(table)
    laws = list(next(iter(table.values()))["controllers"])
    n_joints = len(next(iter(table.values()))["controllers"][laws[0]]["joints"])
    fig, axes = plt.subplots(n_joints, 1, figsize=(10, 3.2 * n_joints), sharex=True)
    width = 0.8 / len(laws)
    x = np.arange(len(keys))
    for joint, ax in enumerate(np.atleast_1d(axes)):
        for i, law in enumerate(laws):
            values = [table[k]["controllers"][law]["joints"][joint]["rmse_after_1s"] for k in keys]
            values = [np.nan if v is None else v for v in values]
            label = next(iter(table.values()))["controllers"][law].get("label", law)
            ax.bar(x + (i - (len(laws) - 1) / 2) * width, values, width, label=label, **style(law, i))
        ax.set_yscale("log")
        ax.set_ylabel(f"RMSE e{joint + 1}, t >= 1 s [rad]")
        ax.grid(alpha=0.3, axis="y")
    axes_list = np.atleast_1d(axes)
    axes_list[0].legend(fontsize=7, ncol=len(laws), loc="upper center", bbox_to_anchor=(0.5, 1.25), frameon=False)
    axes_list[-1].set_xticks(x, keys, rotation=25, ha="right", fontsize=8)
    return _save(fig, path)
