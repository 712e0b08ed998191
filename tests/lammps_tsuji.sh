# Sourced by the LAMMPS tests. tsuji_input E [NORMAL]: the input e' for LAMMPS' `damping tsuji`
# whose Tsuji polynomial P(e') is our damping factor alpha for restitution E
# (contact/restitution_damping.h): Eq. (4) for NORMAL linear (the default), the scaled Hertz
# impact for hertz. LAMMPS maps its input through P, so P is inverted by bisection.
tsuji_input() {
  /usr/bin/python3 - "$1" "${2:-linear}" << 'PY'
import math, sys
e, normal = float(sys.argv[1]), sys.argv[2]
def hertz_restitution(alpha):
    acc = lambda x, v: -max(x, 0) ** 1.5 - alpha * max(x, 0) ** 0.25 * v
    h, x, v, step = 2e-4, 0.0, 1.0, 0
    while True:
        k1x, k1v = v, acc(x, v)
        k2x, k2v = v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v)
        k3x, k3v = v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v)
        k4x, k4v = v + h * k3v, acc(x + h * k3x, v + h * k3v)
        xn, vn = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x), v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        if step > 0 and xn <= 0:
            f = x / (x - xn)
            return -(v + f * (vn - v))
        x, v, step = xn, vn, step + 1
if normal == "linear":
    l = math.log(e)
    target = 2 * abs(l) / math.sqrt(math.pi ** 2 + l * l)
else:
    lo, hi = 0.0, 1.0
    while hertz_restitution(hi) > e: hi *= 2
    for _ in range(60):
        if hi - lo <= 1e-12 * hi: break
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if hertz_restitution(mid) > e else (lo, mid)
    target = 0.5 * (lo + hi)
P = lambda c: 1.2728 - 4.2783 * c + 11.087 * c**2 - 22.348 * c**3 + 27.467 * c**4 - 18.022 * c**5 + 4.8218 * c**6
lo, hi = 0.0, 1.0
for _ in range(100):
    mid = (lo + hi) / 2
    lo, hi = (mid, hi) if P(mid) > target else (lo, mid)
assert abs(P(lo) / target - 1) < 1e-12, "alpha reached"
print(f"{lo:.17g}")
PY
}
