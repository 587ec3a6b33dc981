#!/usr/bin/env python3
"""The survival table of docs/reliability.md from the campaigns of scripts/reliability.sh.

    python3 scripts/reliability_table.py OUT [--vision]   (OUT: the folder of the campaigns, each with its
                                                           campaign.json)

One row per fault and level (a --compare campaign gives one row per value): trials, runs that kept standing
(no fall, no supervisor trip), successes with the 95% Wilson interval, MuJoCo warnings and resets over all the
runs, max tilt (mean and worst), drift (mean) and the monitors' violation ticks (mean); read from campaign.json and
each trial's summary.json. --vision (scripts/reliability_vision.sh): instead of tilt and drift, what the camera
gave: frames delivered and dropped (means), the bottle in view (mean and worst fraction of the delivered
frames), the feature error's RMS (mean) and, for sag-bottle, the runs that grasped and the time to the grasp.
"""
import json
import math
import sys
from pathlib import Path


def wilson(k, n, z=1.959964):
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def rows(out: Path):
    for cj in sorted(out.glob("*/campaign.json")):
        c = json.loads(cj.read_text())
        name = cj.parent.name
        blocks = c["configurations"] if "configurations" in c else None
        if blocks is None and "compare" in c:
            blocks = c.get("blocks")
        if blocks is None:
            # the campaign's own sets, less the ones every survival campaign has
            own = [x for x in c.get("sets", []) if not x.startswith(("camera.enabled=", "scenario.duration_s="))]
            yield name, " ".join(own), cj.parent, c["trials"]
            continue
        for b in blocks:
            yield name, b.get("set", ""), cj.parent, b["trials"]


def summary(folder: Path, trial):
    """A trial's summary.json; a trial that left none (it crashed) as a run that neither stood nor succeeded."""
    p = folder / trial["dir"] / "summary.json"
    if not p.exists():
        return {"fell": True, "mujoco_reset": False, "success": False, "mujoco_warnings": 0, "metrics": {}}
    return json.loads(p.read_text())


def summarise(folder: Path, trials):
    n = len(trials)
    stood = ok = warn = resets = 0
    tilts, drifts, mon = [], [], []
    for t in trials:
        s = summary(folder, t)
        trip = s.get("supervisor", {}).get("state") == "damping"
        stood += (not s["fell"]) and not trip and not s["mujoco_reset"]
        ok += bool(s["success"])
        warn += s["mujoco_warnings"]
        resets += bool(s["mujoco_reset"])
        m = s["metrics"]
        tilts.append(m.get("max_tilt_deg", float("nan")))
        drifts.append(m.get("drift_m", float("nan")))
        mon.append(m.get("monitor_violation_ticks", 0))
    return n, stood, ok, warn, resets, tilts, drifts, mon


def vision_columns(folder: Path, trials):
    delivered, dropped, inview, err, grasped, t_grasp = [], [], [], [], 0, []
    for t in trials:
        s = summary(folder, t)
        m, cf = s["metrics"], s.get("camera_frames", {})
        delivered.append(cf.get("delivered", 0))
        dropped.append(cf.get("dropped", 0))
        if m.get("in_view_fraction") is not None:
            inview.append(m["in_view_fraction"])
        if m.get("feature_err_rms") is not None:
            err.append(m["feature_err_rms"])
        if m.get("time_to_grasp_s") is not None and s.get("success"):
            grasped += 1
            t_grasp.append(m["time_to_grasp_s"])
    mean = lambda v: sum(v) / len(v) if v else float("nan")
    grasp = f"{grasped}, {mean(t_grasp):.1f} s" if t_grasp else "-"
    return (f" {mean(delivered):.0f} / {mean(dropped):.0f} | {100 * mean(inview):.1f} / "
            f"{100 * min(inview) if inview else float('nan'):.1f} | {mean(err):.3f} | {grasp} |")


def main():
    args = [a for a in sys.argv[1:] if a != "--vision"]
    vision = len(args) != len(sys.argv) - 1
    if len(args) != 1:
        sys.exit("usage: reliability_table.py OUT [--vision]")
    out = Path(args[0])
    if not out.is_dir():
        sys.exit(f"reliability_table.py: {out}: no such folder")
    if vision:
        print("| campaign | fault (--set) | runs | standing | success (95% Wilson) | MuJoCo warnings / resets |"
              " frames delivered / dropped (mean) | bottle in view, mean / worst [% of frames] |"
              " feature error RMS (mean) | grasped, mean time to grasp |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
        for name, fault, folder, trials in rows(out):
            n, stood, ok, warn, resets, _, _, _ = summarise(folder, trials)
            lo, hi = wilson(ok, n)
            print(f"| {name} | `{fault or 'none'}` | {n} | {stood} | {ok} ({100 * lo:.0f}-{100 * hi:.0f}%) |"
                  f" {warn} / {resets} |" + vision_columns(folder, trials))
        return
    print("| campaign | fault (--set) | runs | standing | success (95% Wilson) | MuJoCo warnings / resets |"
          " max tilt mean / worst [deg] | drift mean [m] | monitor ticks mean |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, fault, folder, trials in rows(out):
        n, stood, ok, warn, resets, tilts, drifts, mon = summarise(folder, trials)
        lo, hi = wilson(ok, n)
        mean = lambda v: sum(v) / len(v) if v else float("nan")
        print(f"| {name} | `{fault or 'none'}` | {n} | {stood} | {ok} ({100 * lo:.0f}-{100 * hi:.0f}%) |"
              f" {warn} / {resets} | {mean(tilts):.2f} / {max(tilts):.2f} | {mean(drifts):.3f} | {mean(mon):.0f} |")


if __name__ == "__main__":
    main()
