# Golden values of the paper's real SH (CS phase, seed N_lm) at high order, 50 digits (mpmath).
# Provenance of the kHighOrderGolden table in tests/pif/sh_test.cc: python3 sh_golden.py
import mpmath as mp
mp.mp.dps = 50

def Y(l, m, d):
    x, y, z = [mp.mpf(v) for v in d]
    n = mp.sqrt(x * x + y * y + z * z)
    x, y, z = x / n, y / n, z / n
    phi = mp.atan2(y, x)
    am = abs(m)
    N = mp.sqrt((2 * l + 1) / (2 * mp.pi) * mp.factorial(l - am) / mp.factorial(l + am))
    P = mp.legenp(l, am, z)
    if m > 0:
        return N * P * mp.cos(m * phi)
    if m < 0:
        return N * P * mp.sin(am * phi)
    return N * P / mp.sqrt(2)

dirs = {"d123": (1, 2, 3), "dtilt": (0.3, -0.5, 0.2), "dpole": (mp.sin(mp.mpf('1e-3')), 0, mp.cos(mp.mpf('1e-3')))}
cases = [("d123", 30, 0), ("d123", 30, 17), ("d123", 30, -29), ("d123", 30, 30),
         ("dtilt", 60, 0), ("dtilt", 60, 35), ("dtilt", 60, -60), ("d123", 60, -7),
         ("dtilt", 100, 0), ("dtilt", 100, 50), ("dtilt", 100, -85), ("d123", 100, 100),
         ("dpole", 30, 3), ("dpole", 60, 1)]
for name, l, m in cases:
    print('    {%s, %d, %d, %s},' % (name, l, m, mp.nstr(Y(l, m, dirs[name]), 17)))
