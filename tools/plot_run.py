#!/usr/bin/python3
"""Plots a laserbt run log (JSON lines, one object per line) in the style of the paper's figures.

Panels, top to bottom, all against daemon time [s]:
  laser spot position x, y, z [m]; tool position x, y, z [m] with the target (dashed);
  tool orientation roll, pitch, yaw [rad]; tool linear velocity [m/s]; tool angular
  velocity [rad/s]; gripper opening [m] and effort (0..1).
Coloured bands across every panel show which action node was running ("active").

Usage: /usr/bin/python3 tools/plot_run.py RUN_LOG[=OUT.png]... [-o OUT.png] [--svg] [--title TEXT]
Writes one figure per run log: OUT.png (default: RUN_LOG with .png), and OUT.svg too with --svg.
Exit status: 0 written, 1 bad input (messages as FILE:LINE: error: ...), 2 bad usage,
3 matplotlib missing.
"""

import argparse
import json
import math
import os
import sys


class RunLogError(Exception):
    """A problem with the run log; the message is ready to print."""


def _where(path, line):
    return f"{path}:{line}: error: " if line else f"{path}: error: "


def _number(value, what, path, line):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise RunLogError(f"{_where(path, line)}'{what}' must be a finite number, got {json.dumps(value)}")
    return float(value)


def _vector(value, size, what, path, line):
    if not isinstance(value, list) or len(value) != size:
        raise RunLogError(
            f"{_where(path, line)}'{what}' must be a list of {size} numbers, got {json.dumps(value)}")
    return [_number(v, what, path, line) for v in value]


def _object(record, key, path, line, nullable):
    if key not in record:
        if nullable:
            return None
        raise RunLogError(f"{_where(path, line)}missing '{key}'")
    value = record[key]
    if value is None and nullable:
        return None
    if not isinstance(value, dict):
        raise RunLogError(
            f"{_where(path, line)}'{key}' must be an object{' or null' if nullable else ''}, "
            f"got {json.dumps(value)}")
    return value


def _field(obj, key, parent, path, line):
    if key not in obj:
        raise RunLogError(f"{_where(path, line)}missing '{parent}.{key}'")
    return obj[key]


NAN3 = [math.nan] * 3


def parse_run_log(path):
    """Reads a run log into column lists. Raises RunLogError naming the file and line."""
    if not os.path.exists(path):
        raise RunLogError(f"{path}: error: no such file")
    if os.path.isdir(path):
        raise RunLogError(f"{path}: error: is a directory, not a run log")
    cols = {k: [] for k in ("t", "spot", "tool", "rpy", "lin", "ang", "target", "grip_pos",
                            "grip_effort", "holding", "active", "mode")}
    last_t = None
    with open(path, encoding="utf-8") as f:
        for number, text in enumerate(f, start=1):
            if not text.strip():
                continue
            try:
                record = json.loads(text)
            except json.JSONDecodeError as e:
                raise RunLogError(f"{_where(path, number)}not valid JSON ({e.msg} at column {e.colno})")
            if not isinstance(record, dict):
                raise RunLogError(f"{_where(path, number)}a line must hold one JSON object")
            if "t_s" not in record:
                raise RunLogError(f"{_where(path, number)}missing 't_s'")
            t = _number(record["t_s"], "t_s", path, number)
            if last_t is not None and t < last_t:
                raise RunLogError(
                    f"{_where(path, number)}'t_s' goes back from {last_t:g} to {t:g} "
                    "(does the file hold more than one run?)")
            last_t = t
            cols["t"].append(t)

            spot = _object(record, "spot", path, number, nullable=True)
            cols["spot"].append(NAN3 if spot is None else
                                _vector(_field(spot, "point", "spot", path, number), 3, "spot.point",
                                        path, number))

            tool = _object(record, "tool", path, number, nullable=False)
            cols["tool"].append(_vector(_field(tool, "position", "tool", path, number), 3,
                                        "tool.position", path, number))
            cols["rpy"].append(_vector(_field(tool, "rpy", "tool", path, number), 3, "tool.rpy",
                                       path, number))
            cols["lin"].append(_vector(_field(tool, "linear_velocity", "tool", path, number), 3,
                                       "tool.linear_velocity", path, number))
            cols["ang"].append(_vector(_field(tool, "angular_velocity", "tool", path, number), 3,
                                       "tool.angular_velocity", path, number))

            target = record.get("target")
            cols["target"].append(NAN3 if target is None else
                                  _vector(target, 3, "target", path, number))

            gripper = _object(record, "gripper", path, number, nullable=True)
            if gripper is None:
                cols["grip_pos"].append(math.nan)
                cols["grip_effort"].append(math.nan)
                cols["holding"].append(False)
            else:
                cols["grip_pos"].append(_number(_field(gripper, "position", "gripper", path, number),
                                                "gripper.position", path, number))
                cols["grip_effort"].append(_number(_field(gripper, "effort", "gripper", path, number),
                                                   "gripper.effort", path, number))
                cols["holding"].append(bool(gripper.get("holding", False)))

            active = record.get("active")
            if active is not None and not isinstance(active, str):
                raise RunLogError(
                    f"{_where(path, number)}'active' must be a string or null, got {json.dumps(active)}")
            cols["active"].append(active)
            mode = record.get("mode")
            cols["mode"].append(mode if isinstance(mode, str) else "")
    if not cols["t"]:
        raise RunLogError(f"{path}: error: no records (empty run log)")
    return cols


