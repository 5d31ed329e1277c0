"""Files a co-simulation run writes: the trajectory CSV, the board log and the
course picture (matplotlib, Agg back end), each atomically (scomp.util.fileio)."""
from __future__ import annotations

import csv
import io
import math
import threading
from pathlib import Path
from typing import Sequence

import numpy as np

from scomp.util.fileio import AtomicFile, atomic_write

#: Board units: a wheel speed (``*_640cps``: forward positive) and LVEL/RVEL/LVELCMD/RVELCMD
#: (``*_u``: the low byte of the command word, signed, as the board decodes it) in
#: velocity units of 640 encoder counts/s (5.155 mm/s); DISTi in mm as the board reads
#: it (17 x raw - 50, 0xFFFF = none or disabled); drives of 4096 (duty = |drive|/4096);
#: raw encoder counts (32-bit, as the board's ports carry them).  Beside each wheel speed in
#: board units, the same speed in mm/s (``*_mm_s``: the robot's mm/s per unit, 640 counts/s
#: over its counts per mm).  Ground truth (pose, side_cm) in cm and degrees.
ROW_COLUMNS = ("t_s", "x_cm", "y_cm", "heading_deg", "vl_640cps", "vr_640cps",
               *(f"dist{i}_mm" for i in range(8)), "lvelcmd_u", "rvelcmd_u", "lvel_u", "rvel_u",
               "lpwm_drive", "rpwm_drive", "sonaren", "lcount", "rcount", "keys", "section", "side_cm")
#: the file's columns: the session's row (ROW_COLUMNS), each mm/s column after its source
MM_S_OF = {"vl_mm_s": "vl_640cps", "vr_mm_s": "vr_640cps", "lvel_mm_s": "lvel_u", "rvel_mm_s": "rvel_u"}
TRAJ_COLUMNS = ("t_s", "x_cm", "y_cm", "heading_deg", "vl_640cps", "vr_640cps", "vl_mm_s", "vr_mm_s",
                *(f"dist{i}_mm" for i in range(8)), "lvelcmd_u", "rvelcmd_u", "lvel_u", "rvel_u",
                "lvel_mm_s", "rvel_mm_s",
                "lpwm_drive", "rpwm_drive", "sonaren", "lcount", "rcount", "keys", "section", "side_cm")


def write_trajectory(path: Path, rows: Sequence[tuple], mm_s_per_unit: float) -> None:
    """The rows (in ROW_COLUMNS' order) as trajectory.csv (TRAJ_COLUMNS: the mm/s columns
    added from the board-unit ones)."""
    at = {name: i for i, name in enumerate(ROW_COLUMNS)}
    pick: list[tuple[int, float | None]] = [(at[c], None) if c in at else (at[MM_S_OF[c]], mm_s_per_unit)
                                            for c in TRAJ_COLUMNS]
    with AtomicFile(path) as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(TRAJ_COLUMNS)
        for r in rows:
            w.writerow(_fmt(r[i]) if k is None else _fmt(float(r[i]) * k) for i, k in pick)


def _fmt(v: object) -> object:
    if isinstance(v, float):
        if math.isnan(v):
            return ""
        return f"{v:.6g}" if abs(v) < 1e5 else f"{v:.1f}"
    return v


def format_view(view: dict) -> str:
    """One board-log line's worth of what a person sees on the board."""
    lcd = view.get("lcd") or ["", ""]
    l1, l2 = (list(lcd) + ["", ""])[:2]
    line = (f"LCD [{str(l1):<16.16}|{str(l2):<16.16}]  HEX {str(view.get('hex', '')):>8}  "
            f"LEDR {int(view.get('ledr', 0)) & 0x3FFFF:018b}  LEDG {int(view.get('ledg', 0)) & 0x1FF:09b}")
    seg = view.get("seg")
    if seg:      # the raw segment bits of HEX7..HEX0 (bit 6 = g .. bit 0 = a, 0 = lit), 2 hex digits each
        line += "  SEG " + " ".join(f"{int(x) & 0x7F:02X}" for x in seg)
    return line


def write_board_log(path: Path, entries: Sequence[tuple[float, dict]], header: str,
                    events: Sequence[tuple[float, str]] = ()) -> None:
    """board.log: the header, then each view line ``t=  1.005 s  LCD [..]`` and
    each event line (already formatted, e.g. an IN/OUT with no device) in time order."""
    rows = [(t, 0, f"t={t:9.3f} s  {format_view(view)}") for t, view in entries]
    rows += [(t, 1, line) for t, line in events]
    rows.sort(key=lambda r: (r[0], r[1]))
    with AtomicFile(path) as f:
        f.write(header.rstrip("\n") + "\n")
        if not entries:
            f.write("(the display was never sampled)\n")
        for _, _, line in rows:
            f.write(line + "\n")


