#!/usr/bin/env python3
"""gen_colormaps.py: generate the colormap tables of render/colormap.c.

    python3 tests/render/gen_colormaps.py > tables.c      (standard library only)
    python3 tests/render/gen_colormaps.py --check         (self checks)

viridis is regenerated from its published design definition (van der Walt &
Smith, 2015, "option D" of bids.github.io/colormap): lightness J' rises
linearly from 18.8671875 to 92.5 in CAM02-UCS while (a', b') follow a Bezier
curve through six control points, parameterised by normalised arc length.
The colour space is CAM02-UCS (Luo, Cui & Li 2006) on CIECAM02 (CIE 159:2004)
with the viewing conditions the design used: D65 white, Y_b = 20, average
surround and L_A = 5 * 64/pi (the value the viscm authors document as what
viridis was actually designed under).  sRGB per IEC 61966-2-1.

The diverging map is Moreland's (2009) "cool to warm" map: the end colours
(59, 76, 192) and (180, 4, 38) interpolated in the Msh space derived from
CIELAB (D65), through an unsaturated white of M = 88.
"""
import math
import sys


# ---------------------------------------------------------------- small linear algebra
def mul(m, v):
    return [sum(m[i][j] * v[j] for j in range(3)) for i in range(3)]


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def inv(m):
    (a, b, c), (d, e, f), (g, h, i) = m
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    return [[(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det],
            [(f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det],
            [(d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det]]


def sign(x):
    return (x > 0) - (x < 0)


# ---------------------------------------------------------------- sRGB / XYZ
M_SRGB_TO_XYZ = [[0.4124, 0.3576, 0.1805],
                 [0.2126, 0.7152, 0.0722],
                 [0.0193, 0.1192, 0.9505]]
M_XYZ_TO_SRGB = inv(M_SRGB_TO_XYZ)
WHITE_D65 = [95.047, 100.0, 108.883]


def srgb_decode(c):
    return [x / 12.92 if x <= 0.04045 else ((x + 0.055) / 1.055) ** 2.4 for x in c]


def srgb_encode(c):
    return [12.92 * x if x <= 0.0031308 else 1.055 * x ** (1 / 2.4) - 0.055 for x in c]


def clip01(c):
    return [min(max(x, 0.0), 1.0) for x in c]


# ---------------------------------------------------------------- CIECAM02
M_CAT02 = [[0.7328, 0.4296, -0.1624],
           [-0.7036, 1.6975, 0.0061],
           [0.0030, 0.0136, 0.9834]]
M_HPE = [[0.38971, 0.68898, -0.07868],
         [-0.22981, 1.18340, 0.04641],
         [0.0, 0.0, 1.0]]


class Ciecam02:
    def __init__(self, white, L_A, Y_b, F=1.0, c=0.69, Nc=1.0):
        self.c, self.Nc = c, Nc
        rgb_w = mul(M_CAT02, white)
        D = min(max(F * (1 - (1 / 3.6) * math.exp((-L_A - 42) / 92)), 0.0), 1.0)
        self.Dscale = [white[1] * D / r + 1 - D for r in rgb_w]
        k = 1 / (5 * L_A + 1)
        self.F_L = 0.2 * k ** 4 * (5 * L_A) + 0.1 * (1 - k ** 4) ** 2 * (5 * L_A) ** (1 / 3)
        self.n = Y_b / white[1]
        self.z = 1.48 + math.sqrt(self.n)
        self.N_bb = self.N_cb = 0.725 * self.n ** -0.2
        self.to_hpe = matmul(M_HPE, inv(M_CAT02))
        self.from_hpe = matmul(M_CAT02, inv(M_HPE))
        self.A_w = self._achromatic(self._adapt(mul(self.to_hpe, [s * r for s, r in zip(self.Dscale, rgb_w)])))

    def _adapt(self, rgb):
        out = []
        for r in rgb:
            x = (self.F_L * abs(r) / 100) ** 0.42
            out.append(sign(r) * 400 * x / (27.13 + x) + 0.1)
        return out

    def _unadapt(self, rgb_a):
        out = []
        for ra in rgb_a:
            y = ra - 0.1
            out.append(sign(y) * (100 / self.F_L) * (27.13 * abs(y) / (400 - abs(y))) ** (1 / 0.42))
        return out

    def _achromatic(self, r):
        return (2 * r[0] + r[1] + r[2] / 20 - 0.305) * self.N_bb

    def forward(self, xyz):
        """XYZ (Y of white = 100) -> J, M, h (radians)."""
        rgb = mul(M_CAT02, xyz)
        r = self._adapt(mul(self.to_hpe, [s * v for s, v in zip(self.Dscale, rgb)]))
        a = r[0] - 12 * r[1] / 11 + r[2] / 11
        b = (r[0] + r[1] - 2 * r[2]) / 9
        h = math.atan2(b, a)
        e_t = 0.25 * (math.cos(h + 2) + 3.8)
        J = 100 * (self._achromatic(r) / self.A_w) ** (self.c * self.z)
        t = (50000 / 13 * self.Nc * self.N_cb * e_t * math.hypot(a, b)) / (r[0] + r[1] + 21 / 20 * r[2])
        C = t ** 0.9 * math.sqrt(J / 100) * (1.64 - 0.29 ** self.n) ** 0.73
        return J, C * self.F_L ** 0.25, h

    def inverse(self, J, M, h):
        """J, M, h (radians) -> XYZ."""
        C = M / self.F_L ** 0.25
        t = (C / (math.sqrt(J / 100) * (1.64 - 0.29 ** self.n) ** 0.73)) ** (1 / 0.9)
        e_t = 0.25 * (math.cos(h + 2) + 3.8)
        A = self.A_w * (J / 100) ** (1 / (self.c * self.z))
        p2 = A / self.N_bb + 0.305
        p3 = 21 / 20
        sh, ch = math.sin(h), math.cos(h)
        if t == 0:
            a = b = 0.0
        else:
            p1 = (50000 / 13 * self.Nc * self.N_cb * e_t) / t
            if abs(sh) >= abs(ch):
                p4 = p1 / sh
                b = p2 * (2 + p3) * (460 / 1403) / (p4 + (2 + p3) * (220 / 1403) * (ch / sh)
                                                    - 27 / 1403 + p3 * (6300 / 1403))
                a = b * ch / sh
            else:
                p5 = p1 / ch
                a = p2 * (2 + p3) * (460 / 1403) / (p5 + (2 + p3) * (220 / 1403)
                                                    - (27 / 1403 - p3 * (6300 / 1403)) * (sh / ch))
                b = a * sh / ch
        r = [(460 * p2 + 451 * a + 288 * b) / 1403,
             (460 * p2 - 891 * a - 261 * b) / 1403,
             (460 * p2 - 220 * a - 6300 * b) / 1403]
        rgb_c = mul(self.from_hpe, self._unadapt(r))
        return mul(inv(M_CAT02), [v / s for v, s in zip(rgb_c, self.Dscale)])


def ucs_to_jmh(Jp, ap, bp):
    J = Jp / (1.7 - 0.007 * Jp)
    M = (math.exp(0.0228 * math.hypot(ap, bp)) - 1) / 0.0228
    return J, M, math.atan2(bp, ap)


def jmh_to_ucs(J, M, h):
    Mp = math.log(1 + 0.0228 * M) / 0.0228
    return 1.7 * J / (1 + 0.007 * J), Mp * math.cos(h), Mp * math.sin(h)


# ---------------------------------------------------------------- viridis
VIRIDIS_XP = [22.674387857633945, 11.221508276482126, -14.356589454756971,
              -47.18817758739222, -34.59001004812521, -6.0516291196352654]
VIRIDIS_YP = [-20.102530541012214, -33.08246073298429, -42.24476439790574,
              -5.595549738219887, 42.5065445026178, 40.13395157135497]
VIRIDIS_JP = (18.8671875, 92.5)


def bezier(t):
    n = len(VIRIDIS_XP) - 1
    x = y = 0.0
    for k in range(n + 1):
        w = math.comb(n, k) * t ** k * (1 - t) ** (n - k)
        x += w * VIRIDIS_XP[k]
        y += w * VIRIDIS_YP[k]
    return x, y


def viridis(count=256, arclength=True):
    cam = Ciecam02(WHITE_D65, L_A=(64 / math.pi) * 5, Y_b=20)
    grid_n = 20000
    pts = [bezier(i / grid_n) for i in range(grid_n + 1)]
    s = [0.0]
    for i in range(grid_n):
        s.append(s[-1] + math.hypot(pts[i + 1][0] - pts[i][0], pts[i + 1][1] - pts[i][1]))
    out = []
    j = 0
    for i in range(count):
        u = i / (count - 1)
        if arclength:  # t with normalised arc length u (linear inversion on the grid)
            target = u * s[-1]
            while j < grid_n - 1 and s[j + 1] < target:
                j += 1
            f = (target - s[j]) / (s[j + 1] - s[j])
            t = (j + f) / grid_n
        else:
            t = u
        ap, bp = bezier(t)
        Jp = VIRIDIS_JP[0] + (VIRIDIS_JP[1] - VIRIDIS_JP[0]) * u
        xyz = cam.inverse(*ucs_to_jmh(Jp, ap, bp))
        out.append(clip01(srgb_encode(mul(M_XYZ_TO_SRGB, [v / 100 for v in xyz]))))
    return out


# ---------------------------------------------------------------- Moreland cool-warm
def lab_f(t):
    return t ** (1 / 3) if t > (6 / 29) ** 3 else t / (3 * (6 / 29) ** 2) + 4 / 29


def lab_finv(f):
    return f ** 3 if f > 6 / 29 else 3 * (6 / 29) ** 2 * (f - 4 / 29)


def srgb_to_msh(rgb):
    xyz = mul(M_SRGB_TO_XYZ, srgb_decode(rgb))
    fx, fy, fz = (lab_f(100 * v / w) for v, w in zip(xyz, WHITE_D65))
    L, a, b = 116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)
    M = math.sqrt(L * L + a * a + b * b)
    return M, math.acos(L / M), math.atan2(b, a)


def msh_to_srgb(M, s, h):
    L, a, b = M * math.cos(s), M * math.sin(s) * math.cos(h), M * math.sin(s) * math.sin(h)
    fy = (L + 16) / 116
    xyz = [lab_finv(f) * w / 100 for f, w in zip((fy + a / 500, fy, fy - b / 200), WHITE_D65)]
    return clip01(srgb_encode(clip01(mul(M_XYZ_TO_SRGB, xyz))))


def adjust_hue(M, s, h, M_unsat):
    if M >= M_unsat:
        return h
    spin = s * math.sqrt(M_unsat ** 2 - M ** 2) / (M * math.sin(s))
    return h + spin if h > -math.pi / 3 else h - spin


def diverging(count=256, c1=(59, 76, 192), c2=(180, 4, 38)):
    out = []
    for i in range(count):
        x = i / (count - 1)
        M1, s1, h1 = srgb_to_msh([v / 255 for v in c1])
        M2, s2, h2 = srgb_to_msh([v / 255 for v in c2])
        if s1 > 0.05 and s2 > 0.05 and abs(h1 - h2) > math.pi / 3:
            Mmid = max(M1, M2, 88.0)
            if x < 0.5:
                M2, s2, h2, x = Mmid, 0.0, 0.0, 2 * x
            else:
                M1, s1, h1, x = Mmid, 0.0, 0.0, 2 * x - 1
        if s1 < 0.05 and s2 > 0.05:
            h1 = adjust_hue(M2, s2, h2, M1)
        elif s2 < 0.05 and s1 > 0.05:
            h2 = adjust_hue(M1, s1, h1, M2)
        out.append(msh_to_srgb((1 - x) * M1 + x * M2, (1 - x) * s1 + x * s2, (1 - x) * h1 + x * h2))
    return out


def emit(name, table):
    print("static const unsigned char %s[256][3] = {" % name)
    rows = ["{%3d, %3d, %3d}" % tuple(int(round(v * 255)) for v in c) for c in table]
    for i in range(0, 256, 4):
        print("    " + ", ".join(rows[i:i + 4]) + ("," if i + 4 < 256 else ""))
    print("};")


if __name__ == "__main__":
    if "--check" in sys.argv:
        cam = Ciecam02(WHITE_D65, L_A=(64 / math.pi) * 5, Y_b=20)
        xyz = [v * 100 for v in mul(M_SRGB_TO_XYZ, srgb_decode([0.3, 0.6, 0.2]))]
        back = cam.inverse(*ucs_to_jmh(*jmh_to_ucs(*cam.forward(xyz))))
        print("CIECAM02/UCS round trip error", max(abs(a - b) for a, b in zip(back, xyz)))
        for arc in (False, True):
            v = viridis(arclength=arc)
            print("arclength", arc, [[round(x, 5) for x in v[k]] for k in (0, 64, 128, 192, 255)])
        d = diverging()
        print("diverging", [[round(x * 255) for x in d[k]] for k in (0, 64, 128, 192, 255)])
        sys.exit(0)
    emit("viridis_table", viridis())
    print()
    emit("diverging_table", diverging())