def active_segments(times, active):
    """[(name, t_start, t_end)] for each run of one non-null active node."""
    segments = []
    start = None
    for i, name in enumerate(active):
        if i > 0 and name == active[i - 1]:
            continue
        if start is not None and active[start] is not None:
            segments.append((active[start], times[start], times[i]))
        start = i
    if start is not None and active[start] is not None:
        end = times[-1] if len(times) - 1 > start else times[start] + 0.1
        segments.append((active[start], times[start], end))
    return segments


def _near(angle, reference):
    """angle + 2 k pi closest to reference."""
    return angle + 2 * math.pi * round((reference - angle) / (2 * math.pi))


def continuous_rpy(rows):
    """Roll-pitch-yaw made continuous for plotting.

    (r, p, y) and (r + pi, pi - p, y + pi) are the same rotation; near a top grasp (roll about
    +-pi) the logger may switch between them and wrap at +-pi. Each sample takes the form and
    the 2 pi offsets closest to the previous sample, so the curves show motion, not notation.
    """
    out = []
    for r, p, y in rows:
        candidates = ((r, p, y), (r + math.pi, math.pi - p, y + math.pi))
        if not out:
            out.append([r, p, y])
            continue
        prev = out[-1]
        best = None
        for c in candidates:
            moved = [_near(v, q) for v, q in zip(c, prev)]
            cost = sum((v - q) ** 2 for v, q in zip(moved, prev))
            if best is None or cost < best[0]:
                best = (cost, moved)
        out.append(best[1])
    return out


def plot(cols, out_png, svg=False, title=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    t = cols["t"]
    fig, axes = plt.subplots(6, 1, sharex=True, figsize=(10, 13))
    xyz_colors = ("tab:red", "tab:green", "tab:blue")

    def lines(ax, rows, labels, ylabel, styles="-"):
        for k in range(3):
            ax.plot(t, [r[k] for r in rows], styles, color=xyz_colors[k], label=labels[k], lw=1.2)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)

    lines(axes[0], cols["spot"], ("x", "y", "z"), "laser spot [m]")
    axes[0].legend(loc="upper right", ncol=3, fontsize=8)
    lines(axes[1], cols["tool"], ("x", "y", "z"), "tool position [m]")
    lines(axes[1], cols["target"], ("target x", "target y", "target z"), "tool position [m]", "--")
    axes[1].legend(loc="upper right", ncol=6, fontsize=8)
    rpy = continuous_rpy(cols["rpy"])
    lines(axes[2], rpy, ("roll", "pitch", "yaw"), "tool orientation [rad]")
    axes[2].legend(loc="upper right", ncol=3, fontsize=8)
    lines(axes[3], cols["lin"], ("vx", "vy", "vz"), "linear velocity [m/s]")
    axes[3].legend(loc="upper right", ncol=3, fontsize=8)
    lines(axes[4], cols["ang"], ("wx", "wy", "wz"), "angular velocity [rad/s]")
    axes[4].legend(loc="upper right", ncol=3, fontsize=8)
    ax = axes[5]
    ax.plot(t, cols["grip_pos"], color="tab:purple", lw=1.2, label="opening")
    ax.set_ylabel("gripper opening [m]")
    ax.grid(True, alpha=0.3)
    effort_ax = ax.twinx()
    effort_ax.plot(t, cols["grip_effort"], color="tab:orange", lw=1.2, label="effort")
    effort_ax.set_ylabel("gripper effort")
    effort_ax.set_ylim(-0.05, 1.05)
    handles = ax.get_legend_handles_labels()[0] + effort_ax.get_legend_handles_labels()[0]
    ax.legend(handles=handles, loc="upper right", fontsize=8)
    ax.set_xlabel("time [s]")

    segments = active_segments(t, cols["active"])
    names = []
    for name, _, _ in segments:
        if name not in names:
            names.append(name)
    palette = plt.get_cmap("tab20")
    color_of = {name: palette((2 * i + 1) % 20) for i, name in enumerate(names)}
    for a in axes:
        for name, t0, t1 in segments:
            a.axvspan(t0, t1, color=color_of[name], alpha=0.35, lw=0)
    if names:
        fig.legend(handles=[Patch(color=color_of[n], alpha=0.5, label=n) for n in names],
                   loc="upper center", ncol=min(len(names), 6), fontsize=9,
                   title="active command", bbox_to_anchor=(0.5, 0.975))
    if title:
        fig.suptitle(title, y=0.995)
    # Fixed margins: tight_layout would cost a third of the run time for the same picture.
    fig.subplots_adjust(left=0.095, right=0.92, bottom=0.045, top=0.915 if names else 0.96,
                        hspace=0.12)
    fig.savefig(out_png, dpi=100)
    written = [out_png]
    if svg:
        out_svg = os.path.splitext(out_png)[0] + ".svg"
        # No date and fixed element ids: the same run log gives the same file.
        matplotlib.rcParams["svg.hashsalt"] = "laserbt"
        fig.savefig(out_svg, metadata={"Date": None})
        written.append(out_svg)
    plt.close(fig)
    return written


