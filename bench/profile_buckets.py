#!/usr/bin/env python3
"""Where the time of a render goes (BENCHMARKS.md, "Where the time goes"): the self time of a perf
profile, summed by phase of the renderer.

    perf record -o p.data build/isfc render examples/paper/fig4_perlin1.isf -o f.png -q
    bench/profile_buckets.py p.data

The phases are told apart by symbol: runtime/render.c keeps its hot spots out of line (PROFILED) for
this.  Samples in JIT code, in the rAA rules (raa.c) and in the noises (noise.c) are kernel
evaluation.  A symbol of more than 0.1 % that no rule knows is listed on stderr as "other".
"""
import collections
import re
import subprocess
import sys

if len(sys.argv) != 2:
    sys.exit("usage: profile_buckets.py PERF.data")
data = sys.argv[1]
out = subprocess.run(["perf", "report", "-i", data, "--no-children", "--sort", "dso,symbol", "--stdio", "-q", "--percent-limit", "0"], capture_output=True, text=True).stdout
cats = collections.OrderedDict((k, 0.0) for k in ["kernel evaluation (JIT code, rAA rules, noise)", "queue (heap push/pop)", "depth marching", "cell splitting and tests (iterate, accept, test_cell, cell coords)", "shading", "pixel writes (fill)", "root refinement along rays (value_at, refine_root, first_root)", "image output and module loading (OpenImageIO, dynamic loader)", "compile (LLVM)", "other"])
for line in out.splitlines():
    m = re.match(r"\s*([\d.]+)%\s+(.+?)\s+\[(.)\]\s+(.*?)\s+-\s+-\s*$", line) or re.match(r"\s*([\d.]+)%\s+(.+?)\s+\[(.)\]\s+(.*)", line)
    if not m: continue
    pct, dso, kind, sym = float(m.group(1)), m.group(2), m.group(3), m.group(4).strip()
    if sym.startswith("isf__"): sym = sym[5:]  # the renderer's files' own functions (runtime/internal/render_internal.h)
    batch_rule = re.match(r"^(\w+)_(avx2|base)$", sym) or re.match(r"^isf_raa_\w+_n$", sym)
    if "LLVM" in dso or "libLLVM" in dso: c = "compile (LLVM)"
    elif batch_rule: c = "kernel evaluation (JIT code, rAA rules, noise)"
    elif sym in ("march_next", "march_take", "march_begin", "march_batch"): c = "depth marching"
    elif sym in ("test_children", "iterate_batch", "split_of", "split_in_t", "halve"): c = "cell splitting and tests (iterate, accept, test_cell, cell coords)"
    elif dso.startswith("[unknown]") or dso.startswith("[JIT") or sym.startswith("0x0000") or re.match(r"isf_(raa|perlin|sparse|worley|fractal|noise)", sym) or sym in ("fractal","piece","emit","affine_around","region_radius","lerp","up","tri","rad","finish","top_in","minmax","emit_interval","store_hull","bounds_from_affine","minmax_spec") or sym.startswith(("emit.", "isf_raa_", "fractal", "isf_perlin", "isf_sparse", "isf_worley")) or "noise" in sym: c = "kernel evaluation (JIT code, rAA rules, noise)"
    elif sym.startswith(("heap_", "steal_from", "sift_down", "push_locked", "pop_locked", "top_bucket", "publish", "queue_")): c = "queue (heap push/pop)"
    elif sym.startswith(("march", "tnode_")): c = "depth marching"
    elif sym in ("test", "test_child", "progressive") or sym.startswith(("iterate", "accept", "reject", "test_cell", "split_in_plane", "isf_cell_coords", "extents", "isf_renderer_step", "render_cell", "cell_t")): c = "cell splitting and tests (iterate, accept, test_cell, cell coords)"
    elif sym.startswith(("shade_", "pow", "__pow", "__ieee754_pow")): c = "shading"
    elif sym.startswith("fill"): c = "pixel writes (fill)"
    elif sym.startswith(("value_at", "refine_root", "first_root", "cast_ray")): c = "root refinement along rays (value_at, refine_root, first_root)"
    elif "OpenImageIO" in dso or "libpng" in dso or "ld-linux" in dso or "libz" in dso or sym.startswith(("do_lookup", "_dl_", "isf_renderer_snapshot", "png_", "deflate")) or "dl_" in sym: c = "image output and module loading (OpenImageIO, dynamic loader)"
    elif "libm" in dso or sym.startswith(("fmax", "fmin")): c = "kernel evaluation (JIT code, rAA rules, noise)"
    else:
        c = "other"
        if pct > 0.1: print("other:", pct, dso, sym, file=sys.stderr)
    cats[c] += pct
tot = sum(cats.values())
for k, v in cats.items(): print(f"{v:6.1f}%  {k}")
print(f"{tot:6.1f}%  total")
