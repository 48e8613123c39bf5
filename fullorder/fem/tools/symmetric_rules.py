#!/usr/bin/env python3
"""Regenerates the symmetric quadrature tables of fullorder/fem/quadrature.cpp.

Each rule is a classical fully symmetric, positive-weight rule: the orbit
structure and a rough starting point come from the literature (Dunavant 1985,
Keast 1986, Walkington 2000), and the parameters are refined here by
Gauss-Newton on the moment equations, in 50-digit arithmetic (mpmath), so the
printed 20-digit values are exact to double precision.  Reference simplices:
triangle (0,0),(1,0),(0,1) (area 1/2), tetrahedron (0,0,0),(1,0,0),(0,1,0),
(0,0,1) (volume 1/6).  Weights printed sum to the reference measure.

Usage:  python3 symmetric_rules.py     (needs only mpmath); prints the C++\norbit tables {orbit, {parameters}, weight} pasted into quadrature.cpp.
"""
import itertools
import mpmath as mp

mp.mp.dps = 50


def orbit_points(kind, params, dim):
    """Barycentric points of one symmetry orbit (dim+1 coordinates)."""
    if dim == 2:
        if kind == "S3":
            base = [mp.mpf(1) / 3] * 3
        elif kind == "S21":
            a = params[0]
            base = [a, a, 1 - 2 * a]
        elif kind == "S111":
            a, b = params
            base = [a, b, 1 - a - b]
    else:
        if kind == "S4":
            base = [mp.mpf(1) / 4] * 4
        elif kind == "S31":
            a = params[0]
            base = [a, a, a, 1 - 3 * a]
        elif kind == "S22":
            a = params[0]
            base = [a, a, mp.mpf(1) / 2 - a, mp.mpf(1) / 2 - a]
        elif kind == "S211":
            a, b = params
            base = [a, a, b, 1 - 2 * a - b]
    pts = []
    for p in itertools.permutations(range(dim + 1)):
        q = tuple(base[i] for i in p)
        if not any(all(abs(q[i] - r[i]) < mp.mpf(10) ** -40 for i in range(dim + 1)) for r in pts):
            pts.append(q)
    return pts


N_PARAMS = {"S3": 0, "S21": 1, "S111": 2, "S4": 0, "S31": 1, "S22": 1, "S211": 2}


def expand(structure, x, dim):
    """Points (barycentric) and weights from the flat parameter vector x."""
    pts, wts, k = [], [], 0
    for kind in structure:
        n = N_PARAMS[kind]
        params = x[k:k + n]
        w = x[k + n]
        k += n + 1
        for p in orbit_points(kind, params, dim):
            pts.append(p)
            wts.append(w)
    return pts, wts


def exact_monomial(exps):
    """Integral of prod x_i^e_i over the reference simplex of dimension len(exps)."""
    num = mp.mpf(1)
    for e in exps:
        num *= mp.factorial(e)
    return num / mp.factorial(sum(exps) + len(exps))


def residual(structure, x, dim, degree):
    pts, wts = expand(structure, x, dim)
    r = []
    for exps in itertools.product(range(degree + 1), repeat=dim):
        if sum(exps) > degree:
            continue
        q = mp.mpf(0)
        for p, w in zip(pts, wts):
            term = w
            for i, e in enumerate(exps):
                term *= p[i + 1] ** e  # reference coords = barycentric 1..dim
            q += term
        r.append(q - exact_monomial(exps))
    return r


def refine(structure, x0, dim, degree):
    x = [mp.mpf(v) for v in x0]
    for _ in range(60):
        r = residual(structure, x, dim, degree)
        h = mp.mpf(10) ** -25
        cols = []
        for j in range(len(x)):
            xp = list(x)
            xp[j] += h
            rp = residual(structure, xp, dim, degree)
            cols.append([(rp[i] - r[i]) / h for i in range(len(r))])
        J = mp.matrix(len(r), len(x))
        for j in range(len(x)):
            for i in range(len(r)):
                J[i, j] = cols[j][i]
        R = mp.matrix(r)
        dx = mp.lu_solve(J.T * J, -(J.T * R))
        x = [x[j] + dx[j] for j in range(len(x))]
        if mp.norm(dx) < mp.mpf(10) ** -40:
            break
    res = max(abs(v) for v in residual(structure, x, dim, degree))
    return x, res


RULES = [
    # name, dim, degree, structure, start (weights normalised to the measure)
    ("triangle_6pt_deg4", 2, 4, ["S21", "S21"],
     [0.445948490915965, 0.223381589678011 / 2, 0.091576213509771, 0.109951743655322 / 2]),
    ("triangle_12pt_deg6", 2, 6, ["S21", "S21", "S111"],
     [0.249286745170910, 0.116786275726379 / 2, 0.063089014491502, 0.050844906370207 / 2,
      0.053145049844817, 0.310352451033784, 0.082851075618374 / 2]),
    ("triangle_16pt_deg8", 2, 8, ["S3", "S21", "S21", "S21", "S111"],
     [0.144315607677787 / 2, 0.459292588292723, 0.095091634267285 / 2,
      0.170569307751760, 0.103217370534718 / 2, 0.050547228317031, 0.032458497623198 / 2,
      0.008394777409958, 0.263112829634638, 0.027230314174435 / 2]),
    ("tet_14pt_deg5", 3, 5, ["S31", "S31", "S22"],
     [0.0927352503108912, 0.01224884051939366, 0.3108859192633006, 0.01878132095300264,
      0.0455037041256496, 0.007091003462846911]),
    ("tet_24pt_deg6", 3, 6, ["S31", "S31", "S31", "S211"],
     [0.214602871259151684, 0.0399227502581679 / 6, 0.0406739585346113397, 0.0100772110553207 / 6,
      0.322337890142275646, 0.0553571815436544 / 6, 0.0636610018750175299, 0.269672331458315867,
      0.0482142857142857 / 6]),
]

if __name__ == "__main__":
    for name, dim, degree, structure, x0 in RULES:
        x, res = refine(structure, x0, dim, degree)
        pts, wts = expand(structure, x, dim)
        print(f"// {name}: max moment residual {mp.nstr(res, 3)}, min weight "
              f"{mp.nstr(min(wts), 5)}, min barycentric {mp.nstr(min(min(p) for p in pts), 5)}")
        k = 0
        for kind in structure:
            n = N_PARAMS[kind]
            params = [mp.nstr(v, 20, min_fixed=-mp.inf) for v in x[k:k + n]] + ["0.0"] * (2 - n)
            print(f"    {{Orbit::{kind}, {{{params[0]}, {params[1]}}}, {mp.nstr(x[k + n], 20, min_fixed=-mp.inf)}}},")
            k += n + 1
