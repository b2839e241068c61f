#!/usr/bin/python3
"""Random rendered takes, scored against their known timing (README, "Random takes").

Draws COUNT takes from a seeded generator (size 160x120 or 320x240, 30 or 60 fps, ease-in, -out,
-in-out, overshoot or two-stage, horizontal, vertical, diagonal or towards the camera, peak speeds
of about 1-12 px/frame, and at random sensor noise, flicker, a moving shadow, a spotlight, motion
blur, an uneven light change and tremor at rest), renders them with easecam_synth, runs
`easecam extract --json` with the true segment (--ts/--te) and with the automatic one, and prints
per take: timing r with the paper's alignment (ease-in at its last frame, the others at their
first), the automatic segment's offset from the true one, and the median ratio of v(t) to the true
speed smoothed by the flow's 5-frame stencil (the speed a centred stencil can see) inside the move.
The same seed gives the same takes. Takes under r 0.98 are listed at the end.

  scripts/random-takes.py                          40 takes, seed 7, build/ binaries
  scripts/random-takes.py --count 114 --seed 11 --json after.json
  scripts/random-takes.py --compare before.json --json after.json
  scripts/random-takes.py --gestures 2 --count 40    two tries per take, each scored
        (before.json from another binary: --easecam /path/to/old/easecam)

Renders are cached in --work (default build/random-takes) by their parameters. Standard library
only; Debian's /usr/bin/python3.
"""
import argparse
import concurrent.futures
import json
import math
import os
import random
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STENCIL = (28, 100, 100, 28)  # interval weights of the 5-frame stencil (/256), see algo/src/timing.cpp


def draw_takes(seed, count, gestures=1):
    rng = random.Random(seed)
    takes = []
    for i in range(count):
        size = rng.choice(["160x120", "320x240"])
        scale = 1 if size == "160x120" else 2
        fps = rng.choice([30, 30, 60])
        ease = rng.choice(["in", "out", "inout", "overshoot", "twostage"])
        direction = rng.choice(["h", "v", "d", "t"])
        peak = rng.uniform(1, 12)
        move = rng.choice([15, 25, 35, 45]) * (2 if fps == 60 else 1)
        rest = 20 if fps == 30 else 40
        travel = min(peak * move / 1.6, (100 if direction == "h" else 70) * scale)
        sign = rng.choice([-1, 1])
        args = ["--size", size, "--fps", str(fps), "--ease", ease, "--frames", f"{rest},{move},{rest}"]
        if direction == "h":
            args += ["--dx", f"{sign * travel:.0f}"]
        elif direction == "v":
            args += ["--dx", "0", "--dy", f"{sign * min(travel, 60 * scale):.0f}"]
        elif direction == "d":
            t = min(travel, 60 * scale) / 1.41
            args += ["--dx", f"{sign * t:.0f}", "--dy", f"{rng.choice([-1, 1]) * t:.0f}"]
        else:
            args += ["--dx", f"{sign * min(travel, 20 * scale):.0f}", "--hand-scale", "0.8",
                     "--hand-scale-end", str(rng.choice([1.3, 1.5]))]
        for option, p in (("--noise", 0.4), ("--flicker", 0.2), ("--shadow", 0.25), ("--spotlight", 0.2),
                          ("--blur", 0.2), ("--light-change", 0.1), ("--jitter", 0.2)):
            if rng.random() < p:
                value = {"--noise": str(rng.choice([1, 2, 3])), "--flicker": "0.05", "--blur": "0.5",
                         "--light-change": "0.05", "--jitter": "0.3"}.get(option)
                args += [option] + ([value] if value else [])
        if gestures == 2:  # a second try: back to the start after 0.3-2 s of rest
            args += ["--retry-after", str(round(rng.uniform(0.3, 2.0) * fps))]
        args += ["--seed", str(1000 + i)]
        takes.append((f"t{i}", {"h": "H", "v": "V", "d": "D", "t": "T"}[direction], size, ease, args))
    return takes


def pearson(a, b):
    n = len(a)
    ma, mb = sum(a) / n, sum(b) / n
    sa = math.sqrt(sum((x - ma) ** 2 for x in a))
    sb = math.sqrt(sum((y - mb) ** 2 for y in b))
    if sa == 0 or sb == 0:
        return float("nan")
    return sum((x - ma) * (y - mb) for x, y in zip(a, b)) / (sa * sb)


def timing_r(measured, truth, at_end):
    """The paper's rule: the shorter curve is padded with zeros, ease-in aligned at its end."""
    n = max(len(measured), len(truth))
    pad = lambda c: [0.0] * (n - len(c)) + c if at_end else c + [0.0] * (n - len(c))
    return pearson(pad(list(measured)), pad(list(truth)))