def plot_path(path: Path, *, segs_cm: np.ndarray, followed: np.ndarray,
              xs: np.ndarray, ys: np.ndarray, errs: np.ndarray, tolerance_cm: float,
              sections: list[dict], cross_dirs: np.ndarray, end_pose: tuple[float, float, float],
              body_cm: np.ndarray, start_body_cm: np.ndarray, title: str, end_text: str) -> None:
    """The course (walls), the followed wall's sections, the path coloured by
    the distance error (grey where it is not sampled), and where it ended.
    One picture at a time: pyplot's figures are global state, and runs at once
    (``scomp sim --jobs``) end in threads of one process."""
    with _PLOT_LOCK:
        _plot_path(path, segs_cm=segs_cm, followed=followed, xs=xs, ys=ys, errs=errs, tolerance_cm=tolerance_cm,
                   sections=sections, cross_dirs=cross_dirs, end_pose=end_pose, body_cm=body_cm,
                   start_body_cm=start_body_cm, title=title, end_text=end_text)


_PLOT_LOCK = threading.Lock()


def _plot_path(path: Path, *, segs_cm: np.ndarray, followed: np.ndarray,
               xs: np.ndarray, ys: np.ndarray, errs: np.ndarray, tolerance_cm: float,
               sections: list[dict], cross_dirs: np.ndarray, end_pose: tuple[float, float, float],
               body_cm: np.ndarray, start_body_cm: np.ndarray, title: str, end_text: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    # frame the run: the followed wall, the path and the start, 40 cm round them
    extent = [np.asarray(followed, float), start_body_cm, body_cm]
    if len(xs):
        extent.append(np.column_stack([xs, ys]))
    allp = np.vstack(extent)
    (xa, ya), (xb, yb) = allp.min(axis=0) - 40.0, allp.max(axis=0) + 40.0
    w, h = xb - xa, yb - ya
    if w < h * 0.6:                                   # not too narrow for the title
        xa, xb = (xa + xb) / 2 - h * 0.3, (xa + xb) / 2 + h * 0.3
        w = xb - xa
    fig_w = 8.0
    fig_h = min(10.0, max(4.0, fig_w * h / w + 1.6))
    fig, ax = plt.subplots(figsize=(fig_w, fig_h), dpi=110)
    for s in segs_cm:
        ax.plot([s[0], s[2]], [s[1], s[3]], color="0.15", lw=2.2, solid_capstyle="round")
    # sections of the followed wall, with the line that marks each one's end
    for k, sec in enumerate(sections):
        a, b = followed[k], followed[k + 1]
        col = "tab:green" if sec["accurate"] else ("tab:orange" if sec["completed"] else "tab:red")
        ax.plot([a[0], b[0]], [a[1], b[1]], color=col, lw=5, alpha=0.35, solid_capstyle="butt")
        mid = (a + b) / 2
        ax.annotate(str(k), mid, fontsize=9, ha="center", va="center",
                    bbox=dict(boxstyle="circle,pad=0.2", fc="white", ec=col))
        d = cross_dirs[k]
        nrm = np.array([-d[1], d[0]])
        p0, p1 = b - 40 * nrm, b + 40 * nrm
        ax.plot([p0[0], p1[0]], [p0[1], p1[1]], ls=":", color="0.5", lw=0.8)
    if len(xs) > 1:
        pts = np.column_stack([xs, ys]).reshape(-1, 1, 2)
        seg = np.concatenate([pts[:-1], pts[1:]], axis=1)
        e = np.asarray(errs[1:], dtype=float)
        grey = np.isnan(e)
        if grey.any():
            ax.add_collection(LineCollection(seg[grey], colors="0.6", lw=1.2))
        if (~grey).any():
            lc = LineCollection(seg[~grey], cmap="RdYlGn_r", lw=2.0)
            lc.set_array(np.abs(e[~grey]))
            lc.set_clim(0, 2 * tolerance_cm)
            ax.add_collection(lc)
            cb = fig.colorbar(lc, ax=ax, orientation="horizontal", fraction=0.04, pad=0.1, aspect=40)
            cb.set_label(f"|distance - target| (cm), band +-{tolerance_cm:g}")
    ax.fill(start_body_cm[:, 0], start_body_cm[:, 1], fc="tab:blue", alpha=0.25, ec="tab:blue")
    ax.fill(body_cm[:, 0], body_cm[:, 1], fc="tab:red", alpha=0.3, ec="tab:red")
    x, y, th = end_pose
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(xa, xb)
    ax.set_ylim(ya, yb)
    # put the label on the side of the end point that faces the middle of the plot
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    right = x > (x0 + x1) / 2
    up = y > (y0 + y1) / 2
    ax.annotate(end_text, (x, y), xytext=(-14 if right else 14, -14 if up else 14),
                textcoords="offset points", fontsize=9, color="tab:red",
                ha="right" if right else "left", va="top" if up else "bottom",
                bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.8),
                arrowprops=dict(arrowstyle="->", color="tab:red"))
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    ax.set_title(title, fontsize=10)
    ax.grid(True, lw=0.3, alpha=0.5)
    buf = io.BytesIO()
    # the title and the end's label also as PNG text (what tests and scripts read back)
    fig.savefig(buf, format="png", bbox_inches="tight",
                metadata={"Title": title.replace("\n", " "), "Description": end_text})
    plt.close(fig)
    atomic_write(path, buf.getvalue())
