#!/usr/bin/env python3
"""Render times of the blended models against their sharp-min twins, and their coverage against the
reference renderer (BENCHMARKS.md, "Ranges").

    bench/ranges/run.py [--isfc build/isfc] [--runs 3] [--time-limit 120] [--width 400 --height 300]
                        [--out DIR] [MODEL ...]

For each model (default: every lse*/smin*/sminexp*/overflow file here): the progressive render's
time (the median of --runs runs, from --stats), its iterations and rAA evaluations, and the ratio to
the twin joined by a sharp min (lseN_sS -> minN_sS, smin10_sS and sminexp10_sS -> min10_sS); then
one reference render, and `isfc compare`: pixels the progressive render covers that the reference
does not (false hits, "dilation") and the other way round ("erosion").  A render stopped by
--time-limit is marked with '>'.  Prints a Markdown table.
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def render(isfc, model, out, args, method="progressive", aov=None):
    stats = os.path.join(out, "stats.json")
    cmd = [isfc, "render", model, "-o", os.path.join(out, "img.png"), "--width", str(args.width), "--height",
           str(args.height), "--method", method, "--stats", stats, "-q"]
    if method == "progressive":
        cmd += ["--time-limit", str(args.time_limit)]
    if aov:
        cmd += ["--aov", "all=" + aov]
    subprocess.run(cmd, check=True)
    with open(stats) as f:
        return json.load(f)


def twin(name):
    if re.fullmatch(r"lse\d+_s\d+", name):
        return "min" + name[3:]
    if re.fullmatch(r"smin(exp)?10_s\d+", name):
        return "min10_" + name.split("_", 1)[1]
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--isfc", default=os.path.join(HERE, "..", "..", "build", "isfc"))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--time-limit", type=float, default=120)
    ap.add_argument("--width", type=int, default=400)
    ap.add_argument("--height", type=int, default=300)
    ap.add_argument("--out", default=None)
    ap.add_argument("models", nargs="*")
    args = ap.parse_args()
    models = args.models or sorted(
        os.path.join(HERE, f) for f in os.listdir(HERE)
        if f.endswith(".isf") and (f.startswith(("lse", "smin", "overflow"))))
    out = args.out or tempfile.mkdtemp(prefix="isf-ranges-")
    os.makedirs(out, exist_ok=True)
    times = {}

    def timed(path):
        name = os.path.basename(path)[:-4]
        if name in times:
            return times[name]
        runs = [render(args.isfc, path, out, args) for _ in range(args.runs)]
        secs = statistics.median(r["seconds"] for r in runs)
        r = runs[0]
        times[name] = (secs, not r["done"], r["iterations"], r["raa_evals"])
        return times[name]

    print("| model | time (s) | iterations | rAA evals | sharp twin (s) | ratio | false hits | missed |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for m in models:
        name = os.path.basename(m)[:-4]
        secs, cut, its, evals = timed(m)
        tw = twin(name)
        tw_txt, ratio = "", ""
        if tw:
            tsecs, tcut, _, _ = timed(os.path.join(os.path.dirname(m), tw + ".isf"))
            tw_txt = "%.3f" % tsecs
            ratio = "%s%.2f" % (">" if cut else "", secs / tsecs)
        prog = os.path.join(out, "prog.exr")
        ref = os.path.join(out, "ref.exr")
        render(args.isfc, m, out, args, aov=prog)
        render(args.isfc, m, out, args, method="reference", aov=ref)
        cj = os.path.join(out, "compare.json")
        subprocess.run([args.isfc, "compare", prog, ref, "--json", cj], check=True, stdout=subprocess.DEVNULL)
        with open(cj) as f:
            c = json.load(f)
        print("| %s | %s%.3f | %d | %d | %s | %s | %d | %d |" % (name, ">" if cut else "", secs, its, evals, tw_txt,
                                                                 ratio, c["dilation"], c["erosion"]))
        sys.stdout.flush()


if __name__ == "__main__":
    main()