def split_job(spec):
    """'RUN_LOG=OUT.png' -> (RUN_LOG, OUT.png); a bare RUN_LOG -> (RUN_LOG, RUN_LOG with .png).

    The split is at the first '=' whose left part is an existing file, so paths holding '='
    work; when no left part exists, at the first '=' (the missing log is then reported).
    """
    cuts = [i for i, c in enumerate(spec) if c == "="]
    if os.path.isfile(spec) or not cuts:
        return spec, os.path.splitext(spec)[0] + ".png"
    for i in cuts:
        if os.path.isfile(spec[:i]) and spec[i + 1:]:
            return spec[:i], spec[i + 1:]
    log, out = spec[:cuts[0]], spec[cuts[0] + 1:]
    return log, out or os.path.splitext(log)[0] + ".png"


def main(argv):
    parser = argparse.ArgumentParser(prog="plot_run.py", description=__doc__.splitlines()[0])
    parser.add_argument("run_logs", nargs="+", metavar="RUN_LOG[=OUT.png]",
                        help="run log(s), JSON lines; '=OUT.png' names the figure")
    parser.add_argument("-o", "--out", help="PNG to write, for a single run log "
                        "(default: the run log's name with .png)")
    parser.add_argument("--svg", action="store_true", help="also write an SVG beside each PNG")
    parser.add_argument("--title", help="figure title (default: the run log's name)")
    args = parser.parse_args(argv)
    jobs = [split_job(spec) for spec in args.run_logs]
    if args.out:
        if len(jobs) != 1:
            parser.error("-o/--out needs exactly one run log (use RUN_LOG=OUT.png for several)")
        jobs = [(jobs[0][0], args.out)]
    # Read every log first, so a bad one is reported before anything is drawn.
    parsed = []
    for log, out in jobs:
        try:
            parsed.append((log, out, parse_run_log(log)))
        except RunLogError as e:
            print(e, file=sys.stderr)
            return 1
        except (OSError, UnicodeDecodeError) as e:
            print(f"{log}: error: cannot read: {e}", file=sys.stderr)
            return 1
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print("plot_run.py: error: matplotlib is not installed for " + sys.executable +
              " (Debian: apt-get install python3-matplotlib)", file=sys.stderr)
        return 3
    for log, out, cols in parsed:
        try:
            written = plot(cols, out, svg=args.svg, title=args.title or os.path.basename(log))
        except OSError as e:
            print(f"{out}: error: cannot write: {e}", file=sys.stderr)
            return 1
        segments = active_segments(cols["t"], cols["active"])
        print(f"{log}: {len(cols['t'])} records, {cols['t'][-1] - cols['t'][0]:.1f} s, "
              f"{len(segments)} command segments -> {', '.join(written)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
