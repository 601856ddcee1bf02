# Independent float64 model of C40DDOF.C (its 75 Hz Butterworth at the DM rate, decimation
# by 20, the NLMS of eq. 2.7 on the eq. 2.19 regressors, Newton on eq. 2.26 warm-started
# from Xo = 0.5, eq. 2.27, eq. 2.8-2.9), run on a `c40emu run --record-adc` CSV recording.
# Plain Python (no numpy), for docs/two_mode_convergence.md; not used by the tests.
#   python3 ddof_model.py REC.csv ALPHA [printed|restart|ls|offline_start] [REPS] [W1,..,W7]
# printed: as C40DDOF.C; restart: Newton from 1 for 20 steps each time (DDOFSIM.M);
# ls: also the off-line least squares of the kernel's own filtered, decimated data and the
# eigenvalues of its regressor correlation; offline_start: NLMS started at the given weights;
# REPS: play the recording that many times (a longer run on the same data).
import csv, math, sys
rec = sys.argv[1]; alpha = float(sys.argv[2]); mode = sys.argv[3] if len(sys.argv) > 3 else 'printed'
reps = int(sys.argv[4]) if len(sys.argv) > 4 else 1
rows = list(csv.reader(open(rec)))[1:]
Y = [-int(r[2]) / 16384 * -1 for r in rows]  # volts as the kernel: TY = -code/16384 ... sign irrelevant
U = [-int(r[3]) / 16384 * -1 for r in rows]
c = [3.692234261, -5.123180777, 3.165651468, -0.734870850]
d = [1.0e-04 * v for v in (0.103686192, 0.414744770, 0.622117156, 0.414744770, 0.1036861926)]
def filt(x):
    out = []; xs = [0]*5; ys = [0]*4
    for v in x:
        xs = [v] + xs[:4]
        f = sum(a*b for a, b in zip(c, ys)) + sum(a*b for a, b in zip(d, xs))
        ys = [f] + ys[:3]; out.append(f)
    return out
FY, FU = filt(Y), filt(U)
# decimate: counter==20 -> samples 19, 39, ... (calibration frames shift the phase; irrelevant)
y = FY[19::20]; u = FU[19::20]
fs = 200.0
W = [0.0]*7
if mode == 'offline_start':
    W = [float(v) for v in sys.argv[5].split(',')]
Xo = 0.5
yk = [0.0]*5; uk = [0.0]*3; vk = [0.0]*3
res = []
def newton(W, x, n):
    W1,W2,W3,W4 = W[:4]
    for _ in range(n):
        f = x**6 + W2*x**5 + (W1*W3+W4)*x**4 + (2*W2*W4 - W3*W3 + W4*W1*W1)*x**3 + (-W1*W3*W4 - W4*W4)*x**2 + W2*W4*W4*x - W4**3
        fp = 6*x**5 + 5*W2*x**4 + 4*(W1*W3+W4)*x**3 + 3*(2*W2*W4 - W3*W3 + W4*W1*W1)*x**2 + 2*(-W1*W3*W4 - W4*W4)*x + W2*W4*W4
        if fp == 0: break
        x = x - f/fp
    return x
def modal(a1, a2):
    t = (1+a1+a2)/(1-a1+a2)
    w = 2*fs*math.sqrt(t) if t > 0 else 0.0
    z = 2*fs*(1-a2)/(w*(1-a1+a2)) if w != 0 else float('inf')
    return w/(2*math.pi), z
n = len(y)
for rep in range(reps):
  for k in range(n):
    yk = [y[k]] + yk[:4]; uk = [u[k]] + uk[:2]
    vk = [uk[0] - 2*uk[1] + uk[2]] + vk[:2]
    P = yk[1:5] + vk
    val = sum(p*p for p in P)
    yout = sum(p*w for p, w in zip(P, W))
    e = yk[0] - yout
    if val > 0:
        W = [w + e*alpha*p/val for w, p in zip(W, P)]
    if mode == 'restart':
        Xo = newton(W, 1.0, 20)
    else:
        Xo = newton(W, Xo, 11)
    a12 = Xo
    if a12 == 0: continue
    a22 = -W[3]/a12
    if a12 == a22: continue
    a21 = (a22*W[0] - W[2])/(a12 - a22); a11 = -W[0] - a21
    res.append((modal(a11, a12), modal(a21, a22), W[:]))
last = res[-len(res)//10:]
def avg(i, j):
    v = [r[i][j] for r in last if math.isfinite(r[i][j])]
    return sum(v)/len(v) if v else float('nan')
print(f"alpha {alpha} {mode} reps {reps}: mode A f={avg(0,0):.2f} z={avg(0,1):.3f} | mode B f={avg(1,0):.2f} z={avg(1,1):.3f}; W={[round(w,4) for w in res[-1][2]]}")

if mode == 'ls':
    # off-line least squares on the kernel's own (filtered, decimated) data: normal equations
    rowsP = []; tgt = []
    for k in range(4, n):
        v = lambda j: u[j] - 2*u[j-1] + u[j-2]
        rowsP.append([y[k-1], y[k-2], y[k-3], y[k-4], v(k), v(k-1), v(k-2)]); tgt.append(y[k])
    A = [[sum(r[i]*r[j] for r in rowsP) for j in range(7)] for i in range(7)]
    b = [sum(r[i]*t for r, t in zip(rowsP, tgt)) for i in range(7)]
    M = [A[i] + [b[i]] for i in range(7)]
    for i in range(7):
        p = max(range(i, 7), key=lambda r: abs(M[r][i])); M[i], M[p] = M[p], M[i]
        for r in range(7):
            if r != i:
                f = M[r][i]/M[i][i]; M[r] = [a - f*c for a, c in zip(M[r], M[i])]
    Wls = [M[i][7]/M[i][i] for i in range(7)]
    print("LS weights", ','.join(f"{w:.6f}" for w in Wls))
    # eigenvalues of the normalized correlation (power iteration is too slow to write; use
    # the Jacobi method)
    R = [[A[i][j]/len(rowsP) for j in range(7)] for i in range(7)]
    tr = sum(R[i][i] for i in range(7))
    a = [row[:] for row in R]
    for sweep in range(60):
        for p in range(7):
            for q in range(p+1, 7):
                if abs(a[p][q]) < 1e-30: continue
                th = 0.5*math.atan2(2*a[p][q], a[q][q]-a[p][p])
                cs, sn = math.cos(th), math.sin(th)
                for k in range(7):
                    akp, akq = a[k][p], a[k][q]
                    a[k][p] = cs*akp - sn*akq; a[k][q] = sn*akp + cs*akq
                for k in range(7):
                    apk, aqk = a[p][k], a[q][k]
                    a[p][k] = cs*apk - sn*aqk; a[q][k] = sn*apk + cs*aqk
    ev = sorted(a[i][i] for i in range(7))
    print("eigenvalues/trace", [f"{e/tr:.2e}" for e in ev], "-> slowest NLMS time constant ~", f"{tr/ev[0]/alpha:.3g}", "steps at alpha", alpha)
