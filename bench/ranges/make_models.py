#!/usr/bin/env python3
"""Writes the blended models of bench/ranges (BENCHMARKS.md, "Ranges") into this folder.

Log-sum-exp unions  f = -log(sum_i exp(-k d_i)) / k  of N parts (spheres and capsules, alternating),
N = 2, 10, 30, in model units scaled by S = 1, 10, 30 (k = 11 in model units, as in published models:
at S = 30 the blend is a tenth of a unit on parts of ten), each beside the same parts joined by a sharp
min; the prelude's polynomial and exponential smooth minimums over the same parts; a surface whose exp
overflows.  The files are committed; run this again after changing it.
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
K = 11.0


def parts(n, s):
    """n parts on a golden-angle spiral inside a ball of radius ~0.8 s, sized to touch their neighbours."""
    out = []
    ring = 0.8 * s if n > 2 else 0.45 * s
    size = s * (0.42 if n == 2 else 0.9 / math.sqrt(n))
    for i in range(n):
        if n == 2:
            c = (ring * (1 if i else -1), 0.0, 0.0)
        else:
            y = 1 - 2 * (i + 0.5) / n
            rr = math.sqrt(max(0.0, 1 - y * y))
            th = i * math.pi * (3 - math.sqrt(5))
            c = (ring * rr * math.cos(th), ring * y * 0.8, ring * rr * math.sin(th))
        r = size * (0.8 + 0.4 * ((i * 7919) % 13) / 12)
        if i % 2 == 0:
            out.append("sphere(translate(p, [%.6g, %.6g, %.6g]), %.6g)" % (c[0], c[1], c[2], r))
        else:
            a = (c[0] - 0.5 * r, c[1] - 0.3 * r, c[2])
            b = (c[0] + 0.5 * r, c[1] + 0.3 * r, c[2] + 0.2 * r)
            out.append("capsule(p, [%.6g, %.6g, %.6g], [%.6g, %.6g, %.6g], %.6g)"
                       % (a[0], a[1], a[2], b[0], b[1], b[2], 0.6 * r))
    return out


def scene(s):
    return """
camera {
    eye = [%g, %g, %g];
    target = [0, 0, 0];
    up = [0, 1, 0];
    fov = 40;
}
light {
    direction = [0.6, 0.7, -0.4];
    color = [1.0, 0.95, 0.9];
    ambient = 0.12;
}
image { width = 400; height = 300; background = [0.05, 0.05, 0.08]; }
bounds sphere { center = [0, 0, 0]; radius = %g; }
""" % (0.4 * s, 0.9 * s, -3.4 * s, 1.7 * s)


def write(name, comment, lets, surface, s):
    with open(os.path.join(HERE, name + ".isf"), "w") as f:
        f.write("// bench/ranges/%s.isf (written by make_models.py): %s\n" % (name, comment))
        for i, d in enumerate(lets):
            f.write("let d%d = %s;\n" % (i, d))
        f.write("surface = %s;\n" % surface)
        f.write(scene(s))


def chain(fn, n, extra=""):
    expr = "d%d" % (n - 1)
    for i in range(n - 2, -1, -1):
        expr = "%s(d%d, %s%s)" % (fn, i, expr, extra)
    return expr


def main():
    for n in (2, 10, 30):
        for s in (1, 10, 30):
            ps = parts(n, s)
            terms = " + ".join("exp(-%g * d%d)" % (K, i) for i in range(n))
            write("lse%d_s%d" % (n, s), "log-sum-exp union of %d parts at model scale %d" % (n, s), ps,
                  "-log(%s) / %g" % (terms, K), s)
            write("min%d_s%d" % (n, s), "the parts of lse%d_s%d joined by a sharp min" % (n, s), ps,
                  chain("min", n), s)
    for s in (1, 30):
        ps = parts(10, s)
        write("smin10_s%d" % s, "the prelude's polynomial smooth minimum (width 1/%g) over 10 parts, scale %d" % (K, s),
              ps, chain("smin", 10, ", %g" % (1 / K)), s)
        write("sminexp10_s%d" % s, "the prelude's exponential smooth minimum (width 1/%g) over 10 parts, scale %d"
              % (K, s), ps, chain("smin_exp", 10, ", %g" % (1 / K)), s)
    write("overflow", "exp overflows to +inf beyond radius 1.71: f = +inf there, no surface",
          [], "exp(1000 * (length(p) - 1)) - 1", 1)


if __name__ == "__main__":
    main()