def run_take(take, easecam, synth, work):
    name, direction, size, ease, args = take
    # Option names lose their "--"; values keep their sign (dx 43 and dx -43 are different takes).
    key = "_".join(a[2:] if a.startswith("--") else a for a in args).replace(",", "-")
    y4m, truth_path = os.path.join(work, key + ".y4m"), os.path.join(work, key + ".json")
    if not (os.path.exists(y4m) and os.path.exists(truth_path)):
        subprocess.run([synth, "-o", y4m + ".part", "--truth", truth_path] + args, check=True, capture_output=True)
        os.replace(y4m + ".part", y4m)
    with open(truth_path) as f:
        truth = json.load(f)
    at_end = ease == "in"
    result = {"name": name, "direction": direction, "size": size, "ease": ease, "args": args,
              "true_segment": [truth["ts"], truth["te"]]}
    for label, extra in (("given", ["--ts", str(truth["ts"]), "--te", str(truth["te"])]), ("auto", [])):
        out = subprocess.run([easecam, "extract", "--json"] + extra + [y4m], capture_output=True, text=True)
        if out.returncode != 0:
            result["r_" + label] = float("nan")
            result["error_" + label] = out.stderr.strip()
            continue
        j = json.loads(out.stdout)
        result["r_" + label] = timing_r(j["timing"], truth["timing_abs"], at_end) if j["timing"] else float("nan")
        if label == "auto" and len(truth.get("gestures", [])) > 1:
            # Each true gesture against the found one that overlaps it most, by its own timing.
            result["gestures_found"] = len(j["gestures"])
            result["r_gestures"] = []
            for g in truth["gestures"]:
                overlap = lambda f: min(f["te"], g["te"]) - max(f["ts"], g["ts"])
                best = max(j["gestures"], key=overlap, default=None)
                ok = best is not None and overlap(best) > 0 and best.get("timing")
                result["r_gestures"].append(timing_r(best["timing"], g["timing_abs"], at_end) if ok else float("nan"))
        if label == "auto":
            result["segment"] = [j["segment"]["ts"], j["segment"]["te"]] if j["segment"] else None
            x, y = truth["x"], truth["y"]
            d = [math.hypot(x[k + 1] - x[k], y[k + 1] - y[k]) for k in range(len(x) - 1)]
            ratios = []
            for t in range(max(2, truth["ts"]), min(len(x) - 2, truth["te"] + 1)):
                seen = sum(w * d[t - 2 + k] for k, w in enumerate(STENCIL)) / 256
                if seen >= 0.5 and j["speed"][t] is not None:
                    ratios.append(j["speed"][t] / seen)
            ratios.sort()
            result["speed_ratio"] = ratios[len(ratios) // 2] if ratios else float("nan")
    return result


def fmt_r(v):
    return "  nan " if v != v else f"{v:6.3f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=7, help="generator seed: the same seed draws the same takes (default 7)")
    ap.add_argument("--count", type=int, default=40, help="how many takes (default 40)")
    ap.add_argument("--gestures", type=int, choices=(1, 2), default=1,
                    help="gestures per take: 2 adds a second try back to the start after 0.3-2 s of rest, "
                         "and scores each gesture by its own timing (default 1)")
    ap.add_argument("--easecam", default=os.path.join(ROOT, "build/host_tool/easecam"), help="the easecam binary to score")
    ap.add_argument("--synth", default=os.path.join(ROOT, "build/tests/easecam_synth"), help="the renderer")
    ap.add_argument("--work", default=os.path.join(ROOT, "build/random-takes"), help="where renders are cached")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="takes scored at once (default: the CPU count)")
    ap.add_argument("--json", help="write the per-take results here")
    ap.add_argument("--compare", help="results of an earlier run (--json) to compare with")
    opt = ap.parse_args()
    for tool in (opt.easecam, opt.synth):
        if not os.access(tool, os.X_OK):
            sys.exit(f"random-takes: {tool} is not built (cmake --build --preset default)")
    os.makedirs(opt.work, exist_ok=True)
    takes = draw_takes(opt.seed, opt.count, opt.gestures)
    with concurrent.futures.ThreadPoolExecutor(max_workers=opt.jobs) as pool:
        results = list(pool.map(lambda t: run_take(t, opt.easecam, opt.synth, opt.work), takes))
    before = {}
    if opt.compare:
        with open(opt.compare) as f:
            before = {r["name"]: r for r in json.load(f)}
    print(f"{'take':5s} dir size     ease      r given r auto  segment  speed/seen  {'was given/auto' if before else ''}")
    for r in results:
        ts, te = r["true_segment"]
        seg = f"{r['segment'][0] - ts:+d},{r['segment'][1] - te:+d}" if r.get("segment") else "none"
        was = before.get(r["name"])
        was_text = f"  {fmt_r(was['r_given'])} {fmt_r(was['r_auto'])}" if was else ""
        print(f"{r['name']:5s} {r['direction']:3s} {r['size']:8s} {r['ease']:9s} {fmt_r(r['r_given'])} {fmt_r(r['r_auto'])}"
              f"  {seg:8s} {r.get('speed_ratio', float('nan')):6.3f}{was_text}")
    for label in ("given", "auto"):
        low = [r["name"] for r in results if not r["r_" + label] >= 0.98]
        text = f"r < 0.98 with the {label} segment: {len(low)} of {len(results)} {' '.join(low)}"
        if before:
            was_low = [n for n, r in before.items() if not r["r_" + label] >= 0.98]
            text += f" (before: {len(was_low)})"
        print(text)
    multi = [r for r in results if "r_gestures" in r]
    if multi:
        two = [r for r in multi if r["gestures_found"] == 2]
        good = [r for r in two if all(x >= 0.98 for x in r["r_gestures"])]
        print(f"two-gesture takes: {len(two)} of {len(multi)} found as two, {len(good)} with both r >= 0.98; "
              f"not: {' '.join(r['name'] + '(' + str(r['gestures_found']) + ':' + ','.join(fmt_r(x).strip() for x in r['r_gestures']) + ')' for r in multi if r not in good)}")
    for direction in "HVDT":
        for size in ("160x120", "320x240"):
            ratios = sorted(r["speed_ratio"] for r in results if r["direction"] == direction and r["size"] == size
                            and not math.isnan(r.get("speed_ratio", math.nan)))
            if ratios:
                off = sum(1 for q in ratios if abs(q - 1) > 0.05)
                print(f"speed/seen {direction} {size}: median {ratios[len(ratios) // 2]:.3f}, "
                      f"{off} of {len(ratios)} off by more than 5 %")
    print("(T: towards the camera; its truth is the palm centre's speed, which the fastest cells exceed)")
    if opt.json:
        with open(opt.json, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
